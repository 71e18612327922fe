//! The run folder (docs/MODEL.md §10): scenario, trajectory, events, metrics, summary and plots.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use uavca_common::record::{events_csv, metrics_csv, trajectory_csv};
use uavca_common::summary::Summary;
use uavca_common::world_core::WorldCore;

/// A new folder under `runs/` named after the scenario, or `out` as given.
pub fn run_dir(out: Option<&Path>, scenario: &str, engine: &str) -> Result<PathBuf> {
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => {
            let secs =
                std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
            let base = PathBuf::from("runs").join(format!("{scenario}-{engine}-{secs}"));
            let mut dir = base.clone();
            let mut n = 2;
            while dir.exists() {
                dir = PathBuf::from(format!("{}-{n}", base.display()));
                n += 1;
            }
            dir
        }
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("creating run folder {}", dir.display()))?;
    Ok(dir)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
}

/// Everything a finished run leaves behind.
pub struct RunOutput {
    pub dir: PathBuf,
    pub summary: Summary,
}

/// Writes `scenario.toml` and `summary.json`.
pub fn write_summary(dir: &Path, core: &WorldCore, summary: &Summary) -> Result<()> {
    write(dir, "scenario.toml", &core.scenario().to_toml())?;
    let json = serde_json::to_string_pretty(summary).context("encoding summary.json")?;
    write(dir, "summary.json", &(json + "\n"))
}

/// Writes the run folder from a finished world; the MCAP log goes to `mcap`
/// if given, else to `run.mcap` in the folder.
pub fn write_run(
    dir: &Path,
    core: &WorldCore,
    engine: &str,
    wall_seconds: f64,
    mcap: Option<&Path>,
) -> Result<RunOutput> {
    let summary = Summary::new(core, engine, wall_seconds);
    write_summary(dir, core, &summary)?;
    write(dir, "trajectory.csv", &trajectory_csv(core.rows()))?;
    write(dir, "events.csv", &events_csv(core.events()))?;
    write(dir, "metrics.csv", &metrics_csv(core.samples()))?;
    let mcap_path = mcap.map(Path::to_path_buf).unwrap_or_else(|| dir.join("run.mcap"));
    let scenario = core.scenario();
    crate::mcap_log::write_mcap(&mcap_path, &scenario.name, core.rows(), core.events())?;
    uavca_plots::plot_run(dir, scenario, core.rows(), core.samples(), scenario.params.policy.as_str())
        .context("plotting the run")?;
    Ok(RunOutput { dir: dir.to_path_buf(), summary })
}
