//! The pass side of a pair: the sign of `L x W`, latched at entry, and the test of a heading against it.

use crate::model::geometry::Vec2;
use crate::model::params::Params;
use crate::model::policy::cone::contacts::separation;
use crate::model::policy::cone::memory::Pass;
use crate::model::policy::situation::Contact;

/// `L x W` for the relative velocity `w`: negative when the pair passes port to port.
pub(super) fn pass_cross(c: &Contact, w: Vec2) -> f64 {
    let l = -c.p;
    l.x * w.y - l.y * w.x
}

/// Does heading `heading` pass contact `c` on the latched side? A pair that
/// is not closing (`P . W >= 0`) or closes beyond the horizon passes either way.
#[cfg(test)]
pub(super) fn passes_as(c: &Contact, pass: Pass, heading: f64, speed: f64, p: &Params) -> bool {
    passes_at(c, pass, crate::model::geometry::velocity(speed, heading), p)
}

/// [`passes_as`] of own velocity `own_v` (see [`super::contacts::clear_at`]).
#[inline]
pub(super) fn passes_at(c: &Contact, pass: Pass, own_v: Vec2, p: &Params) -> bool {
    let w = own_v - c.v;
    let closing = c.p.dot(&w) < 0.0;
    let t_star = -c.p.dot(&w) / w.norm_squared().max(f64::MIN_POSITIVE);
    if !closing || t_star > p.horizon {
        return true;
    }
    match pass {
        Pass::Port => pass_cross(c, w) <= 0.0,
        Pass::Starboard => pass_cross(c, w) >= 0.0,
        Pass::Either => true,
    }
}

/// The pass side latched when a conflict with `c` begins, from the current
/// velocities `w = V_i - V_j`: port (the rules of the air) unless the pair is
/// already passing starboard with a straight-line miss of at least half the
/// separation, where crossing over to port would cost more than it buys. A
/// near collision course gives port on both sides, whatever their rounding.
pub(super) fn latch_pass(c: &Contact, w: Vec2, p: &Params) -> Pass {
    if !c.cooperative {
        return Pass::Either;
    }
    let cross = pass_cross(c, w);
    let miss = cross.abs() / w.norm().max(f64::MIN_POSITIVE);
    if cross > 0.0 && miss >= 0.5 * separation(c, p) {
        Pass::Starboard
    } else {
        Pass::Port
    }
}
