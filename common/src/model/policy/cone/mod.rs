//! `cone`: a signed collision-cone law (docs/MODEL.md §9). Of the headings reachable
//! within a short look-ahead, fly the one nearest the goal bearing for which
//! Theorem 1's clear test (docs/MODEL.md §4, (19)–(22)) holds against every contact;
//! ties and deadlocks go right, as the rules of the air say.
//!
//! Why it improves on (23): the paper's `gamma` is unsigned and its law acts
//! only inside `R_c_in` (docs/MODEL.md §5). Here every contact within `R_d` counts from
//! the moment it is heard, the turn has a sign (the pair's pass side, agreed
//! without negotiation, then whichever side of the goal bearing is nearer), and
//! the heading flown is checked against all contacts at once rather than
//! summed from per-pair maneuvers.
//!
//! The law, per tick:
//! 1. contacts: neighbours within `R_d` (centre distance) and obstacles within
//!    `R_d` (surface distance), with their current velocities (an obstacle's is 0);
//! 2. candidates: `psi + omega_max T k / K` for `k = -K..=K` (`T` =
//!    `cone_lookahead`, spacing about `cone_resolution`), plus the goal bearing
//!    itself when it is reachable, `|wrap(bearing - psi)| <= omega_max T`;
//! 3. a candidate `c` is admissible when, for every contact,
//!    `is_clear(P, v (cos c, sin c) - V_j, R_s + cone_margin + radius, T_h)`:
//!    own velocity along `c`, the contact's held; and, for a pair in
//!    conflict, when it passes on the pair's latched side ([`Pass`]) (with
//!    `params.cone_pass_turns`, also when it lies on that side's world sense
//!    of the heading at the pair's entry: `fan.rs: turns_as`);
//! 4. per-pair conflict: a contact enters when it blocks the candidate nearest
//!    the bearing (the bearing itself when reachable), and latches a pass
//!    side: port to port (the rules of the air: head-on both turn right;
//!    converging, the one with the other on its right passes behind it),
//!    unless the pair is already passing starboard by half the separation.
//!    Both vehicles of a pair compute the same side (the sign of `L x W` is
//!    the pair's), so their maneuvers rotate the relative velocity the same
//!    way instead of undoing each other (the velocity-obstacle "dance"), and
//!    they do not settle side by side in parallel flight with each goal
//!    beyond the other's track, as a plain nearest-to-goal rule does on shallow
//!    crossings. A pair leaves the conflict once the mission's heading is
//!    admissible against it, clear by [`EXIT_MARGIN`] more than the
//!    separation (so the status does not flap while the vehicle deviates and
//!    the deviated heading diverges, nor under delay as the heading turns back),
//!    judged against the partner as [`credited`]: under delay only part of its
//!    deviation is counted on; while one pair alone is in conflict, that
//!    credited partner also guards any turn back towards the bearing
//!    ([`TurnBack`]);
//! 5. if the candidate nearest the bearing is admissible, the mission law
//!    flies (mode `safe`), or, while a pair is still held in conflict by the
//!    exit margin, that candidate (mode `danger`, no side kept, rescued as in
//!    step 6); otherwise the vehicle deviates (mode `danger`) to the
//!    admissible candidate nearest the bearing, on the side of the bearing kept
//!    in memory unless the other side is nearer by `cone_switch_margin`
//!    (hysteresis); on a fresh deviation the right side unless the left is
//!    nearer by `cone_right_bias`. If the pass sides leave no candidate,
//!    safety comes before convention: any candidate clear of every contact.
//!    With none at all (deadlock), the candidate with the largest flown
//!    margin ([`flown_margin`]) on the remembered side, right if none.
//!    A fresh deviation flies out the best heading of each side
//!    ([`flown_margin`]: the turn by the heading law, then straight, against
//!    every contact at once) and takes the other side of the bearing when its
//!    flown margin is larger by [`FLOWN_SIDE_MARGIN`]: the straight-line test
//!    of Theorem 1 judges each pair from the present position, and misses the
//!    ground covered while the heading lags. A deviation beside intruders
//!    or obstacles alone that stalls, clear now but never freeing the
//!    goal's heading before the direct flight would have arrived (parallel
//!    flight beside an intruder as fast), flies instead the fan heading
//!    whose two-leg plan reaches the goal soonest, until its second leg is
//!    due ([`plan`]);
//! 6. rescue ([`rescue`]): when the heading of step 5 is short as flown
//!    (flown margin < 0), the fan heading that is better by [`RESCUE_MARGIN`]
//!    and turns least from it, first among those that keep every cooperative
//!    partner's pass side (unless the pair already passes the other way), and
//!    the whole fan only when those are short too and more than a lone partner
//!    is in view: the straight-line test judges each pair alone, and misses a
//!    third vehicle that boxes the turn in;
//!    6b. the long way round ([`long_way`]): a vehicle flying away from its
//!    goal beside a lone partner in conflict that it gives way to, whose
//!    short turn to the goal is short as flown, turns at full rate the other
//!    way, away from the partner, until the bearing is within the fan on
//!    that side (side by side after a crossing, each goal beyond the other's
//!    track, no heading of the fan leads out);
//! 7. `omega = sat(K_psi wrap(chosen - psi), omega_max)` (docs/MODEL.md §5's heading law).
//!
//! Mirror symmetry: reflecting a scenario about the x axis reflects every
//! decision (the fan is symmetric about `psi`, the costs are even) except
//! where a right-hand rule acts: the port-to-port pass side, the right bias
//! of a fresh deviation, a deadlock without memory, an exact tie of the
//! rescue (the rescue's tests are otherwise even). The mirror of "right" is
//! "left", and there the law is deliberately not symmetric: it is the mirror
//! of the rules of the air that a mirrored scenario would need. With
//! `cone_right_bias = 0` and a case whose pairs never latch a pass side (so
//! without cooperative conflicts) the law is exactly mirror-symmetric.

