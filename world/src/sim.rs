//! `uavca-world sim`: the in-process reference simulator — the same tick loop
//! as `run`, with in-process agents on a virtual clock (lockstep or realtime).

use crate::output::{write_run, RunOutput};
use anyhow::{Context, Result};
use std::path::Path;
use uavca_common::virtual_fleet::fly_in_process;
use uavca_common::Scenario;

/// Flies a scenario in process and writes its run folder into `dir`.
pub fn simulate(scenario: &Scenario, dir: &Path, mcap: Option<&Path>) -> Result<RunOutput> {
    let started = std::time::Instant::now();
    let core = fly_in_process(scenario).context("flying in process")?;
    write_run(dir, &core, "sim", started.elapsed().as_secs_f64(), mcap)
}

/// Flies a scenario in process and writes only `scenario.toml` and
/// `summary.json` (for sweeps: no trajectory, plots or log). Returns the summary.
pub fn simulate_quiet(scenario: &Scenario, dir: &Path) -> Result<uavca_common::summary::Summary> {
    let started = std::time::Instant::now();
    let core = fly_in_process(scenario).context("flying in process")?;
    let summary = uavca_common::summary::Summary::new(&core, "sim", started.elapsed().as_secs_f64());
    crate::output::write_summary(dir, &core, &summary)?;
    Ok(summary)
}
