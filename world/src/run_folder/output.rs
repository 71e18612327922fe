//! The run folder (docs/MODEL.md §10), written as the run flies: the records
//! of every tick are appended to `trajectory.csv`, `events.csv`,
//! `metrics.csv` and `run.mcap` and reach the disk at least every
//! [`FLUSH_EVERY`]; `summary.json` is written last, through a temporary file
//! and a rename. An interrupted or failed run still gets its summary
//! (`"completed": false`); a killed one keeps every flushed tick, and
//! `uavca-world summarize DIR` rebuilds its summary from them.

use crate::run_folder::mcap::McapSpec;
use crate::run_folder::writer::FolderWriter;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use uavca_common::engine::tick_loop::{FleetAbort, TickSink};
use uavca_common::engine::world_core::{Records, WorldCore};
use uavca_common::score::summary::Engine;
use uavca_common::score::summary::Summary;
use uavca_common::Scenario;

pub use crate::run_folder::writer::FLUSH_EVERY;

/// A new folder under `runs/` named after the scenario, or `out` as given.
/// An existing `out` that is not empty is refused, unless `force` is set and
/// it holds an old run's files and nothing else: then those are removed.
///
/// Every output path is checked before the folder is made: an `--mcap FILE`
/// elsewhere must have an existing folder and, unless `force`, not exist yet.
pub fn run_dir(
    out: Option<&Path>,
    scenario: &str,
    engine: Engine,
    force: bool,
    mcap: Option<&Path>,
) -> Result<PathBuf> {
    if let Some(path) = mcap {
        check_mcap(path, force)?;
    }
    let dir = match out {
        Some(d) => {
            check_out(d, force)?;
            d.to_path_buf()
        }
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

/// Refuses an `--mcap` path that cannot be written, or would replace a file unasked.
fn check_mcap(path: &Path, force: bool) -> Result<()> {
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() {
        bail!("--mcap {}: the folder {} does not exist", path.display(), parent.display());
    }
    match std::fs::symlink_metadata(path) {
        Err(_) => Ok(()),
        Ok(m) if !m.is_file() => bail!("--mcap {}: exists and is not a regular file; give a new file", path.display()),
        Ok(_) if !force => {
            bail!("--mcap {}: the file exists; give a new file, or --force to replace it", path.display())
        }
        Ok(_) => Ok(()),
    }
}

/// Every file a run writes into its folder (and the temporary names of the
/// two written by rename): all that `--force` may remove.
pub const RUN_FILES: &[&str] = &[
    "scenario.toml",
    ".scenario.toml.tmp",
    "trajectory.csv",
    "events.csv",
    "metrics.csv",
    "summary.json",
    ".summary.json.tmp",
    "run.mcap",
    "trajectories.png",
    "trajectories.svg",
    "distance.png",
    "distance.svg",
    "safety.png",
    "safety.svg",
];

/// Refuses to mix a new run into a folder that holds something else. With
/// `force`, an old run folder's own files are removed, and nothing else is:
/// a folder holding anything a run does not write is refused, as is the
/// working folder or any folder above it.
fn check_out(dir: &Path, force: bool) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    let mut names: Vec<std::fs::DirEntry> =
        entries.collect::<std::io::Result<_>>().with_context(|| format!("reading --out {}", dir.display()))?;
    if names.is_empty() {
        return Ok(());
    }
    if !force {
        bail!(
            "--out {}: the folder exists and is not empty; give a new folder, or --force to replace the run folder there",
            dir.display()
        );
    }
    refuse_working_folder(dir)?;
    names.sort_by_key(|e| e.file_name());
    if let Some(stranger) = names.iter().find(|e| !is_run_file(e)) {
        bail!(
            "--out {} --force: the folder holds {:?}, which no run writes; nothing was removed",
            dir.display(),
            stranger.file_name()
        );
    }
    if !dir.join("scenario.toml").is_file() {
        bail!(
            "--out {} --force: the folder holds no scenario.toml, so it is not a run folder; it is left alone",
            dir.display()
        );
    }
    for e in &names {
        std::fs::remove_file(e.path()).with_context(|| format!("removing the old run's {}", e.path().display()))?;
    }
    Ok(())
}

/// A regular file (not a link, not a folder) of a name in [`RUN_FILES`].
fn is_run_file(e: &std::fs::DirEntry) -> bool {
    let regular = e.file_type().is_ok_and(|t| t.is_file());
    regular && e.file_name().to_str().is_some_and(|n| RUN_FILES.contains(&n))
}

/// `--force` never clears the working folder or a folder above it.
fn refuse_working_folder(dir: &Path) -> Result<()> {
    let here = std::env::current_dir().context("reading the working folder")?;
    let target = dir.canonicalize().with_context(|| format!("resolving --out {}", dir.display()))?;
    let here = here.canonicalize().unwrap_or(here);
    if here.starts_with(&target) {
        bail!(
            "--out {} --force: that is the working folder or a folder above it; give the run its own folder",
            dir.display()
        );
    }
    Ok(())
}

/// Writes `text` to `dir/name` through a temporary file and a rename, so the
/// file is either the old one or the whole new one.
pub fn write_atomic(dir: &Path, name: &str, text: &str) -> Result<()> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Writes `summary.json` atomically.
pub fn write_summary(dir: &Path, summary: &Summary) -> Result<()> {
    let json = serde_json::to_string_pretty(summary).context("encoding summary.json")?;
    write_atomic(dir, "summary.json", &(json + "\n"))
}

/// Everything a finished (or stopped) run leaves behind.
pub struct RunOutput {
    pub dir: PathBuf,
    pub summary: Summary,
    /// Seconds from the world's start until every agent had joined
    /// (distributed runs; `None` for `sim`).
    pub joined_seconds: Option<f64>,
}

/// The run folder of one run, open while it flies.
pub struct RunFolder {
    dir: PathBuf,
    scenario: Scenario,
    writer: FolderWriter,
}

impl RunFolder {
    /// Opens the folder's files and writes `scenario.toml`, the run as it will fly;
    /// the MCAP log goes to `mcap.path` if given, else to `run.mcap` in the folder.
    pub fn create(dir: &Path, scenario: &Scenario, mcap: &McapSpec) -> Result<Self> {
        write_atomic(dir, "scenario.toml", &scenario.to_toml())?;
        let mcap_path = mcap.path.clone().unwrap_or_else(|| dir.join("run.mcap"));
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            scenario: scenario.clone(),
            writer: FolderWriter::start(dir, scenario, &mcap_path, mcap)?,
        })
    }

    /// Writes the rest, the plots and `summary.json` for a run that flew to its end.
    pub fn finish(self, core: &mut WorldCore, engine: Engine, wall_seconds: f64) -> Result<RunOutput> {
        self.close(core, Summary::new(core, engine, wall_seconds))
    }

    /// Like [`RunFolder::finish`] for a run that stopped early: the summary
    /// says `"completed": false` and why.
    pub fn stop(self, core: &mut WorldCore, engine: Engine, wall_seconds: f64, why: &str) -> Result<RunOutput> {
        core.finish();
        self.close(core, Summary::new(core, engine, wall_seconds).stopped(why))
    }

    /// After a flight that `abort`ed: keeps what was flown, with a summary
    /// that says why, unless the records themselves could not be written
    /// (then nothing more can be; the caller reports the first error).
    pub fn abandon(self, core: &mut WorldCore, engine: Engine, wall_seconds: f64, abort: &FleetAbort) {
        if matches!(abort, FleetAbort::Record(_)) {
            return;
        }
        if let Err(also) = self.stop(core, engine, wall_seconds, &abort.to_string()) {
            tracing::warn!("the stopped run's folder is incomplete: {also:#}");
        }
    }

    fn close(mut self, core: &mut WorldCore, summary: Summary) -> Result<RunOutput> {
        self.writer.send(core.take_records())?;
        let (trace, live_view) = self.writer.finish()?;
        let summary = summary.with_live_view(live_view);
        let stride = trace.stride();
        let (rows, samples) = trace.finish();
        let policy = self.scenario.params.policy.as_str();
        uavca_plots::plot_run(&self.dir, &self.scenario, &rows, &samples, stride, policy)
            .context("plotting the run")?;
        write_summary(&self.dir, &summary)?;
        Ok(RunOutput { dir: self.dir, summary, joined_seconds: None })
    }
}

impl RunFolder {
    /// Hands one tick's records to the writer thread.
    pub fn write(&mut self, records: Records) -> Result<(), FleetAbort> {
        self.writer
            .send(records)
            .map_err(|e| FleetAbort::Record(Box::<dyn std::error::Error + Send + Sync>::from(e).into()))
    }
}

impl TickSink for RunFolder {
    fn tick_closed(&mut self, core: &mut WorldCore) -> Result<(), FleetAbort> {
        self.write(core.take_records())
    }
}
