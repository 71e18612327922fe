//! The fan of candidate headings (step 2) and how far each lies from the goal bearing.

use crate::model::geometry::wrap_angle;
use crate::model::params::Params;
use crate::model::policy::cone::memory::Side;

/// The candidate headings (step 2), right to left, then the bearing if reachable.
pub(super) fn candidates(psi: f64, bearing: f64, p: &Params) -> Vec<f64> {
    let reach = p.omega_max * p.cone_lookahead;
    let k = (reach / p.cone_resolution).ceil().max(1.0) as i64;
    // `reach * i / k` is odd in `i` bit for bit, so the fan is exactly symmetric about `psi`.
    let mut out: Vec<f64> = (-k..=k).map(|i| wrap_angle(psi + reach * i as f64 / k as f64)).collect();
    if wrap_angle(bearing - psi).abs() <= reach {
        out.push(bearing);
    }
    out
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
