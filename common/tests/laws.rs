//! The project's own laws (docs/MODEL.md §9), `cone` and `orca`, flown in-process on
//! head-on, crossing, 4-way and circle cases; the feasibility limits; and delay compensation (docs/MODEL.md §7).
//!
//! Every measured number is printed (`cargo test -- --nocapture` shows them)
//! so it can be reported; only what the law promises is asserted.

use std::f64::consts::PI;
use uavca_common::engine::flight::Flight;
use uavca_common::engine::tick_loop::{FleetAbort, Transport};
use uavca_common::engine::virtual_fleet::VirtualFleet;
use uavca_common::engine::world_core::WorldCore;
use uavca_common::model::feasibility::{max_recoverable_delay, min_start_distance, table};
use uavca_common::model::modes::Mode;
use uavca_common::model::params::{Params, PolicyName};
use uavca_common::model::scenario::Override;
use uavca_common::model::scenario::{circle, CircleSpec};
use uavca_common::proto::drops::DropCounts;
use uavca_common::proto::to_world::{FromAgent, StateReport};
use uavca_common::proto::wire::Message;
use uavca_common::Scenario;

/// A vehicle of an inline scenario: id, start, goal.
type V = (u32, [f64; 2], [f64; 2]);

/// An inline scenario: the paper's parameters, `policy`, dt = 0.01 and the given extra TOML lines.
fn scenario(name: &str, policy: &str, duration: f64, vehicles: &[V], extra: &[&str]) -> Scenario {
    let mut t =
        format!("name = \"{name}\"\n[sim]\ndt = 0.01\nduration = {duration}\n[params]\npolicy = \"{policy}\"\n");
    for v in vehicles {
        t += &format!(
            "[[vehicles]]\nid = {}\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            v.0, v.1[0], v.1[1], v.2[0], v.2[1]
        );
    }
    let overrides: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scenario::parse(&t, &Override::all(&overrides).unwrap()).unwrap().0
}

/// Two vehicles whose straight tracks cross at the origin at encounter angle
/// `theta` [deg], each `s` from the crossing point so they would collide
/// there; `s` is chosen so they start at least 1.5 `R_d` apart (beyond
/// detection: they first hear each other at `R_d`).
fn crossing(theta_deg: f64) -> Vec<V> {
    let theta = theta_deg.to_radians();
    let s = (1.5 * 3.0 / (2.0 * (theta / 2.0).sin())).max(5.0);
    let (c, sn) = (theta.cos(), theta.sin());
    vec![(0, [-s, 0.0], [s, 0.0]), (1, [-s * c, -s * sn], [s * c, s * sn])]
}

fn four_way() -> Vec<V> {
    vec![
        (0, [-5.0, 0.0], [5.0, 0.0]),
        (1, [0.0, -5.0], [0.0, 5.0]),
        (2, [5.0, 0.0], [-5.0, 0.0]),
        (3, [0.0, 5.0], [0.0, -5.0]),
    ]
}

fn circle8(policy: PolicyName) -> Scenario {
    circle(&CircleSpec {
        n: 8,
        radius: 6.0,
        dt: 0.01,
        duration: None,
        seed: 1,
        jitter: 0.0,
        params: Params { policy, ..Params::default() },
    })
    .unwrap()
}

/// The cases every law flies, by name, for a policy.
fn cases(policy: &str) -> Vec<(&'static str, Scenario)> {
    let pname = match policy {
        "cone" => PolicyName::Cone,
        "orca" => PolicyName::Orca,
        "paper" => PolicyName::Paper,
        _ => PolicyName::None,
    };
    vec![
        ("head-on", scenario("head-on", policy, 4.0, &crossing(180.0), &[])),
        ("crossing-30", scenario("crossing-30", policy, 6.0, &crossing(30.0), &[])),
        ("crossing-90", scenario("crossing-90", policy, 4.0, &crossing(90.0), &[])),
        ("crossing-150", scenario("crossing-150", policy, 4.0, &crossing(150.0), &[])),
        ("four-way", scenario("four-way", policy, 4.0, &four_way(), &[])),
        ("circle-8", circle8(pname)),
    ]
}

