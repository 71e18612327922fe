//! `cone`'s unit tests.

use super::conflicts::*;
use super::contacts::*;
use super::fan::*;
use super::flown::*;
use super::headings::*;
use super::memory::*;
use super::passing::*;
use super::rescue::*;
use crate::model::dynamics::Kinematics;
use crate::model::geometry::{velocity, wrap_angle, Vec2};
use crate::model::modes::{Mode, Other};
use crate::model::params::{Params, PolicyName};
use crate::model::policy::decision::{Decision, PairEvent, PairEventKind};
use crate::model::policy::mission::steer_to;
use crate::model::policy::policy_for;
use crate::model::policy::situation::{Contact, Memory, Neighbour, Situation};
use std::collections::BTreeMap;
use std::f64::consts::PI;

fn kin(x: f64, y: f64, psi: f64) -> Kinematics {
    Kinematics { x, y, psi, v: 5.0 }
}

fn decide(me: Kinematics, target: Vec2, others: &[(u32, Kinematics)], memory: &mut Memory) -> Decision {
    let params = Params { policy: PolicyName::Cone, ..Params::default() };
    let neighbours: Vec<Neighbour> = others.iter().map(|&(id, kin)| Neighbour::current(id, kin, true)).collect();
    let s = Situation { id: 0, t: 0.0, own: me, target, neighbours: &neighbours, obstacles: &[], params: &params };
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
fn the_mission_flies_straight_on_while_its_full_rate_turn_only_circles_the_goal() {
    let p = Params::default();
    let me = kin(0.0, 0.0, 0.0);
    // The goal 0.9 m to the left: inside the left turn's circle (centre (0, 1), radius 1).
    let d = decide(me, Vec2::new(0.0, 0.9), &[], &mut Memory::default());
    assert_eq!((d.mode, d.command.omega), (Mode::Safe, 0.0));
    // 2.5 m to the left a full-rate left turn reaches it.
    let d = decide(me, Vec2::new(0.0, 2.5), &[], &mut Memory::default());
    assert_eq!((d.mode, d.command.omega), (Mode::Safe, p.omega_max));
}

#[test]
fn head_on_tie_turns_right_and_keeps_the_side() {
    let mut m = Memory::default();
    let d = decide(kin(0.0, 0.0, 0.0), Vec2::new(10.0, 0.0), &[(1, kin(2.9, 0.0, PI))], &mut m);
    assert_eq!(d.mode, Mode::Danger);
    assert!(d.command.omega < 0.0, "{:?}", d.command);
    assert_eq!(m.cone.side, Some(Side::Right));
    assert!(matches!(d.events[..], [PairEvent { other: Other::Vehicle(1), kind: PairEventKind::EnterDanger { .. } }]));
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
    let s =
        Situation { id: 0, t: 0.0, own: me, target: Vec2::new(10.0, 0.0), neighbours: &n, obstacles: &[], params: &p };
    let cs = cone_contacts(&s);
    let fan = candidates(0.0, 0.0, &p);
    let nearest_allowed = nearest_admissible(&fan, 0.0, &|_, _| true, &cs, &m.cone.conflicts, 5.0, &p);
    let (_, chosen) = pick(nearest_allowed, 0.0, None, &cs, &me, &p).unwrap();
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
        t: 0.0,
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
    let s = Situation {
        id: 0,
        t: 0.0,
        own: me,
        target: Vec2::new(10.0, 0.0),
        neighbours: &n,
        obstacles: &[],
        params: &params,
    };
    let d = policy_for(PolicyName::Cone).decide(&s, &mut m);
    assert_eq!(d.mode, Mode::Danger);
    assert_eq!(m.cone.side, Some(expected), "{mr} {ml} {d:?}");
}

#[test]
fn a_partners_pass_side_binds_the_rescue_until_it_is_broken() {
    let p = Params::default();
    let me = kin(0.0, 0.0, 0.0);
    let port = BTreeMap::from([(
        Other::Vehicle(1),
        Conflict { pass: Pass::Port, entry_v: Vec2::new(-5.0, 0.0), entry_psi: 0.0 },
    )]);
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
    let (h, m) = best_as_flown((0.0, m0), &scored(&fan, &[c], &me, &p));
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
    let (hm, mm) = best_as_flown((0.0, m0), &scored(&fan, &[still(-0.3)], &me, &p));
    assert!((hm + h).abs() < 1e-12 && (mm - m).abs() < 1e-12, "{hm} {h}");
    // A start within the margin of the best is kept.
    let (h2, _) = best_as_flown((h, m), &scored(&fan, &[c], &me, &p));
    assert_eq!(h2, h);
}

#[test]
fn an_old_partner_state_is_credited_half_and_guards_the_turn_back() {
    let p = Params::default();
    let me = kin(0.0, 0.0, 0.3);
    // Head-on at entry; since then the partner turned 1 rad (to its right): the
    // mission's heading 0 is clear of it as it now flies, by Theorem 1's test.
    let held = Conflict { pass: Pass::Port, entry_v: kin(3.0, 0.0, PI).velocity(), entry_psi: 0.0 };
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
    let guard = |credited: &[Contact], h: f64| {
        TurnBack { psi: me.psi, bearing: 0.0, speed: 5.0, credited: Some(credited), p: &p }.keeps(h, velocity(5.0, h))
    };
    assert!(!guard(&[half], 0.0));
    assert!(guard(&[half], 0.4));
    assert!(guard(&[credited(&aged(0.05), &held, &p)], 0.0));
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
        m.cone.conflicts.insert(
            Other::Vehicle(1),
            Conflict { pass: Pass::Port, entry_v: kin(2.5, y, PI).velocity(), entry_psi: 0.0 },
        );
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

#[test]
fn pass_turns_keep_the_pass_sides_world_sense_from_the_entry_heading() {
    let held = |pass| Conflict { pass, entry_v: Vec2::new(-5.0, 0.0), entry_psi: 0.5 };
    // Port to port: right of the entry heading, or along it; starboard the mirror.
    assert!(turns_as(&held(Pass::Port), 0.2) && turns_as(&held(Pass::Port), 0.5));
    assert!(!turns_as(&held(Pass::Port), 0.7));
    assert!(turns_as(&held(Pass::Starboard), 0.7) && !turns_as(&held(Pass::Starboard), 0.2));
    assert!(turns_as(&held(Pass::Either), 0.2) && turns_as(&held(Pass::Either), 0.7));
    // Across the wrap at +-pi the sense is the short way round.
    let wrapped = Conflict { entry_psi: 3.1, ..held(Pass::Port) };
    assert!(!turns_as(&wrapped, -3.1) && turns_as(&wrapped, 3.0));
}

/// The headings left of `psi + cut`, and the turn-back guard's where given.
struct CutAndGuard<'a> {
    psi: f64,
    cut: f64,
    guard: Option<TurnBack<'a>>,
}

impl Keep for CutAndGuard<'_> {
    fn keeps(&self, h: f64, v: Vec2) -> bool {
        wrap_angle(h - self.psi) < self.cut && self.guard.as_ref().is_none_or(|g| g.keeps(h, v))
    }

    fn refused_reach(&self, h: f64, v: Vec2) -> f64 {
        self.guard.as_ref().map_or(0.0, |g| g.refused_reach(h, v))
    }
}

