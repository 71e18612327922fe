//! `uavca-world bench-sim`: the in-process loop's vehicle-ticks per second at
//! equal density (`gen random -n N --size 8·√N`), per law, with the spatial
//! index and, up to a size, with the all-pairs oracle beside it, and on more
//! threads (`sim --threads`) beside one: all in one run.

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
    /// Rounds of measurements, every size in each; the fastest is kept (the machine's noise only slows).
    pub repeats: u32,
    /// Fly each size on this many threads too (`sim --threads`); 1: not.
    pub threads: usize,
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
    /// The threads and vehicle-ticks/s of the same flight on them, where flown.
    pub threads_rate: Option<(usize, f64)>,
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

/// Vehicle-ticks and seconds of flights of `scenario` back to back until they
/// add up to at least `at_least` vehicle-ticks (one flight at least), the
/// loop only (no scenario generation, no output): the loop as `sim` flies it,
/// each tick's records taken away as they close (the run folder streams
/// them), so the figure is not the cost of keeping every row of the flight
/// in memory.
///
/// Why back to back: a flight of 100 vehicles takes a hundredth of the time
/// of one of 10 000, and on a shared machine the fastest of a few short
/// flights is one that found the machine quiet, while a long one always
/// shares it with its neighbours. Sizes compared on equal work are compared
/// under the same weather.
fn measure(scenario: &Scenario, search: PairSearch, threads: usize, at_least: u64) -> Result<(u64, f64)> {
    let (mut vehicle_ticks, mut seconds) = (0, 0.0);
    while vehicle_ticks == 0 || vehicle_ticks < at_least {
        let mut rows = CountRows::default();
        let started = Instant::now();
        let flight = Flight::new(scenario).searching(search).threads(threads);
        let (_, flown) = flight.in_process_into(&mut rows).context("flying in process")?;
        seconds += started.elapsed().as_secs_f64();
        flown.context("flying in process")?;
        anyhow::ensure!(rows.0 > 0, "a flight of `{}` flew no vehicle-tick", scenario.name);
        vehicle_ticks += rows.0;
    }
    Ok((vehicle_ticks, seconds))
}

/// The seconds of one flight of [`measure`] with the spatial index: the loop
/// a run folder's writing is compared with.
pub fn loop_seconds(scenario: &Scenario) -> Result<f64> {
    Ok(measure(scenario, PairSearch::Grid, 1, 0)?.1)
}

/// The fastest of the measurements kept: (vehicle-ticks, seconds).
#[derive(Debug, Clone, Copy, Default)]
struct Fastest(Option<(u64, f64)>);

impl Fastest {
    fn keep(&mut self, (vt, s): (u64, f64)) {
        if self.0.is_none_or(|(best_vt, best_s)| s / (vt as f64) < best_s / (best_vt as f64)) {
            self.0 = Some((vt, s));
        }
    }

    fn rate(&self) -> Option<f64> {
        self.0.map(|(vt, s)| vt as f64 / s)
    }
}