/// The in-process fleet, recording the largest `|omega|` any law asked for
/// before the world saturated it.
struct Checked {
    inner: VirtualFleet,
    max_omega: f64,
    danger_decisions: u64,
}

impl Transport for Checked {
    fn now(&self) -> u64 {
        self.inner.now()
    }
    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        self.inner.send(id, message)
    }
    fn announce(&mut self, state: &StateReport) -> Result<(), FleetAbort> {
        self.inner.announce(state)
    }
    fn next(&mut self, deadline: u64, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        let m = self.inner.next(deadline, drops)?;
        if let Some(FromAgent::Command(r) | FromAgent::StepReply(_, r)) = &m {
            self.max_omega = self.max_omega.max(r.decision.command.omega.abs());
            self.danger_decisions += (r.decision.mode == Mode::Danger) as u64;
        }
        Ok(m)
    }
    fn is_live(&self, id: u32) -> bool {
        self.inner.is_live(id)
    }
}

struct Flown {
    core: WorldCore,
    max_omega: f64,
    danger_decisions: u64,
}

fn fly(s: &Scenario) -> Flown {
    let mut fleet = Checked { inner: VirtualFleet::new(s).unwrap(), max_omega: 0.0, danger_decisions: 0 };
    let core = Flight::new(s).over(&mut fleet).unwrap();
    Flown { core, max_omega: fleet.max_omega, danger_decisions: fleet.danger_decisions }
}

fn report(policy: &str, case: &str, f: &Flown) {
    let m = &f.core.metrics();
    let arrived = m.vehicles().iter().filter(|v| v.arrived).count();
    let switches: u32 = m.vehicles().iter().map(|v| v.mode_switches).sum();
    eprintln!(
        "RESULT policy={policy} case={case} min_separation={:.4} los={} collisions={} arrived={}/{} mode_switches={} max_raw_omega={:.3}",
        m.min_vehicle_separation,
        m.los_events,
        m.collisions,
        arrived,
        m.vehicles().len(),
        switches,
        f.max_omega
    );
}

#[test]
fn cone_keeps_separation_at_zero_delay() {
    for (case, s) in cases("cone") {
        let f = fly(&s);
        report("cone", case, &f);
        let m = &f.core.metrics();
        assert!(m.min_vehicle_separation >= s.params.r_safe, "{case}: {}", m.min_vehicle_separation);
        assert_eq!(m.los_events, 0, "{case}");
        assert!(m.vehicles().iter().all(|v| v.arrived), "{case}: not every vehicle arrived");
        assert!(f.danger_decisions > 0, "{case}: the law never acted, so the case tests nothing");
    }
}

#[test]
fn cone_reaches_a_goal_that_the_heading_law_alone_circles_for_ever() {
    // Started heading east with the goal 0.9 m to its left, inside the circle
    // of its full-rate left turn: the heading law saturates and orbits.
    let extra = ["vehicles.0.heading=0.0"];
    let near = |policy: &str| scenario("near-goal", policy, 6.0, &[(0, [0.0, 0.0], [0.0, 0.9])], &extra);
    let arrived = |policy: &str| fly(&near(policy)).core.metrics().vehicles()[0].arrived;
    assert!(!arrived("none"), "the mission law alone reached it");
    assert!(arrived("cone"));
}

#[test]
fn cone_never_exceeds_omega_max() {
    for (case, s) in cases("cone") {
        let f = fly(&s);
        let w = s.params.omega_max;
        assert!(f.max_omega <= w, "{case}: the law asked for {}", f.max_omega);
        assert!(f.core.rows().iter().all(|r| r.omega.abs() <= w), "{case}");
        assert_eq!(f.core.commands().rejected, 0, "{case}");
    }
}