/// The draw the property test once failed on, with its bearing wrapped as the
/// law's is: a heading beyond -pi, the bearing on it (the fan's middle), no contact.
#[test]
fn a_bearing_on_the_fan_beyond_minus_pi_is_found_as_in_the_whole_list() {
    let (p, psi) = (Params::default(), -3.1720463734228392);
    let bearing = wrap_angle(psi);
    let fan = candidates(psi, bearing, &p);
    let keep = CutAndGuard { psi, cut: 0.5875718359081987, guard: None };
    let kept: Vec<f64> = fan.iter().copied().filter(|&h| keep.keeps(h, velocity(5.0, h))).collect();
    let all = admissible_candidates(&kept, &[], &BTreeMap::new(), 5.0, &p);
    let side = |want: Side| nearest(all.iter().copied().filter(|&h| side_of(h, bearing) == want), bearing);
    let found = nearest_admissible(&fan, bearing, &keep, &[], &BTreeMap::new(), 5.0, &p);
    assert_eq!(found, (side(Side::Right), side(Side::Left)));
    assert_eq!(found.0, Some(bearing), "the bearing itself, clear");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
    /// The law's search for the nearest admissible heading per side gives
    /// what the nearest of each side of the whole admissible list does, bit
    /// for bit: with and without pass sides latched, with a turn-back filter,
    /// with the pass sides leaving nothing (the fallback), across the wrap,
    /// with the bearing on a fan heading, behind, and fans walked or sorted.
    #[test]
    fn the_nearest_admissible_per_side_is_that_of_the_whole_list(
        psi in -3.2..3.2f64,
        bearing in -3.2..3.2f64,
        others in proptest::collection::vec(((-3.0..3.0f64, -3.0..3.0f64), (-5.0..5.0f64, -5.0..5.0f64), 0..3u8), 0..5),
        cut in -1.6..1.6f64,
        pass_turns in proptest::bool::ANY,
        guarded in proptest::bool::ANY,
        lookahead in proptest::prop_oneof![proptest::strategy::Just(0.3), 0.05..0.5f64],
        on_fan in proptest::option::of(0..1000usize),
    ) {
        // Fans of a quarter turn and more either side (lookahead above 0.314 s) are sorted, not walked.
        let p = Params { cone_pass_turns: pass_turns, cone_lookahead: lookahead, ..Params::default() };
        // Half the cases put the bearing on a fan heading: a tie of costs at 0.
        // Wrapped, as the law's bearing (an `atan2`) always is: an unwrapped
        // one (the appended `psi` beyond pi) ties a fan heading of the same
        // angle but another value, which the walks do not promise to order.
        let bearing = wrap_angle(on_fan.map_or(bearing, |j| {
            let fan = candidates(psi, psi, &p);
            fan[j % fan.len()]
        }));
        let me = kin(0.0, 0.0, psi);
        let mut cs = Vec::new();
        let mut conflicts = BTreeMap::new();
        for (i, &((x, y), (vx, vy), latch)) in others.iter().enumerate() {
            let id = i as u32;
            let c = Contact { v: Vec2::new(vx, vy), ..contact(id, &me, &kin(x, y, 0.0), true) };
            let pass = [Pass::Port, Pass::Starboard, Pass::Either][usize::from(latch)];
            if latch < 2 || i % 2 == 0 {
                conflicts.insert(Other::Vehicle(id), Conflict { pass, entry_v: c.v, entry_psi: psi + cut / 2.0 });
            }
            cs.push(c);
        }
        let fan = candidates(psi, bearing, &p);
        // The cut alone, or with the turn-back guard against every contact (whose reach the search uses).
        let keep = CutAndGuard { psi, cut, guard: guarded.then_some(TurnBack { psi, bearing, speed: 5.0, credited: Some(&cs), p: &p }) };
        let kept: Vec<f64> = fan.iter().copied().filter(|&h| keep.keeps(h, velocity(5.0, h))).collect();
        let all = admissible_candidates(&kept, &cs, &conflicts, 5.0, &p);
        let side = |want: Side| nearest(all.iter().copied().filter(|&h| side_of(h, bearing) == want), bearing);
        let expected = (side(Side::Right), side(Side::Left));
        proptest::prop_assert_eq!(nearest_admissible(&fan, bearing, &keep, &cs, &conflicts, 5.0, &p), expected);
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
    /// The fan's skip is sure: every heading within a blocked heading's
    /// reach fails the clear test too, also where the contact is near the
    /// separation, inside it, as fast as the vehicle (`W` near 0), an
    /// obstacle, or widened by its uncertainty.
    #[test]
    fn every_heading_within_a_blocked_headings_reach_is_blocked(
        (h, speed, c) in near_contact(),
        steps in proptest::collection::vec(-1.0..1.0f64, 1..12),
    ) {
        let p = Params::default();
        let reach = blocked_reach(velocity(speed, h), speed, &[c], &p);
        assert_sure_reach(h, reach, &steps, |turned| !clear_at(&c, velocity(speed, turned), 0.0, &p))?;
    }
}

#[test]
fn the_fans_skip_covers_a_head_on_contacts_cone_and_stops_at_a_finite_horizon() {
    let p = Params::default();
    // A head-on contact 4 m ahead at the same speed: headed at it, the
    // relative velocity is 10 m/s straight at it, blocked with a wide margin.
    let c = point_contact(Vec2::new(-4.0, 0.0), Vec2::new(-5.0, 0.0));
    let reach = blocked_reach(velocity(5.0, 0.0), 5.0, &[c], &p);
    assert!(reach > 0.05 && reach < 0.5, "{reach}");
    // Along the edge of the cone there is no margin, so no reach.
    let edge = (1..2000).map(|k| f64::from(k) * 1e-3).find(|&h| clear_at(&c, velocity(5.0, h), 0.0, &p)).unwrap();
    assert!(blocked_reach(velocity(5.0, edge - 1e-9), 5.0, &[c], &p) < 1e-6);
    let finite = Params { horizon: 10.0, ..p };
    assert_eq!(blocked_reach(velocity(5.0, 0.0), 5.0, &[c], &finite), 0.0);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
    /// The fan's skip of the pass sides is sure: every heading within the
    /// reach of one that passes a pair on the wrong side passes it so too,
    /// also near a collision course, inside the separation and with `W` near 0.
    #[test]
    fn every_heading_within_a_wrong_sides_reach_passes_wrong_too(
        (h, speed, c) in near_contact(),
        port in proptest::bool::ANY,
        steps in proptest::collection::vec(-1.0..1.0f64, 1..12),
    ) {
        let p = Params::default();
        let pass = if port { Pass::Port } else { Pass::Starboard };
        let reach = pass_reach(&c, pass, velocity(speed, h), speed, &p);
        assert_sure_reach(h, reach, &steps, |turned| !passes_at(&c, pass, velocity(speed, turned), &p))?;
    }

    /// The turn-back guard's skip is sure: every heading within the reach of
    /// one the guard refuses is refused too, across the wrap and near the
    /// present heading's cost.
    #[test]
    fn every_heading_within_a_refused_turn_backs_reach_is_refused(
        psi in -3.2..3.2f64,
        bearing in -3.2..3.2f64,
        offset in -1.5..1.5f64,
        others in proptest::collection::vec(((-4.0..4.0f64, -4.0..4.0f64), (-6.0..6.0f64, -6.0..6.0f64)), 1..4),
        steps in proptest::collection::vec(-1.0..1.0f64, 1..12),
    ) {
        let p = Params::default();
        let me = kin(0.0, 0.0, psi);
        let cs = moving_contacts(&me, &others);
        let guard = TurnBack { psi, bearing, speed: 5.0, credited: Some(&cs), p: &p };
        let h = wrap_angle(psi + offset);
        let reach = guard.refused_reach(h, velocity(5.0, h));
        let refused = |turned: f64| !guard.keeps(wrap_angle(turned), velocity(5.0, wrap_angle(turned)));
        assert_sure_reach(h, reach, &steps, refused)?;
        // No guard, no reach.
        let none = TurnBack { credited: None, ..guard };
        proptest::prop_assert_eq!(none.refused_reach(h, velocity(5.0, h)), 0.0);
    }
}

#[test]
fn a_wrong_sides_reach_is_none_on_its_side_at_a_finite_horizon_or_for_either() {
    let p = Params::default();
    // Head-on 4 m ahead, 0.5 m to the left: the pair passes port to port now.
    let c = point_contact(Vec2::new(-4.0, -0.5), Vec2::new(-5.0, 0.0));
    let own = velocity(5.0, 0.0);
    assert!(passes_at(&c, Pass::Port, own, &p) && !passes_at(&c, Pass::Starboard, own, &p));
    let reach = pass_reach(&c, Pass::Starboard, own, 5.0, &p);
    assert!(reach > 0.005 && reach < 0.5, "{reach}");
    assert_eq!(pass_reach(&c, Pass::Port, own, 5.0, &p), 0.0);
    assert_eq!(pass_reach(&c, Pass::Either, own, 5.0, &p), 0.0);
    assert_eq!(pass_reach(&c, Pass::Starboard, own, 5.0, &Params { horizon: 10.0, ..p }), 0.0);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
    /// The rescue's skip is sure: a heading within a given-up flight's short
    /// reach falls below the level too when flown, whatever the contacts.
    #[test]
    fn every_heading_within_a_short_flights_reach_falls_short_too(
        psi in -3.2..3.2f64,
        offset in -1.5..1.5f64,
        others in proptest::collection::vec(((-4.0..4.0f64, -4.0..4.0f64), (-6.0..6.0f64, -6.0..6.0f64)), 1..4),
        give_up in -0.5..0.2f64,
        above in 0.0..0.3f64,
        steps in proptest::collection::vec(-1.0..1.0f64, 1..8),
    ) {
        let p = Params::default();
        let me = kin(0.0, 0.0, psi);
        let cs = moving_contacts(&me, &others);
        let h = wrap_angle(psi + offset);
        let flown = fly(h, &mut Threats::new(&cs, &p), &me, &p, give_up);
        if let Some(t) = flown.given_up_at {
            proptest::prop_assert!(flown.margin < give_up);
            let level = give_up + above;
            let reach = short_reach(flown.margin, t, level, &me, &p);
            for k in steps {
                let turned = wrap_angle(psi + (offset + k * reach).clamp(-1.5, 1.5));
                if wrap_angle(turned - h).abs() < reach {
                    let m = flown_margin_below(turned, &cs, &me, &p, level);
                    proptest::prop_assert!(m < level, "{turned} within {reach} of {h}: {m} >= {level}");
                }
            }
        }
    }
}

#[test]
fn a_short_reach_is_none_without_the_heading_laws_contraction() {
    let p = Params::default();
    let me = kin(0.0, 0.0, 0.0);
    assert!(short_reach(-0.5, 0.2, 0.0, &me, &p) > 0.1);
    // K_psi FLOWN_DT above 1: the headings may overshoot, nothing is sure.
    assert_eq!(short_reach(-0.5, 0.2, 0.0, &me, &Params { k_heading: 60.0, ..p.clone() }), 0.0);
    // A margin not below the level, or no time flown: nothing.
    assert_eq!(short_reach(0.1, 0.2, 0.0, &me, &p), 0.0);
    assert_eq!(short_reach(-0.5, 0.0, 0.0, &me, &p), 0.0);
}

/// A contact's position `(x, y)` and velocity `(vx, vy)`, as proptest draws them.
type PlacedVelocity = ((f64, f64), (f64, f64));

/// Cooperative contacts at the given positions with the given velocities, as
/// seen from `me`.
fn moving_contacts(me: &Kinematics, others: &[PlacedVelocity]) -> Vec<Contact> {
    others
        .iter()
        .enumerate()
        .map(|(i, &((x, y), (vx, vy)))| Contact {
            v: Vec2::new(vx, vy),
            ..contact(i as u32, me, &kin(x, y, 0.0), true)
        })
        .collect()
}

/// A heading, a speed and a contact near the vehicle, maybe widened by a
/// radius and an uncertainty; half the cases fly the contact's own velocity,
/// nearly (`W` near 0).
fn near_contact() -> impl proptest::strategy::Strategy<Value = (f64, f64, Contact)> {
    use proptest::prelude::*;
    let at = (-4.0..4.0f64, -4.0..4.0f64);
    let v = (-6.0..6.0f64, -6.0..6.0f64);
    let widened = (prop_oneof![Just(0.0), 0.0..2.0f64], 0.0..0.5f64);
    (-3.2..3.2f64, 0.5..8.0f64, at, v, any::<bool>(), widened).prop_map(
        |(h, speed, (px, py), (vx, vy), along, (radius, uncertainty))| {
            let v = if along { velocity(speed, h) + Vec2::new(vx, vy) * 1e-4 } else { Vec2::new(vx, vy) };
            let c = Contact { radius, uncertainty, ..point_contact(Vec2::new(px, py), v) };
            (h, speed, c)
        },
    )
}

/// Asserts that a skip of `reach` around `h` is sure: `fails` holds at `h`,
/// at each of `steps` (shares of the reach either way) and at both edges.
fn assert_sure_reach(
    h: f64,
    reach: f64,
    steps: &[f64],
    fails: impl Fn(f64) -> bool,
) -> Result<(), proptest::test_runner::TestCaseError> {
    proptest::prop_assert!(reach >= 0.0, "reach {reach}");
    if reach > 0.0 {
        proptest::prop_assert!(fails(h), "a reach of {reach} around {h}, which does not fail");
        let edges = [h - reach * (1.0 - 1e-12), h + reach * (1.0 - 1e-12)];
        for turned in steps.iter().map(|k| h + k * reach).chain(edges) {
            proptest::prop_assert!(fails(turned), "{turned} within {reach} of {h} does not fail");
        }
    }
    Ok(())
}

/// Vehicle 1, fresh and cooperative, at offset `at` (own position minus its)
/// flying `v`.
fn point_contact(at: Vec2, v: Vec2) -> Contact {
    Contact {
        other: Other::Vehicle(1),
        p: at,
        v,
        d: at.norm(),
        radius: 0.0,
        cooperative: true,
        uncertainty: 0.0,
        age: 0.0,
    }
}

/// The flown margin by its definition: every step's distances, a square root
/// each, the least kept, given up after the first step at which it falls
/// below `give_up` (the tail's miss distances left out: `fly` takes them as before).
fn plain_flight(h: f64, cs: &[Contact], me: &Kinematics, p: &Params, give_up: f64) -> (f64, Option<f64>) {
    let at = |q: Vec2, t: f64| {
        cs.iter().map(|c| (q + c.p - c.v * t).norm() - separation(c, p)).fold(f64::INFINITY, f64::min)
    };
    let mut flight = super::arc::HeadingFlight::new(h, me, p);
    let mut worst = at(Vec2::zeros(), 0.0);
    for i in 1..=FLOWN_STEPS {
        flight.step(FLOWN_DT);
        let t = FLOWN_DT * f64::from(i);
        worst = worst.min(at(flight.displacement(), t));
        if worst < give_up {
            return (worst, Some(t));
        }
    }
    (worst, None)
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
    /// `fly` keeps each contact's least squared distance and takes one root
    /// per contact at the end: the margin and the time it gives up are the
    /// definition's, bit for bit.
    #[test]
    fn a_flight_takes_its_roots_at_the_end_and_loses_nothing(
        psi in -3.2..3.2f64,
        offset in -1.5..1.5f64,
        others in proptest::collection::vec(((-4.0..4.0f64, -4.0..4.0f64), (-6.0..6.0f64, -6.0..6.0f64)), 1..5),
        give_up in proptest::prop_oneof![proptest::strategy::Just(f64::NEG_INFINITY), -1.5..0.5f64],
    ) {
        let p = Params::default();
        let me = kin(0.0, 0.0, psi);
        let cs = moving_contacts(&me, &others);
        let h = wrap_angle(psi + offset);
        let flown = fly(h, &mut Threats::new(&cs, &p), &me, &p, give_up);
        let (worst, given_up_at) = plain_flight(h, &cs, &me, &p, give_up);
        proptest::prop_assert_eq!(flown.given_up_at, given_up_at);
        if given_up_at.is_some() {
            proptest::prop_assert_eq!(flown.margin.to_bits(), worst.to_bits());
        } else {
            proptest::prop_assert!(flown.margin <= worst);
        }
    }
}