/// Runs the measurements, one row per law and size (law by law). Each of
/// `repeats` rounds measures every size in turn, and each size keeps its
/// fastest round: a stretch of heavy load on the shared machine slows one
/// round of every size, not every round of one.
pub fn measure_sizes(spec: &SimSpeedSpec) -> Result<Vec<SpeedRow>> {
    let mut rows = Vec::new();
    // Every size flies at least the vehicle-ticks of one flight of the largest ([`measure`]).
    let equal_work = spec.sizes.iter().max().map_or(0, |&n| u64::from(n) * spec.ticks);
    for &policy in &spec.policies {
        let mut scenarios = Vec::with_capacity(spec.sizes.len());
        for &n in &spec.sizes {
            let mut scenario = crossings(n, spec.ticks, spec.seed)?;
            scenario.params.policy = policy;
            scenarios.push(scenario);
        }
        // Per size: the grid on one thread, the oracle, the grid on threads.
        let mut best = vec![[Fastest::default(); 3]; spec.sizes.len()];
        for _ in 0..spec.repeats.max(1) {
            for ((&n, scenario), best) in spec.sizes.iter().zip(&scenarios).zip(&mut best) {
                best[0].keep(measure(scenario, PairSearch::Grid, 1, equal_work)?);
                // The oracle is compared with the grid at its own size, one flight each:
                // equal work would cost it N times the grid's time.
                if n <= spec.all_pairs_up_to {
                    best[1].keep(measure(scenario, PairSearch::AllPairs, 1, 0)?);
                }
                if spec.threads > 1 {
                    best[2].keep(measure(scenario, PairSearch::Grid, spec.threads, equal_work)?);
                }
            }
        }
        for (&n, [grid, oracle, threaded]) in spec.sizes.iter().zip(best) {
            let (vehicle_ticks, seconds) = grid.0.context("every size is measured at least once")?;
            let threads_rate = threaded.rate().map(|rate| (spec.threads, rate));
            let row = SpeedRow { policy, n, vehicle_ticks, seconds, all_pairs_rate: oracle.rate(), threads_rate };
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
    // The threaded columns when some row was flown on threads (all on the same number).
    let threads = rows.iter().find_map(|r| r.threads_rate.map(|(t, _)| t));
    let mut table = Table::new(
        [
            "law".to_string(),
            "N".to_string(),
            "vehicle-ticks".into(),
            "loop [s]".into(),
            "vehicle-ticks/s".into(),
            "µs per vehicle-tick".into(),
            format!("cost vs N = {anchor_n}"),
            "all pairs, vehicle-ticks/s".into(),
            "speed-up".into(),
        ]
        .into_iter()
        .chain(
            threads
                .map(|t| [format!("on {t} threads, vehicle-ticks/s"), "threads speed-up".into()])
                .into_iter()
                .flatten(),
        ),
    )
    .right_aligned();
    for r in rows {
        let base = anchor(rows, r.policy).map_or(1.0, |a| 1e6 / a.rate());
        let cost = 1e6 / r.rate();
        let (oracle, speed_up) = match r.all_pairs_rate {
            Some(o) => (format!("{o:.0}"), format!("{:.1}×", r.rate() / o)),
            None => ("—".into(), "—".into()),
        };
        let threaded = threads.map(|_| match r.threads_rate {
            Some((_, rate)) => [format!("{rate:.0}"), format!("{:.2}×", rate / r.rate())],
            None => ["—".into(), "—".into()],
        });
        table.row(
            [
                format!("`{}`", r.policy),
                r.n.to_string(),
                r.vehicle_ticks.to_string(),
                format!("{:.3}", r.seconds),
                format!("{:.0}", r.rate()),
                format!("{cost:.3}"),
                format!("{:.2}×", cost / base),
                oracle,
                speed_up,
            ]
            .into_iter()
            .chain(threaded.into_iter().flatten()),
        );
    }
    Ok(table.render())
}

/// `bench-sim`: measures and renders.
pub fn sim_speed(spec: &SimSpeedSpec) -> Result<String> {
    render(&measure_sizes(spec)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_fleet_flies_back_to_back_up_to_the_work_asked() {
        let scenario = crossings(10, 20, 1).unwrap();
        let (one, _) = measure(&scenario, PairSearch::Grid, 1, 0).unwrap();
        assert!(one > 0 && one <= 200, "one flight of 10 vehicles and 20 ticks: {one}");
        let (vt, seconds) = measure(&scenario, PairSearch::Grid, 1, 5 * one + 1).unwrap();
        assert_eq!(vt, 6 * one, "whole flights, until the work asked is reached");
        assert!(seconds > 0.0);
    }

    #[test]
    fn the_fastest_is_the_least_time_per_vehicle_tick() {
        let mut best = Fastest::default();
        assert_eq!(best.rate(), None);
        best.keep((100, 2.0));
        best.keep((1000, 10.0));
        best.keep((10, 1.0));
        assert_eq!(best.0, Some((1000, 10.0)));
        assert_eq!(best.rate(), Some(100.0));
    }
}
