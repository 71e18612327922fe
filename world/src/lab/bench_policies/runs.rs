//! The runs of the suite: every case flown without avoidance for its labels, then
//! one run per policy, case, link delay and compensation setting, each with
//! what it measured (its summary, its losses and collisions judged pair by
//! pair, its mode switches per encounter).

use crate::lab::bench_policies::cases::Case;
use anyhow::{Context, Result};
use uavca_common::engine::flight::Flight;
use uavca_common::engine::virtual_fleet::InProcessError;
use uavca_common::model::params::PolicyName;
use uavca_common::model::scenario::{Override, ScenarioError};
use uavca_common::record::events::EventKind;
use uavca_common::record::metrics::Pair;
use uavca_common::score::attribution::{lag_ticks, Attribution, NominalPairs, Verdict};
use uavca_common::score::classify::ClassifyError;
use uavca_common::score::crowding::Crowding;
use uavca_common::score::encounters::{encounter_switches, EncounterSwitches};
use uavca_common::score::summary::Engine;
use uavca_common::score::summary::Summary;

/// One run of the suite.
#[derive(Debug, Clone)]
pub struct BenchRun {
    pub policy: PolicyName,
    pub case: String,
    pub group: &'static str,
    pub delay: f64,
    pub compensate: bool,
    pub result: Result<Flown, FlyError>,
}

impl BenchRun {
    /// The losses of separation this run counts against its law.
    pub fn attributable(&self) -> Option<u32> {
        self.result.as_ref().ok().map(|f| f.los.law)
    }
}

/// What one run of the suite measured.
#[derive(Debug, Clone)]
pub struct Flown {
    pub summary: Summary,
    /// Entries into LoS, pair by pair, split by who answers for them.
    pub los: Attribution,
    /// Collisions, split the same way.
    pub collisions: Attribution,
    /// The cooperative vehicles' mode switches per encounter.
    pub switches: EncounterSwitches,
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

/// Flies every case of the suite without avoidance, on `jobs` threads, and
/// keeps the pairs it met with states for the lag of every delay of `delays` (the labels' input).
pub fn nominal(cases: &[Case], delays: &[f64], jobs: usize) -> Result<Vec<NominalPairs>> {
    let flown: Vec<Result<NominalPairs, ClassifyError>> = crate::lab::pool::parallel_map(
        cases,
        jobs,
        |c| format!("label {}", c.name),
        |c| {
            let lags: Vec<u64> = delays.iter().map(|&d| lag_ticks(d, c.scenario.sim.dt)).collect();
            NominalPairs::fly(&c.scenario, &lags)
        },
    );
    cases.iter().zip(flown).map(|(c, l)| l.with_context(|| format!("labelling {}", c.name))).collect()
}

/// Flies one case in process with this policy, link delay and compensation
/// setting; its losses judged pair by pair against `pairs` (the case's run
/// without avoidance) at the delay's lag.
pub fn fly(
    case: &Case,
    pairs: &NominalPairs,
    policy: PolicyName,
    delay: f64,
    compensate: bool,
) -> Result<Flown, FlyError> {
    let o = [
        Override::set("params.policy", policy.as_str()),
        Override::set("link.delay", delay),
        Override::set("params.compensate", compensate),
    ];
    let s = case.scenario.with(&o)?;
    let started = std::time::Instant::now();
    let core = Flight::new(&s).in_process()?;
    let summary = Summary::new(&core, Engine::Sim, started.elapsed().as_secs_f64());
    let lag = lag_ticks(delay, s.sim.dt);
    let of = |kind: EventKind| {
        core.events().iter().filter(move |e| e.kind == kind).filter_map(|e| e.other.map(|o| (Pair(e.id, o), e.tick)))
    };
    // Built only for a run with a loss that is the law's: most runs have none.
    let crowding = std::cell::OnceCell::new();
    let crowded = |pair, tick| {
        crowding.get_or_init(|| Crowding::new(core.rows(), &s.obstacles, s.params.r_detect)).crowded(pair, tick)
    };
    Ok(Flown {
        los: Attribution::of(of(EventKind::LosStart), |p| pairs.verdict(p, lag), crowded),
        collisions: Attribution::of(of(EventKind::Collision), |p| pairs.verdict(p, lag), crowded),
        switches: encounter_switches(&s, core.rows()),
        summary,
    })
}

/// One run to fly: policy, case, its run without avoidance, link delay [s], compensation.
pub(super) type Job<'a> = (PolicyName, &'a Case, &'a NominalPairs, f64, bool);

/// Every policy × case × delay × compensation, in that nesting order.
pub(super) fn grid<'a>(cases: &'a [Case], nominal: &'a [NominalPairs], delays: &[f64]) -> Vec<Job<'a>> {
    let mut grid = Vec::new();
    for &policy in PolicyName::ALL {
        for (case, pairs) in cases.iter().zip(nominal) {
            for &delay in delays {
                for compensate in [false, true] {
                    grid.push((policy, case, pairs, delay, compensate));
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
        |&(policy, case, pairs, delay, compensate)| BenchRun {
            policy,
            case: case.name.clone(),
            group: case.group,
            delay,
            compensate,
            result: fly(case, pairs, policy, delay, compensate),
        },
    )
}

/// The pairs one case met flown without avoidance, and how many of them the
/// limit excuses at each delay of the suite.
#[derive(Debug, Clone)]
pub struct CasePairs {
    pub name: String,
    pub group: &'static str,
    pub met: usize,
    /// Per delay of the suite: the pairs not recoverable when a law can first act.
    pub not_recoverable: Vec<usize>,
}

impl CasePairs {
    pub fn new(case: &Case, pairs: &NominalPairs, delays: &[f64]) -> Self {
        let dt = case.scenario.sim.dt;
        let count =
            |d: f64| pairs.verdicts(lag_ticks(d, dt)).values().filter(|v| **v == Verdict::NotRecoverable).count();
        CasePairs {
            name: case.name.clone(),
            group: case.group,
            met: pairs.met(),
            not_recoverable: delays.iter().map(|&d| count(d)).collect(),
        }
    }
}
