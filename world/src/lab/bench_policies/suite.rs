//! `uavca-world bench-policies`: one fixed, seeded suite, the same for every
//! policy, at several link delays with and without compensation. Every case
//! is labelled from the physical limit (docs/MODEL.md §14); every table gives
//! the raw losses of separation and those the law answers for. Writes a CSV
//! of every run, a markdown table per policy and case group, and a plot per metric.

use crate::fly::scenario_file;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use uavca_common::engine::virtual_fleet::{fly_in_process, InProcessError};
use uavca_common::model::params::{Params, PolicyName};
use uavca_common::model::scenario::{circle, random_crossings, CircleSpec, Override, RandomSpec, ScenarioError};
use uavca_common::score::classify::{attributable_los, classify, ClassifyError, Recoverable};
use uavca_common::score::summary::Engine;
use uavca_common::score::summary::Summary;
use uavca_common::Scenario;

/// The link delays of the full suite [s]: whole ticks, through the head-on
/// budget of the feasibility section (0.076 s at the paper's numbers) and past it.
pub const DELAYS: &[f64] = &[0.0, 0.02, 0.04, 0.06, 0.08, 0.1];
const QUICK_DELAYS: &[f64] = &[0.0, 0.05];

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
    if !quick {
        // Started 2 m apart, inside the head-on limit (sqrt(5) m): no law can keep R_s.
        add(
            "head-on",
            "head-on-inside-limit".into(),
            inline("name = \"head-on-inside-limit\"\n[sim]\ndt = 0.01\nduration = 3.0\n[[vehicles]]\nid = 0\nstart = [-1.0, 0.0]\ngoal = [6.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [1.0, 0.0]\ngoal = [-6.0, 0.0]\n")?,
        );
    }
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
        // An intruder that flies through an obstacle and across the vehicle's track:
        // its meeting with the obstacle is no law's loss.
        add(
            "obstacles+intruders",
            "intruder-through-obstacle".into(),
            inline("name = \"intruder-through-obstacle\"\n[sim]\ndt = 0.01\nduration = 4.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[obstacles]]\ncenter = [5.0, 4.0]\nradius = 0.5\n[[intruders]]\nstart = [5.0, 9.0]\ngoal = [5.0, -5.0]\n")?,
        );
    }
    Ok(cases)
}

/// One run of the suite.
#[derive(Debug, Clone)]
pub struct BenchRun {
    pub policy: PolicyName,
    pub case: String,
    pub group: &'static str,
    pub delay: f64,
    pub compensate: bool,
    /// The case's label from the physical limit.
    pub label: Recoverable,
    pub result: Result<Flown, FlyError>,
}

impl BenchRun {
    /// The losses of separation this run counts against its law.
    pub fn attributable(&self) -> Option<u32> {
        self.result.as_ref().ok().map(|f| attributable_los(self.label, f.summary.cooperative_los_events))
    }
}

/// What one run of the suite measured.
#[derive(Debug, Clone)]
pub struct Flown {
    pub summary: Summary,
    /// Encounters: each cooperative vehicle and every party that came within `R_d` of it.
    pub encounters: u32,
    /// Mode switches of the cooperative vehicles.
    pub switches: u32,
}

