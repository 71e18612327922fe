//! Step 5's stall test: a deviation judged as a two-leg plan (fly a heading
//! until the goal's heading is clear, then straight to the goal), and the
//! plan that reaches the goal soonest when flying on would not free the way
//! in time (parallel flight beside an intruder).
//!
//! Why: step 5 flies the admissible heading nearest the bearing, the edge of
//! the blocking cone. Beside an intruder of about the same speed and course
//! that edge is nearly the intruder's own course: the relative velocity `W`
//! is almost zero, the pair neither closes nor passes, and the bearing stays
//! blocked for as long as the intruder flies on (one 10 % faster overtakes
//! 1.2 m of offset in seconds; one as fast, never). Turning further away,
//! against the nearest-heading rule, lets it go by and opens the way behind it.
//!
//! Both legs are straight and every contact holds its velocity, so each
//! pair's relative position is linear in time and the first moment the
//! goal's heading is clear has a closed form ([`free_after`]). That holds
//! for intruders and obstacles only, so only they are planned against
//! ([`may_plan`]).

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{velocity, Vec2, STILL_EPS};
use crate::model::params::Params;
use crate::model::policy::cone::contacts::{clear_at, separation};
use crate::model::policy::cone::flown::{fly, Threats};
use crate::model::policy::cone::memory::Plan;
use crate::model::policy::situation::{Contact, Situation};

/// A heading as a two-leg plan: fly `heading` until the goal's heading is
/// clear of every contact, then straight to the goal at `speed`. Its time to
/// the goal [s] (infinite when the way never opens), and when the second leg
/// starts [s]. The second leg's heading is the present bearing.
pub(super) fn two_leg_time(
    heading: f64,
    own_p: Vec2,
    target: Vec2,
    speed: f64,
    contacts: &[Contact],
    p: &Params,
) -> (f64, f64) {
    let to_goal = target - own_p;
    let goal_v = velocity(speed, to_goal.y.atan2(to_goal.x));
    let own_v = velocity(speed, heading);
    let t = free_after(own_v, goal_v, contacts, p);
    if !t.is_finite() {
        return (f64::INFINITY, t);
    }
    let turned_at = own_p + own_v * t;
    (t + (target - turned_at).norm() / speed.max(f64::MIN_POSITIVE), t)
}

/// The first time `t >= 0` at which, having flown `own_v` since now, the
/// velocity `goal_v` is clear of every contact by Theorem 1's test
/// (`geometry::is_clear` with the law's separation). Each contact blocks one
/// interval of `t` ([`blocked`]); the answer is the first moment outside all.
pub(super) fn free_after(own_v: Vec2, goal_v: Vec2, contacts: &[Contact], p: &Params) -> f64 {
    let spans: Vec<(f64, f64)> = contacts.iter().filter_map(|c| blocked(c, own_v, goal_v, p)).collect();
    let mut t = 0.0_f64;
    // Each pass either leaves `t` or moves it to an interval's end; at most one move per interval.
    for _ in 0..=spans.len() {
        match spans.iter().filter(|(lo, hi)| *lo <= t && t < *hi).map(|s| s.1).reduce(f64::max) {
            Some(end) => t = end,
            None => return t,
        }
    }
    t
}

/// The times at which `goal_v` is not clear of `c` after flying `own_v`: with
/// `P(t) = P + (own_v - V_j) t` and `W = goal_v - V_j`, closing (`P·W < 0`),
/// closest approach within the horizon, and the miss `|P x W| / |W|` under the
/// separation. Each is linear in `t`, so the set is one interval.
fn blocked(c: &Contact, own_v: Vec2, goal_v: Vec2, p: &Params) -> Option<(f64, f64)> {
    let (w_fly, w) = (own_v - c.v, goal_v - c.v);
    let sep = separation(c, p);
    let w2 = w.norm_squared();
    if w2 < STILL_EPS {
        // The goal's velocity is the contact's: blocked while within the separation.
        return within(c.p, w_fly, sep);
    }
    let mut span = (0.0_f64, f64::INFINITY);
    // Closing: P(t)·W < 0; beyond the horizon: -P(t)·W > horizon |W|^2 is clear.
    span = below(span, c.p.dot(&w), w_fly.dot(&w), 0.0)?;
    if p.horizon.is_finite() {
        span = below(span, -c.p.dot(&w), -w_fly.dot(&w), p.horizon * w2 + f64::MIN_POSITIVE)?;
    }
    // Miss under the separation: |P(t) x W| < sep |W|.
    let (m0, m1, bound) = (c.p.perp(&w), w_fly.perp(&w), sep * w2.sqrt());
    span = below(span, m0, m1, bound)?;
    span = below(span, -m0, -m1, bound)?;
    Some(span)
}

