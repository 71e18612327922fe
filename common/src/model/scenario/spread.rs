//! Points kept at least a distance apart, as a generator draws them: the far-enough test by cells, not against every point.

use std::collections::HashMap;

/// Cell coordinates beyond this many cells from the origin are not used: the
/// cell of a point is `floor(x / min)`, exact to far better than a cell
/// while `x / min` is well inside f64's integers.
const CELL_RANGE: f64 = 1e15;

/// Points at least `min` apart: [`Spread::far`] answers as a test against
/// every point kept would (`distance >= min` for all, the distance as
/// [`distance`] computes it), looking only at the points of the 5 x 5 cells
/// of side `min` around the point. A point three or more cells away in either
/// coordinate is more than `min` away (two whole cells, less any rounding of
/// the cell arithmetic, which is far below a cell), so it passes the test.
pub(super) struct Spread {
    min: f64,
    cells: HashMap<(i64, i64), Vec<[f64; 2]>>,
    /// The points the cells cannot hold (a coordinate not finite or too far
    /// out, or a `min` not positive and finite): met by every query.
    strays: Vec<[f64; 2]>,
    /// Every point, for a query the cells cannot hold.
    all: Vec<[f64; 2]>,
}

/// Distance between two points.
pub(super) fn distance(a: &[f64; 2], b: &[f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

impl Spread {
    pub(super) fn new(min: f64) -> Self {
        Spread { min, cells: HashMap::new(), strays: Vec::new(), all: Vec::new() }
    }

    /// The cell of `a`, where the cells can hold it.
    fn cell_of(&self, a: &[f64; 2]) -> Option<(i64, i64)> {
        let usable = self.min > 0.0 && self.min.is_finite();
        let (x, y) = (a[0] / self.min, a[1] / self.min);
        (usable && x.abs() < CELL_RANGE && y.abs() < CELL_RANGE).then(|| (x.floor() as i64, y.floor() as i64))
    }

    /// Is `a` at least `min` from every point kept?
    pub(super) fn far(&self, a: &[f64; 2]) -> bool {
        let Some((cx, cy)) = self.cell_of(a) else {
            return self.all.iter().all(|b| distance(a, b) >= self.min);
        };
        let near = (-2..=2).flat_map(|dx| (-2..=2).map(move |dy| (cx + dx, cy + dy)));
        let mut candidates = near.filter_map(|c| self.cells.get(&c)).flatten().chain(&self.strays);
        candidates.all(|b| distance(a, b) >= self.min)
    }

    pub(super) fn insert(&mut self, a: [f64; 2]) {
        match self.cell_of(&a) {
            Some(c) => self.cells.entry(c).or_default().push(a),
            None => self.strays.push(a),
        }
        self.all.push(a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        /// The cells answer as the test against every point does: points
        /// drawn in clusters (many near each other, some exactly `min` apart),
        /// with strays the cells cannot hold and separations of every scale.
        #[test]
        fn the_cells_answer_as_every_point_does(
            min in prop_oneof![Just(0.0), Just(f64::INFINITY), 1e-3..1e3f64],
            centre in (-1e3..1e3f64, -1e3..1e3f64),
            offsets in proptest::collection::vec((-3.0..3.0f64, -3.0..3.0f64, 0u8..8), 1..80),
        ) {
            let mut spread = Spread::new(min);
            let mut kept: Vec<[f64; 2]> = Vec::new();
            for (dx, dy, kind) in offsets {
                let scale = if min.is_finite() && min > 0.0 { min } else { 1.0 };
                let a = match kind {
                    0 => [f64::NAN, centre.1],
                    1 => [1e300, centre.1 + dy * scale],
                    // Exactly `min` along an axis from the last point kept.
                    2 => kept.last().map_or([centre.0, centre.1], |b| [b[0] + scale, b[1]]),
                    _ => [centre.0 + dx * scale, centre.1 + dy * scale],
                };
                let every = kept.iter().all(|b| distance(&a, b) >= min);
                prop_assert_eq!(spread.far(&a), every, "{:?} against {:?}", a, kept);
                if every || kind % 2 == 0 {
                    spread.insert(a);
                    kept.push(a);
                }
            }
        }
    }
}
