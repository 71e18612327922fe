//! The guard (step 8): a safety filter over the command of steps 1–7, in the
//! shape of simplex and backup-set designs. Each pair keeps an agreed escape,
//! the physical limit's own maneuver (docs/MODEL.md §14: every party that
//! cooperates turns at full rate at once in a fixed sense until the pair is
//! clear); the law's command flies only while that escape, started one tick
//! later, would still keep `R_s`; else the escape flies.
//!
//! Agreement without talking: while the law flies, each tick the escape is
//! chosen from the pair's predicted state a tick ahead, as the turn senses
//! (in the pair's own order, smaller id first) with the largest margin, the
//! one held so far kept while within [`TIE`] of the best, ties going to the
//! first of right-right, right-left, left-right, left-left; once it flies it
//! is kept until the pair is clear. Both vehicles see the same pair state
//! when their partner flies a steady arc over the age of its state (exact
//! extrapolation), so both choose the same senses. A non-cooperative party
//! (an intruder holding its course, an obstacle) takes no part: only the
//! vehicle turns.

use crate::model::dynamics::{integrate, Command, Kinematics};
use crate::model::feasibility::{escape_margin, Turn};
use crate::model::geometry::is_clear;
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::policy::cone::contacts::{drift_bound, predicted};
use crate::model::policy::cone::memory::Escape;
use crate::model::policy::situation::{Neighbour, Situation};
use std::collections::BTreeMap;

/// The step the escape is sampled at [s]: one tick at the defaults. A pair
/// closing at most at `2 v` dips at most `v STEP` (0.05 m) between samples.
const STEP: f64 = 0.01;

/// Margins of two senses this close [m] are a tie: the two vehicles' views
/// of one pair differ by their predictions of each other (a few centimetres
/// when a partner changed its turn over a state's age), and in a near-symmetric
/// encounter two senses (right-right, left-left) differ by less than that, so
/// a smaller tie lets the two views choose differently.
const TIE: f64 = 0.05;

/// The senses an escape may use, in the pair's order (smaller id first): both turn
/// when both cooperate, else only the vehicle (first) while the other holds its
/// course; last, both straight on, the escape of a pair that is clear already.
fn senses(both_cooperative: bool) -> &'static [(Turn, Turn)] {
    use Turn::{Left as L, Right as R, Straight as S};
    if both_cooperative {
        &[(R, R), (R, L), (L, R), (L, L), (S, S)]
    } else {
        &[(R, S), (L, S), (S, S)]
    }
}

/// One party of a pair as the guard sees it now.
#[derive(Debug, Clone, Copy)]
struct Party {
    other: Other,
    /// Its predicted state now, and the turn rate it was last reported flying.
    kin: Kinematics,
    omega: f64,
    /// Extra separation (an obstacle's radius).
    radius: f64,
    cooperative: bool,
    /// The own vehicle comes second in the pair's order.
    own_second: bool,
    /// How far its predicted state may be off a tick from now [m]: the
    /// drift bound of its age (at least `cone_delay_bound`) plus the tick.
    drift: f64,
}

impl Party {
    /// `escape` as the own vehicle's and this party's senses.
    fn as_own(&self, escape: (Turn, Turn)) -> (Turn, Turn) {
        if self.own_second {
            (escape.1, escape.0)
        } else {
            escape
        }
    }

    /// The margin of `escape` (pair order) started from `own` and `other`:
    /// its first tick flown whatever the clear test says (so that a pair
    /// clear now by a hair tells its senses apart), then to clear and straight.
    fn margin(&self, own: Kinematics, other: Kinematics, escape: (Turn, Turn), p: &Params) -> f64 {
        let r = p.r_safe + self.radius;
        let (a, b) = self.as_own(escape);
        let own_1 = integrate(&own, &Command { omega: a.omega(p.omega_max), v: own.v }, STEP);
        let other_1 = integrate(&other, &Command { omega: b.omega(p.omega_max), v: other.v }, STEP);
        let now = (own.position() - other.position()).norm() - r;
        now.min(escape_margin(own_1, other_1, (a, b), p.omega_max, r, STEP, f64::NEG_INFINITY))
    }

    /// The escape to keep from `own` and `other`, with its margin: `held` while it is within
    /// [`TIE`] of the best margin (so two views that differ a little keep one
    /// choice), else the first of the best, in the order of [`senses`].
    fn choose(
        &self,
        own: Kinematics,
        other: Kinematics,
        held: Option<(Turn, Turn)>,
        p: &Params,
    ) -> ((Turn, Turn), f64) {
        let all = senses(self.cooperative);
        let margins: Vec<f64> = all.iter().map(|&e| self.margin(own, other, e, p)).collect();
        let best = margins.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // The tie narrows to nothing as the best margin comes down to what is
        // needed: a thin escape is flown at its best, not at a convention's.
        let tie = (best - needed(self, &own)).clamp(0.0, TIE);
        if let Some(k) = held.and_then(|h| all.iter().position(|&e| e == h)) {
            if margins[k] >= best - tie {
                return (all[k], margins[k]);
            }
        }
        let k = margins.iter().position(|&m| m >= best - tie).unwrap_or(0);
        (all[k], margins[k])
    }
}

