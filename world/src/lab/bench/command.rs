//! The `bench` command's forms: the whole bench, `--lockstep`, `--writing`, `--fleets`.

use crate::lab::bench::fleet::{fleet_part, fleets};
use crate::lab::bench::goals::{self, Goal};
use crate::lab::bench::measure::{lockstep, machine, measure, write_time};
use crate::lab::bench::render::{lockstep_table, render, write_section, write_table};
use crate::lab::bench::rows::Plan;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use tempfile::TempDir;

/// What every partial bench starts with: `flag`'s sizes checked (at least
/// one agent each), a scratch folder, and the machine's line printed.
fn partial(flag: &str, sizes: &[u32]) -> Result<TempDir> {
    if let Some(bad) = sizes.iter().find(|&&n| n == 0) {
        anyhow::bail!("{flag}: {bad} agents; expected at least 1 per size");
    }
    let scratch = tempfile::Builder::new().prefix("uavca-bench-").tempdir().context("making a scratch folder")?;
    println!("Machine: {}\n", machine());
    Ok(scratch)
}

/// A partial bench's goals at the sizes it flew, each under the table.
fn print_goals(goals: impl IntoIterator<Item = Goal>) {
    for goal in goals {
        println!("\n{}", goal.sentence());
    }
}

/// `bench --lockstep N,...`: the lockstep table alone, at these sizes.
pub fn bench_lockstep(sizes: Vec<u32>, agent_bin: &Path) -> Result<()> {
    let scratch = partial("--lockstep", &sizes)?;
    let plan = Plan { lockstep_sizes: sizes, ..Plan::new(false) };
    let rows = lockstep(&plan, agent_bin, scratch.path())?;
    print!("{}", lockstep_table(&rows)?);
    print_goals([goals::tight_floor(&rows), goals::socket(&rows)].into_iter().flatten());
    if let Some(floor) = goals::socket_floor(&rows) {
        println!("{floor}");
    }
    Ok(())
}

/// `bench --fleets N,...`: the fleets' table alone, at these sizes.
pub fn bench_fleets(sizes: Vec<u32>, agent_bin: &Path) -> Result<()> {
    let scratch = partial("--fleets", &sizes)?;
    let plan = Plan { fleet_sizes: sizes, ..Plan::new(false) };
    let mut md = String::new();
    let rows = fleets(&plan, agent_bin, scratch.path())?;
    fleet_part(&mut md, &rows)?;
    print!("{md}");
    print_goals(goals::fleets(&rows));
    Ok(())
}

/// `bench --writing`: the run folder's table alone.
pub fn bench_writing() -> Result<()> {
    let scratch = partial("--writing", &[])?;
    let row = write_time(&Plan::new(false), scratch.path())?;
    print!("{}", write_table(&row)?);
    print_goals(goals::write(&row));
    Ok(())
}

/// `bench [--quick] [--out FILE]`: measures, prints or writes the section into
/// FILE (between its markers, or appended), then fails if a check failed.
pub fn bench(quick: bool, agent_bin: &Path, out: Option<&PathBuf>) -> Result<()> {
    let results = measure(&Plan::new(quick), agent_bin)?;
    let (section, failed) = render(&results)?;
    match out {
        Some(path) => {
            write_section(path, &section)?;
            println!("wrote the bench section of {}", path.display());
        }
        None => print!("{section}"),
    }
    if failed.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("bench: {} check(s) failed: {}", failed.len(), failed.join("; "))
    }
}