#[test]
fn cone_on_the_papers_own_scenarios() {
    // 5.1: three point obstacles and two non-cooperative intruders; 5.2: three UAVs.
    let read = |name: &str| {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
        std::fs::read_to_string(path).unwrap()
    };
    for policy in ["cone", "orca"] {
        let s = Scenario::parse(&read("paper-5.2"), &Override::all(&[format!("params.policy={policy}")]).unwrap())
            .unwrap()
            .0;
        let f = fly(&s);
        report(policy, "paper-5.2", &f);
        if policy == "cone" {
            assert!(f.core.metrics().min_vehicle_separation >= 1.0 && f.core.metrics().los_events == 0);
        }
    }
    let text = read("paper-5.1");
    for policy in ["cone", "orca"] {
        let s = Scenario::parse(&text, &Override::all(&[format!("params.policy={policy}")]).unwrap()).unwrap().0;
        let f = fly(&s);
        // The UAV's own record, to obstacles and intruders (the scripted
        // intruders' distances to the obstacles are not the law's business).
        let m = f.core.metrics().vehicle(0).unwrap();
        eprintln!(
            "RESULT policy={policy} case=paper-5.1 uav_min_d_tsd={:.4} (obstacles and intruders) uav_los={} arrived={}",
            m.min_d_tsd, m.los_events, m.arrived
        );
        assert!(m.min_d_tsd.is_finite());
        if policy == "cone" {
            assert!(m.min_d_tsd >= s.params.r_safe, "{}", m.min_d_tsd);
            assert_eq!(m.los_events, 0);
        }
    }
}

/// One vehicle among disc obstacles and a non-cooperative intruder, placed
/// without symmetry, and its mirror image about the x axis (`y -> -y`; the
/// headings, taken towards the goals, mirror with it).
fn obstacle_course(mirror: bool, bias: f64) -> Scenario {
    let k = if mirror { -1.0 } else { 1.0 };
    let text = format!(
        "name = \"course\"\n[sim]\ndt = 0.01\nduration = 5.0\n[params]\npolicy = \"cone\"\ncone_right_bias = {bias:?}\n\
         [[vehicles]]\nid = 0\nstart = [0.0, {a:?}]\ngoal = [12.0, {b:?}]\n\
         [[obstacles]]\ncenter = [3.1, {c:?}]\nradius = 0.3\n\
         [[obstacles]]\ncenter = [6.7, {d:?}]\nradius = 0.0\n\
         [[intruders]]\nstart = [11.0, {e:?}]\ngoal = [4.0, {f:?}]\nspeed = 3.0\n",
        a = k * 0.3,
        b = k * 1.1,
        c = k * 0.75,
        d = k * 0.2,
        e = k * -3.2,
        f = k * 4.1,
    );
    Scenario::parse(&text, &[]).unwrap().0
}

#[test]
fn cone_is_mirror_symmetric_where_no_rule_of_the_air_acts() {
    // Obstacles and a non-cooperative intruder latch no pass side
    // (Pass::Either); with the right bias off, no right-hand rule is left but
    // exact ties, and every decision must mirror (up to the libm's odd/even
    // symmetry of sin, cos and atan2). With the bias on, its near tie at the
    // first obstacle turns both runs right, and they differ.
    let a = fly(&obstacle_course(false, 0.0));
    let b = fly(&obstacle_course(true, 0.0));
    // The vehicle's own record (the scripted intruder may graze an obstacle: not the law's business).
    let m = a.core.metrics().vehicle(0).unwrap();
    eprintln!(
        "RESULT policy=cone case=obstacle-course min_d_tsd={:.4} los={} danger_decisions={}",
        m.min_d_tsd, m.los_events, a.danger_decisions
    );
    assert!(a.danger_decisions > 20, "the case must make the law act: {}", a.danger_decisions);
    assert!(m.min_d_tsd >= 1.0 && m.los_events == 0, "{m:?}");
    assert_eq!(a.core.rows().len(), b.core.rows().len());
    let mut worst: f64 = 0.0;
    for (r, m) in a.core.rows().iter().zip(b.core.rows()) {
        assert_eq!((r.tick, r.id, r.mode), (m.tick, m.id, m.mode));
        for (x, y) in [(r.kin.x, m.kin.x), (r.kin.y, -m.kin.y), (r.kin.psi, -m.kin.psi), (r.omega, -m.omega)] {
            worst = worst.max((x - y).abs());
        }
    }
    eprintln!("RESULT cone mirror (obstacle course): largest difference {worst:e}");
    assert!(worst <= 1e-9, "{worst}");
    let (c, d) = (fly(&obstacle_course(false, 0.2)), fly(&obstacle_course(true, 0.2)));
    let first = |f: &Flown| f.core.rows().iter().find(|r| r.mode == Mode::Danger).map(|r| r.omega).unwrap();
    assert!(first(&c) < 0.0 && first(&d) < 0.0, "the bias turns both right");
}

