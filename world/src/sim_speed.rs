//! `uavca-world bench-sim`: the in-process loop's vehicle-ticks per second at
//! equal density (`gen random -n N --size 8·√N`), with the spatial index and,
//! up to a size, with the all-pairs oracle beside it: both in one run.

use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::time::Instant;
use uavca_common::scenario::{random_crossings, RandomSpec};
use uavca_common::spatial::PairSearch;
use uavca_common::virtual_fleet::fly_in_process_searching;

/// What to measure.
pub struct SimSpeedSpec {
    pub sizes: Vec<u32>,
    pub ticks: u64,
    pub seed: u64,
    /// Fly the all-pairs oracle too, for N up to this.
    pub all_pairs_up_to: u32,
}

/// Vehicle-ticks per second of one flight, the loop only (no scenario generation, no output).
fn measure(n: u32, spec: &SimSpeedSpec, search: PairSearch) -> Result<(u64, f64)> {
    let dt = 0.01;
    let random = RandomSpec {
        n,
        size: 8.0 * f64::from(n).sqrt(),
        dt,
        duration: Some(spec.ticks as f64 * dt),
        seed: spec.seed,
        params: Default::default(),
    };
    let scenario = random_crossings(&random).with_context(|| format!("generating {n} random crossings"))?;
    let started = Instant::now();
    let core = fly_in_process_searching(&scenario, search).context("flying in process")?;
    let seconds = started.elapsed().as_secs_f64();
    Ok((core.rows().len() as u64, seconds))
}

/// Runs the measurements; returns a Markdown table.
pub fn sim_speed(spec: &SimSpeedSpec) -> Result<String> {
    let mut md = String::from(
        "| N | vehicle-ticks | loop [s] | vehicle-ticks/s | µs per vehicle-tick | cost vs first N | all pairs, vehicle-ticks/s | speed-up |\n| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mut first: Option<f64> = None;
    for &n in &spec.sizes {
        let (vt, s) = measure(n, spec, PairSearch::Grid)?;
        let rate = vt as f64 / s;
        let cost = 1e6 / rate;
        let base = *first.get_or_insert(cost);
        let oracle = if n <= spec.all_pairs_up_to {
            let (ovt, os) = measure(n, spec, PairSearch::AllPairs)?;
            let orate = ovt as f64 / os;
            format!("{orate:.0} | {:.1}×", rate / orate)
        } else {
            "— | —".into()
        };
        writeln!(md, "| {n} | {vt} | {s:.3} | {rate:.0} | {cost:.3} | {:.2}× | {oracle} |", cost / base)?;
        eprintln!("N = {n}: {rate:.0} vehicle-ticks/s");
    }
    Ok(md)
}
