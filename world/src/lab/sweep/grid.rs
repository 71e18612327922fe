//! `uavca-world sweep`: a grid of runs (varied keys × seeds), in parallel,
//! with a progress bar; writes `sweep.csv` and a plot of one metric.
//! A failed run is a row with its error, never an aborted sweep.

use crate::lab::sweep::manifest::{Manifest, Shard};
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use uavca_common::model::rng::{draw_unit, Stream};
use uavca_common::model::scenario::{Override, ScenarioError};
use uavca_common::record::rows::csv_field;
use uavca_common::score::summary::Engine;
use uavca_common::Scenario;

/// Which engine flies each run of a sweep (`--engine`): the engines that fly, not a rebuilt summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepEngine {
    /// In-process reference, on worker threads.
    Sim,
    /// `uavca-world run` subprocesses: agents as processes.
    Run,
}

impl SweepEngine {
    /// The engine as every output spells it.
    pub fn engine(self) -> Engine {
        match self {
            SweepEngine::Sim => Engine::Sim,
            SweepEngine::Run => Engine::Run,
        }
    }
}

/// One varied key and its values, from `--vary K=V1,V2,...`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    pub key: String,
    pub values: Vec<String>,
}

impl std::str::FromStr for Vary {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, v) = s.split_once('=').ok_or_else(|| format!("--vary {s}: expected KEY=V1,V2,..."))?;
        // Split on commas outside brackets, so `vehicles.0.start=[1,2],[3,4]` works.
        let mut values = Vec::new();
        let (mut depth, mut cur) = (0i32, String::new());
        for c in v.chars() {
            match c {
                '[' => depth += 1,
                ']' => depth -= 1,
                _ => {}
            }
            if c == ',' && depth == 0 {
                values.push(std::mem::take(&mut cur));
            } else {
                cur.push(c);
            }
        }
        values.push(cur);
        let values: Vec<String> = values.into_iter().map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect();
        if k.trim().is_empty() || values.is_empty() {
            return Err(format!("--vary {s}: expected KEY=V1,V2,..."));
        }
        Ok(Vary { key: k.trim().to_string(), values })
    }
}

/// A sweep as asked for.
pub struct SweepSpec {
    pub scenario: PathBuf,
    pub overrides: Vec<Override>,
    pub vary: Vec<Vary>,
    pub seeds: u64,
    /// Each seed moves every vehicle's start by up to this much in x and y [m] (0: starts unchanged).
    pub start_jitter: f64,
    pub engine: SweepEngine,
    pub jobs: usize,
    pub out: PathBuf,
    pub metric: String,
    /// Fly only this slice of the grid (`--shard I/N`); `sweep-merge` joins the slices.
    pub shard: Option<Shard>,
}

/// The headline numbers of `summary.json` a sweep row keeps.
pub const HEADLINE: &[&str] =
    &["min_separation", "min_vehicle_separation", "los_events", "collisions", "arrived", "all_arrived", "wall_seconds"];

/// One cell of the grid.
#[derive(Debug, Clone)]
struct Cell {
    index: usize,
    values: Vec<String>,
    seed: u64,
}