#[test]
fn cone_mirror_of_a_cooperative_case_is_the_mirror_of_the_rule() {
    // Between cooperative vehicles the law keeps port to port (the rules of
    // the air), whose mirror image is starboard to starboard: the mirrored
    // scenario is flown port to port again, so it is not the mirrored run.
    // Both runs keep the separation; how far they differ is reported.
    let case = |mirror: bool| {
        let k = if mirror { -1.0 } else { 1.0 };
        let vs: Vec<V> = [(0, [0.0, 0.3], [10.0, 1.1]), (1, [8.7, -4.1], [2.9, 6.2]), (2, [1.1, 5.3], [8.2, -3.6])]
            .iter()
            .map(|&(id, a, b): &(u32, [f64; 2], [f64; 2])| (id, [a[0], k * a[1]], [b[0], k * b[1]]))
            .collect();
        scenario("asymmetric", "cone", 4.0, &vs, &[])
    };
    let (a, b) = (fly(&case(false)), fly(&case(true)));
    report("cone", "asymmetric", &a);
    report("cone", "asymmetric-mirrored", &b);
    for f in [&a, &b] {
        assert!(f.core.metrics().min_vehicle_separation >= 1.0 && f.core.metrics().los_events == 0);
    }
    let worst = a
        .core
        .rows()
        .iter()
        .zip(b.core.rows())
        .map(|(r, m)| (r.kin.x - m.kin.x).abs().max((r.kin.y + m.kin.y).abs()))
        .fold(0.0, f64::max);
    eprintln!("RESULT cone mirror (cooperative, port to port both): largest position difference {worst:.4} m");
}

#[test]
fn cone_tie_rule_breaks_the_mirror_of_a_symmetric_head_on() {
    // Exactly head-on, the two sides are equally near the goal: both vehicles
    // turn right, and the mirror image of that (both left) is not what the
    // mirrored case flies, which is again both right. The rule, not the
    // geometry, decides; it is the rules of the air.
    let f = fly(&scenario("head-on", "cone", 4.0, &crossing(180.0), &[]));
    let first_danger = |id: u32| f.core.rows().iter().find(|r| r.id == id && r.mode == Mode::Danger).unwrap();
    assert!(first_danger(0).omega < 0.0 && first_danger(1).omega < 0.0);
}

#[test]
fn cone_runs_are_deterministic() {
    let s = circle8(PolicyName::Cone);
    assert_eq!(fly(&s).core.rows(), fly(&s).core.rows());
}

#[test]
fn orca_runs_on_the_same_cases() {
    for (case, s) in cases("orca") {
        let f = fly(&s);
        report("orca", case, &f);
        let m = &f.core.metrics();
        assert!(m.min_vehicle_separation.is_finite(), "{case}");
        assert!(f.max_omega <= s.params.omega_max, "{case}");
        assert_eq!(f.core.commands().rejected, 0, "{case}");
    }
    let s = circle8(PolicyName::Orca);
    assert_eq!(fly(&s).core.rows(), fly(&s).core.rows(), "orca is deterministic");
}

