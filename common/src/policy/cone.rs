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
//!    conflict, when it passes on the pair's latched side ([`Pass`]);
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
//!    ([`turn_back_allowed`]);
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
//!    ground covered while the heading lags;
//! 6. rescue ([`rescue`]): when the heading of step 5 is short as flown
//!    (flown margin < 0), the fan heading that is better by [`RESCUE_MARGIN`]
//!    and turns least from it, first among those that keep every cooperative
//!    partner's pass side (unless the pair already passes the other way), and
//!    the whole fan only when those are short too and more than a lone partner
//!    is in view: the straight-line test judges each pair alone, and misses a
//!    third vehicle that boxes the turn in;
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

use super::mission::steer_to;
use super::{contacts, forget_unseen, mission_omega, Contact, Memory, Neighbour, Policy, Situation};
use crate::dynamics::{integrate, Command, Kinematics};
use crate::geometry::{closest_approach, is_clear, velocity, wrap_angle, Vec2};
use crate::messages::{Decision, PairEvent, PairEventKind};
use crate::modes::{Mode, Other};
use crate::params::Params;
use std::collections::BTreeMap;

/// Which side of the goal bearing a deviation lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    /// Clockwise of the bearing: `wrap(heading - bearing) < 0`.
    Right,
    /// Counter-clockwise of the bearing.
    Left,
}

/// The side on which a pair passes, a property of the pair: with `L = p_j - p_i`
/// and `W = V_i - V_j`, the sign of `L x W` is the same seen from i and from j
/// (both vectors change sign), so both vehicles agree on it without talking.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// `L x W <= 0`: each keeps the other on its left (port to port), the
    /// rules of the air: head-on both turn right; converging, the one that has
    /// the other on its right passes behind it.
    Port,
    /// `L x W >= 0`: starboard to starboard, kept only when the pair was
    /// already passing that way by a clear margin when the conflict began.
    Starboard,
    /// No convention: obstacles and non-cooperative intruders, which do not take part.
    Either,
}

/// What `cone` remembers between ticks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConeMemory {
    /// The side of the current deviation; `None` while the mission law flies.
    pub side: Option<Side>,
    /// Pairs in conflict, each with what was latched when its conflict began
    /// (like (23)'s maneuver, latched at entry); a pair leaves when it diverges.
    pub conflicts: BTreeMap<Other, Conflict>,
}

/// A pair in conflict, as latched when the conflict began.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conflict {
    /// The side on which the pair passes.
    pub pass: Pass,
    /// The other party's velocity at entry: what a cooperative partner flies
    /// again if it turns back before the conflict is over ([`credited`]).
    pub entry_v: Vec2,
}

