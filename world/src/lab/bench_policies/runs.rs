//! The runs of the suite: every case labelled from the physical limit, then
//! one run per policy, case, link delay and compensation setting, each with
//! what it measured (its summary, its encounters and mode switches).

use crate::lab::bench_policies::cases::Case;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use uavca_common::engine::flight::Flight;
use uavca_common::engine::virtual_fleet::InProcessError;
use uavca_common::model::params::PolicyName;
use uavca_common::model::scenario::{Override, ScenarioError};
use uavca_common::score::classify::{attributable_los, classify, ClassifyError, Recoverable};
use uavca_common::score::summary::Engine;
use uavca_common::score::summary::Summary;
use uavca_common::Scenario;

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
#[derive(Debug, Clone, thiserror::Error)]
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
    let core = Flight::new(&s).in_process()?;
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

/// One run to fly: policy, case, its label, link delay [s], compensation.
pub(super) type Job<'a> = (PolicyName, &'a Case, Recoverable, f64, bool);

/// Every policy × case × delay × compensation, in that nesting order.
pub(super) fn grid<'a>(cases: &'a [Case], labels: &[Recoverable], delays: &[f64]) -> Vec<Job<'a>> {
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
pub(super) fn fly_grid(grid: &[Job], jobs: usize) -> Vec<BenchRun> {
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
