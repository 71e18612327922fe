//! `uavca-world bench-policies`: one fixed, seeded suite, the same for every
//! policy, at several link delays with and without compensation. Writes a CSV
//! of every run, a markdown table per policy and case group, and a plot per metric.

use crate::scenario_file;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use uavca_common::params::Params;
use uavca_common::scenario::{circle, random_crossings, CircleSpec, RandomSpec, ScenarioError};
use uavca_common::summary::Summary;
use uavca_common::virtual_fleet::{fly_in_process, InProcessError};
use uavca_common::Scenario;

pub const POLICIES: &[&str] = &["none", "paper", "cone", "orca"];

/// One case of the suite.
#[derive(Debug, Clone)]
pub struct Case {
    pub group: &'static str,
    pub name: String,
    pub scenario: Scenario,
}

/// A case written inline, as scenario TOML.
fn inline(text: &str) -> Result<Scenario> {
    Ok(Scenario::load(text, &[]).context("building a suite case")?.scenario)
}

/// Two vehicles whose straight tracks cross at the origin at the same time,
/// `angle` [deg] between their headings (180 = head on), each starting 5 m out.
fn crossing(angle: f64) -> Result<Scenario> {
    let a = angle.to_radians();
    let (c, s) = (5.0 * a.cos(), 5.0 * a.sin());
    inline(&format!(
        "name = \"crossing-{angle}\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [-5.0, 0.0]\ngoal = [5.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
        -c, -s, c, s
    ))
}

/// The suite; `quick` is the subset CI runs.
pub fn suite(repo: &Path, quick: bool) -> Result<Vec<Case>> {
    let file = |name: &str| scenario_file::load(&repo.join("scenarios").join(format!("{name}.toml")), &[]);
    let mut cases = Vec::new();
    let mut add = |group: &'static str, name: String, scenario: Scenario| cases.push(Case { group, name, scenario });
    add("paper", "paper-5.2".into(), file("paper-5.2")?);
    if !quick {
        add("paper", "paper-5.1".into(), file("paper-5.1")?);
    }
    add("head-on", "head-on".into(), file("head-on")?);
    let angles: &[f64] = if quick { &[90.0] } else { &[30.0, 60.0, 90.0, 120.0, 150.0] };
    for &a in angles {
        add("crossing", format!("crossing-{a}"), crossing(a)?);
    }
    let circles: &[u32] = if quick { &[8] } else { &[4, 8, 16, 32] };
    for &n in circles {
        let radius = (n as f64 * 0.5).max(5.0);
        let s = circle(&CircleSpec {
            n,
            radius,
            dt: 0.01,
            duration: None,
            seed: 1,
            jitter: 0.0,
            params: Params::default(),
        })?;
        add("circle", format!("circle-{n}"), s);
    }
    let randoms = if quick { 5 } else { 100 };
    for seed in 1..=randoms {
        let n = 2 + (seed as u32 - 1) % 5;
        let s =
            random_crossings(&RandomSpec { n, size: 12.0, dt: 0.01, duration: None, seed, params: Params::default() })?;
        add("random", format!("random-{n}-seed{seed}"), s);
    }
    if !quick {
        add("obstacles+intruders", "overtaking".into(), file("overtaking")?);
        add(
            "obstacles+intruders",
            "obstacle-on-track".into(),
            inline("name = \"obstacle-on-track\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[obstacles]]\ncenter = [5.0, 0.05]\nradius = 0.5\n")?,
        );
        add(
            "obstacles+intruders",
            "intruder-crossing".into(),
            inline("name = \"intruder-crossing\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[intruders]]\nstart = [5.0, -5.0]\ngoal = [5.0, 5.0]\n")?,
        );
    }
    Ok(cases)
}

/// One run of the suite.
#[derive(Debug, Clone)]
pub struct BenchRun {
    pub policy: String,
    pub case: String,
    pub group: &'static str,
    pub delay: f64,
    pub compensate: bool,
    pub result: Result<Summary, FlyError>,
}

/// Why one run of the suite could not be flown; its text is the run's `status` in `bench.csv`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlyError {
    /// The policy, delay or compensation setting makes the case invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    InProcess(#[from] InProcessError),
}

/// Flies one case in process with this policy, link delay and compensation setting.
pub fn fly(case: &Case, policy: &str, delay: f64, compensate: bool) -> Result<Summary, FlyError> {
    let o = vec![
        format!("params.policy={policy}"),
        format!("link.delay={delay}"),
        format!("params.compensate={compensate}"),
    ];
    let s = case.scenario.with(&o)?;
    let started = std::time::Instant::now();
    let core = fly_in_process(&s)?;
    Ok(Summary::new(&core, "sim", started.elapsed().as_secs_f64()))
}