/// `span` narrowed to where `a + b t < bound`; `None` when that leaves nothing.
fn below((lo, hi): (f64, f64), a: f64, b: f64, bound: f64) -> Option<(f64, f64)> {
    let (lo, hi) = if b > 0.0 {
        (lo, hi.min((bound - a) / b))
    } else if b < 0.0 {
        (lo.max((bound - a) / b), hi)
    } else if a < bound {
        (lo, hi)
    } else {
        return None;
    };
    (lo < hi).then_some((lo, hi))
}

/// The times `t >= 0` at which `|P + w t| < sep`: a quadratic's interval.
fn within(p0: Vec2, w: Vec2, sep: f64) -> Option<(f64, f64)> {
    let (a, b, c) = (w.norm_squared(), 2.0 * p0.dot(&w), p0.norm_squared() - sep * sep);
    if a < STILL_EPS {
        return (c < 0.0).then_some((0.0, f64::INFINITY));
    }
    let disc = b * b - 4.0 * a * c;
    if disc <= 0.0 {
        return None;
    }
    let r = disc.sqrt();
    let (lo, hi) = ((-b - r) / (2.0 * a), (-b + r) / (2.0 * a));
    (hi > 0.0).then_some((lo.max(0.0), hi))
}

/// Step 5's deviation as picked, with what the plan search needs.
pub(super) struct Deviation<'a> {
    /// The heading step 5 picked (nearest the bearing on the kept side).
    pub picked: f64,
    /// The pick as the law would fly it (rescued, step 6).
    pub flown: &'a dyn Fn() -> f64,
    pub cands: &'a [f64],
    /// The headings step 5 may fly (admissible, and the turn-back guard's).
    pub ok: &'a dyn Fn(f64, Vec2) -> bool,
    pub contacts: &'a [Contact],
}

/// The heading to deviate to: the plan in flight while it stays admissible
/// (against every contact, a partner come into view since included) and its
/// second leg is not yet due (re-chosen each tick, a plan and the
/// pick flap at the stall's edge: the plan turns away, the turned heading no
/// longer stalls, the pick turns back into the stall); else, when flying on
/// along the present heading stalls ([`stalls`]), the plan that reaches the
/// goal soonest ([`soonest`]) if it beats the law's own choice (the pick as
/// rescued) judged alike; else the pick.
pub(super) fn unstall(d: &Deviation<'_>, s: &Situation<'_>, plan: &mut Option<Plan>) -> f64 {
    let (own_p, speed, p) = (s.own.position(), s.own.v, s.params);
    if let Some(held) = *plan {
        if s.t < held.until && (d.ok)(held.heading, velocity(speed, held.heading)) {
            return held.heading;
        }
    }
    *plan = None;
    if p.cone_guard || !may_plan(d.contacts) || !stalls(s.own.psi, own_p, s.target, speed, d.contacts, p) {
        return d.picked;
    }
    // The plan only where it beats what the law would fly, judged alike.
    let flown = two_leg_time((d.flown)(), own_p, s.target, speed, d.contacts, p).0;
    match soonest(d, &s.own, s.target, p) {
        Some((heading, free, time)) if time < flown => {
            *plan = Some(Plan { heading, until: s.t + free });
            heading
        }
        _ => d.picked,
    }
}

/// May this vehicle plan? Only when every contact holds its course as the
/// plan assumes: intruders and obstacles. Never against a cooperative
/// partner, which maneuvers too: measured on the tuning material, a plan
/// against a lone partner held it to a course it was already leaving, and
/// the 30-degree crossing turned away and back (at 0.06 s: one vehicle 12
/// mode switches, the other 1.57 times its direct path); against several
/// partners at once 32 vehicles on a circle lost separation.
fn may_plan(contacts: &[Contact]) -> bool {
    contacts.iter().all(|c| !c.cooperative)
}

/// Does flying on along `heading` stall? It is clear of every contact now,
/// yet its plan frees the goal's heading only after the direct flight would
/// have reached the goal, or never: the scale is the encounter's own, no
/// constant. A goal nearer than a full turn's diameter (`2 v / omega_max`)
/// is never judged: the plan's straight legs ignore the turn between them,
/// and so near the goal that turn is most of the way (a vehicle sent past
/// such a goal circles it).
fn stalls(heading: f64, own_p: Vec2, target: Vec2, speed: f64, contacts: &[Contact], p: &Params) -> bool {
    let distance = (target - own_p).norm();
    let direct = distance / speed.max(f64::MIN_POSITIVE);
    let own_v = velocity(speed, heading);
    distance >= 2.0 * speed / p.omega_max
        && contacts.iter().all(|c| clear_at(c, own_v, 0.0, p))
        && two_leg_time(heading, own_p, target, speed, contacts, p).1 > direct
}

