//! `uavca-world bench-policies`: one fixed, seeded set of cases, the same for
//! every policy, at several link delays with and without compensation. Every
//! pair is labelled from the physical limit when a law can first act on it
//! (docs/MODEL.md §14); every table gives the raw losses of separation, those
//! the law answers for, and the rest by reason. Writes a CSV of every run, a
//! markdown table per policy and case group, and a plot per metric.

use crate::lab::bench_policies::aggregate::{aggregate, critical_delays};
use crate::lab::bench_policies::cases::{cases, families, Set, DELAYS, QUICK_DELAYS};
use crate::lab::bench_policies::figures::{plot_critical, plot_metrics};
use crate::lab::bench_policies::runs::{fly_grid, grid, nominal, BenchRun, CasePairs};
use crate::lab::bench_policies::tables::{bench_md, runs_csv};
use crate::lab::sweep::manifest::Shard;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use uavca_common::model::params::Params;
use uavca_common::model::scenario::Override;

/// What `bench-policies` produced.
pub struct BenchOutput {
    pub set: Set,
    pub csv: PathBuf,
    pub table: String,
    pub runs: Vec<BenchRun>,
    /// Every case with the pairs it met and those excused per delay, in set order.
    pub pairs: Vec<CasePairs>,
    /// The delays flown [s].
    pub delays: Vec<f64>,
    /// The head-on delay budget of a detection at `R_d` [s] (feasibility).
    pub budget: f64,
}

/// What to fly: which set, the quick subset or all of it, one shard or every
/// case, and scenario overrides applied to every case.
#[derive(Debug, Clone)]
pub struct Selection {
    pub set: Set,
    pub quick: bool,
    pub shard: Option<Shard>,
    pub overrides: Vec<Override>,
}

/// Runs the selected cases for every policy and writes the outputs into `out`.
pub fn bench(repo: &Path, out: &Path, selection: Selection, jobs: usize) -> Result<BenchOutput> {
    let Selection { set, quick, shard, overrides } = selection;
    let mut cases = cases(repo, set, quick)?;
    if let Some(shard) = shard {
        cases = cases.into_iter().enumerate().filter(|(i, _)| shard.has(*i)).map(|(_, c)| c).collect();
    }
    for c in &mut cases {
        c.scenario = c.scenario.with(&overrides).with_context(|| format!("--set on case {}", c.name))?;
    }
    let delays = if quick { QUICK_DELAYS } else { DELAYS };
    let nominal = nominal(&cases, delays, jobs)?;
    let grid = grid(&cases, &nominal, delays);
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let runs = fly_grid(&grid, jobs);
    let csv_path = out.join("bench.csv");
    std::fs::write(&csv_path, runs_csv(&runs)).with_context(|| format!("writing {}", csv_path.display()))?;
    let p = Params::default();
    let budget = uavca_common::model::feasibility::max_recoverable_delay(p.speed, p.omega_max, p.r_safe, p.r_detect);
    let pairs: Vec<CasePairs> = cases.iter().zip(&nominal).map(|(c, n)| CasePairs::new(c, n, delays)).collect();
    let (by_group, by_delay) = aggregate(&runs);
    let critical = critical_delays(&runs, delays, families(set));
    let table = bench_md(&pairs, &by_group, &by_delay, &critical, delays, budget, families(set));
    let md_path = out.join("bench.md");
    std::fs::write(&md_path, &table).with_context(|| format!("writing {}", md_path.display()))?;
    plot_metrics(out, &by_delay)?;
    plot_critical(out, &critical, delays, budget, families(set))?;
    Ok(BenchOutput { set, csv: csv_path, table, runs, pairs, delays: delays.to_vec(), budget })
}