#[test]
fn paper_on_the_same_cases_for_comparison() {
    // The paper's law acts only inside R_c_in, below the feasibility limit of
    // these encounters (docs/MODEL.md §5): it loses separation on most of them.
    let mut lost = 0;
    let all = cases("paper");
    for (case, s) in &all {
        let f = fly(s);
        report("paper", case, &f);
        lost += (f.core.metrics().los_events > 0) as usize;
    }
    assert!(lost * 2 > all.len(), "paper lost separation on {lost} of {} cases", all.len());
}

/// LoS count and minimum separation of `policy` on the compensation cases
/// (head-on and crossings at 30, 90 and 150 degrees) under `delay`.
fn delayed(policy: &str, delay: f64, compensate: bool, extra_cases: bool) -> Vec<(String, u32, f64)> {
    let mut cases: Vec<(String, Vec<V>)> =
        [180.0, 30.0, 90.0, 150.0].iter().map(|&a| (format!("crossing-{a}"), crossing(a))).collect();
    if extra_cases {
        cases.push(("four-way".into(), four_way()));
    }
    cases
        .into_iter()
        .map(|(name, vs)| {
            let extra = [format!("link.delay={delay}"), format!("params.compensate={compensate}")];
            let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
            let f = fly(&scenario(&name, policy, 6.0, &vs, &extra));
            report(policy, &format!("{name} delay={delay} compensate={compensate}"), &f);
            (name, f.core.metrics().los_events, f.core.metrics().min_vehicle_separation)
        })
        .collect()
}

#[test]
fn compensation_under_delay() {
    // 50 ms of link delay (5 ticks): each vehicle steers on its neighbours'
    // states of 50 ms ago, unless it extrapolates them along their reported
    // turn rate (params.compensate, docs/MODEL.md §7; pilot::extrapolate).
    let mut totals = std::collections::BTreeMap::new();
    for policy in ["cone", "paper"] {
        for compensate in [false, true] {
            let runs = delayed(policy, 0.05, compensate, false);
            let total: u32 = runs.iter().map(|r| r.1).sum();
            eprintln!("RESULT policy={policy} delay=0.05 compensate={compensate} total_los={total}");
            totals.insert((policy, compensate), total);
        }
    }
    // What was measured: compensation never increases the summed LoS count.
    // It does not strictly reduce it here: `cone` has no LoS at 50 ms with or
    // without it, and `paper` loses separation once per case either way (its
    // law acts only inside R_c_in, docs/MODEL.md §5), so the count cannot move.
    for policy in ["cone", "paper"] {
        assert!(totals[&(policy, true)] <= totals[&(policy, false)], "{policy}: {totals:?}");
    }
    // Under `paper` compensation buys margin in every case: the minimum
    // separation rises (measured: back to each case's zero-delay value).
    let without = delayed("paper", 0.05, false, false);
    let with = delayed("paper", 0.05, true, false);
    for (a, b) in without.iter().zip(&with) {
        assert!(b.2 > a.2 + 0.05, "{}: compensated {} vs {}", a.0, b.2, a.2);
    }
}

#[test]
fn feasibility_table_for_the_paper_numbers() {
    let rows = table(5.0, 5.0, 1.0);
    eprintln!("RESULT feasibility v=5 omega_max=5 R_s=1: angle_deg, cooperative_m, non_cooperative_m, turns");
    for r in &rows {
        eprintln!(
            "RESULT feasibility {:>5.0} {:.4} {:.4} {:?} {:?}",
            r.angle_deg, r.cooperative, r.non_cooperative, r.cooperative_turns, r.non_cooperative_turn
        );
        assert!(r.non_cooperative > r.cooperative);
    }
    assert!((rows[11].cooperative - 5f64.sqrt()).abs() < 0.01);
    assert_eq!(min_start_distance(5.0, 5.0, 1.0, PI, true), rows[11].cooperative);
    let tau = max_recoverable_delay(5.0, 5.0, 1.0, 3.0);
    eprintln!("RESULT max_recoverable_delay R_d=3: {tau:.5} s");
    assert!(tau > 0.0 && tau < 0.1);
}