/// Aggregates of one (policy, group) or (policy, delay, compensate) cell.
#[derive(Debug, Default, Clone)]
pub struct Aggregate {
    pub runs: usize,
    pub failed: usize,
    pub with_los: usize,
    pub collisions: u64,
    pub min_separation: f64,
    pub arrived: usize,
    pub vehicles: usize,
    pub path_ratio_sum: f64,
    pub ttg_sum: f64,
    pub ttg_n: usize,
    pub effort_sum: f64,
}

impl Aggregate {
    pub fn add(&mut self, r: &BenchRun) {
        if self.runs == 0 && self.failed == 0 {
            self.min_separation = f64::INFINITY;
        }
        match &r.result {
            Err(_) => self.failed += 1,
            Ok(s) => {
                self.runs += 1;
                self.with_los += (s.los_events > 0) as usize;
                self.collisions += s.collisions as u64;
                self.min_separation = self.min_separation.min(s.min_separation);
                for v in s.vehicles.iter().filter(|v| v.cooperative) {
                    self.vehicles += 1;
                    self.arrived += v.arrived as usize;
                    self.path_ratio_sum += v.path_ratio;
                    self.effort_sum += v.control_effort;
                    if let Some(t) = v.time_to_goal {
                        self.ttg_sum += t;
                        self.ttg_n += 1;
                    }
                }
            }
        }
    }
    pub fn los_share(&self) -> f64 {
        self.with_los as f64 / self.runs.max(1) as f64
    }
    pub fn arrival_share(&self) -> f64 {
        self.arrived as f64 / self.vehicles.max(1) as f64
    }
    pub fn mean_path_ratio(&self) -> f64 {
        self.path_ratio_sum / self.vehicles.max(1) as f64
    }
    pub fn mean_ttg(&self) -> f64 {
        self.ttg_sum / self.ttg_n.max(1) as f64
    }
    pub fn mean_effort(&self) -> f64 {
        self.effort_sum / self.vehicles.max(1) as f64
    }
}

/// What `bench-policies` produced.
pub struct BenchOutput {
    pub csv: PathBuf,
    pub table: String,
    pub runs: Vec<BenchRun>,
}

/// Runs the suite for every policy and writes the outputs into `out`.
pub fn bench(repo: &Path, out: &Path, quick: bool, jobs: usize) -> Result<BenchOutput> {
    let cases = suite(repo, quick)?;
    let grid = grid(&cases, quick);
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let runs = fly_grid(&grid, jobs);
    let csv_path = out.join("bench.csv");
    std::fs::write(&csv_path, runs_csv(&runs)).with_context(|| format!("writing {}", csv_path.display()))?;
    let (by_group, by_delay) = aggregate(&runs);
    let table = format!("{}\nBy delay, over every case:\n\n{}", group_table(&by_group), delay_table(&by_delay));
    let md_path = out.join("bench.md");
    std::fs::write(&md_path, &table).with_context(|| format!("writing {}", md_path.display()))?;
    plot_metrics(out, &by_delay)?;
    Ok(BenchOutput { csv: csv_path, table, runs })
}

/// One run to fly: policy, case, link delay [s], compensation.
type Job<'a> = (&'static str, &'a Case, f64, bool);

/// Every policy × case × delay × compensation, in that nesting order.
fn grid(cases: &[Case], quick: bool) -> Vec<Job<'_>> {
    let delays: &[f64] = if quick { &[0.0, 0.05] } else { &[0.0, 0.02, 0.05, 0.1] };
    let mut grid = Vec::new();
    for policy in POLICIES {
        for case in cases {
            for &delay in delays {
                for compensate in [false, true] {
                    grid.push((*policy, case, delay, compensate));
                }
            }
        }
    }
    grid
}

/// Flies the grid on `jobs` threads; runs in grid order.
fn fly_grid(grid: &[Job], jobs: usize) -> Vec<BenchRun> {
    crate::pool::parallel_map(
        grid,
        jobs,
        |(policy, case, delay, compensate)| format!("{policy} {} delay {delay} compensate {compensate}", case.name),
        |&(policy, case, delay, compensate)| BenchRun {
            policy: policy.into(),
            case: case.name.clone(),
            group: case.group,
            delay,
            compensate,
            result: fly(case, policy, delay, compensate),
        },
    )
}