/// Why one cell failed; its `to_string()` is the cell's `error` column in `sweep.csv`.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// The cell's overrides make the scenario invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("creating {}: {source}", path.display())]
    CreateDir { path: PathBuf, source: std::io::Error },
    /// The in-process run failed.
    #[error("{0:#}")]
    Sim(anyhow::Error),
    /// The path of `uavca-world` itself, to start `run` with.
    #[error(transparent)]
    CurrentExe(std::io::Error),
    #[error("starting uavca-world run: {0}")]
    Spawn(std::io::Error),
    /// `uavca-world run` failed: the last line of its stderr.
    #[error("{0}")]
    RunFailed(String),
    #[error("reading summary.json: {source}")]
    ReadSummary { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

/// The headline numbers of one run, by name.
pub type Headline = BTreeMap<String, serde_json::Value>;

/// The result of a cell: the headline numbers, or the error.
type Outcome = Result<Headline, CellError>;

/// The most runs one sweep (or one shard's whole grid) may hold; every cell is
/// listed before the first flies.
pub const MAX_RUNS: u64 = 1_000_000;

fn cells(spec: &SweepSpec) -> Vec<Cell> {
    let mut grid: Vec<Vec<String>> = vec![Vec::new()];
    for v in &spec.vary {
        grid = grid
            .into_iter()
            .flat_map(|prefix| v.values.iter().map(move |x| [prefix.clone(), vec![x.clone()]].concat()))
            .collect();
    }
    let mut out = Vec::new();
    for values in grid {
        for seed in 1..=spec.seeds {
            out.push(Cell { index: out.len(), values: values.clone(), seed });
        }
    }
    out
}

/// The overrides of one cell: the sweep's own, the varied values, the seed,
/// and (with `start_jitter`) seeded moves of every vehicle's start.
fn cell_overrides(spec: &SweepSpec, base: &Scenario, cell: &Cell) -> Result<Vec<Override>, ScenarioError> {
    let mut o = spec.overrides.clone();
    for (v, x) in spec.vary.iter().zip(&cell.values) {
        o.push(Override::parse(&format!("{}={x}", v.key))?);
    }
    o.push(Override::parse(&format!("sim.seed={}", cell.seed))?);
    if spec.start_jitter > 0.0 {
        for (i, v) in base.vehicles.iter().enumerate() {
            let d =
                |axis| (2.0 * draw_unit(cell.seed, Stream::StartJitter, i as u64, axis, 1) - 1.0) * spec.start_jitter;
            o.push(Override::parse(&format!("vehicles.{i}.start=[{:?}, {:?}]", v.start[0] + d(0), v.start[1] + d(1)))?);
        }
    }
    Ok(o)
}

fn headline(summary: &serde_json::Value) -> BTreeMap<String, serde_json::Value> {
    HEADLINE.iter().map(|k| (k.to_string(), summary.get(*k).cloned().unwrap_or(serde_json::Value::Null))).collect()
}

fn fly_cell(spec: &SweepSpec, text: &str, base: &Scenario, cell: &Cell) -> Outcome {
    let overrides = cell_overrides(spec, base, cell)?;
    // Validated first, so a bad cell is reported without starting anything. From the
    // file's text, as `run` reads it: derived defaults (headings, intruder speeds)
    // follow the cell's overrides, which `base.with` would keep at the base's values.
    let scenario = Scenario::load(text, &overrides)?.scenario;
    let dir = spec.out.join("runs").join(format!("{:04}", cell.index));
    match spec.engine {
        SweepEngine::Sim => fly_sim(&scenario, &dir),
        SweepEngine::Run => fly_run(spec, cell, &overrides, &dir),
    }
}

/// One cell in process, on this thread.
fn fly_sim(scenario: &Scenario, dir: &Path) -> Outcome {
    std::fs::create_dir_all(dir).map_err(|source| CellError::CreateDir { path: dir.to_path_buf(), source })?;
    let out = crate::fly::sim::simulate_quiet(scenario, dir).map_err(CellError::Sim)?;
    Ok(headline(&serde_json::to_value(&out)?))
}

/// One cell as a `uavca-world run` subprocess, agents as processes.
fn fly_run(spec: &SweepSpec, cell: &Cell, overrides: &[Override], dir: &Path) -> Outcome {
    let exe = std::env::current_exe().map_err(CellError::CurrentExe)?;
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("run").arg(&spec.scenario).arg("--out").arg(dir).arg("--run").arg(format!(
        "sweep-{}-{}",
        std::process::id(),
        cell.index
    ));
    for o in overrides {
        cmd.arg("--set").arg(o.to_string());
    }
    // A killed sweep takes its runs (and through them their agents) with it.
    // The wait itself is bounded by the run: its join wait, its tick timeouts
    // and its duration.
    crate::runtime::procs::die_with_parent(&mut cmd);
    let out = cmd.output().map_err(CellError::Spawn)?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        return Err(CellError::RunFailed(stderr.trim().lines().last().unwrap_or("run failed").to_string()));
    }
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|source| CellError::ReadSummary { path, source })?;
    Ok(headline(&serde_json::from_str(&text)?))
}

/// Runs the sweep; returns the path of `sweep.csv`.
pub fn sweep(spec: &SweepSpec) -> Result<PathBuf> {
    if spec.seeds == 0 {
        bail!("--seeds 0: expected at least 1");
    }
    let runs = spec.vary.iter().map(|v| v.values.len() as u64).try_fold(spec.seeds, u64::checked_mul);
    if runs.is_none_or(|n| n > MAX_RUNS) {
        let values: Vec<usize> = spec.vary.iter().map(|v| v.values.len()).collect();
        bail!(
            "--seeds {} × --vary values {values:?}: {} runs, expected at most {MAX_RUNS} a sweep; split it with --shard or fewer values",
            spec.seeds,
            runs.map_or("more than 2^64".to_string(), |n| n.to_string())
        );
    }
    let text = crate::fly::scenario_file::read(&spec.scenario)?;
    // The base scenario must be valid on its own; single cells may still fail.
    let base = crate::fly::scenario_file::from_text(&spec.scenario, &text, &spec.overrides)?;
    std::fs::create_dir_all(&spec.out).with_context(|| format!("creating {}", spec.out.display()))?;
    let cells: Vec<Cell> = cells(spec).into_iter().filter(|c| spec.shard.is_none_or(|s| s.has(c.index))).collect();
    manifest(spec, &text).write(&spec.out)?;
    let outcomes = crate::lab::pool::parallel_map(
        &cells,
        spec.jobs,
        |c| format!("run {} {:?} seed {}", c.index, c.values, c.seed),
        |c| fly_cell(spec, &text, &base, c),
    );
    let results: BTreeMap<usize, Outcome> = cells.iter().map(|c| c.index).zip(outcomes).collect();
    let csv_path = spec.out.join("sweep.csv");
    std::fs::write(&csv_path, csv(spec, &cells, &results))
        .with_context(|| format!("writing {}", csv_path.display()))?;
    let ok: Vec<(Vec<String>, Headline)> =
        cells.iter().filter_map(|c| results[&c.index].as_ref().ok().map(|h| (c.values.clone(), h.clone()))).collect();
    plot(&spec.out, &spec.scenario, &spec.vary, &spec.metric, &ok)?;
    let failed = results.values().filter(|r| r.is_err()).count();
    eprintln!("{} runs, {failed} failed; {}", cells.len(), csv_path.display());
    Ok(csv_path)
}

