//! `uavca-world sim`: the in-process reference simulator — the same tick loop
//! as `run`, with in-process agents on a virtual clock (lockstep or realtime).

use crate::run_folder::mcap::McapSpec;
use crate::run_folder::output::{write_summary, RunFolder, RunOutput};
use anyhow::{Context, Result};
use std::path::Path;
use uavca_common::engine::flight::Flight;
use uavca_common::engine::tick_loop::KeepInWorld;
use uavca_common::score::summary::Engine;
use uavca_common::Scenario;

/// Flies a scenario in process, its agents deciding on `threads` threads, and
/// writes its run folder into `dir` as it flies.
pub fn simulate(scenario: &Scenario, dir: &Path, mcap: &McapSpec, threads: usize) -> Result<RunOutput> {
    let started = std::time::Instant::now();
    let mut folder = RunFolder::create(dir, scenario, mcap)?;
    let (mut core, flown) =
        Flight::new(scenario).threads(threads).in_process_into(&mut folder).context("flying in process")?;
    let wall = started.elapsed().as_secs_f64();
    match flown {
        Ok(()) => folder.finish(&mut core, Engine::Sim, wall),
        Err(e) => {
            folder.abandon(&mut core, Engine::Sim, wall, &e);
            Err(e).context("flying in process")
        }
    }
}

/// Flies a scenario in process and writes only `scenario.toml` and
/// `summary.json` (for sweeps: no trajectory, plots or log). Returns the summary.
pub fn simulate_quiet(scenario: &Scenario, dir: &Path) -> Result<uavca_common::score::summary::Summary> {
    let started = std::time::Instant::now();
    let (core, flown) = Flight::new(scenario).in_process_into(&mut KeepInWorld).context("flying in process")?;
    flown.context("flying in process")?;
    let summary = uavca_common::score::summary::Summary::new(&core, Engine::Sim, started.elapsed().as_secs_f64());
    crate::run_folder::output::write_atomic(dir, "scenario.toml", &scenario.to_toml())?;
    write_summary(dir, &summary)?;
    Ok(summary)
}