/// Of the headings `ok` admits that are not short as flown (the turn to them
/// included: [`super::flown::flown_margin_below`] at least 0; the plan's straight legs
/// ignore that turn, and a heading the rescue would refuse is no plan), the
/// one whose plan reaches the goal soonest (the first of the fan on a tie),
/// with when its second leg starts [s]; `None` when no plan frees the way.
fn soonest(d: &Deviation<'_>, own: &Kinematics, target: Vec2, p: &Params) -> Option<(f64, f64, f64)> {
    let own_p = own.position();
    let mut plans: Vec<(f64, f64, f64)> = d
        .cands
        .iter()
        .map(|&h| {
            let (t, free) = two_leg_time(h, own_p, target, own.v, d.contacts, p);
            (t, h, free)
        })
        .filter(|(t, _, _)| t.is_finite())
        .collect();
    plans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut threats = Threats::new(d.contacts, p);
    plans
        .into_iter()
        .find(|&(_, h, _)| (d.ok)(h, velocity(own.v, h)) && fly(h, &mut threats, own, p, 0.0).margin >= 0.0)
        .map(|(t, h, free)| (h, free, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::is_clear;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    use crate::model::policy::cone::contacts::vehicle_contact as contact;

    /// Is `goal_v` clear of every contact after flying `own_v` for `t`?
    fn clear_after(own_v: Vec2, goal_v: Vec2, contacts: &[Contact], t: f64, p: &Params) -> bool {
        contacts.iter().all(|c| is_clear(c.p + (own_v - c.v) * t, goal_v - c.v, separation(c, p), p.horizon))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]
        /// The closed form is the first moment the sampled clear test holds.
        #[test]
        fn free_after_is_the_first_clear_moment(
            raw in proptest::collection::vec((-4.0..4.0f64, -4.0..4.0f64, -PI..PI, 0.0..8.0f64), 1..4),
            own in -PI..PI,
            goal in -PI..PI,
        ) {
            let p = Params::default();
            let contacts: Vec<Contact> =
                raw.iter().map(|&(x, y, h, v)| contact(Vec2::new(x, y), velocity(v, h), false)).collect();
            let (own_v, goal_v) = (velocity(5.0, own), velocity(5.0, goal));
            let t = free_after(own_v, goal_v, &contacts, &p);
            if t.is_finite() {
                prop_assert!(clear_after(own_v, goal_v, &contacts, t + 1e-9 * (1.0 + t), &p), "not clear at {t}");
            }
            let end = if t.is_finite() { t } else { 50.0 };
            for k in (0..100).filter(|_| end > 0.0) {
                let before = end * (k as f64 + 0.5) / 100.0;
                prop_assert!(!clear_after(own_v, goal_v, &contacts, before, &p), "clear at {before}, before {t}");
            }
        }
    }

    /// Own vehicle at the origin flying east at 5 m/s; an intruder 1.3 m to
    /// its right on the same course at `speed`; the goal ahead and to the right.
    fn beside(speed: f64, goal: Vec2) -> (Vec<Contact>, Vec2) {
        (vec![contact(Vec2::new(0.0, 1.3), velocity(speed, 0.0), false)], goal)
    }

    #[test]
    fn flying_beside_an_intruder_as_fast_stalls_and_a_far_goal_is_needed() {
        let p = Params::default();
        let (contacts, goal) = beside(5.0, Vec2::new(20.0, -10.0));
        // Beside it at the same speed the goal's heading never opens.
        assert!(!free_after(velocity(5.0, 0.0), velocity(5.0, (-0.5f64).atan()), &contacts, &p).is_finite());
        assert!(stalls(0.0, Vec2::zeros(), goal, 5.0, &contacts, &p));
        // 10 % faster it pulls ahead, and the way behind it opens in under 2 s
        // of the 4.5 s direct flight: not a stall.
        let (faster, _) = beside(5.5, goal);
        let (_, free) = two_leg_time(0.0, Vec2::zeros(), goal, 5.0, &faster, &p);
        assert!(free > 1.0 && free < 2.0, "free {free}");
        assert!(!stalls(0.0, Vec2::zeros(), goal, 5.0, &faster, &p));
        // Turning away 90 degrees frees the way behind it within a second.
        let (t, free) = two_leg_time(-PI / 2.0, Vec2::zeros(), goal, 5.0, &contacts, &p);
        assert!(free < 1.0 && t.is_finite(), "free {free}, time {t}");
        // A goal within a turn's diameter is never judged.
        assert!(!stalls(0.0, Vec2::zeros(), Vec2::new(1.5, -0.5), 5.0, &contacts, &p));
        // A heading that is not clear now is a conflict, not a stall.
        let ahead = [contact(Vec2::new(-2.0, 0.0), velocity(0.0, 0.0), false)];
        assert!(!stalls(0.0, Vec2::zeros(), goal, 5.0, &ahead, &p));
    }

    #[test]
    fn only_intruders_and_obstacles_are_planned_against() {
        let v = velocity(5.0, 0.0);
        assert!(may_plan(&[contact(Vec2::new(0.0, 1.3), v, false)]));
        assert!(may_plan(&[]));
        assert!(!may_plan(&[contact(Vec2::new(0.0, 1.3), v, false), contact(Vec2::new(0.0, -1.3), v, true)]));
    }
}