mod arc;
mod conflicts;
mod contacts;
mod fan;
mod flown;
mod guard;
mod headings;
mod long_way;
pub mod memory;
mod order;
mod passing;
mod plan;
mod rescue;

pub use memory::{ConeMemory, Pass, Side};

use crate::model::dynamics::Command;
use crate::model::geometry::{velocity, Vec2};
use crate::model::modes::{Mode, Other};
use crate::model::policy::cone::conflicts::{credited, update_conflicts, TurnBack};
use crate::model::policy::cone::contacts::cone_contacts;
use crate::model::policy::cone::fan::{admissible, nearest_admissible, pick, Keep};
use crate::model::policy::cone::flown::deadlock_heading;
use crate::model::policy::cone::guard::guard;
use crate::model::policy::cone::headings::{candidates, nearest_candidate, side_of};
use crate::model::policy::cone::long_way::long_way;
use crate::model::policy::cone::memory::{Conflict, Plan};
use crate::model::policy::cone::plan::{unstall, Deviation};
use crate::model::policy::cone::rescue::rescue;
use crate::model::policy::decision::{Decision, PairEvent};
use crate::model::policy::mission::{circles_goal, mission_omega, steer_to};
use crate::model::policy::situation::{Contact, Memory, Policy, Situation};
use std::collections::BTreeMap;

/// `cone`: the signed collision-cone law of this module.
pub struct ConePolicy;

impl Policy for ConePolicy {
    fn decide(&self, s: &Situation<'_>, memory: &mut Memory) -> Decision {
        let mut d = steer(s, memory);
        if !s.params.cone_guard {
            return d;
        }
        if let Some(omega) = guard(s, d.command.omega, &mut memory.cone.escapes) {
            d.command.omega = omega;
            d.mode = Mode::Danger;
        }
        d
    }
}

/// Steps 1–7: the law's command before the guard.
fn steer(s: &Situation<'_>, memory: &mut Memory) -> Decision {
    let p = s.params;
    let to_goal = s.target - s.own.position();
    let bearing = to_goal.y.atan2(to_goal.x);
    let contacts = cone_contacts(s);
    let cone = &mut memory.cone;
    if contacts.is_empty() && cone.conflicts.is_empty() {
        // Nothing within R_d and no pair to forget: what steps 2–5 come to
        // (every candidate admissible, the mission flies), without the fan.
        cone.side = None;
        cone.plan = None;
        cone.long_way = None;
        return mission(s, vec![]);
    }
    let unconstrained = nearest_candidate(s.own.psi, bearing, p);
    let events = update_conflicts(&mut cone.conflicts, &contacts, unconstrained, &s.own, p);
    let scene = Scene { s, contacts: &contacts, conflicts: &cone.conflicts, bearing, unconstrained };
    // The long way round goes on, through an exit of its conflict too: the
    // mission's short turn back is the one it avoids.
    let heading = match cone.long_way.take().and_then(|held| scene.long_way_round(Some(held))) {
        Some((h, sense)) => {
            cone.long_way = Some(sense);
            Some(h)
        }
        None => scene.heading(&mut cone.side, &mut cone.plan, &mut cone.long_way),
    };
    match heading {
        None => mission(s, events),
        Some(h) => {
            Decision { command: Command { omega: steer_to(h, s.own.psi, p), v: p.speed }, mode: Mode::Danger, events }
        }
    }
}