#[test]
fn new_policies_and_params_parse_and_validate() {
    let base =
        "name = \"t\"\n[sim]\ndt = 0.01\nduration = 1.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [5.0, 0.0]\n";
    for (name, want) in [("cone", PolicyName::Cone), ("orca", PolicyName::Orca)] {
        let s = Scenario::parse(base, &Override::all(&[format!("params.policy={name}")]).unwrap()).unwrap().0;
        assert_eq!(s.params.policy, want);
        assert_eq!(want.as_str(), name);
        assert!(PolicyName::NAMES.contains(&name));
    }
    for key in ["cone_lookahead", "cone_resolution", "orca_time_horizon", "cone_margin", "cone_switch_margin"] {
        let e = Scenario::parse(base, &Override::all(&[format!("params.{key}=-1")]).unwrap()).unwrap_err().to_string();
        assert!(e.contains(&format!("params.{key}")), "{e}");
    }
    for key in ["cone_lookahead", "cone_resolution", "orca_time_horizon"] {
        assert!(
            Scenario::parse(base, &Override::all(&[format!("params.{key}=0")]).unwrap()).is_err(),
            "{key}=0 accepted"
        );
    }
    let e = Scenario::parse(base, &Override::all(&["params.cone_resolution=1e-9"]).unwrap()).unwrap_err().to_string();
    assert!(e.contains("params.cone_resolution"), "{e}");
    // Margins may be 0: Theorem 1's bare test, no hysteresis.
    assert!(Scenario::parse(base, &Override::all(&["params.cone_margin=0", "params.cone_switch_margin=0"]).unwrap())
        .is_ok());
}

/// The delays of the lockstep suite up to the feasibility budget for a
/// head-on pair first heard at `R_d`: a delay of `n` ticks costs `n + 1` ticks
/// of straight flight, so `tau + dt` must stay within the budget.
fn delays_within_budget(s: &Scenario) -> Vec<f64> {
    let p = &s.params;
    let budget = max_recoverable_delay(p.speed, p.omega_max, p.r_safe, p.r_detect);
    let dt = s.sim.dt;
    (0..).map(|n| n as f64 * dt).take_while(|tau| tau + dt <= budget + 1e-12).collect()
}

#[test]
fn cone_has_no_attributable_loss_through_the_delay_budget() {
    use uavca_common::score::classify::{attributable_los, classify, Recoverable};
    // Head-on, the crossing family and the circle of 8, every delay of
    // whole ticks up to the budget, with and without compensation.
    let mut subset: Vec<(String, Scenario)> = [180.0, 30.0, 60.0, 90.0, 120.0, 150.0]
        .iter()
        .map(|&a| (format!("crossing-{a}"), scenario(&format!("crossing-{a}"), "cone", 6.0, &crossing(a), &[])))
        .collect();
    subset.push(("circle-8".into(), circle8(PolicyName::Cone)));
    let delays = delays_within_budget(&subset[0].1);
    assert!(delays.len() >= 6, "the budget covers {delays:?}");
    let mut worst = f64::INFINITY;
    for (name, s) in &subset {
        let label = classify(s).unwrap();
        // Each starts beyond R_d on a collision course: recoverable from detection.
        assert_eq!(label, Recoverable::FromDetection, "{name}");
        for &delay in &delays {
            for compensate in [false, true] {
                let o = [format!("link.delay={delay}"), format!("params.compensate={compensate}")];
                let f = fly(&s.with(&Override::all(&o).unwrap()).unwrap());
                report("cone", &format!("{name} delay={delay} compensate={compensate}"), &f);
                let m = f.core.metrics();
                worst = worst.min(m.min_vehicle_separation);
                assert_eq!(
                    attributable_los(label, m.cooperative_los_events),
                    0,
                    "{name} delay {delay} compensate {compensate}"
                );
                assert!(m.vehicles().iter().all(|v| v.arrived), "{name} delay {delay}: not every vehicle arrived");
            }
        }
    }
    eprintln!("RESULT cone through the budget {delays:?}: worst min separation {worst:.4}");
}

