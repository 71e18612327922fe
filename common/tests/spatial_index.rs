//! The spatial index against the all-pairs oracle: the same trajectories,
//! metrics, events, link counts and summary, bit for bit, on every shipped
//! scenario and on seeded ones with vehicles exactly at `R_d` and on cell corners.

use uavca_common::engine::flight::Flight;
use uavca_common::engine::world_core::WorldCore;
use uavca_common::model::scenario::Override;
use uavca_common::model::scenario::{random_crossings, RandomSpec};
use uavca_common::model::spatial::PairSearch;
use uavca_common::record::rows::{events_csv, metrics_csv, trajectory_csv};
use uavca_common::score::summary::Summary;
use uavca_common::Scenario;

/// Everything a run folder is made of, as text (the wall time fixed).
fn outputs(core: &WorldCore) -> [String; 4] {
    [
        trajectory_csv(core.rows()),
        metrics_csv(core.samples()),
        events_csv(core.events()),
        format!("{:?} {:?}", Summary::new(core, uavca_common::score::summary::Engine::Sim, 0.0), core.link().stats),
    ]
}

/// Flies `s` both ways and asserts the outputs equal; returns the grid's run.
fn same_both_ways(s: &Scenario, what: &str) -> WorldCore {
    let grid = Flight::new(s).searching(PairSearch::Grid).in_process().unwrap();
    let oracle = Flight::new(s).searching(PairSearch::AllPairs).in_process().unwrap();
    let names = ["trajectory", "metrics", "events", "summary"];
    for ((a, b), name) in outputs(&grid).iter().zip(outputs(&oracle).iter()).zip(names) {
        assert!(a == b, "{what}: {name} differs between the grid and all pairs");
    }
    grid
}

fn shipped() -> Vec<(String, String)> {
    let dir = format!("{}/../scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files.into_iter().map(|p| (p.display().to_string(), std::fs::read_to_string(&p).unwrap())).collect()
}

#[test]
fn shipped_scenarios_fly_the_same_under_both_clocks_and_link_faults() {
    let shipped = shipped();
    assert!(shipped.len() >= 6, "the shipped scenarios are found");
    let variants: [&[&str]; 3] = [
        &[],
        &["link.delay=0.02", "link.loss=0.2", "link.jitter=0.01"],
        &["sim.clock=\"realtime\"", "link.delay=0.013", "link.jitter=0.02", "link.loss=0.1"],
    ];
    for (path, text) in &shipped {
        for sets in variants {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let s = Scenario::load(text, &Override::all(&sets).unwrap()).unwrap().scenario;
            same_both_ways(&s, &format!("{path} {sets:?}"));
        }
    }
}

#[test]
fn seeded_random_crossings_fly_the_same() {
    for (n, seed) in [(40, 1), (60, 7), (25, 11)] {
        let spec = RandomSpec {
            n,
            // Dense: many pairs inside R_d, LoS and collisions.
            size: 6.0 * (n as f64).sqrt(),
            dt: 0.02,
            duration: Some(8.0),
            seed,
            params: Default::default(),
        };
        let s = random_crossings(&spec).unwrap();
        let core = same_both_ways(&s, &format!("random n {n} seed {seed}"));
        assert!(core.metrics().los_events > 0, "seed {seed}: the case exercises LoS bookkeeping");
    }
}

/// A vehicle on the origin, others exactly `R_d` (3) away and on the corners
/// of its 3 m cells, all flying in parallel so the distances hold for a while.
fn on_the_edges(heading: f64) -> String {
    let mut text = String::from("name = \"edges\"\n[sim]\ndt = 0.01\nduration = 2.0\n");
    let starts = [[0.0, 0.0], [3.0, 0.0], [0.0, 3.0], [-3.0, 0.0], [0.0, -3.0], [3.0, 3.0], [-3.0, -3.0], [6.0, 0.0]];
    let (c, s) = (f64::cos(heading), f64::sin(heading));
    for (i, p) in starts.iter().enumerate() {
        text.push_str(&format!(
            "[[vehicles]]\nid = {i}\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            p[0],
            p[1],
            p[0] + 100.0 * c,
            p[1] + 100.0 * s
        ));
    }
    text.push_str("[[intruders]]\nstart = [1.5, 1.5]\ngoal = [1.5, -40.0]\n");
    text
}

#[test]
fn vehicles_exactly_at_detection_range_and_on_cell_corners_fly_the_same() {
    for heading in [0.0, std::f64::consts::FRAC_PI_2, 0.3] {
        let s = Scenario::load(&on_the_edges(heading), &[]).unwrap().scenario;
        let core = same_both_ways(&s, &format!("edges heading {heading}"));
        // Pairs exactly at R_d are out of range: the cut is exercised, both ways.
        assert!(core.link().stats.out_of_range > 0 && core.link().stats.delivered > 0);
    }
}