impl Flown {
    /// Mode switches per encounter (0 without encounters); 2 is one clean
    /// avoidance, and an encounter that needs none costs none.
    pub fn switches_per_encounter(&self) -> f64 {
        if self.encounters == 0 {
            0.0
        } else {
            self.switches as f64 / self.encounters as f64
        }
    }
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

/// Labels every case of the suite from the physical limit, on `jobs` threads.
pub fn labels(cases: &[Case], jobs: usize) -> Result<Vec<Recoverable>> {
    let labels: Vec<Result<Recoverable, ClassifyError>> =
        crate::lab::pool::parallel_map(cases, jobs, |c| format!("label {}", c.name), |c| classify(&c.scenario));
    cases.iter().zip(labels).map(|(c, l)| l.with_context(|| format!("labelling {}", c.name))).collect()
}

/// Flies one case in process with this policy, link delay and compensation setting.
pub fn fly(case: &Case, policy: PolicyName, delay: f64, compensate: bool) -> Result<Flown, FlyError> {
    let o = [
        Override::set("params.policy", policy.as_str()),
        Override::set("link.delay", delay),
        Override::set("params.compensate", compensate),
    ];
    let s = case.scenario.with(&o)?;
    let started = std::time::Instant::now();
    let core = fly_in_process(&s)?;
    let summary = Summary::new(&core, Engine::Sim, started.elapsed().as_secs_f64());
    let switches = summary.vehicles.iter().filter(|v| v.cooperative).map(|v| v.mode_switches).sum();
    Ok(Flown { encounters: encounters(&s, core.rows()), switches, summary })
}

/// The encounters of a run, the same for every law: each cooperative vehicle
/// and every vehicle or obstacle that came within `R_d` of it (centre
/// distance; an obstacle's surface), counted once per ordered pair.
fn encounters(s: &Scenario, rows: &[uavca_common::proto::to_world::StateReport]) -> u32 {
    let r_d = s.params.r_detect;
    let mut by_tick: BTreeMap<u64, Vec<&uavca_common::proto::to_world::StateReport>> = BTreeMap::new();
    for r in rows {
        by_tick.entry(r.tick).or_default().push(r);
    }
    let mut met = std::collections::BTreeSet::new();
    for present in by_tick.values() {
        for a in present.iter().filter(|a| !s.is_intruder(a.id)) {
            for b in present.iter().filter(|b| b.id != a.id) {
                if (a.kin.position() - b.kin.position()).norm() < r_d {
                    met.insert((a.id, Some(b.id), 0));
                }
            }
            for (k, o) in s.obstacles.iter().enumerate() {
                let c = uavca_common::model::geometry::Vec2::new(o.center[0], o.center[1]);
                if (a.kin.position() - c).norm() - o.radius < r_d {
                    met.insert((a.id, None, k));
                }
            }
        }
    }
    met.len() as u32
}

/// Aggregates of one (policy, group) or (policy, delay, compensate) cell.
#[derive(Debug, Default, Clone)]
pub struct Aggregate {
    pub runs: usize,
    pub failed: usize,
    pub with_los: usize,
    /// Runs with a loss of separation the law answers for.
    pub with_attributable_los: usize,
    /// Entries into LoS, raw and attributable.
    pub los_events: u64,
    pub attributable_los_events: u64,
    /// Runs of cases recoverable from detection.
    pub recoverable_runs: usize,
    pub switches: u64,
    pub encounters: u64,
    /// The largest switches per encounter of one run.
    pub max_switches_per_encounter: f64,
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
            Ok(f) => {
                let s = &f.summary;
                let attributable = attributable_los(r.label, s.cooperative_los_events);
                self.runs += 1;
                self.with_los += (s.los_events > 0) as usize;
                self.with_attributable_los += (attributable > 0) as usize;
                self.los_events += s.los_events as u64;
                self.attributable_los_events += attributable as u64;
                self.recoverable_runs += (r.label == Recoverable::FromDetection) as usize;
                self.switches += f.switches as u64;
                self.encounters += f.encounters as u64;
                self.max_switches_per_encounter = self.max_switches_per_encounter.max(f.switches_per_encounter());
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
    /// Share of the runs of cases recoverable from detection with an attributable loss.
    pub fn attributable_share(&self) -> f64 {
        self.with_attributable_los as f64 / self.recoverable_runs.max(1) as f64
    }
    /// Mode switches per encounter over the cell.
    pub fn switches_per_encounter(&self) -> f64 {
        self.switches as f64 / self.encounters.max(1) as f64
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
    let table = format!(
        "{}\n{}\nBy delay, over every case:\n\n{}\nCritical delay (the first delay of the suite with a loss the law answers for; the head-on budget of a detection at R_d is {budget:.4} s, and in lockstep a delay of n ticks costs n + 1, so the delays of the suite within it are those with delay + dt <= {budget:.4}):\n\n{}",
        label_table(&labelled),
        group_table(&by_group),
        delay_table(&by_delay),
        critical_table(&critical, delays)
    );
    let md_path = out.join("bench.md");
    std::fs::write(&md_path, &table).with_context(|| format!("writing {}", md_path.display()))?;
    plot_metrics(out, &by_delay)?;
    plot_critical(out, &critical, delays, budget)?;
    Ok(BenchOutput { csv: csv_path, table, runs, labels: labelled, delays: delays.to_vec(), budget })
}

/// One run to fly: policy, case, its label, link delay [s], compensation.
type Job<'a> = (PolicyName, &'a Case, Recoverable, f64, bool);

/// Every policy × case × delay × compensation, in that nesting order.
fn grid<'a>(cases: &'a [Case], labels: &[Recoverable], delays: &[f64]) -> Vec<Job<'a>> {
    let mut grid = Vec::new();
    for &policy in PolicyName::ALL {
        for (case, &label) in cases.iter().zip(labels) {
            for &delay in delays {
                for compensate in [false, true] {
                    grid.push((policy, case, label, delay, compensate));
                }
            }
        }
    }
    grid
}