/// The separation the law keeps from a contact: `R_s + cone_margin` (+ an
/// obstacle's radius, + how far a stale state may be off, [`drift_bound`]).
fn separation(c: &Contact, p: &Params) -> f64 {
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
fn predicted(s: &Situation<'_>) -> Vec<(Neighbour, f64)> {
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
fn cone_contacts(s: &Situation<'_>) -> Vec<Contact> {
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

/// Does contact `c` leave heading `heading` clear (step 3)?
fn clear_for(c: &Contact, heading: f64, speed: f64, p: &Params) -> bool {
    clear_by(c, heading, speed, 0.0, p)
}

/// [`clear_for`] with the separation widened by `widen` [m].
fn clear_by(c: &Contact, heading: f64, speed: f64, widen: f64, p: &Params) -> bool {
    is_clear(c.p, velocity(speed, heading) - c.v, separation(c, p) + widen, p.horizon)
}

/// How much wider than the separation the mission's heading must clear a
/// pair in conflict before the pair leaves [m]: without it the heading is
/// admissible for a tick, the mission law turns back, and the pair re-enters
/// (the mode flaps safe / danger under delay).
const EXIT_MARGIN: f64 = 0.1;

/// Contact `c` of a pair in conflict as the law counts on it before it turns
/// back: a cooperative partner's velocity taken between its velocity at the
/// pair's entry ([`Conflict::entry_v`]) and its velocity now, so only part of
/// the partner's deviation is credited, the less the older its state.
///
/// Why: each vehicle of a pair sees the other's deviation a delay late. If
/// both take the whole deviation as lasting, both turn back together, meet
/// again a delay later and deviate again: a limit cycle of period about twice
/// the delay (the 30-degree crossing chattered so at 0.1 s, 13 mode switches
/// per encounter). The credit is whole up to [`CREDIT_ONSET`] heading-law time
/// constants `1 / K_psi` of age, where the heading's own lag still damps the
/// loop, and falls to [`MIN_CREDIT`] at one time constant.
fn credited(c: &Contact, held: &Conflict, p: &Params) -> Contact {
    let lateness = ((c.age * p.k_heading - CREDIT_ONSET) / (1.0 - CREDIT_ONSET)).clamp(0.0, 1.0);
    let credit = 1.0 - (1.0 - MIN_CREDIT) * lateness;
    let (now, then) = (c.v.norm(), held.entry_v.norm());
    if !c.cooperative || credit >= 1.0 || now == 0.0 || then == 0.0 {
        return *c;
    }
    let mid = c.v / now * credit + held.entry_v / then * (1.0 - credit);
    if mid.norm() < 1e-9 {
        return *c;
    }
    Contact { v: mid * (now / mid.norm()), ..*c }
}

/// The age, in heading-law time constants, below which [`credited`] counts
/// the whole of a partner's deviation. Measured on the policy suite: at ages
/// up to 0.06 s (0.6 time constants) `cone` chatters nowhere (at most 3.3
/// switches per encounter) and the full credit keeps every attributable case.
const CREDIT_ONSET: f64 = 0.6;

/// The share of a partner's deviation [`credited`] counts on at the oldest.
const MIN_CREDIT: f64 = 0.5;

/// The turn-back guard: while exactly one pair is in conflict, a heading
/// nearer the bearing than the present one (turning back) must also be clear
/// of the partner as [`credited`]. Only turning back is guarded, so the law
/// never deviates further than without the guard; and only for a lone pair,
/// since with more parties in conflict turning back may be the way out of
/// the third.
fn turn_back_allowed(h: f64, psi: f64, bearing: f64, credited: Option<&[Contact]>, p: &Params, speed: f64) -> bool {
    match credited {
        Some(credited) if cost(h, bearing) < cost(psi, bearing) => credited.iter().all(|c| clear_for(c, h, speed, p)),
        _ => true,
    }
}

/// `L x W` for the relative velocity `w`: negative when the pair passes port to port.
fn pass_cross(c: &Contact, w: Vec2) -> f64 {
    let l = -c.p;
    l.x * w.y - l.y * w.x
}

/// Does heading `heading` pass contact `c` on the latched side? A pair that
/// is not closing (`P . W >= 0`) or closes beyond the horizon passes either way.
fn passes_as(c: &Contact, pass: Pass, heading: f64, speed: f64, p: &Params) -> bool {
    let w = velocity(speed, heading) - c.v;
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
fn latch_pass(c: &Contact, w: Vec2, p: &Params) -> Pass {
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

/// The candidate headings (step 2), right to left, then the bearing if reachable.
fn candidates(psi: f64, bearing: f64, p: &Params) -> Vec<f64> {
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
fn cost(heading: f64, bearing: f64) -> f64 {
    wrap_angle(heading - bearing).abs()
}

fn side_of(heading: f64, bearing: f64) -> Side {
    if wrap_angle(heading - bearing) > 0.0 {
        Side::Left
    } else {
        Side::Right
    }
}

/// The nearest-to-bearing candidate among `it` (strictly less: the first, i.e.
/// the rightmost of the fan, wins a tie).
fn nearest(it: impl Iterator<Item = f64>, bearing: f64) -> Option<f64> {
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

/// Step 4: updates the per-pair conflicts (latched). A pair enters when it
/// blocks the mission's heading `mission`, with its pass side; it leaves once
/// that heading is admissible against it (clear by [`EXIT_MARGIN`] more than
/// the separation, and on its side), or when it is lost.
fn update_conflicts(
    conflicts: &mut BTreeMap<Other, Conflict>,
    contacts: &[Contact],
    mission: f64,
    own: &Kinematics,
    p: &Params,
) -> Vec<PairEvent> {
    let speed = own.v;
    let own_v = own.velocity();
    let mut events = forget_unseen(conflicts, contacts);
    let close_limit = 2.0 * p.speed / p.omega_max;
    let old = std::mem::take(conflicts);
    for c in contacts {
        let w = own_v - c.v;
        match old.get(&c.other) {
            Some(&held) if leaves(&credited(c, &held, p), held.pass, mission, speed, p) => {
                events.push(PairEvent { other: c.other, kind: PairEventKind::ExitDanger { distance: c.d } })
            }
            Some(&held) => {
                conflicts.insert(c.other, held);
            }
            None if !clear_for(c, mission, speed, p) => {
                conflicts.insert(c.other, Conflict { pass: latch_pass(c, w, p), entry_v: c.v });
                events.push(PairEvent {
                    other: c.other,
                    kind: PairEventKind::EnterDanger { distance: c.d, close: c.d < close_limit },
                });
            }
            None => {}
        }
    }
    events
}

/// A pair in conflict leaves it: the mission's heading clears contact `c` (as
/// [`credited`]) by [`EXIT_MARGIN`] more than the separation, on its side.
fn leaves(c: &Contact, pass: Pass, mission: f64, speed: f64, p: &Params) -> bool {
    clear_by(c, mission, speed, EXIT_MARGIN, p) && passes_as(c, pass, mission, speed, p)
}

/// Step 3: heading `h` is clear of every contact, and on the latched side of every pair in conflict.
fn admissible(h: f64, contacts: &[Contact], conflicts: &BTreeMap<Other, Conflict>, speed: f64, p: &Params) -> bool {
    contacts.iter().all(|c| {
        clear_for(c, h, speed, p)
            && match conflicts.get(&c.other) {
                Some(held) => passes_as(c, held.pass, h, speed, p),
                None => true,
            }
    })
}

/// The admissible candidates, in fan order. When the pass sides leave none,
/// safety comes before convention: every candidate clear of every contact.
fn admissible_candidates(
    cands: &[f64],
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    speed: f64,
    p: &Params,
) -> Vec<f64> {
    let strict: Vec<f64> = cands.iter().copied().filter(|&h| admissible(h, contacts, conflicts, speed, p)).collect();
    if !strict.is_empty() {
        return strict;
    }
    cands.iter().copied().filter(|&h| contacts.iter().all(|c| clear_for(c, h, speed, p))).collect()
}

/// Step 5: the heading to deviate to, with its side of the bearing: the
/// nearest-to-bearing heading of the side [`choose_side`] keeps. `None` when
/// nothing is admissible (deadlock).
fn pick(
    allowed: &[f64],
    bearing: f64,
    remembered: Option<Side>,
    contacts: &[Contact],
    own: &Kinematics,
    p: &Params,
) -> Option<(Side, f64)> {
    let (mut right, mut left): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for &c in allowed {
        match side_of(c, bearing) {
            Side::Right => right.push(c),
            Side::Left => left.push(c),
        }
    }
    let best_right = nearest(right.into_iter(), bearing);
    let best_left = nearest(left.into_iter(), bearing);
    match (best_right, best_left) {
        (Some(r), Some(l)) => {
            let mut side = choose_side(cost(r, bearing), cost(l, bearing), remembered, p);
            if remembered.is_none() {
                // A fresh deviation: the side whose best heading is clearly better as flown.
                let (mr, ml) = (flown_margin(r, contacts, own, p), flown_margin(l, contacts, own, p));
                if side == Side::Right && ml > mr + FLOWN_SIDE_MARGIN {
                    side = Side::Left;
                } else if side == Side::Left && mr > ml + FLOWN_SIDE_MARGIN {
                    side = Side::Right;
                }
            }
            Some((side, if side == Side::Right { r } else { l }))
        }
        (Some(r), None) => Some((Side::Right, r)),
        (None, Some(l)) => Some((Side::Left, l)),
        (None, None) => None,
    }
}

/// The side to deviate to when both have an admissible heading, of costs `cr`
/// (right) and `cl` (left): hysteresis on the remembered side, so the vehicle
/// does not flap between near-equal sides; the rules of the air on a fresh deviation.
fn choose_side(cr: f64, cl: f64, remembered: Option<Side>, p: &Params) -> Side {
    match remembered {
        // Hysteresis: switch only when the other side is better by the margin.
        Some(Side::Right) if cl + p.cone_switch_margin < cr => Side::Left,
        Some(Side::Right) => Side::Right,
        Some(Side::Left) if cr + p.cone_switch_margin < cl => Side::Right,
        Some(Side::Left) => Side::Left,
        // Fresh conflict: right unless left is nearer by the bias.
        None if cl + p.cone_right_bias < cr => Side::Left,
        None => Side::Right,
    }
}

/// How much a deadlocked heading must beat the other side's by to switch
/// sides [m] (the vehicles of a symmetric pair round differently; without a
/// width they could choose opposite world senses and turn into each other).
const DEADLOCK_SIDE_MARGIN: f64 = 0.1;

/// Time step and number of steps of [`flown_margin`]'s turn phase [s]: 0.6 s,
/// long enough for the heading law to settle on any heading of the fan (a
/// full-rate turn of at most `omega_max cone_lookahead` = 0.3 s at the
/// defaults, then three time constants `1 / K_psi` of its linear tail).
const FLOWN_DT: f64 = 0.02;
const FLOWN_STEPS: u32 = 30;

/// The worst margin of heading `h` as it would be flown [m]: the vehicle
/// turns to `h` with the heading law (docs/MODEL.md §5's `sat(K_psi wrap(h - psi))`),
/// integrated on the unicycle (2), then flies straight; every contact holds
/// its velocity, as in Theorem 1's test. Over every contact at once, the least
/// distance less the separation kept from it, then the straight tail's miss
/// distance (19) less the separation (none beyond the horizon). Larger is better.
fn flown_margin(h: f64, contacts: &[Contact], own: &Kinematics, p: &Params) -> f64 {
    let at = |k: &Kinematics, t: f64| -> f64 {
        contacts
            .iter()
            // `c.p` is own - contact at t = 0; the contact moves with `c.v`.
            .map(|c| (k.position() - (own.position() - c.p + c.v * t)).norm() - separation(c, p))
            .fold(f64::INFINITY, f64::min)
    };
    let mut k = *own;
    let mut worst = at(&k, 0.0);
    for i in 1..=FLOWN_STEPS {
        k = integrate(&k, &Command { omega: steer_to(h, k.psi, p), v: own.v }, FLOWN_DT);
        worst = worst.min(at(&k, FLOWN_DT * f64::from(i)));
    }
    let t0 = FLOWN_DT * f64::from(FLOWN_STEPS);
    let tail = contacts
        .iter()
        .map(|c| {
            let a = closest_approach(k.position() - (own.position() - c.p + c.v * t0), k.velocity() - c.v);
            match a.t_star {
                Some(t) if t + t0 > p.horizon => f64::INFINITY,
                _ => a.miss - separation(c, p),
            }
        })
        .fold(f64::INFINITY, f64::min);
    worst.min(tail)
}

/// How much larger the other side's flown margin must be for a fresh
/// deviation to leave the rules of the air's side [m]. Measured on the
/// suite's intruder crossing: passing behind a straight intruder keeps 1.12 m
/// at zero delay and loses R_s from 0.04 s on, passing ahead keeps R_s.
const FLOWN_SIDE_MARGIN: f64 = 0.1;

/// How much better as flown a heading must be to replace the chosen one in
/// [`rescue`], and how near the best flown margin the replacement must come
/// unless it is clear as flown [m] (the same width as [`FLOWN_SIDE_MARGIN`]).
const RESCUE_MARGIN: f64 = 0.1;

/// Step 7, the rescue: the chosen heading `chosen` is admissible by Theorem
/// 1's test but short as flown ([`flown_margin`] < 0), e.g. boxed in by a
/// third vehicle, where the straight-line test judges each pair alone. Fly
/// instead the heading of the fan that is better as flown ([`best_as_flown`]),
/// first among those that keep the pass side of every cooperative partner
/// ([`keeps_partner_sides`]): breaking a side alone while the partner keeps it
/// turns both the same way into parallel flight. Only when those are all short
/// too, and more than a lone cooperative partner is in view (a lone partner does
/// its half of the pass, which the flown margin, holding its velocity, does not
/// count), the whole fan.
fn rescue(
    chosen: f64,
    cands: &[f64],
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    own: &Kinematics,
    p: &Params,
) -> f64 {
    let margin = flown_margin(chosen, contacts, own, p);
    if margin >= 0.0 {
        return chosen;
    }
    let kept: Vec<f64> =
        cands.iter().copied().filter(|&h| keeps_partner_sides(h, contacts, conflicts, own, p)).collect();
    let best = best_as_flown((chosen, margin), &kept, contacts, own, p);
    if best.1 >= 0.0 || lone_partner(contacts, conflicts) {
        return best.0;
    }
    best_as_flown(best, cands, contacts, own, p).0
}

/// Does heading `h` pass every cooperative partner in conflict on its latched
/// side? A partner the pair already passes the other way (at the present
/// heading) binds nothing: it or a third party has broken the side, and
/// holding to it would turn into the partner.
fn keeps_partner_sides(
    h: f64,
    contacts: &[Contact],
    conflicts: &BTreeMap<Other, Conflict>,
    own: &Kinematics,
    p: &Params,
) -> bool {
    contacts.iter().all(|c| match conflicts.get(&c.other).map(|held| held.pass) {
        Some(pass) if pass != Pass::Either && passes_as(c, pass, own.psi, own.v, p) => passes_as(c, pass, h, own.v, p),
        _ => true,
    })
}

/// The only contact is a cooperative partner with a latched pass side.
fn lone_partner(contacts: &[Contact], conflicts: &BTreeMap<Other, Conflict>) -> bool {
    match contacts {
        [c] => {
            c.cooperative && matches!(conflicts.get(&c.other).map(|held| held.pass), Some(Pass::Port | Pass::Starboard))
        }
        _ => false,
    }
}

/// The heading of `pool` that replaces `start` (heading, flown margin): none
/// unless the pool's best flown margin beats `start`'s by [`RESCUE_MARGIN`];
/// then, of the headings clear as flown (or, if none, within the margin of the
/// best), the nearest to `start`: the least departure from the law's choice.
/// Every test is even under a mirror image; an exact tie goes to the first in
/// fan order (the right).
fn best_as_flown(start: (f64, f64), pool: &[f64], contacts: &[Contact], own: &Kinematics, p: &Params) -> (f64, f64) {
    let scored: Vec<(f64, f64)> = pool.iter().map(|&h| (h, flown_margin(h, contacts, own, p))).collect();
    let top = scored.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
    if top <= start.1 + RESCUE_MARGIN {
        return start;
    }
    let floor = (top - RESCUE_MARGIN).min(0.0);
    let turn = |h: f64| wrap_angle(h - start.0).abs();
    let mut best = start;
    let mut found = false;
    for &(h, m) in &scored {
        if m >= floor && (!found || turn(h) < turn(best.0)) {
            best = (h, m);
            found = true;
        }
    }
    best
}

/// Deadlock: nothing reachable is clear. Fly the least bad heading, the one
/// whose flown margin ([`flown_margin`]) is largest, on the side already taken (right if
/// none) unless the other side's best is better by [`DEADLOCK_SIDE_MARGIN`];
/// on a head-on pair that is the full-rate turn to the right both vehicles
/// make, the maneuver of the feasibility limit.
fn deadlock_heading(cands: &[f64], contacts: &[Contact], side: &mut Option<Side>, own: &Kinematics, p: &Params) -> f64 {
    let best = |want: Side| -> Option<(f64, f64)> {
        let mut best: Option<(f64, f64)> = None;
        for &h in cands {
            let s = if wrap_angle(h - own.psi) > 0.0 { Side::Left } else { Side::Right };
            if s != want {
                continue;
            }
            let m = flown_margin(h, contacts, own, p);
            // Strictly greater: the outermost heading of the side (first in fan order on the right) wins a tie.
            let outer_first =
                if want == Side::Right { best.is_none_or(|b| m > b.1) } else { best.is_none_or(|b| m >= b.1) };
            if outer_first {
                best = Some((h, m));
            }
        }
        best
    };
    let kept = *side.get_or_insert(Side::Right);
    let other = if kept == Side::Right { Side::Left } else { Side::Right };
    match (best(kept), best(other)) {
        (Some(k), Some(o)) if o.1 > k.1 + DEADLOCK_SIDE_MARGIN => {
            *side = Some(other);
            o.0
        }
        (Some(k), _) => k.0,
        (None, Some(o)) => {
            *side = Some(other);
            o.0
        }
        (None, None) => own.psi,
    }
}

/// `cone`: the signed collision-cone law of this module.
pub struct ConePolicy;

impl Policy for ConePolicy {
    fn decide(&self, s: &Situation<'_>, memory: &mut Memory) -> Decision {
        let p = s.params;
        let to_goal = s.target - s.own.position();
        let bearing = to_goal.y.atan2(to_goal.x);
        let contacts = cone_contacts(s);
        let cands = candidates(s.own.psi, bearing, p);
        let unconstrained = nearest(cands.iter().copied(), bearing).expect("the fan is never empty");
        let events = update_conflicts(&mut memory.cone.conflicts, &contacts, unconstrained, &s.own, p);
        let conflicts = &memory.cone.conflicts;
        // The turn-back guard (on a lone pair in conflict): the partner as credited.
        let credited_partner: Option<Vec<Contact>> = (conflicts.len() == 1).then(|| {
            contacts.iter().map(|c| conflicts.get(&c.other).map_or(*c, |held| credited(c, held, p))).collect()
        });
        let turn_back_ok = |h: f64| turn_back_allowed(h, s.own.psi, bearing, credited_partner.as_deref(), p, s.own.v);
        if admissible(unconstrained, &contacts, conflicts, s.own.v, p) && turn_back_ok(unconstrained) {
            memory.cone.side = None;
            if conflicts.is_empty() {
                return Decision { command: Command { omega: mission_omega(s), v: p.speed }, mode: Mode::Safe, events };
            }
            // A pair held by the exit margin: the mission's heading, rescued if short as
            // flown; a deviation from here is fresh (no side kept).
            let h = rescue(unconstrained, &cands, &contacts, conflicts, &s.own, p);
            return Decision {
                command: Command { omega: steer_to(h, s.own.psi, p), v: p.speed },
                mode: Mode::Danger,
                events,
            };
        }
        let guarded: Vec<f64> = cands.iter().copied().filter(|&h| turn_back_ok(h)).collect();
        let allowed = admissible_candidates(&guarded, &contacts, conflicts, s.own.v, p);
        let omega = match pick(&allowed, bearing, memory.cone.side, &contacts, &s.own, p) {
            Some((_, heading)) => {
                memory.cone.side = Some(side_of(heading, bearing));
                // The side kept in memory is the pick's; the rescue overrides one tick at a time.
                let heading = rescue(heading, &cands, &contacts, conflicts, &s.own, p);
                steer_to(heading, s.own.psi, p)
            }
            None => {
                let h = deadlock_heading(&cands, &contacts, &mut memory.cone.side, &s.own, p);
                steer_to(h, s.own.psi, p)
            }
        };
        Decision { command: Command { omega, v: p.speed }, mode: Mode::Danger, events }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Kinematics;
    use crate::params::PolicyName;
    use crate::policy::{policy_for, Neighbour};
    use std::f64::consts::PI;

    fn kin(x: f64, y: f64, psi: f64) -> Kinematics {
        Kinematics { x, y, psi, v: 5.0 }
    }

    fn decide(me: Kinematics, target: Vec2, others: &[(u32, Kinematics)], memory: &mut Memory) -> Decision {
        let params = Params { policy: PolicyName::Cone, ..Params::default() };
        let neighbours: Vec<Neighbour> = others.iter().map(|&(id, kin)| Neighbour::current(id, kin, true)).collect();
        let s = Situation { id: 0, own: me, target, neighbours: &neighbours, obstacles: &[], params: &params };
        policy_for(PolicyName::Cone).decide(&s, memory)
    }

    /// Vehicle `id` at `other` as a fresh contact of `me`.
    fn contact(id: u32, me: &Kinematics, other: &Kinematics, cooperative: bool) -> Contact {
        Contact {
            other: Other::Vehicle(id),
            p: me.position() - other.position(),
            v: other.velocity(),
            d: 0.0,
            radius: 0.0,
            cooperative,
            uncertainty: 0.0,
            age: 0.0,
        }
    }

    #[test]
    fn fan_mirrors_exactly_and_includes_the_bearing() {
        let p = Params::default();
        let c = candidates(0.3, 0.5, &p);
        let mirrored = candidates(-0.3, -0.5, &p);
        let k = (c.len() - 2) / 2;
        assert_eq!(*c.last().unwrap(), 0.5);
        // The mirror of the fan is the mirrored fan, bit for bit, in reverse order.
        for i in 0..=2 * k {
            assert_eq!(mirrored[i], -c[2 * k - i], "{i}");
        }
        assert_eq!(*mirrored.last().unwrap(), -0.5);
        // A bearing out of reach is not a candidate.
        assert_eq!(candidates(0.0, 3.0, &p).len(), 2 * k + 1);
    }

    #[test]
    fn no_contacts_flies_the_mission() {
        let mut m = Memory::default();
        let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(1.0, 1.0), &[], &mut m);
        assert_eq!(d.mode, Mode::Safe);
        assert_eq!(d.command.omega, 5.0);
        assert!(d.events.is_empty());
    }

    #[test]
    fn head_on_tie_turns_right_and_keeps_the_side() {
        let mut m = Memory::default();
        let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(10.0, 0.0), &[(1, kin(2.9, 0.0, PI))], &mut m);
        assert_eq!(d.mode, Mode::Danger);
        assert!(d.command.omega < 0.0, "{:?}", d.command);
        assert_eq!(m.cone.side, Some(Side::Right));
        assert!(matches!(
            d.events[..],
            [PairEvent { other: Other::Vehicle(1), kind: PairEventKind::EnterDanger { .. } }]
        ));
        assert_eq!(m.cone.conflicts.get(&Other::Vehicle(1)).map(|held| held.pass), Some(Pass::Port));
        // A neighbour slightly right of the track is still passed port to port
        // (the rules of the air), from memory or afresh.
        let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(10.0, 0.0), &[(1, kin(2.9, -0.05, PI))], &mut m);
        assert!(d.command.omega < 0.0);
        assert!(d.events.is_empty());
        let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(10.0, 0.0), &[(1, kin(2.9, -0.05, PI))], &mut Memory::default());
        assert!(d.command.omega < 0.0);
        // Already passing starboard by more than half the separation: widened that way, a left turn.
        let mut m = Memory::default();
        let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(10.0, 0.0), &[(1, kin(2.8, -0.8, PI))], &mut m);
        assert!(d.command.omega > 0.0, "{d:?} {m:?}");
        assert_eq!(m.cone.conflicts.get(&Other::Vehicle(1)).map(|held| held.pass), Some(Pass::Starboard));
    }

    #[test]
    fn chosen_heading_is_clear_and_nearest_the_bearing() {
        let p = Params { policy: PolicyName::Cone, ..Params::default() };
        let me = kin(0.0, 0.0, 0.0);
        // Head-on with a 0.6 m offset: the needed right turn (~0.45 rad) is
        // below the saturation of K_psi = 10.
        let other = kin(2.8, 0.6, PI);
        let mut m = Memory::default();
        let d = decide(me, Vec2::new(10.0, 0.0), &[(1, other)], &mut m);
        assert_eq!(d.mode, Mode::Danger);
        let c = contact(1, &me, &other, true);
        let pass = m.cone.conflicts[&Other::Vehicle(1)].pass;
        let admissible = |h: f64| clear_for(&c, h, 5.0, &p) && passes_as(&c, pass, h, 5.0, &p);
        // The pick is admissible, and every candidate nearer the bearing is not.
        let n = [Neighbour::current(1, other, true)];
        let s = Situation { id: 0, own: me, target: Vec2::new(10.0, 0.0), neighbours: &n, obstacles: &[], params: &p };
        let cs = cone_contacts(&s);
        let fan = candidates(0.0, 0.0, &p);
        let allowed = admissible_candidates(&fan, &cs, &m.cone.conflicts, 5.0, &p);
        let (_, chosen) = pick(&allowed, 0.0, None, &cs, &me, &p).unwrap();
        assert!(admissible(chosen));
        for &h in &fan {
            if cost(h, 0.0) < cost(chosen, 0.0) - 1e-12 {
                assert!(!admissible(h), "{h} is admissible and nearer than {chosen}");
            }
        }
        // Flown, the pick is short (the heading lags): the rescue turns further
        // right, still passing port, and that is what the law flies.
        assert!(flown_margin(chosen, &cs, &me, &p) < 0.0);
        let flown = rescue(chosen, &fan, &cs, &m.cone.conflicts, &me, &p);
        assert!(flown < chosen && passes_as(&c, pass, flown, 5.0, &p), "{flown} {chosen}");
        assert_eq!(d.command.omega, steer_to(flown, 0.0, &p));
        assert!(d.command.omega.abs() <= p.omega_max);
    }

    #[test]
    fn deadlock_flies_the_largest_flown_margin() {
        // Boxed in by two close neighbours converging from ahead on both sides.
        let others = [
            (1, kin(1.3, 0.3, PI)),
            (2, kin(1.3, -0.3, PI)),
            (3, kin(0.0, 1.25, -PI / 2.0)),
            (4, kin(0.0, -1.25, PI / 2.0)),
        ];
        let p = Params { policy: PolicyName::Cone, ..Params::default() };
        let me = kin(0.0, 0.0, 0.0);
        let mut m = Memory::default();
        let d = decide(me, Vec2::new(10.0, 0.0), &others, &mut m);
        assert_eq!(d.mode, Mode::Danger);
        let neighbours: Vec<Neighbour> = others.iter().map(|&(id, k)| Neighbour::current(id, k, true)).collect();
        let s = Situation {
            id: 0,
            own: me,
            target: Vec2::new(10.0, 0.0),
            neighbours: &neighbours,
            obstacles: &[],
            params: &p,
        };
        let cs = cone_contacts(&s);
        let fan = candidates(0.0, 0.0, &p);
        assert!(fan.iter().all(|&h| !cs.iter().all(|c| clear_for(c, h, 5.0, &p))), "not a deadlock");
        let best = fan.iter().map(|&h| flown_margin(h, &cs, &me, &p)).fold(f64::NEG_INFINITY, f64::max);
        let flown = fan.iter().find(|&&h| steer_to(h, 0.0, &p) == d.command.omega).copied().unwrap();
        assert!(flown_margin(flown, &cs, &me, &p) + DEADLOCK_SIDE_MARGIN >= best, "{flown} {best}");
        // Better than the blind full-rate right turn of the old rule.
        assert!(flown_margin(flown, &cs, &me, &p) >= flown_margin(fan[0], &cs, &me, &p));
    }

    #[test]
    fn a_straight_intruder_is_passed_ahead_when_behind_is_short_as_flown() {
        // The suite's intruder crossing at first detection: the intruder, which
        // will not turn, comes up from the right on a collision course.
        let p = Params::default();
        let me = kin(2.95, 0.0, 0.0);
        let intruder = kin(5.0, -2.05, PI / 2.0);
        let c = contact(1000, &me, &intruder, false);
        // Behind it (a right turn, the first of the fan) is clear in the cone
        // but not as flown: the heading lag eats the margin.
        let behind = candidates(0.0, 0.0, &p)[0];
        assert!(clear_for(&c, behind, 5.0, &p));
        assert!(flown_margin(behind, &[c], &me, &p) < 0.0, "{}", flown_margin(behind, &[c], &me, &p));
        // Each side's nearest clear heading, as flown: the fresh deviation takes the better by the margin.
        let fan = candidates(0.0, 0.0, &p);
        let side_best = |left: bool| {
            nearest(fan.iter().copied().filter(|&h| (h > 0.0) == left && clear_for(&c, h, 5.0, &p)), 0.0).unwrap()
        };
        let (mr, ml) = (flown_margin(side_best(false), &[c], &me, &p), flown_margin(side_best(true), &[c], &me, &p));
        let expected = if ml > mr + FLOWN_SIDE_MARGIN { Side::Left } else { Side::Right };
        // The law, from a fresh memory, deviates to that side.
        let mut m = Memory::default();
        let params = Params { policy: PolicyName::Cone, ..Params::default() };
        let n = [Neighbour::current(1000, intruder, false)];
        let s =
            Situation { id: 0, own: me, target: Vec2::new(10.0, 0.0), neighbours: &n, obstacles: &[], params: &params };
        let d = policy_for(PolicyName::Cone).decide(&s, &mut m);
        assert_eq!(d.mode, Mode::Danger);
        assert_eq!(m.cone.side, Some(expected), "{mr} {ml} {d:?}");
    }

    #[test]
    fn a_partners_pass_side_binds_the_rescue_until_it_is_broken() {
        let p = Params::default();
        let me = kin(0.0, 0.0, 0.0);
        let port = BTreeMap::from([(Other::Vehicle(1), Conflict { pass: Pass::Port, entry_v: Vec2::new(-5.0, 0.0) })]);
        // Head-on, offset to the left: passing port now. A left turn that would
        // cross over to starboard is refused, a right turn kept.
        let c = contact(1, &me, &kin(3.0, 0.5, PI), true);
        assert!(passes_as(&c, Pass::Port, 0.0, 5.0, &p));
        assert!(!keeps_partner_sides(0.5, &[c], &port, &me, &p));
        assert!(keeps_partner_sides(-0.3, &[c], &port, &me, &p));
        // Offset to the right, latched port but passing starboard at the present
        // heading: the side is already broken and binds nothing.
        let c = contact(1, &me, &kin(3.0, -0.5, PI), true);
        assert!(!passes_as(&c, Pass::Port, 0.0, 5.0, &p));
        assert!(candidates(0.0, 0.0, &p).iter().all(|&h| keeps_partner_sides(h, &[c], &port, &me, &p)));
        // A lone latched partner is one; with a second contact, or unlatched, it is not.
        assert!(lone_partner(&[c], &port));
        assert!(!lone_partner(&[c, c], &port));
        assert!(!lone_partner(&[c], &BTreeMap::new()));
    }

    #[test]
    fn the_rescue_turns_least_to_a_heading_clear_as_flown_and_mirrors() {
        let p = Params::default();
        let me = kin(0.0, 0.0, 0.0);
        let still = |y: f64| contact(1000, &me, &Kinematics { x: 2.0, y, psi: 0.0, v: 0.0 }, false);
        let fan = candidates(0.0, 0.0, &p);
        let c = still(0.3);
        let m0 = flown_margin(0.0, &[c], &me, &p);
        assert!(m0 < 0.0, "{m0}");
        let (h, m) = best_as_flown((0.0, m0), &fan, &[c], &me, &p);
        let top = fan.iter().map(|&g| flown_margin(g, &[c], &me, &p)).fold(f64::NEG_INFINITY, f64::max);
        let floor = (top - RESCUE_MARGIN).min(0.0);
        assert!(m >= floor && m > m0 + RESCUE_MARGIN, "{h} {m} {top}");
        // No heading at least as good as the floor turns less.
        for &g in &fan {
            if flown_margin(g, &[c], &me, &p) >= floor {
                assert!(g.abs() >= h.abs(), "{g} turns less than {h}");
            }
        }
        // The mirror image of the case gives the mirror image of the heading.
        let (hm, mm) = best_as_flown((0.0, m0), &fan, &[still(-0.3)], &me, &p);
        assert!((hm + h).abs() < 1e-12 && (mm - m).abs() < 1e-12, "{hm} {h}");
        // A start within the margin of the best is kept.
        let (h2, _) = best_as_flown((h, m), &fan, &[c], &me, &p);
        assert_eq!(h2, h);
    }

    #[test]
    fn an_old_partner_state_is_credited_half_and_guards_the_turn_back() {
        let p = Params::default();
        let me = kin(0.0, 0.0, 0.3);
        // Head-on at entry; since then the partner turned 1 rad (to its right): the
        // mission's heading 0 is clear of it as it now flies, by Theorem 1's test.
        let held = Conflict { pass: Pass::Port, entry_v: kin(3.0, 0.0, PI).velocity() };
        let aged = |age: f64| Contact { age, ..contact(1, &me, &kin(3.0, 0.0, PI + 1.0), true) };
        assert!(clear_for(&aged(0.1), 0.0, 5.0, &p));
        // Young states are credited whole (up to 0.6 time constants of the heading law).
        assert_eq!(credited(&aged(0.05), &held, &p).v, aged(0.05).v);
        // At one time constant, half: the velocity halfway between entry and now.
        let half = credited(&aged(0.1), &held, &p);
        assert!((half.v.y.atan2(half.v.x) - wrap_angle(PI + 0.5)).abs() < 1e-12, "{:?}", half.v);
        assert!((half.v.norm() - 5.0).abs() < 1e-12);
        assert!(!clear_for(&half, 0.0, 5.0, &p));
        // So turning back to 0 from 0.3 is refused against the half-credited partner;
        // deviating further, or turning back against a young state, is not.
        assert!(!turn_back_allowed(0.0, me.psi, 0.0, Some(&[half]), &p, 5.0));
        assert!(turn_back_allowed(0.4, me.psi, 0.0, Some(&[half]), &p, 5.0));
        assert!(turn_back_allowed(0.0, me.psi, 0.0, Some(&[credited(&aged(0.05), &held, &p)]), &p, 5.0));
        // An intruder does no half of a pass: whatever it flies is what it flies.
        let intruder = Contact { cooperative: false, ..aged(0.1) };
        assert_eq!(credited(&intruder, &held, &p).v, intruder.v);
    }

    #[test]
    fn a_pair_leaves_its_conflict_only_clear_by_the_exit_margin() {
        // Opposite tracks 1.25 m apart, passing port: the mission's heading is
        // clear of the 1.2 m separation, but not by the exit margin.
        let held = |y: f64| {
            let mut m = Memory::default();
            m.cone
                .conflicts
                .insert(Other::Vehicle(1), Conflict { pass: Pass::Port, entry_v: kin(2.5, y, PI).velocity() });
            m.cone.side = Some(Side::Right);
            let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(10.0, 0.0), &[(1, kin(2.5, y, PI))], &mut m);
            (d, m)
        };
        let (d, m) = held(1.25);
        assert_eq!(d.mode, Mode::Danger);
        assert!(d.events.is_empty(), "{d:?}");
        assert_eq!(m.cone.conflicts.get(&Other::Vehicle(1)).map(|held| held.pass), Some(Pass::Port));
        // The mission's heading flies (clear as flown), and a later deviation is fresh.
        assert_eq!(d.command.omega, 0.0);
        assert_eq!(m.cone.side, None);
        // Clear by more than the margin: the pair leaves, the mission law flies.
        let (d, m) = held(1.35);
        assert_eq!(d.mode, Mode::Safe);
        assert!(matches!(d.events[..], [PairEvent { kind: PairEventKind::ExitDanger { .. }, .. }]), "{d:?}");
        assert!(m.cone.conflicts.is_empty());
    }
}