/// `sweep.csv`: a row per cell, its varied values, seed, status, error and headline numbers.
fn csv(spec: &SweepSpec, cells: &[Cell], results: &BTreeMap<usize, Outcome>) -> String {
    let mut csv = String::from("index,");
    for v in &spec.vary {
        csv.push_str(&csv_field(&v.key));
        csv.push(',');
    }
    csv.push_str("seed,status,error,");
    csv.push_str(&HEADLINE.join(","));
    csv.push('\n');
    for cell in cells {
        csv.push_str(&format!("{},", cell.index));
        for v in &cell.values {
            csv.push_str(&csv_field(v));
            csv.push(',');
        }
        match &results[&cell.index] {
            Ok(h) => {
                csv.push_str(&format!("{},ok,,", cell.seed));
                let nums: Vec<String> =
                    HEADLINE.iter().map(|k| h.get(*k).map(value_text).unwrap_or_default()).collect();
                csv.push_str(&nums.join(","));
            }
            Err(e) => {
                csv.push_str(&format!("{},error,{},", cell.seed, csv_field(&e.to_string())));
                csv.push_str(&vec![""; HEADLINE.len()].join(","));
            }
        }
        csv.push('\n');
    }
    csv
}

/// How `sweep.csv` writes a headline value; [`value_of`] reads it back.
fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => "inf".into(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// What decides this sweep's rows, for `sweep.json`.
fn manifest(spec: &SweepSpec, text: &str) -> Manifest {
    Manifest {
        scenario: spec.scenario.display().to_string(),
        scenario_hash: crate::lab::sweep::manifest::text_hash(text),
        overrides: spec.overrides.iter().map(|o| o.to_string()).collect(),
        vary: spec.vary.iter().map(|v| (v.key.clone(), v.values.clone())).collect(),
        seeds: spec.seeds,
        start_jitter: spec.start_jitter,
        engine: spec.engine.engine(),
        metric: spec.metric.clone(),
        cells: cells(spec).len(),
        shard: spec.shard,
    }
}

/// A headline value as `sweep.csv` wrote it, read back: `inf` (null),
/// numbers and booleans as JSON, anything else as text.
pub(crate) fn value_of(text: &str) -> serde_json::Value {
    match text {
        "inf" => serde_json::Value::Null,
        t => serde_json::from_str(t).unwrap_or_else(|_| serde_json::Value::String(t.to_string())),
    }
}

/// The metric against the first varied key, one line per value of the
/// second, mean ± sd over seeds; `ok` holds each good cell's values and headline.
pub(crate) fn plot(
    out: &Path,
    scenario: &Path,
    vary: &[Vary],
    metric: &str,
    ok: &[(Vec<String>, Headline)],
) -> Result<()> {
    let Some(first) = vary.first() else { return Ok(()) };
    let mut groups: BTreeMap<String, BTreeMap<usize, Vec<f64>>> = BTreeMap::new();
    for (values, h) in ok {
        let Some(y) = h.get(metric).and_then(|v| v.as_f64().or_else(|| v.as_bool().map(|b| b as u8 as f64))) else {
            continue;
        };
        // One line per combination of the keys after the first.
        let label = if vary.len() > 1 {
            vary[1..].iter().zip(&values[1..]).map(|(v, x)| format!("{} = {x}", v.key)).collect::<Vec<_>>().join(", ")
        } else {
            metric.to_string()
        };
        let xi = first.values.iter().position(|x| *x == values[0]).unwrap_or(0);
        groups.entry(label).or_default().entry(xi).or_default().push(y);
    }
    let series: Vec<uavca_plots::Series> = groups
        .into_iter()
        .map(|(label, by_x)| uavca_plots::Series {
            label,
            points: by_x
                .into_iter()
                .filter_map(|(xi, ys)| {
                    let x: f64 = first.values[xi].parse().ok()?;
                    let n = ys.len() as f64;
                    let mean = ys.iter().sum::<f64>() / n;
                    let sd = (ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n).sqrt();
                    Some((x, mean, (ys.len() > 1).then_some(sd)))
                })
                .collect(),
        })
        .collect();
    let name = scenario.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
    uavca_plots::line_chart(
        &out.join(format!("sweep-{metric}")),
        &format!("{name} · {metric} against {}", first.key),
        &first.key,
        metric,
        &series,
    )
    .context("plotting the sweep")?;
    Ok(())
}