/// The policy suite's crossings: each vehicle 5 m from the crossing point
/// (the 30-degree pair starts 2.6 m apart, inside `R_d`), 4 s.
fn suite_crossing(theta_deg: f64) -> Scenario {
    let (c, sn) = (5.0 * theta_deg.to_radians().cos(), 5.0 * theta_deg.to_radians().sin());
    scenario(
        &format!("suite-crossing-{theta_deg}"),
        "cone",
        4.0,
        &[(0, [-5.0, 0.0], [5.0, 0.0]), (1, [-c, -sn], [c, sn])],
        &[],
    )
}

#[test]
fn cone_does_not_chatter_beyond_the_delay_budget() {
    // Beyond the budget separation may be lost, but the law must not flap.
    // Before the turn-back guard (docs/MODEL.md §9) the suite's 30-degree
    // crossing switched mode 13 times per encounter at 0.1 s, and the crossings
    // below up to 28 times per vehicle: a limit cycle of period about twice the
    // delay. Each case at 0.08 and 0.1 s, with and without compensation, and
    // the most mode switches any vehicle of it may make.
    let mut cases: Vec<(String, Scenario, u32)> =
        [30.0, 60.0, 90.0].iter().map(|&a| (format!("suite-crossing-{a}"), suite_crossing(a), 4)).collect();
    for a in [30.0, 60.0, 90.0, 120.0, 150.0, 180.0] {
        // From 1.5 R_d on the 30-degree crossing the pair still cycles: each
        // deviation carries it beyond R_d, where it is forgotten, and the
        // mission brings it back (8 switches per vehicle at 0.1 s, 28 before).
        let bound = if a == 30.0 { 8 } else { 4 };
        cases.push((
            format!("crossing-{a}"),
            scenario(&format!("crossing-{a}"), "cone", 6.0, &crossing(a), &[]),
            bound,
        ));
    }
    at_most_switches(&cases, &[0.08, 0.1]);
}

#[test]
fn cone_does_not_chatter_within_the_delay_budget() {
    // The goal of at most 4 mode switches in an encounter, on the suite's
    // crossings at every delay within the budget. A give-way plan tried on
    // 2026-12-25 (docs/MODEL.md §9) passed the test above yet switched the
    // 30-degree crossing 11 times at 0.06 s: the exit margin let the mission
    // turn back after the plan's turn away, and the pair re-entered.
    let cases: Vec<(String, Scenario, u32)> = [30.0, 60.0, 90.0, 120.0, 150.0]
        .iter()
        .map(|&a| (format!("suite-crossing-{a}"), suite_crossing(a), 4))
        .collect();
    at_most_switches(&cases, &[0.0, 0.02, 0.04, 0.06]);
}

/// Every vehicle of each `(name, scenario, bound)` switches mode at most
/// `bound` times at each delay, with and without compensation.
fn at_most_switches(cases: &[(String, Scenario, u32)], delays: &[f64]) {
    for (name, s, bound) in cases {
        let mut worst = 0;
        for &delay in delays {
            for compensate in [false, true] {
                let o = [format!("link.delay={delay}"), format!("params.compensate={compensate}")];
                let f = fly(&s.with(&Override::all(&o).unwrap()).unwrap());
                for v in f.core.metrics().vehicles() {
                    worst = worst.max(v.mode_switches);
                    assert!(
                        v.mode_switches <= *bound,
                        "{name} delay {delay} compensate {compensate}: vehicle {} switched {} times (at most {bound})",
                        v.id,
                        v.mode_switches
                    );
                }
            }
        }
        eprintln!("RESULT cone {name} at {delays:?} s: at most {worst} mode switches per vehicle (bound {bound})");
    }
}

