//! `uavca-world summarize DIR`: the summary of a run folder whose world died
//! before writing one, rebuilt from `scenario.toml`, `trajectory.csv` and
//! `events.csv` (the ticks that reached the disk).

use crate::run_folder::output::write_summary;
use anyhow::{bail, Context, Result};
use std::path::Path;
use uavca_common::record::rows::{read_event_kinds, read_trajectory_csv};
use uavca_common::score::rescore::rescore;
use uavca_common::score::summary::Engine;
use uavca_common::score::summary::{Books, LinkSummary, Summary};
use uavca_common::Scenario;

fn read(dir: &Path, name: &str) -> Result<String> {
    let path = dir.join(name);
    std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))
}

/// Rebuilds and writes `DIR/summary.json`; refuses a folder that already has one.
pub fn summarize(dir: &Path) -> Result<Summary> {
    let existing = dir.join("summary.json");
    if existing.exists() {
        bail!("{}: the run already has its summary; summarize rebuilds only a missing one", existing.display());
    }
    let scenario = Scenario::load(&read(dir, "scenario.toml")?, &[])
        .with_context(|| format!("{} is not a valid scenario", dir.join("scenario.toml").display()))?
        .scenario;
    let rows = read_trajectory_csv(&read(dir, "trajectory.csv")?)
        .with_context(|| format!("reading {}", dir.join("trajectory.csv").display()))?;
    let events = read_event_kinds(&read(dir, "events.csv")?)
        .with_context(|| format!("reading {}", dir.join("events.csv").display()))?;
    let r = rescore(&scenario, &rows, &events)
        .with_context(|| format!("scoring {} against its scenario.toml", dir.join("trajectory.csv").display()))?;
    let books = Books {
        scenario: &scenario,
        metrics: &r.metrics,
        ticks: r.ticks,
        link: LinkSummary::default(),
        commands: r.commands,
        drops: Default::default(),
    };
    let summary = Summary::from_books(books, Engine::Rebuilt, f64::NAN);
    let ended = summary.all_arrived || r.ticks >= scenario.ticks();
    let summary = if ended {
        summary
    } else {
        summary.stopped(format!(
            "rebuilt from the rows on disk: the world stopped after tick {} of {} without writing a summary; link and drop counts were not on disk",
            r.ticks.saturating_sub(1),
            scenario.ticks()
        ))
    };
    write_summary(dir, &summary)?;
    Ok(summary)
}
