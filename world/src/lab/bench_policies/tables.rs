//! What `bench-policies` writes as text: `bench.csv` (every run) and
//! `bench.md` (the labels per family, the tables per group and per delay,
//! and the critical delays).

use crate::lab::bench_policies::aggregate::{Aggregate, ByDelay, ByGroup, Critical};
use crate::lab::bench_policies::cases::FAMILIES;
use crate::lab::bench_policies::runs::BenchRun;
use crate::lab::markdown::Table;
use std::collections::BTreeMap;
use std::fmt::Write;
use uavca_common::model::params::PolicyName;
use uavca_common::score::classify::Recoverable;

/// `bench.csv`: every run, a failed one with its error as the status.
pub(super) fn runs_csv(runs: &[BenchRun]) -> String {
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

/// `bench.md`: the labels, the tables per group and per delay, the critical delays.
pub(super) fn bench_md(
    labelled: &[(String, &'static str, Recoverable)],
    by_group: &ByGroup,
    by_delay: &ByDelay,
    critical: &Critical,
    delays: &[f64],
    budget: f64,
) -> String {
    format!(
        "{}\n{}\nBy delay, over every case:\n\n{}\nCritical delay (the first delay of the suite with a loss the law answers for; the head-on budget of a detection at R_d is {budget:.4} s, and in lockstep a delay of n ticks costs n + 1, so the delays of the suite within it are those with delay + dt <= {budget:.4}):\n\n{}",
        label_table(labelled),
        group_table(by_group),
        delay_table(by_delay),
        critical_table(critical, delays)
    )
}

/// The labels per case family, naming every case not recoverable from detection.
fn label_table(labels: &[(String, &'static str, Recoverable)]) -> String {
    let mut families: BTreeMap<&str, [Vec<&str>; 3]> = BTreeMap::new();
    for (name, group, label) in labels {
        families.entry(group).or_default()[*label as usize].push(name);
    }
    let mut table = Table::new(["family", "from detection", "only from farther out", "not recoverable"]);
    for (group, [from, farther, not]) in &families {
        let named =
            |v: &Vec<&str>| if v.is_empty() { "0".to_string() } else { format!("{} ({})", v.len(), v.join(", ")) };
        table.row([group.to_string(), from.len().to_string(), named(farther), named(not)]);
    }
    format!("Cases by label from the physical limit at first detection (docs/MODEL.md §14):\n\n{}", table.render())
}

/// The outcome columns both tables share, after their own leading columns.
const OUTCOME: [&str; 8] = [
    "runs with LoS (raw)",
    "runs with attributable LoS",
    "LoS events raw / attributable",
    "collisions",
    "min separation",
    "arrived",
    "mean path ratio",
    "switches per encounter (max)",
];

/// The cells of [`OUTCOME`] for `a`, the attributable share written as `attributable`.
fn outcome(a: &Aggregate, attributable: String) -> [String; 8] {
    [
        format!("{:.0}%", 100.0 * a.los_share()),
        attributable,
        format!("{} / {}", a.los_events, a.attributable_los_events),
        a.collisions.to_string(),
        format!("{:.3}", a.min_separation),
        format!("{:.0}%", 100.0 * a.arrival_share()),
        format!("{:.3}", a.mean_path_ratio()),
        format!("{:.2} ({:.1})", a.switches_per_encounter(), a.max_switches_per_encounter),
    ]
}

/// The markdown table per policy and case group.
fn group_table(by_group: &ByGroup) -> String {
    let head =
        ["policy", "group", "runs"].into_iter().chain(OUTCOME).chain(["mean time to goal", "mean control effort"]);
    let mut table = Table::new(head);
    for ((pi, group), a) in by_group {
        let attributable = format!("{:.0}% of {}", 100.0 * a.attributable_share(), a.recoverable_runs);
        let lead = [PolicyName::ALL[*pi].to_string(), group.to_string(), a.runs.to_string()];
        let tail = [format!("{:.2}", a.mean_ttg()), format!("{:.2}", a.mean_effort())];
        table.row(lead.into_iter().chain(outcome(a, attributable)).chain(tail));
    }
    table.render()
}

/// The markdown table per policy, compensation and delay: the headline table.
fn delay_table(by_delay: &ByDelay) -> String {
    let mut table = Table::new(["policy", "compensate", "delay [s]"].into_iter().chain(OUTCOME));
    for ((pi, comp, ms), a) in by_delay {
        let attributable = format!("{:.0}%", 100.0 * a.attributable_share());
        let lead = [PolicyName::ALL[*pi].to_string(), comp.to_string(), (*ms as f64 / 1000.0).to_string()];
        table.row(lead.into_iter().chain(outcome(a, attributable)));
    }
    table.render()
}

/// The critical delay per policy and compensation setting, a column per family flown.
fn critical_table(critical: &Critical, delays: &[f64]) -> String {
    let mut families: Vec<&str> = FAMILIES.iter().copied().filter(|f| critical.keys().any(|k| k.2 == *f)).collect();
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