/// Where a cooperative partner is now when its pair's escape flies since
/// `since`: its stamped state flown on its reported turn up to then, and its
/// part of the escape after (it chose the same escape at the same moment, by
/// the agreement above), instead of its reported turn all along, which a
/// state stamped before the escape began cannot show.
fn partner_in_escape(n: &Neighbour, t: f64, since: f64, rate: f64) -> Kinematics {
    let stamp = t - n.age;
    // A state stamped after the escape began shows the partner's turn itself.
    let before = if since > stamp { (since - stamp).min(n.age) } else { n.age };
    let k = integrate(&n.stamped, &Command { omega: n.omega, v: n.stamped.v }, before);
    integrate(&k, &Command { omega: rate, v: k.v }, n.age - before)
}

/// The parties within `R_d` now: the predicted neighbours and the obstacles.
fn parties(s: &Situation<'_>, escapes: &BTreeMap<Other, Escape>) -> Vec<Party> {
    let p = s.params;
    let own = s.own.position();
    let mut out = Vec::new();
    for (n, _) in predicted(s) {
        if (n.kin.position() - own).norm() < p.r_detect {
            let other = Other::Vehicle(n.id);
            let ahead = n.age.max(p.cone_delay_bound) + STEP;
            let drift = drift_bound(n.kin.v, n.omega, p.omega_max, ahead);
            // An intruder takes no part: the own vehicle is the pair's first, the one that turns.
            let own_second = n.cooperative && n.id < s.id;
            let mut q =
                Party { other, kin: n.kin, omega: n.omega, radius: 0.0, cooperative: n.cooperative, own_second, drift };
            if let Some((e, since)) = escapes.get(&other).and_then(|e| e.since.map(|t| (e, t))) {
                if n.cooperative {
                    let rate = q.as_own(e.turns).1.omega(p.omega_max);
                    q.kin = partner_in_escape(&n, s.t, since, rate);
                    q.omega = rate;
                }
            }
            out.push(q);
        }
    }
    for (k, o) in s.obstacles.iter().enumerate() {
        if (o.center() - own).norm() - o.radius < p.r_detect {
            let kin = Kinematics { x: o.center[0], y: o.center[1], psi: 0.0, v: 0.0 };
            let other = Other::Obstacle(k as u32);
            let radius = o.radius;
            out.push(Party { other, kin, omega: 0.0, radius, cooperative: false, own_second: false, drift: 0.0 });
        }
    }
    out
}

/// How much margin the escape must keep when it starts a tick late [m]: the
/// sampling of [`STEP`] (half a step at the closing speed, at most `v STEP`
/// for two vehicles at one speed) and how far the party may be off.
fn needed(party: &Party, own: &Kinematics) -> f64 {
    0.5 * (own.v + party.kin.v) * STEP + party.drift
}

/// Step 8: the turn rate to fly instead of `omega` (the command of steps 1–7),
/// if some pair's escape must fly now; `escapes` is the guard's memory.
pub(super) fn guard(s: &Situation<'_>, omega: f64, escapes: &mut BTreeMap<Other, Escape>) -> Option<f64> {
    let p = s.params;
    let parties = parties(s, escapes);
    escapes.retain(|other, _| parties.iter().any(|q| q.other == *other));
    let own_next = integrate(&s.own, &Command { omega, v: s.own.v }, STEP);
    let mut urgent: Option<(f64, f64)> = None;
    for q in &parties {
        let rel = s.own.velocity() - q.kin.velocity();
        let clear = is_clear(s.own.position() - q.kin.position(), rel, p.r_safe + q.radius, f64::INFINITY);
        let held = escapes.get(&q.other).copied();
        let still_flying = held.is_some_and(|e| e.since.is_some()) && !clear;
        let e = if still_flying {
            held.expect("flying")
        } else {
            // Chosen from the pair's state now, which both vehicles see alike;
            // then simplex: the law flies one more tick only if the escape still works after it.
            let turns = q.choose(s.own, q.kin, held.map(|e| e.turns), p).0;
            let other_next = integrate(&q.kin, &Command { omega: q.omega, v: q.kin.v }, STEP);
            if q.margin(own_next, other_next, turns, p) >= needed(q, &s.own) {
                Escape { turns, since: None }
            } else {
                Escape { turns, since: Some(held.and_then(|e| e.since).unwrap_or(s.t)) }
            }
        };
        escapes.insert(q.other, e);
        if e.since.is_some() {
            let margin = q.margin(s.own, q.kin, e.turns, p);
            let rate = q.as_own(e.turns).0.omega(p.omega_max);
            if urgent.is_none_or(|(m, _)| margin < m) {
                urgent = Some((margin, rate));
            }
        }
    }
    urgent.map(|(_, rate)| rate)
}
