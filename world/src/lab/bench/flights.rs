//! The bench's flights: agents on a circle, and a `run` of one agent process per vehicle.

use crate::run_folder::mcap::McapSpec;
use crate::run_folder::output::RunOutput;
use crate::runtime::distributed::{fly_distributed, RunSetup};
use crate::runtime::net_world::Attach;
use crate::runtime::security::Security;
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Duration;
use uavca_common::model::scenario::{circle, CircleSpec, Override};
use uavca_common::Scenario;

/// N vehicles on a circle wide enough that none arrives within `ticks` of
/// `dt` (at 5 m/s), each to its antipode: they meet in the middle.
pub(crate) fn circle_of(n: u32, ticks: u64, dt: f64, sets: &[String]) -> Result<Scenario> {
    let radius = (0.5 * f64::from(n)).max(0.5 * 5.0 * ticks as f64 * dt + 1.0);
    let spec = CircleSpec {
        n,
        radius,
        dt,
        duration: Some(ticks as f64 * dt),
        seed: 1,
        jitter: 0.0,
        params: Default::default(),
    };
    let base = circle(&spec).with_context(|| format!("generating a circle of {n}"))?;
    base.with(&Override::all(sets)?).with_context(|| format!("overriding {sets:?}"))
}

/// Flies `scenario` with one agent process per vehicle at `endpoint`, its log as `mcap` says.
pub(crate) fn fly_agents(
    scenario: &Scenario,
    agent_bin: &Path,
    dir: &Path,
    tag: &str,
    endpoint: &str,
    mcap: McapSpec,
) -> Result<RunOutput> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let setup = RunSetup {
        run: format!("bench{}{tag}", std::process::id()),
        attach: Attach::Listen(endpoint.to_string()),
        spawn: Some(agent_bin),
        join_timeout: Duration::from_secs(120),
        tick_timeout: Duration::from_secs(2),
        mcap,
        ros2: None,
        // As `run` flies its own agents (its lease): what a user's run does.
        security: Security::default().for_own_agents(true),
    };
    fly_distributed(scenario, dir, setup)
}