#[test]
fn cone_has_no_attributable_loss_on_the_random_cases_it_used_to_lose() {
    use uavca_common::model::scenario::{random_crossings, RandomSpec};
    use uavca_common::score::classify::{attributable_los, classify};
    // The suite's random crossings (12 m box) where the law lost separation
    // before the rescue (docs/MODEL.md §9), e.g. random-5-seed19: vehicle 2,
    // boxed in by vehicles 0 and 1, broke its pass side with 1, which kept it
    // and swung into 2. The suite's delays within the budget, both settings.
    let cases = [(5, 19), (5, 24), (6, 60), (6, 15), (3, 67), (6, 95), (6, 10), (3, 32)];
    for (n, seed) in cases {
        let params = Params { policy: PolicyName::Cone, ..Params::default() };
        let s = random_crossings(&RandomSpec { n, size: 12.0, dt: 0.01, duration: None, seed, params }).unwrap();
        let label = classify(&s).unwrap();
        for delay in [0.0, 0.02, 0.04, 0.06] {
            for compensate in [false, true] {
                let o = [format!("link.delay={delay}"), format!("params.compensate={compensate}")];
                let f = fly(&s.with(&Override::all(&o).unwrap()).unwrap());
                let name = format!("random-{n}-seed{seed} delay={delay} compensate={compensate}");
                report("cone", &name, &f);
                assert_eq!(attributable_los(label, f.core.metrics().cooperative_los_events), 0, "{name}");
            }
        }
    }
}

#[test]
fn a_pair_settled_side_by_side_is_left_the_long_way_round() {
    // Two crossings of the training draws where the pair used to settle side
    // by side after its deviations, each goal beyond the other's track,
    // flying away from both goals: `train-crossing-82` (a 107-degree
    // crossing, the second vehicle 0.3 m later; the pair latches port but
    // passes starboard at entry, the second vehicle did not arrive in the
    // case's 4.83 s) and `train-crossing-146` (an 89-degree crossing; 17 m
    // past both goals, neither arrived at 0.02 s). The give-way now turns
    // the long way round, away from its partner (docs/MODEL.md §9), and
    // both arrive keeping R_s, at every delay within the budget, with and
    // without compensation, and with `params.cone_pass_turns` too.
    let cases: [(&str, f64, [V; 2]); 2] = [
        (
            "crossing-107",
            4.83,
            [
                (0, [3.53231246464802, -2.396510317624646], [-3.53231246464802, 2.396510317624646]),
                (1, [1.3532979126119509, 4.369987809737319], [-1.2627211235082931, -4.077502717918788]),
            ],
        ),
        (
            "crossing-89",
            7.851633324375357,
            [
                (0, [-7.745809313113768, -4.557551824718982], [7.745809313113768, 4.557551824718982]),
                (1, [5.573083949794171, -7.444189568170096], [-5.386065913857743, 7.1943821501014975]),
            ],
        ),
    ];
    for (name, duration, vehicles) in &cases {
        for extra in [&[][..], &["params.cone_pass_turns=true"][..]] {
            for delay in [0.0, 0.02, 0.04, 0.06] {
                for compensate in [false, true] {
                    let mut o = vec![format!("link.delay={delay}"), format!("params.compensate={compensate}")];
                    o.extend(extra.iter().map(|e| e.to_string()));
                    let o: Vec<&str> = o.iter().map(String::as_str).collect();
                    let f = fly(&scenario(name, "cone", *duration, vehicles, &o));
                    let label = format!("{name} {o:?}");
                    report("cone", &label, &f);
                    let m = f.core.metrics();
                    assert!(m.min_vehicle_separation >= 1.0, "{label}: {}", m.min_vehicle_separation);
                    assert!(m.vehicles().iter().all(|v| v.arrived), "{label}: not every vehicle arrived");
                }
            }
        }
    }
}