/// Flies the grid on `jobs` threads; runs in grid order.
fn fly_grid(grid: &[Job], jobs: usize) -> Vec<BenchRun> {
    crate::lab::pool::parallel_map(
        grid,
        jobs,
        |(policy, case, _, delay, compensate)| format!("{policy} {} delay {delay} compensate {compensate}", case.name),
        |&(policy, case, label, delay, compensate)| BenchRun {
            policy,
            case: case.name.clone(),
            group: case.group,
            delay,
            compensate,
            label,
            result: fly(case, policy, delay, compensate),
        },
    )
}

/// `bench.csv`: every run, a failed one with its error as the status.
fn runs_csv(runs: &[BenchRun]) -> String {
    let mut csv = String::from("policy,group,case,label,delay,compensate,status,min_separation,los_events,cooperative_los_events,attributable_los_events,collisions,arrived,vehicles,mean_path_ratio,mean_time_to_goal,mean_control_effort,mode_switches,encounters\n");
    for r in runs {
        let _ = write!(csv, "{},{},{},{},{},{},", r.policy, r.group, r.case, r.label.as_str(), r.delay, r.compensate);
        match &r.result {
            Ok(f) => {
                let s = &f.summary;
                let mut a = Aggregate::default();
                a.add(r);
                let _ = writeln!(
                    csv,
                    "ok,{},{},{},{},{},{},{},{},{},{},{},{}",
                    s.min_separation,
                    s.los_events,
                    s.cooperative_los_events,
                    a.attributable_los_events,
                    s.collisions,
                    a.arrived,
                    a.vehicles,
                    a.mean_path_ratio(),
                    a.mean_ttg(),
                    a.mean_effort(),
                    f.switches,
                    f.encounters
                );
            }
            Err(e) => {
                let _ = writeln!(csv, "{},,,,,,,,,,,", uavca_common::record::rows::csv_field(&format!("error: {e}")));
            }
        }
    }
    csv
}

