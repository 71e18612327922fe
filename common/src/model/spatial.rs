//! A uniform grid over one tick's positions (docs/MODEL.md §7): the points
//! near a point, and the nearest one, without touching the pairs beyond.
//!
//! The grid only proposes candidates, in index order; callers decide with
//! the same distance formula as the all-pairs code, in the same order, so
//! every count, sum and tie comes out bit for bit as before.

use crate::model::geometry::Vec2;

/// How the world finds the pairs it must look at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PairSearch {
    /// The uniform grid: cost grows as N at equal density.
    #[default]
    Grid,
    /// Every pair, every tick: the oracle the grid is tested against.
    AllPairs,
}

/// Points binned into square cells, each cell's points in index order.
#[derive(Debug, Clone)]
pub struct Grid {
    points: Vec<Vec2>,
    cell: f64,
    /// Cell coordinates of the lower-left cell.
    origin: (i64, i64),
    width: usize,
    height: usize,
    /// `items[starts[c]..starts[c + 1]]` are the indices in cell `c`, ascending.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// Points with a non-finite coordinate: a candidate of every query, as
    /// the all-pairs code compares them with everyone.
    strays: Vec<u32>,
}

/// Cells per point at most: a far outlier grows the cells instead of the memory.
const CELLS_PER_POINT: usize = 8;

/// Relative slack on every bound, larger than any rounding of the cell arithmetic.
const SLACK: f64 = 1e-9;

