//! The contacts as `cone` sees them: predicted, widened by their age, and Theorem 1's clear test against each (steps 1 and 3).

use crate::model::dynamics::{integrate, Command};
use crate::model::geometry::{is_clear, Vec2};
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::situation::{contacts, Contact, Neighbour, Situation};

/// The separation the law keeps from a contact: `R_s + cone_margin` (+ an
/// obstacle's radius, + how far a stale state may be off, [`drift_bound`]).
#[inline]
pub(super) fn separation(c: &Contact, p: &Params) -> f64 {
    p.r_safe + p.cone_margin + c.radius + c.uncertainty
}

/// The worst-case closing a state `age` seconds old hides [m]: the neighbour
/// was extrapolated along its reported arc (rate `omega`), but may have flown
/// any rate in `[-omega_max, omega_max]` since the stamp. Two unicycle arcs
/// from one state whose rates differ by at most `omega_max + |omega|` differ
/// in heading by at most that times `t`, so their ends are at most
/// `v (omega_max + |omega|) age^2 / 2` apart; and never more than `2 v age`.
pub fn drift_bound(v: f64, omega: f64, omega_max: f64, age: f64) -> f64 {
    let age = age.max(0.0);
    (0.5 * v * (omega_max + omega.abs()) * age * age).min(2.0 * v * age)
}

/// The neighbours as `cone` sees them: each stamped state extrapolated to now
/// along its reported arc (the unicycle with its reported turn rate, as
/// `params.compensate` does, whatever that flag says), and how far off it may be.
pub(super) fn predicted(s: &Situation<'_>) -> Vec<(Neighbour, f64)> {
    let p = s.params;
    s.neighbours
        .iter()
        .map(|n| {
            let kin = if n.age > 0.0 {
                integrate(&n.stamped, &Command { omega: n.omega, v: n.stamped.v }, n.age)
            } else {
                n.stamped
            };
            let age = n.age.max(p.cone_delay_bound);
            (Neighbour { kin, ..*n }, drift_bound(n.stamped.v, n.omega, p.omega_max, age))
        })
        .collect()
}

/// Step 1 on the predicted neighbours, each widened by its drift bound.
pub(super) fn cone_contacts(s: &Situation<'_>) -> Vec<Contact> {
    let predicted = predicted(s);
    let neighbours: Vec<Neighbour> = predicted.iter().map(|(n, _)| *n).collect();
    let mut out = contacts(&Situation { neighbours: &neighbours, ..*s });
    for c in &mut out {
        if let Some((_, u)) = predicted.iter().find(|(n, _)| c.other == Other::Vehicle(n.id)) {
            c.uncertainty = *u;
        }
    }
    out
}

/// A test's contact: vehicle 1 at `p = own - contact`, flying `v`, cooperative or not.
#[cfg(test)]
pub(super) fn vehicle_contact(p: Vec2, v: Vec2, cooperative: bool) -> Contact {
    Contact { other: Other::Vehicle(1), p, v, d: p.norm(), radius: 0.0, cooperative, uncertainty: 0.0, age: 0.0 }
}

/// Does contact `c` leave heading `heading` clear (step 3)? (The law calls [`clear_at`].)
#[cfg(test)]
pub(super) fn clear_for(c: &Contact, heading: f64, speed: f64, p: &Params) -> bool {
    clear_at(c, crate::model::geometry::velocity(speed, heading), 0.0, p)
}

/// [`clear_for`] of own velocity `own_v` (a heading's, computed once for all
/// contacts), with the separation widened by `widen` [m].
#[inline]
pub(super) fn clear_at(c: &Contact, own_v: Vec2, widen: f64, p: &Params) -> bool {
    is_clear(c.p, own_v - c.v, separation(c, p) + widen, p.horizon)
}

/// The share of a proven reach that the fan's and the rescue's searches
/// skip: each proof bounds how fast a margin can be used up as the heading
/// turns, so a turn of this share of the reach leaves a tenth of the margin,
/// which every reach keeps at least `1e-9` of its scale: far beyond
/// rounding, which is near `1e-16` of it.
pub(super) const SURE_SHARE: f64 = 0.9;

/// How far [rad] a heading of own velocity `own_v` (at `speed`) may turn
/// with some contact's clear test ([`clear_at`], unwidened) still surely
/// failing: 0 when no contact blocks it by a margin, or with a finite
/// horizon (the bound below does not follow `t* <= T_h`). The fan's search
/// skips the headings this close to a blocked one: they would fail too.
///
/// Why it is sure: with `P` the contact's offset, `W = own_v - V_j` and `s`
/// the separation, the test fails when `-P·W > 0` (`t* > 0`) and
/// `|P × W| < s |W|` (the miss distance `|P × W| / |W|` below `s`). Turning
/// the heading by `d` moves `W` by a chord of at most `speed |d|`, which
/// changes `-P·W` and `|P × W|` by at most `|P| speed |d|` and `s |W|` by at
/// most `s speed |d|`; [`SURE_SHARE`] of the turn that would use up the
/// smallest of the three margins (and keeps `|W|` away from the still-pair
/// branch) leaves each condition holding by a tenth of its margin.
pub(super) fn blocked_reach(own_v: Vec2, speed: f64, contacts: &[Contact], p: &Params) -> f64 {
    if p.horizon.is_finite() || speed.is_nan() || speed <= 0.0 {
        return 0.0;
    }
    contacts.iter().map(|c| reach_of(c, own_v, p)).fold(0.0, f64::max) / speed
}

/// [`blocked_reach`] against one contact, times the speed [m/s].
fn reach_of(c: &Contact, own_v: Vec2, p: &Params) -> f64 {
    /// Margins below this share of their scale are left to the test itself.
    const RELATIVE_FLOOR: f64 = 1e-9;
    let w = own_v - c.v;
    let (s, pn, wn) = (separation(c, p), c.p.norm(), w.norm());
    let closing = -c.p.dot(&w);
    let miss_margin = s * wn - (c.p.x * w.y - c.p.y * w.x).abs();
    if !(closing > RELATIVE_FLOOR * pn * wn && miss_margin > RELATIVE_FLOOR * (s + pn) * wn) {
        return 0.0;
    }
    let still = crate::model::geometry::STILL_EPS.sqrt();
    let bound = (closing / pn).min(miss_margin / (s + pn)).min(wn - still);
    (SURE_SHARE * bound).max(0.0)
}