/// Aggregates per (policy index, group), "all" included, over every delay and compensation setting.
pub type ByGroup = BTreeMap<(usize, &'static str), Aggregate>;
/// Aggregates per (policy index, compensate, delay [ms]), over every case.
pub type ByDelay = BTreeMap<(usize, bool, u64), Aggregate>;

pub fn aggregate(runs: &[BenchRun]) -> (ByGroup, ByDelay) {
    let mut by_group = ByGroup::new();
    let mut by_delay = ByDelay::new();
    for r in runs {
        let pi = PolicyName::ALL.iter().position(|p| *p == r.policy).unwrap_or(0);
        by_group.entry((pi, r.group)).or_default().add(r);
        by_group.entry((pi, "all")).or_default().add(r);
        by_delay.entry((pi, r.compensate, (r.delay * 1000.0).round() as u64)).or_default().add(r);
    }
    (by_group, by_delay)
}

/// The labels per case family, naming every case not recoverable from detection.
fn label_table(labels: &[(String, &'static str, Recoverable)]) -> String {
    let mut families: BTreeMap<&str, [Vec<&str>; 3]> = BTreeMap::new();
    for (name, group, label) in labels {
        families.entry(group).or_default()[*label as usize].push(name);
    }
    let mut table = String::from("Cases by label from the physical limit at first detection (docs/MODEL.md §14):\n\n| family | from detection | only from farther out | not recoverable |\n| --- | --- | --- | --- |\n");
    for (group, [from, farther, not]) in &families {
        let named =
            |v: &Vec<&str>| if v.is_empty() { "0".to_string() } else { format!("{} ({})", v.len(), v.join(", ")) };
        let _ = writeln!(table, "| {group} | {} | {} | {} |", from.len(), named(farther), named(not));
    }
    table
}

/// The markdown table per policy and case group.
fn group_table(by_group: &ByGroup) -> String {
    let mut table = String::from("| policy | group | runs | runs with LoS (raw) | runs with attributable LoS | LoS events raw / attributable | collisions | min separation | arrived | mean path ratio | switches per encounter (max) | mean time to goal | mean control effort |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for ((pi, group), a) in by_group {
        let _ = writeln!(
            table,
            "| {} | {group} | {} | {:.0}% | {:.0}% of {} | {} / {} | {} | {:.3} | {:.0}% | {:.3} | {:.2} ({:.1}) | {:.2} | {:.2} |",
            PolicyName::ALL[*pi],
            a.runs,
            100.0 * a.los_share(),
            100.0 * a.attributable_share(),
            a.recoverable_runs,
            a.los_events,
            a.attributable_los_events,
            a.collisions,
            a.min_separation,
            100.0 * a.arrival_share(),
            a.mean_path_ratio(),
            a.switches_per_encounter(),
            a.max_switches_per_encounter,
            a.mean_ttg(),
            a.mean_effort()
        );
    }
    table
}

/// The markdown table per policy, compensation and delay: the headline table.
fn delay_table(by_delay: &ByDelay) -> String {
    let mut table = String::from("| policy | compensate | delay [s] | runs with LoS (raw) | runs with attributable LoS | LoS events raw / attributable | collisions | min separation | arrived | mean path ratio | switches per encounter (max) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for ((pi, comp, ms), a) in by_delay {
        let _ = writeln!(
            table,
            "| {} | {comp} | {} | {:.0}% | {:.0}% | {} / {} | {} | {:.3} | {:.0}% | {:.3} | {:.2} ({:.1}) |",
            PolicyName::ALL[*pi],
            *ms as f64 / 1000.0,
            100.0 * a.los_share(),
            100.0 * a.attributable_share(),
            a.los_events,
            a.attributable_los_events,
            a.collisions,
            a.min_separation,
            100.0 * a.arrival_share(),
            a.mean_path_ratio(),
            a.switches_per_encounter(),
            a.max_switches_per_encounter
        );
    }
    table
}

/// The families of the suite, in table order.
pub const FAMILIES: &[&str] = &["paper", "head-on", "crossing", "circle", "random", "obstacles+intruders"];

/// Per (policy index, compensate, family): the first delay with an attributable loss, if any.
pub type Critical = BTreeMap<(usize, bool, &'static str), Option<f64>>;

/// The critical delay of every law per family and compensation setting.
pub fn critical_delays(runs: &[BenchRun], delays: &[f64]) -> Critical {
    let mut out = Critical::new();
    for (pi, policy) in PolicyName::ALL.iter().enumerate() {
        for comp in [false, true] {
            for family in FAMILIES {
                let cell: Vec<&BenchRun> =
                    runs.iter().filter(|r| r.policy == *policy && r.compensate == comp && r.group == *family).collect();
                if cell.is_empty() {
                    continue;
                }
                let first = delays
                    .iter()
                    .copied()
                    .find(|&d| cell.iter().any(|r| r.delay == d && r.attributable().is_some_and(|n| n > 0)));
                out.insert((pi, comp, family), first);
            }
        }
    }
    out
}

fn critical_table(critical: &Critical, delays: &[f64]) -> String {
    let mut families: Vec<&str> = FAMILIES.iter().copied().filter(|f| critical.keys().any(|k| k.2 == *f)).collect();
    families.dedup();
    let mut table = String::from("| policy | compensate |");
    let mut rule = String::from("| --- | --- |");
    for f in &families {
        let _ = write!(table, " {f} |");
        rule.push_str(" --- |");
    }
    let _ = write!(table, "\n{rule}\n");
    let last = delays.last().copied().unwrap_or(0.0);
    for (pi, policy) in PolicyName::ALL.iter().enumerate() {
        for comp in [false, true] {
            let _ = write!(table, "| {policy} | {comp} |");
            for f in &families {
                match critical.get(&(pi, comp, f)) {
                    Some(Some(d)) => {
                        let _ = write!(table, " {d} |");
                    }
                    _ => {
                        let _ = write!(table, " none up to {last} |");
                    }
                }
            }
            table.push('\n');
        }
    }
    table
}

/// The critical delay per family against the physical budget: one line per law and setting.
fn plot_critical(out: &Path, critical: &Critical, delays: &[f64], budget: f64) -> Result<()> {
    let last = delays.last().copied().unwrap_or(0.0);
    let mut series: BTreeMap<String, Vec<(f64, f64, Option<f64>)>> = BTreeMap::new();
    for ((pi, comp, family), d) in critical {
        let x = FAMILIES.iter().position(|f| f == family).unwrap_or(0) as f64 + 1.0;
        let name = format!("{}{}", PolicyName::ALL[*pi], if *comp { " + compensation" } else { "" });
        series.entry(name).or_default().push((x, d.unwrap_or(last), None));
    }
    let mut series: Vec<uavca_plots::Series> =
        series.into_iter().map(|(label, points)| uavca_plots::Series { label, points }).collect();
    let n = FAMILIES.len() as f64;
    series.push(uavca_plots::Series {
        label: format!("physical budget (head-on from R_d), {budget:.3} s"),
        points: vec![(1.0, budget, None), (n, budget, None)],
    });
    let axis = FAMILIES.iter().enumerate().map(|(i, f)| format!("{} {f}", i + 1)).collect::<Vec<_>>().join(", ");
    uavca_plots::line_chart(
        &out.join("bench-critical-delay"),
        &format!("critical delay per family (drawn at {last} s when none up to it)"),
        &format!("case family: {axis}"),
        "first delay with an attributable LoS [s]",
        &series,
    )?;
    Ok(())
}

/// One plot per metric against the delay, a line per policy and compensation.
fn plot_metrics(out: &Path, by_delay: &ByDelay) -> Result<()> {
    type Metric = (&'static str, &'static str, fn(&Aggregate) -> f64);
    let metrics: [Metric; 9] = [
        ("los-share", "share of runs with LoS (raw)", Aggregate::los_share),
        ("attributable-share", "share of recoverable runs with attributable LoS", Aggregate::attributable_share),
        ("collisions", "collisions per run", |a| a.collisions as f64 / a.runs.max(1) as f64),
        ("min-separation", "min separation [m]", |a| a.min_separation),
        ("arrivals", "share of vehicles arrived", Aggregate::arrival_share),
        ("path-ratio", "mean path ratio", Aggregate::mean_path_ratio),
        ("switches", "mode switches per encounter", Aggregate::switches_per_encounter),
        ("time-to-goal", "mean time to goal [s]", Aggregate::mean_ttg),
        ("control-effort", "mean control effort [rad]", Aggregate::mean_effort),
    ];
    for (stem, label, f) in metrics {
        let mut series: BTreeMap<String, Vec<(f64, f64, Option<f64>)>> = BTreeMap::new();
        for ((pi, comp, ms), a) in by_delay {
            let name = format!("{}{}", PolicyName::ALL[*pi], if *comp { " + compensation" } else { "" });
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