impl Grid {
    /// Bins `points` in cells of side at least `cell` (> 0): a query of radius
    /// up to `cell` looks at no more than 3 × 3 cells.
    pub fn new(points: Vec<Vec2>, cell: f64) -> Grid {
        let finite = |p: &Vec2| p.x.is_finite() && p.y.is_finite();
        let strays: Vec<u32> = (0..points.len() as u32).filter(|&i| !finite(&points[i as usize])).collect();
        let (mut lo, mut hi) =
            (Vec2::new(f64::INFINITY, f64::INFINITY), Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        for p in points.iter().filter(|p| finite(p)) {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let mut cell = if cell > 0.0 && cell.is_finite() { cell } else { 1.0 };
        let limit = CELLS_PER_POINT * points.len() + 64;
        if lo.x <= hi.x {
            // Grow the cells until the box holds at most `limit` of them.
            while ((hi.x - lo.x) / cell + 2.0) * ((hi.y - lo.y) / cell + 2.0) > limit as f64 {
                cell *= 2.0;
            }
        }
        let mut grid =
            Grid { points, cell, origin: (0, 0), width: 0, height: 0, starts: vec![0], items: Vec::new(), strays };
        if lo.x > hi.x {
            return grid;
        }
        let (x0, y0) = grid.cell_of(lo);
        let (x1, y1) = grid.cell_of(hi);
        grid.origin = (x0, y0);
        grid.width = (x1 - x0 + 1) as usize;
        grid.height = (y1 - y0 + 1) as usize;
        // Counting sort by cell, stable, so each cell lists its points by index.
        let mut counts = vec![0u32; grid.width * grid.height + 1];
        let slots: Vec<Option<usize>> = grid.points.iter().map(|p| finite(p).then(|| grid.slot(*p))).collect();
        for s in slots.iter().flatten() {
            counts[s + 1] += 1;
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let mut next = counts.clone();
        grid.items = vec![0; slots.iter().flatten().count()];
        for (i, s) in slots.iter().enumerate() {
            if let Some(s) = s {
                grid.items[next[*s] as usize] = i as u32;
                next[*s] += 1;
            }
        }
        grid.starts = counts;
        grid
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    fn cell_of(&self, p: Vec2) -> (i64, i64) {
        (floor(p.x / self.cell), floor(p.y / self.cell))
    }

    fn slot(&self, p: Vec2) -> usize {
        let (cx, cy) = self.cell_of(p);
        (cy - self.origin.1) as usize * self.width + (cx - self.origin.0) as usize
    }

    /// The points of cell `(cx, cy)` in grid coordinates (empty outside the grid).
    fn cell_items(&self, cx: i64, cy: i64) -> &[u32] {
        if cx < 0 || cy < 0 || cx >= self.width as i64 || cy >= self.height as i64 {
            return &[];
        }
        let c = cy as usize * self.width + cx as usize;
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// Every point that may lie within `r` of `p` (a superset), ascending,
    /// into `out` (cleared first).
    pub fn near(&self, p: Vec2, r: f64, out: &mut Vec<u32>) {
        out.clear();
        out.extend_from_slice(&self.strays);
        if !(p.x.is_finite() && p.y.is_finite() && r.is_finite()) {
            // Its distances are NaN, which no comparison with a radius cuts:
            // every point is a candidate, as in the all-pairs code.
            out.clear();
            out.extend(0..self.points.len() as u32);
            return;
        }
        let pad = r * (1.0 + SLACK) + SLACK * (1.0 + p.x.abs() + p.y.abs());
        let (x0, y0) = self.cell_of(p - Vec2::new(pad, pad));
        let (x1, y1) = self.cell_of(p + Vec2::new(pad, pad));
        let (x0, x1) = ((x0 - self.origin.0).max(0), (x1 - self.origin.0).min(self.width as i64 - 1));
        if x0 <= x1 {
            for y in (y0 - self.origin.1).max(0)..=(y1 - self.origin.1).min(self.height as i64 - 1) {
                // A row of cells is one run of `items`.
                out.extend_from_slice(self.row(y, x0, x1));
            }
        }
        out.sort_unstable();
    }

    /// The point other than `skip` with the smallest `distance` (the
    /// smallest index on a tie, as a scan in index order finds it), searched
    /// ring by ring outwards from `p`; `None` when no distance is finite.
    /// `distance(j)` must be the distance from `p` to point `j`.
    pub fn nearest(&self, p: Vec2, skip: usize, mut distance: impl FnMut(usize) -> f64) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        let mut offer = |j: usize, best: &mut Option<(usize, f64)>| {
            if j == skip {
                return;
            }
            let d = distance(j);
            match *best {
                Some((k, b)) if d < b || (d == b && j < k) => *best = Some((j, d)),
                None if d < f64::INFINITY => *best = Some((j, d)),
                _ => {}
            }
        };
        for &j in &self.strays {
            offer(j as usize, &mut best);
        }
        if !(p.x.is_finite() && p.y.is_finite()) || self.width == 0 {
            for j in 0..self.points.len() {
                offer(j, &mut best);
            }
            return best;
        }
        let (ax, ay) = self.cell_of(p);
        let (cx, cy) = (ax - self.origin.0, ay - self.origin.1);
        let rings = self.width.max(self.height) as i64 + cx.abs().max(cy.abs());
        let margin = SLACK * (self.cell + p.x.abs() + p.y.abs());
        let mut visited = 0usize;
        for k in 0..=rings {
            // Every point not yet visited lies outside the block of rings
            // 0..k: at least as far as that block's nearest edge.
            let edge = |a: i64, x: f64| (x - (a - k + 1) as f64 * self.cell).min((a + k) as f64 * self.cell - x);
            let reach = edge(ax, p.x).min(edge(ay, p.y));
            if best.is_some_and(|(_, b)| b < reach - margin) {
                return best;
            }
            if visited > self.points.len() {
                // A sparse grid: one scan of all points is cheaper than more rings.
                for j in 0..self.points.len() {
                    offer(j, &mut best);
                }
                return best;
            }
            visited += self.ring(cx, cy, k, |items| {
                for &j in items {
                    offer(j as usize, &mut best);
                }
            });
        }
        best
    }

    /// Hands `f` the points of every cell of the grid at Chebyshev distance
    /// exactly `k` from cell `(cx, cy)`; returns how many cells it visited.
    fn ring(&self, cx: i64, cy: i64, k: i64, mut f: impl FnMut(&[u32])) -> usize {
        let (w, h) = (self.width as i64, self.height as i64);
        let (x0, x1) = ((cx - k).max(0), (cx + k).min(w - 1));
        let mut visited = 0;
        // The bottom and top rows are contiguous runs of cells: one slice each.
        for y in if k > 0 { [cy - k, cy + k] } else { [cy, h] } {
            if (0..h).contains(&y) && x0 <= x1 {
                f(self.row(y, x0, x1));
                visited += (x1 - x0 + 1) as usize;
            }
        }
        for y in (cy - k + 1).max(0)..=(cy + k - 1).min(h - 1) {
            for x in [cx - k, cx + k] {
                if (0..w).contains(&x) {
                    f(self.cell_items(x, y));
                    visited += 1;
                }
            }
        }
        visited
    }

    /// The points of cells `x0..=x1` of row `y` (all inside the grid), in one slice.
    fn row(&self, y: i64, x0: i64, x1: i64) -> &[u32] {
        let c = y as usize * self.width;
        &self.items[self.starts[c + x0 as usize] as usize..self.starts[c + x1 as usize + 1] as usize]
    }
}

/// `x.floor() as i64`, without the call into libm that `floor` compiles to
/// on baseline x86-64 (`as` truncates towards zero and saturates).
fn floor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t - 1
    } else {
        t
    }
}

#[cfg(test)]
mod tests;
