//! What the suite's runs add up to: aggregates per policy and case group,
//! per policy, compensation and delay, and each law's critical delay per family.

use crate::lab::bench_policies::runs::BenchRun;
use std::collections::BTreeMap;
use uavca_common::model::params::PolicyName;
use uavca_common::score::attribution::Attribution;
use uavca_common::score::encounters::EncounterSwitches;

/// Aggregates of one (policy, group) or (policy, delay, compensate) cell.
#[derive(Debug, Default, Clone)]
pub struct Aggregate {
    pub runs: usize,
    pub failed: usize,
    pub with_los: usize,
    /// Runs with a loss of separation the law answers for.
    pub with_attributable_los: usize,
    /// Entries into LoS, pair by pair, by who answers for them.
    pub los: Attribution,
    /// Collisions, the same way.
    pub collisions: Attribution,
    pub switches: EncounterSwitches,
    pub min_separation: f64,
    pub arrived: usize,
    pub vehicles: usize,
    /// Path ratios of the vehicles that arrived.
    pub path_ratio_sum: f64,
    pub ttg_sum: f64,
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
                self.runs += 1;
                self.with_los += (s.los_events > 0) as usize;
                self.with_attributable_los += (f.los.law > 0) as usize;
                self.los.add(&f.los);
                self.collisions.add(&f.collisions);
                self.switches.add(&f.switches);
                self.min_separation = self.min_separation.min(s.min_separation);
                for v in s.vehicles.iter().filter(|v| v.cooperative) {
                    self.vehicles += 1;
                    self.effort_sum += v.control_effort;
                    if v.arrived {
                        self.arrived += 1;
                        self.path_ratio_sum += v.path_ratio;
                        self.ttg_sum += v.time_to_goal.unwrap_or(0.0);
                    }
                }
            }
        }
    }
    pub fn los_share(&self) -> f64 {
        self.with_los as f64 / self.runs.max(1) as f64
    }
    /// Share of the runs with an attributable loss.
    pub fn attributable_share(&self) -> f64 {
        self.with_attributable_los as f64 / self.runs.max(1) as f64
    }
    pub fn arrival_share(&self) -> f64 {
        self.arrived as f64 / self.vehicles.max(1) as f64
    }
    /// Mean path ratio over the vehicles that arrived.
    pub fn mean_path_ratio(&self) -> f64 {
        self.path_ratio_sum / self.arrived.max(1) as f64
    }
    /// Mean time to goal over the vehicles that arrived.
    pub fn mean_ttg(&self) -> f64 {
        self.ttg_sum / self.arrived.max(1) as f64
    }
    pub fn mean_effort(&self) -> f64 {
        self.effort_sum / self.vehicles.max(1) as f64
    }
}

/// Aggregates per (policy index, group), "all" included, over every delay and compensation setting.
pub type ByGroup = BTreeMap<(usize, &'static str), Aggregate>;
/// Aggregates per (policy index, compensate, delay [ms]), over every case.
pub type ByDelay = BTreeMap<(usize, bool, u64), Aggregate>;

/// Adds every run into its group's cell, its policy's "all" and its delay's cell.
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

/// Per (policy index, compensate, family): the first delay with an attributable loss, if any.
pub type Critical = BTreeMap<(usize, bool, &'static str), Option<f64>>;

/// The critical delay of every law per family and compensation setting.
pub fn critical_delays(runs: &[BenchRun], delays: &[f64], families: &[&'static str]) -> Critical {
    let mut out = Critical::new();
    for (pi, policy) in PolicyName::ALL.iter().enumerate() {
        for comp in [false, true] {
            for family in families {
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