/// `bench.csv`: every run, a failed one with its error as the status.
fn runs_csv(runs: &[BenchRun]) -> String {
    let mut csv = String::from("policy,group,case,delay,compensate,status,min_separation,los_events,collisions,arrived,vehicles,mean_path_ratio,mean_time_to_goal,mean_control_effort\n");
    for r in runs {
        let _ = write!(csv, "{},{},{},{},{},", r.policy, r.group, r.case, r.delay, r.compensate);
        match &r.result {
            Ok(s) => {
                let mut a = Aggregate::default();
                a.add(r);
                let _ = writeln!(
                    csv,
                    "ok,{},{},{},{},{},{},{},{}",
                    s.min_separation,
                    s.los_events,
                    s.collisions,
                    a.arrived,
                    a.vehicles,
                    a.mean_path_ratio(),
                    a.mean_ttg(),
                    a.mean_effort()
                );
            }
            Err(e) => {
                let _ = writeln!(csv, "{},,,,,,,,", uavca_common::record::csv_field(&format!("error: {e}")));
            }
        }
    }
    csv
}

/// Aggregates per (policy index, group), "all" included, over every delay and compensation setting.
type ByGroup = BTreeMap<(usize, &'static str), Aggregate>;
/// Aggregates per (policy index, compensate, delay [ms]), over every case.
type ByDelay = BTreeMap<(usize, bool, u64), Aggregate>;

fn aggregate(runs: &[BenchRun]) -> (ByGroup, ByDelay) {
    let mut by_group = ByGroup::new();
    let mut by_delay = ByDelay::new();
    for r in runs {
        let pi = POLICIES.iter().position(|p| *p == r.policy).unwrap_or(0);
        by_group.entry((pi, r.group)).or_default().add(r);
        by_group.entry((pi, "all")).or_default().add(r);
        by_delay.entry((pi, r.compensate, (r.delay * 1000.0).round() as u64)).or_default().add(r);
    }
    (by_group, by_delay)
}

/// The markdown table per policy and case group.
fn group_table(by_group: &ByGroup) -> String {
    let mut table = String::from("| policy | group | runs | runs with LoS | collisions | min separation | arrived | mean path ratio | mean time to goal | mean control effort |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for ((pi, group), a) in by_group {
        let _ = writeln!(
            table,
            "| {} | {group} | {} | {:.0}% | {} | {:.3} | {:.0}% | {:.3} | {:.2} | {:.2} |",
            POLICIES[*pi],
            a.runs,
            100.0 * a.los_share(),
            a.collisions,
            a.min_separation,
            100.0 * a.arrival_share(),
            a.mean_path_ratio(),
            a.mean_ttg(),
            a.mean_effort()
        );
    }
    table
}

/// The markdown table per policy, compensation and delay.
fn delay_table(by_delay: &ByDelay) -> String {
    let mut table = String::from("| policy | compensate | delay [s] | runs with LoS | collisions | min separation | arrived |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for ((pi, comp, ms), a) in by_delay {
        let _ = writeln!(
            table,
            "| {} | {comp} | {} | {:.0}% | {} | {:.3} | {:.0}% |",
            POLICIES[*pi],
            *ms as f64 / 1000.0,
            100.0 * a.los_share(),
            a.collisions,
            a.min_separation,
            100.0 * a.arrival_share()
        );
    }
    table
}

/// One plot per metric against the delay, a line per policy and compensation.
fn plot_metrics(out: &Path, by_delay: &ByDelay) -> Result<()> {
    type Metric = (&'static str, &'static str, fn(&Aggregate) -> f64);
    let metrics: [Metric; 7] = [
        ("los-share", "share of runs with LoS", Aggregate::los_share),
        ("collisions", "collisions per run", |a| a.collisions as f64 / a.runs.max(1) as f64),
        ("min-separation", "min separation [m]", |a| a.min_separation),
        ("arrivals", "share of vehicles arrived", Aggregate::arrival_share),
        ("path-ratio", "mean path ratio", Aggregate::mean_path_ratio),
        ("time-to-goal", "mean time to goal [s]", Aggregate::mean_ttg),
        ("control-effort", "mean control effort [rad]", Aggregate::mean_effort),
    ];
    for (stem, label, f) in metrics {
        let mut series: BTreeMap<String, Vec<(f64, f64, Option<f64>)>> = BTreeMap::new();
        for ((pi, comp, ms), a) in by_delay {
            let name = format!("{}{}", POLICIES[*pi], if *comp { " + compensation" } else { "" });
            series.entry(name).or_default().push((*ms as f64 / 1000.0, f(a), None));
        }
        let series: Vec<uavca_plots::Series> =
            series.into_iter().map(|(label, points)| uavca_plots::Series { label, points }).collect();
        uavca_plots::line_chart(
            &out.join(format!("bench-{stem}")),
            &format!("policy suite · {label} against delay"),
            "link.delay [s]",
            label,
            &series,
        )?;
    }
    Ok(())
}
