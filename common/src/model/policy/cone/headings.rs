//! The fan of candidate headings (step 2) and how far each lies from the goal bearing.

use crate::model::geometry::wrap_angle;
use crate::model::params::Params;
use crate::model::policy::cone::memory::Side;
use std::ops::Range;

/// The fan's reach either side of `psi` [rad] and its number of steps `k` per side.
pub(super) fn fan_size(p: &Params) -> (f64, i64) {
    let reach = p.omega_max * p.cone_lookahead;
    (reach, (reach / p.cone_resolution).ceil().max(1.0) as i64)
}

/// The fan's `i`-th heading, `i` in `-k..=k`.
#[inline]
fn fan_heading(psi: f64, reach: f64, i: i64, k: i64) -> f64 {
    // `reach * i / k` is odd in `i` bit for bit, so the fan is exactly symmetric about `psi`.
    wrap_angle(psi + reach * i as f64 / k as f64)
}

/// The candidate headings (step 2), right to left, then the bearing if reachable.
pub(super) fn candidates(psi: f64, bearing: f64, p: &Params) -> Vec<f64> {
    let (reach, k) = fan_size(p);
    let mut out: Vec<f64> = (-k..=k).map(|i| fan_heading(psi, reach, i, k)).collect();
    if wrap_angle(bearing - psi).abs() <= reach {
        out.push(bearing);
    }
    out
}

/// `nearest(candidates(psi, bearing, p), bearing)`, bit for bit, without the
/// fan: the law's unconstrained heading on every tick with a contact in view.
/// While the fan reaches less than a quarter turn either side (`reach < pi / 2`),
/// its headings less the bearing span less than `pi`, so the cost along the
/// fan has at most one turning point: a minimum where the bearing falls on the
/// fan (the nearest is within two steps of it) or a maximum (the nearest is an
/// end). Those steps and the ends are scanned in fan order, as `nearest` does.
pub(super) fn nearest_candidate(psi: f64, bearing: f64, p: &Params) -> f64 {
    let (reach, k) = fan_size(p);
    let offset = wrap_angle(bearing - psi);
    // (A NaN reach or offset fails the test too, and takes the whole fan.)
    let spans_under_a_quarter = reach < std::f64::consts::FRAC_PI_2 && offset.is_finite();
    if !spans_under_a_quarter {
        return nearest(candidates(psi, bearing, p).into_iter(), bearing).expect("the fan is never empty");
    }
    let at = ((offset * k as f64 / reach).round() as i64).clamp(-k, k);
    let (lo, hi) = ((at - 2).max(-k), (at + 2).min(k));
    let ends = [-k].into_iter().filter(|&i| i < lo).chain(lo..=hi).chain([k].into_iter().filter(|&i| i > hi));
    let fan = ends.map(|i| fan_heading(psi, reach, i, k));
    let reachable = (offset.abs() <= reach).then_some(bearing);
    nearest(fan.chain(reachable), bearing).expect("the fan is never empty")
}

/// Each side's candidates of [`candidates`]`(psi, bearing, p)`, nearest the
/// bearing first: the right side's indices, the bearing itself (when in the
/// list) then its fan range downwards; the left side's fan range upwards.
pub(super) struct SideWalks {
    pub right: (Option<usize>, Range<usize>),
    pub left: Range<usize>,
}

impl SideWalks {
    pub(super) fn right(&self) -> impl Iterator<Item = usize> + '_ {
        self.right.0.into_iter().chain(self.right.1.clone().rev())
    }

    pub(super) fn left(&self) -> impl Iterator<Item = usize> + '_ {
        self.left.clone()
    }
}

/// [`SideWalks`] of `cands`, laid out as [`candidates`] lays them out, or
/// `None` where the walks are not the order of the costs (a fan of a
/// quarter turn or more either side, a heading not finite): there the
/// caller sorts by cost.
///
/// Why the walks are that order, bit for bit: while the fan spans less than
/// `pi`, it holds at most one of the bearing and its antipode, the two points
/// where the side changes, so each side's headings are one run of indices;
/// along a run the cost moves by the fan's step (about `cone_resolution`)
/// per index, far beyond rounding, and grows away from the bearing: on the
/// right downwards, on the left upwards, whichever point splits the fan.
/// The bearing itself (cost 0) leads its side, the right; a fan heading of
/// cost 0 is the bearing's own value, tested alike.
pub(super) fn side_walks(cands: &[f64], bearing: f64, p: &Params) -> Option<SideWalks> {
    let (reach, k) = fan_size(p);
    let n = usize::try_from(2 * k + 1).ok()?;
    let ends_finite = cands.first().is_some_and(|h| h.is_finite()) && cands.get(n - 1).is_some_and(|h| h.is_finite());
    let laid_out = cands.len() == n || cands.len() == n + 1;
    if !(reach < std::f64::consts::FRAC_PI_2 && laid_out && ends_finite && bearing.is_finite()) {
        return None;
    }
    let first = side_of(cands[0], bearing);
    // The first index of the other side (`n`: none): the sides are one run each.
    let split = if side_of(cands[n - 1], bearing) == first {
        n
    } else {
        cands[..n].partition_point(|&h| side_of(h, bearing) == first)
    };
    let (low, high) = (0..split, split..n);
    let bearing_index = (cands.len() == n + 1).then_some(n);
    Some(match first {
        Side::Right => SideWalks { right: (bearing_index, low), left: high },
        Side::Left => SideWalks { right: (bearing_index, high), left: low },
    })
}

/// Distance of a heading from the bearing [rad]: what the law minimises.
pub(super) fn cost(heading: f64, bearing: f64) -> f64 {
    wrap_angle(heading - bearing).abs()
}

pub(super) fn side_of(heading: f64, bearing: f64) -> Side {
    if wrap_angle(heading - bearing) > 0.0 {
        Side::Left
    } else {
        Side::Right
    }
}

/// The nearest-to-bearing candidate among `it` (strictly less: the first, i.e.
/// the rightmost of the fan, wins a tie).
pub(super) fn nearest(it: impl Iterator<Item = f64>, bearing: f64) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for c in it {
        let k = cost(c, bearing);
        let better = match best {
            Some((bk, _)) => k < bk,
            None => true,
        };
        if better {
            best = Some((k, c));
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5000))]
        /// Bit for bit the scan of the whole fan: any heading and bearing, bearings
        /// on a fan heading (ties), beyond the fan's reach, behind; fans of every
        /// reach, those of a quarter turn and more through the whole scan.
        #[test]
        fn the_nearest_candidate_is_the_whole_fans(
            psi in -7.0..7.0f64,
            step in -400i64..400,
            nudge in prop_oneof![Just(0.0), -1e-12..1e-12f64, -0.02..0.02f64, -3.5..3.5f64],
            lookahead in prop_oneof![Just(0.3), 0.01..0.5f64],
            resolution in prop_oneof![Just(0.01), 0.003..0.2f64],
        ) {
            let p = Params { cone_lookahead: lookahead, cone_resolution: resolution, ..Params::default() };
            let (reach, k) = fan_size(&p);
            let bearing = wrap_angle(psi + reach * step as f64 / k as f64 + nudge);
            let whole = nearest(candidates(psi, bearing, &p).into_iter(), bearing).unwrap();
            prop_assert_eq!(nearest_candidate(psi, bearing, &p).to_bits(), whole.to_bits());
        }
    }
}
