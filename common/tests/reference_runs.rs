//! The reference simulator on the shipped scenarios: the paper's results, determinism.

use std::path::PathBuf;
use uavca_common::engine::flight::Flight;
use uavca_common::engine::world_core::WorldCore;
use uavca_common::model::scenario::Override;
use uavca_common::record::rows::trajectory_csv;
use uavca_common::Scenario;

fn scenario(name: &str, overrides: &[&str]) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios").join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::parse(&text, &Override::all(&o).unwrap()).unwrap().0
}

fn fly(s: &Scenario) -> WorldCore {
    Flight::new(s).in_process().unwrap()
}

#[test]
fn paper_5_2_keeps_separation_under_the_paper_law() {
    let core = fly(&scenario("paper-5.2", &[]));
    let m = core.metrics();
    assert_eq!(m.los_events, 0);
    assert!(m.min_vehicle_separation >= 1.0, "{}", m.min_vehicle_separation);
    // An independent implementation of the spec measures about 1.20 m.
    assert!((m.min_vehicle_separation - 1.20).abs() < 0.03, "{}", m.min_vehicle_separation);
    assert!(m.vehicles().iter().all(|v| v.arrived));
    // Each maneuvering pair entered and left danger exactly once (the buffer stops chattering).
    assert!(m.vehicles().iter().all(|v| v.mode_switches <= 2));
}

#[test]
fn paper_5_2_loses_separation_without_avoidance() {
    let flown = fly(&scenario("paper-5.2", &["params.policy=none"]));
    let m = flown.metrics();
    assert!(m.los_events >= 1);
    assert!(m.min_vehicle_separation < 1.0);
}

#[test]
fn literal_gamma_breaks_the_paper_scenario() {
    // docs/MODEL.md §4: read literally, (23) turns one vehicle of each pair by 135–180 degrees.
    let flown = fly(&scenario("paper-5.2", &["params.gamma_reference=literal"]));
    let m = flown.metrics();
    assert!(m.min_vehicle_separation < 1.0, "{}", m.min_vehicle_separation);
}

#[test]
fn runs_are_deterministic() {
    for name in ["paper-5.1", "paper-5.2", "circle-8"] {
        let s = scenario(name, &["link.delay=0.03", "link.jitter=0.02", "link.loss=0.2"]);
        let a = trajectory_csv(fly(&s).rows());
        let b = trajectory_csv(fly(&s).rows());
        assert_eq!(a, b, "{name}");
        assert!(a.lines().count() > 100);
    }
}

#[test]
fn trajectory_obeys_the_dynamics_exactly() {
    // Recompute each step from the recorded state and command: the arc of (1).
    let s = scenario("paper-5.1", &[]);
    let core = fly(&s);
    let rows = core.rows();
    let mut checked = 0;
    for r in rows {
        if let Some(next) = rows.iter().find(|n| n.tick == r.tick + 1 && n.id == r.id) {
            let cmd = uavca_common::model::dynamics::Command { omega: r.omega, v: r.kin.v };
            let want = uavca_common::model::dynamics::integrate(&r.kin, &cmd, s.sim.dt);
            assert_eq!(want, next.kin);
            assert!(r.omega.abs() <= s.params.omega_max);
            checked += 1;
        }
    }
    assert!(checked > 500);
}
