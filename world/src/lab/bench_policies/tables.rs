//! What `bench-policies` writes as text: `bench.csv` (every run) and
//! `bench.md` (the labels per family, the tables per group and per delay,
//! and the critical delays).

use crate::lab::bench_policies::aggregate::{Aggregate, ByDelay, ByGroup, Critical};
use crate::lab::bench_policies::runs::{BenchRun, CasePairs};
use crate::lab::markdown::Table;
use std::collections::BTreeMap;
use std::fmt::Write;
use uavca_common::model::params::PolicyName;

/// `bench.csv`: every run, a failed one with its error as the status.
pub(super) fn runs_csv(runs: &[BenchRun]) -> String {
    let mut csv = String::from("policy,group,case,delay,compensate,status,min_separation,los_events,attributable_los_events,los_not_recoverable,los_intruder_intruder,los_intruder_obstacle,collisions,attributable_collisions,arrived,vehicles,mean_path_ratio_arrived,mean_time_to_goal,mean_control_effort,encounters,mode_switches,max_switches_per_encounter,attributable_los_crowded,attributable_collisions_crowded\n");
    for r in runs {
        let _ = write!(csv, "{},{},{},{},{},", r.policy, r.group, r.case, r.delay, r.compensate);
        match &r.result {
            Ok(f) => {
                let mut a = Aggregate::default();
                a.add(r);
                let (l, c, w) = (&f.los, &f.collisions, &f.switches);
                let _ = writeln!(
                    csv,
                    "ok,{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    f.summary.min_separation,
                    l.raw,
                    l.law,
                    l.not_recoverable,
                    l.intruder_intruder,
                    l.intruder_obstacle,
                    c.raw,
                    c.law,
                    a.arrived,
                    a.vehicles,
                    a.mean_path_ratio(),
                    a.mean_ttg(),
                    a.mean_effort(),
                    w.encounters,
                    w.switches,
                    w.max,
                    l.law_crowded,
                    c.law_crowded
                );
            }
            Err(e) => {
                let status = uavca_common::record::rows::csv_field(&format!("error: {e}"));
                let _ = writeln!(csv, "{status}{}", ",".repeat(18));
            }
        }
    }
    csv
}

/// `bench.md`: the labels, the tables per group and per delay, the critical delays.
pub(super) fn bench_md(
    pairs: &[CasePairs],
    by_group: &ByGroup,
    by_delay: &ByDelay,
    critical: &Critical,
    delays: &[f64],
    budget: f64,
    families: &[&str],
) -> String {
    format!(
        "{}\n{}\nBy delay, over every case:\n\n{}\nCritical delay (the first delay of the suite with a loss the law answers for; the head-on budget of a detection at R_d is {budget:.4} s, and in lockstep a delay of n ticks costs n + 1, so the delays of the suite within it are those with delay + dt <= {budget:.4}):\n\n{}",
        label_table(pairs, delays),
        group_table(by_group),
        delay_table(by_delay),
        critical_table(critical, delays, families)
    )
}

/// The pairs met per case family, and how many of them the limit excuses at each delay.
fn label_table(pairs: &[CasePairs], delays: &[f64]) -> String {
    let mut families: BTreeMap<&str, (usize, Vec<usize>)> = BTreeMap::new();
    for c in pairs {
        let f = families.entry(c.group).or_insert_with(|| (0, vec![0; delays.len()]));
        f.0 += c.met;
        for (n, k) in f.1.iter_mut().zip(&c.not_recoverable) {
            *n += k;
        }
    }
    let head = ["family".to_string(), "pairs met (within R_d, flown without avoidance)".to_string()];
    let mut table = Table::new(head.into_iter().chain(delays.iter().map(|d| format!("not recoverable at {d} s"))));
    for (group, (met, not)) in &families {
        table.row([group.to_string(), met.to_string()].into_iter().chain(not.iter().map(|n| n.to_string())));
    }
    format!("Pairs by label from the physical limit, each judged when a law can first act on it: first detection + delay / dt + 1 ticks (docs/MODEL.md §14):\n\n{}", table.render())
}

/// The outcome columns both tables share, after their own leading columns.
const OUTCOME: [&str; 10] = [
    "runs with LoS (raw)",
    "runs with attributable LoS",
    "LoS raw / attributable",
    "LoS excused: not recoverable / intruder-intruder / intruder-obstacle",
    "collisions raw / attributable",
    "attributable with a third party within R_d: LoS / collisions",
    "min separation",
    "arrived",
    "path ratio (arrived)",
    "switches per encounter: mean / max",
];

/// The cells of [`OUTCOME`] for `a`.
fn outcome(a: &Aggregate) -> [String; 10] {
    let l = &a.los;
    [
        format!("{:.0}%", 100.0 * a.los_share()),
        format!("{:.0}%", 100.0 * a.attributable_share()),
        format!("{} / {}", l.raw, l.law),
        format!("{} / {} / {}", l.not_recoverable, l.intruder_intruder, l.intruder_obstacle),
        format!("{} / {}", a.collisions.raw, a.collisions.law),
        format!("{} / {}", l.law_crowded, a.collisions.law_crowded),
        format!("{:.3}", a.min_separation),
        format!("{:.1}%", 100.0 * a.arrival_share()),
        format!("{:.3}", a.mean_path_ratio()),
        format!("{:.2} / {}", a.switches.mean(), a.switches.max),
    ]
}

/// The markdown table per policy and case group.
fn group_table(by_group: &ByGroup) -> String {
    let head =
        ["policy", "group", "runs"].into_iter().chain(OUTCOME).chain(["mean time to goal", "mean control effort"]);
    let mut table = Table::new(head);
    for ((pi, group), a) in by_group {
        let lead = [PolicyName::ALL[*pi].to_string(), group.to_string(), a.runs.to_string()];
        let tail = [format!("{:.2}", a.mean_ttg()), format!("{:.2}", a.mean_effort())];
        table.row(lead.into_iter().chain(outcome(a)).chain(tail));
    }
    table.render()
}

/// The markdown table per policy, compensation and delay: the headline table.
fn delay_table(by_delay: &ByDelay) -> String {
    let mut table = Table::new(["policy", "compensate", "delay [s]"].into_iter().chain(OUTCOME));
    for ((pi, comp, ms), a) in by_delay {
        let lead = [PolicyName::ALL[*pi].to_string(), comp.to_string(), (*ms as f64 / 1000.0).to_string()];
        table.row(lead.into_iter().chain(outcome(a)));
    }
    table.render()
}

/// The critical delay per policy and compensation setting, a column per family flown.
fn critical_table(critical: &Critical, delays: &[f64], families: &[&str]) -> String {
    let mut families: Vec<&str> = families.iter().copied().filter(|f| critical.keys().any(|k| k.2 == *f)).collect();
    families.dedup();
    let mut table = Table::new(["policy", "compensate"].into_iter().chain(families.iter().copied()));
    let last = delays.last().copied().unwrap_or(0.0);
    for (pi, policy) in PolicyName::ALL.iter().enumerate() {
        for comp in [false, true] {
            let cells = families.iter().map(|f| match critical.get(&(pi, comp, f)) {
                Some(Some(d)) => d.to_string(),
                _ => format!("none up to {last}"),
            });
            table.row([policy.to_string(), comp.to_string()].into_iter().chain(cells));
        }
    }
    table.render()
}
