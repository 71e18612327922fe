//! `uavca-world bench-sim`: the in-process loop's vehicle-ticks per second at
//! equal density (`gen random -n N --size 8·√N`), per law, with the spatial
//! index and, up to a size, with the all-pairs oracle beside it: all in one run.

use crate::lab::markdown::Table;
use anyhow::{Context, Result};
use std::time::Instant;
use uavca_common::engine::flight::Flight;
use uavca_common::engine::tick_loop::{FleetAbort, TickSink};
use uavca_common::engine::world_core::WorldCore;
use uavca_common::model::params::PolicyName;
use uavca_common::model::scenario::{random_crossings, RandomSpec};
use uavca_common::model::spatial::PairSearch;
use uavca_common::Scenario;

/// What to measure.
pub struct SimSpeedSpec {
    /// The laws flown, each at every size.
    pub policies: Vec<PolicyName>,
    pub sizes: Vec<u32>,
    pub ticks: u64,
    pub seed: u64,
    /// Fly the all-pairs oracle too, for N up to this.
    pub all_pairs_up_to: u32,
    /// Flights per size and search; the fastest is kept (the machine's noise only slows).
    pub repeats: u32,
}

/// One fleet size's figures.
#[derive(Debug, Clone, Copy)]
pub struct SpeedRow {
    pub policy: PolicyName,
    pub n: u32,
    pub vehicle_ticks: u64,
    pub seconds: f64,
    /// The all-pairs oracle's vehicle-ticks/s on the same flight, where flown.
    pub all_pairs_rate: Option<f64>,
}

impl SpeedRow {
    pub fn rate(&self) -> f64 {
        self.vehicle_ticks as f64 / self.seconds
    }
}

/// The seeded random crossings of `n` vehicles at the bench's density, `ticks` long.
pub fn crossings(n: u32, ticks: u64, seed: u64) -> Result<Scenario> {
    let dt = 0.01;
    let random = RandomSpec {
        n,
        size: 8.0 * f64::from(n).sqrt(),
        dt,
        duration: Some(ticks as f64 * dt),
        seed,
        params: Default::default(),
    };
    random_crossings(&random).with_context(|| format!("generating {n} random crossings"))
}

/// Takes each tick's records from the world, as a run folder does, and
/// counts the trajectory rows (vehicle-ticks) instead of writing them.
#[derive(Default)]
struct CountRows(u64);

impl TickSink for CountRows {
    fn tick_closed(&mut self, core: &mut WorldCore) -> Result<(), FleetAbort> {
        self.0 += core.take_records().rows.len() as u64;
        Ok(())
    }
}

/// Vehicle-ticks and seconds of one flight, the loop only (no scenario
/// generation, no output): the loop as `sim` flies it, each tick's records
/// taken away as they close (the run folder streams them), so the figure is
/// not the cost of keeping every row of the flight in memory.
fn measure(scenario: &Scenario, search: PairSearch) -> Result<(u64, f64)> {
    let mut rows = CountRows::default();
    let started = Instant::now();
    let (_, flown) = Flight::new(scenario).searching(search).in_process_into(&mut rows).context("flying in process")?;
    let seconds = started.elapsed().as_secs_f64();
    flown.context("flying in process")?;
    Ok((rows.0, seconds))
}

/// The seconds of one flight of [`measure`] with the spatial index: the loop
/// a run folder's writing is compared with.
pub fn loop_seconds(scenario: &Scenario) -> Result<f64> {
    Ok(measure(scenario, PairSearch::Grid)?.1)
}

/// The fastest of `repeats` (at least one) flights of [`measure`].
fn fastest(scenario: &Scenario, search: PairSearch, repeats: u32) -> Result<(u64, f64)> {
    let mut best = measure(scenario, search)?;
    for _ in 1..repeats {
        let (vt, s) = measure(scenario, search)?;
        if s < best.1 {
            best = (vt, s);
        }
    }
    Ok(best)
}

/// Runs the measurements, one row per law and size (law by law).
pub fn measure_sizes(spec: &SimSpeedSpec) -> Result<Vec<SpeedRow>> {
    let mut rows = Vec::new();
    for &policy in &spec.policies {
        for &n in &spec.sizes {
            let mut scenario = crossings(n, spec.ticks, spec.seed)?;
            scenario.params.policy = policy;
            let (vehicle_ticks, seconds) = fastest(&scenario, PairSearch::Grid, spec.repeats)?;
            let all_pairs_rate = if n <= spec.all_pairs_up_to {
                let (vt, s) = fastest(&scenario, PairSearch::AllPairs, spec.repeats)?;
                Some(vt as f64 / s)
            } else {
                None
            };
            let row = SpeedRow { policy, n, vehicle_ticks, seconds, all_pairs_rate };
            eprintln!("{policy}, N = {n}: {:.0} vehicle-ticks/s", row.rate());
            rows.push(row);
        }
    }
    Ok(rows)
}

/// The row a law's costs are compared with: its N = 100 (the anchor), else its first.
pub fn anchor(rows: &[SpeedRow], policy: PolicyName) -> Option<&SpeedRow> {
    let own = || rows.iter().filter(move |r| r.policy == policy);
    own().find(|r| r.n == 100).or(own().next())
}

/// The rows as a Markdown table; each law's costs relative to its [`anchor`].
pub fn render(rows: &[SpeedRow]) -> Result<String> {
    let anchor_n = rows.first().and_then(|r| anchor(rows, r.policy)).map_or(0, |r| r.n);
    let mut table = Table::new([
        "law".to_string(),
        "N".to_string(),
        "vehicle-ticks".into(),
        "loop [s]".into(),
        "vehicle-ticks/s".into(),
        "µs per vehicle-tick".into(),
        format!("cost vs N = {anchor_n}"),
        "all pairs, vehicle-ticks/s".into(),
        "speed-up".into(),
    ])
    .right_aligned();
    for r in rows {
        let base = anchor(rows, r.policy).map_or(1.0, |a| 1e6 / a.rate());
        let cost = 1e6 / r.rate();
        let (oracle, speed_up) = match r.all_pairs_rate {
            Some(o) => (format!("{o:.0}"), format!("{:.1}×", r.rate() / o)),
            None => ("—".into(), "—".into()),
        };
        table.row([
            format!("`{}`", r.policy),
            r.n.to_string(),
            r.vehicle_ticks.to_string(),
            format!("{:.3}", r.seconds),
            format!("{:.0}", r.rate()),
            format!("{cost:.3}"),
            format!("{:.2}×", cost / base),
            oracle,
            speed_up,
        ]);
    }
    Ok(table.render())
}

/// `bench-sim`: measures and renders.
pub fn sim_speed(spec: &SimSpeedSpec) -> Result<String> {
    render(&measure_sizes(spec)?)
}
