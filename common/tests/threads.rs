//! `sim --threads`: the in-process agents deciding on several threads fly
//! the same flight, bit for bit, as on one, at every kind of delay and under both clocks.

use uavca_common::engine::flight::Flight;
use uavca_common::engine::world_core::WorldCore;
use uavca_common::model::params::PolicyName;
use uavca_common::model::scenario::{random_crossings, Override, RandomSpec};
use uavca_common::record::rows::{events_csv, metrics_csv, trajectory_csv};
use uavca_common::Scenario;

/// 80 random crossings (more than the fleet hands out to its threads at
/// once) at the bench's density, where neighbours meet from the start.
fn crowded(policy: PolicyName, sets: &[&str]) -> Scenario {
    let spec = RandomSpec { n: 80, size: 72.0, dt: 0.01, duration: Some(1.5), seed: 7, params: Default::default() };
    let mut s = random_crossings(&spec).unwrap();
    s.params.policy = policy;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    s.with(&Override::all(&sets).unwrap()).unwrap()
}

fn outputs(core: &WorldCore) -> [String; 3] {
    [trajectory_csv(core.rows()), metrics_csv(core.samples()), events_csv(core.events())]
}

#[test]
fn every_delay_and_clock_flies_the_same_on_three_threads_as_on_one() {
    let shapes: [&[&str]; 3] = [
        // No delay (states relayed ahead), a whole tick of delay, realtime.
        &[],
        &["link.delay=0.01", "link.loss=0.1"],
        &["sim.clock=\"realtime\"", "link.delay=0.013", "link.jitter=0.02", "sim.turnaround=0.002"],
    ];
    for policy in [PolicyName::Cone, PolicyName::Paper] {
        for sets in shapes {
            let s = crowded(policy, sets);
            let one = Flight::new(&s).in_process().unwrap();
            let three = Flight::new(&s).threads(3).in_process().unwrap();
            // The flight is busy enough to tell: the vehicles met and turned.
            assert!(one.rows().iter().any(|r| r.omega != 0.0), "{policy} {sets:?}: nobody turned");
            assert!(one.events().len() > 10, "{policy} {sets:?}: {} events", one.events().len());
            assert!(outputs(&one) == outputs(&three), "{policy} {sets:?}: the threads changed the flight");
            assert_eq!(one.commands(), three.commands(), "{policy} {sets:?}");
        }
    }
}