/// The mission law's command, in safe mode: straight on while its full-rate
/// turn would only circle the goal ([`circles_goal`]), until the turn reaches it.
fn mission(s: &Situation<'_>, events: Vec<PairEvent>) -> Decision {
    let omega = mission_omega(s);
    let omega = if circles_goal(&s.own, s.target, omega, s.params) { 0.0 } else { omega };
    Decision { command: Command { omega, v: s.params.speed }, mode: Mode::Safe, events }
}

/// What steps 2–7 decide on once the contacts and the pairs in conflict are known.
struct Scene<'a, 'b> {
    s: &'a Situation<'b>,
    contacts: &'a [Contact],
    conflicts: &'a BTreeMap<Other, Conflict>,
    bearing: f64,
    /// The fan's heading nearest the bearing (step 2).
    unconstrained: f64,
}

impl Scene<'_, '_> {
    /// The heading to fly (steps 3–6), or `None` where the mission flies.
    /// `side`, `plan` and `long_way` are the law's memory of them.
    fn heading(&self, side: &mut Option<Side>, plan: &mut Option<Plan>, long_way: &mut Option<Side>) -> Option<f64> {
        let (s, p) = (self.s, self.s.params);
        // The turn-back guard (on a lone pair in conflict): the partner as credited.
        let credited_partner: Option<Vec<Contact>> = (self.conflicts.len() == 1).then(|| {
            self.contacts.iter().map(|c| self.conflicts.get(&c.other).map_or(*c, |held| credited(c, held, p))).collect()
        });
        let turn_back = TurnBack {
            psi: s.own.psi,
            bearing: self.bearing,
            speed: s.own.v,
            credited: credited_partner.as_deref(),
            p,
        };
        let unconstrained_v = velocity(s.own.v, self.unconstrained);
        if !(admissible(self.unconstrained, unconstrained_v, self.contacts, self.conflicts, p)
            && turn_back.keeps(self.unconstrained, unconstrained_v))
        {
            return Some(self.deviate(&turn_back, side, plan, long_way));
        }
        *side = None;
        *plan = None;
        if self.conflicts.is_empty() {
            return None;
        }
        // A pair held by the exit margin: the mission's heading, rescued if short as
        // flown; a deviation from here is fresh (no side kept).
        let cands = candidates(s.own.psi, self.bearing, p);
        let h = rescue(self.unconstrained, &cands, self.contacts, self.conflicts, &s.own, p);
        Some(self.round(h, long_way))
    }

    /// Steps 3–6 when the mission's heading is not admissible: the nearest
    /// admissible heading of the side kept, unstalled, rescued, or the long
    /// way round; the least bad heading in deadlock.
    fn deviate(
        &self,
        turn_back: &TurnBack<'_>,
        side: &mut Option<Side>,
        plan: &mut Option<Plan>,
        long_way: &mut Option<Side>,
    ) -> f64 {
        let (s, p, contacts, conflicts) = (self.s, self.s.params, self.contacts, self.conflicts);
        let cands = candidates(s.own.psi, self.bearing, p);
        let nearest_allowed = nearest_admissible(&cands, self.bearing, turn_back, contacts, conflicts, s.own.v, p);
        let Some((_, picked)) = pick(nearest_allowed, self.bearing, *side, contacts, &s.own, p) else {
            *plan = None;
            return deadlock_heading(&cands, contacts, side, &s.own, p);
        };
        let ok = |h: f64, v: Vec2| turn_back.keeps(h, v) && admissible(h, v, contacts, conflicts, p);
        let flown = || rescue(picked, &cands, contacts, conflicts, &s.own, p);
        let deviation = Deviation { picked, flown: &flown, cands: &cands, ok: &ok, contacts };
        let heading = unstall(&deviation, s, plan);
        *side = Some(side_of(heading, self.bearing));
        // The side kept in memory is the pick's; the rescue overrides one tick at a time.
        let heading = rescue(heading, &cands, contacts, conflicts, &s.own, p);
        self.round(heading, long_way)
    }

    /// [`long_way`] from this scene, `held` the sense of one under way.
    fn long_way_round(&self, held: Option<Side>) -> Option<(f64, Side)> {
        let s = self.s;
        long_way(held, &s.own, s.target, self.unconstrained, self.contacts, self.conflicts, s.params)
    }

    /// Heading `h` as chosen, or the long way round's where one starts (its sense kept in `held`).
    fn round(&self, h: f64, held: &mut Option<Side>) -> f64 {
        let start = self.long_way_round(None);
        *held = start.map(|(_, sense)| sense);
        start.map_or(h, |(heading, _)| heading)
    }
}

#[cfg(test)]
mod tests;
