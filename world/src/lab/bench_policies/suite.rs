//! `uavca-world bench-policies`: one fixed, seeded suite, the same for every
//! policy, at several link delays with and without compensation. Every case
//! is labelled from the physical limit (docs/MODEL.md §14); every table gives
//! the raw losses of separation and those the law answers for. Writes a CSV
//! of every run, a markdown table per policy and case group, and a plot per metric.

use crate::lab::bench_policies::aggregate::{aggregate, critical_delays};
use crate::lab::bench_policies::cases::{suite, DELAYS, QUICK_DELAYS};
use crate::lab::bench_policies::figures::{plot_critical, plot_metrics};
use crate::lab::bench_policies::runs::{fly_grid, grid, labels, BenchRun};
use crate::lab::bench_policies::tables::{bench_md, runs_csv};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use uavca_common::model::params::Params;
use uavca_common::score::classify::Recoverable;

/// What `bench-policies` produced.
pub struct BenchOutput {
    pub csv: PathBuf,
    pub table: String,
    pub runs: Vec<BenchRun>,
    /// Every case with its label from the physical limit, in suite order.
    pub labels: Vec<(String, &'static str, Recoverable)>,
    /// The delays flown [s].
    pub delays: Vec<f64>,
    /// The head-on delay budget of a detection at `R_d` [s] (feasibility).
    pub budget: f64,
}

/// Runs the suite for every policy and writes the outputs into `out`.
pub fn bench(repo: &Path, out: &Path, quick: bool, jobs: usize) -> Result<BenchOutput> {
    let cases = suite(repo, quick)?;
    let labels = labels(&cases, jobs)?;
    let delays = if quick { QUICK_DELAYS } else { DELAYS };
    let grid = grid(&cases, &labels, delays);
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let runs = fly_grid(&grid, jobs);
    let csv_path = out.join("bench.csv");
    std::fs::write(&csv_path, runs_csv(&runs)).with_context(|| format!("writing {}", csv_path.display()))?;
    let p = Params::default();
    let budget = uavca_common::model::feasibility::max_recoverable_delay(p.speed, p.omega_max, p.r_safe, p.r_detect);
    let labelled: Vec<(String, &'static str, Recoverable)> =
        cases.iter().zip(&labels).map(|(c, l)| (c.name.clone(), c.group, *l)).collect();
    let (by_group, by_delay) = aggregate(&runs);
    let critical = critical_delays(&runs, delays);
    let table = bench_md(&labelled, &by_group, &by_delay, &critical, delays, budget);
    let md_path = out.join("bench.md");
    std::fs::write(&md_path, &table).with_context(|| format!("writing {}", md_path.display()))?;
    plot_metrics(out, &by_delay)?;
    plot_critical(out, &critical, delays, budget)?;
    Ok(BenchOutput { csv: csv_path, table, runs, labels: labelled, delays: delays.to_vec(), budget })
}
