//! The pass side of a pair: the sign of `L x W`, latched at entry, and the test of a heading against it.

use crate::model::geometry::Vec2;
use crate::model::params::Params;
use crate::model::policy::cone::contacts::{separation, SURE_SHARE};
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

/// How far [rad] a heading of own velocity `own_v` (at `speed`) may turn
/// with [`passes_at`] on `pass` still surely failing: 0 when the heading
/// passes, fails by no margin, or with a finite horizon. The fan's search
/// skips the headings this close to one on the wrong side (they would fail too).
///
/// Why it is sure: with `P` the contact's offset and `W = own_v - V_j`, the
/// test fails when the pair closes (`-P·W > 0`) with `L x W` (`L = -P`) of
/// the wrong sign. Turning the heading by `d` moves `W` by a chord of at most
/// `speed |d|`, which changes `P·W` and `L x W` by at most `|P| speed |d|`;
/// [`SURE_SHARE`] of the turn that would use up the smaller margin leaves
/// both holding by a tenth of it.
pub(super) fn pass_reach(c: &Contact, pass: Pass, own_v: Vec2, speed: f64, p: &Params) -> f64 {
    /// Margins below this share of their scale are left to the test itself.
    const RELATIVE_FLOOR: f64 = 1e-9;
    if p.horizon.is_finite() || speed.is_nan() || speed <= 0.0 {
        return 0.0;
    }
    let w = own_v - c.v;
    let wrong = match pass {
        Pass::Port => pass_cross(c, w),
        Pass::Starboard => -pass_cross(c, w),
        Pass::Either => return 0.0,
    };
    let (closing, pn) = (-c.p.dot(&w), c.p.norm());
    let floor = RELATIVE_FLOOR * pn * w.norm();
    if closing > floor && wrong > floor {
        SURE_SHARE * closing.min(wrong) / (pn * speed)
    } else {
        0.0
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
