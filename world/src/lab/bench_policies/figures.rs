//! The suite's figures: a plot per metric against the link delay, and the
//! critical delay per family against the physical budget.

use crate::lab::bench_policies::aggregate::{Aggregate, ByDelay, Critical};
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::Path;
use uavca_common::model::params::PolicyName;

/// The critical delay per family against the physical budget: one line per law and setting.
pub(super) fn plot_critical(
    out: &Path,
    critical: &Critical,
    delays: &[f64],
    budget: f64,
    families: &[&str],
) -> Result<()> {
    let last = delays.last().copied().unwrap_or(0.0);
    let mut series: BTreeMap<String, Vec<(f64, f64, Option<f64>)>> = BTreeMap::new();
    for ((pi, comp, family), d) in critical {
        let x = families.iter().position(|f| f == family).unwrap_or(0) as f64 + 1.0;
        let name = format!("{}{}", PolicyName::ALL[*pi], if *comp { " + compensation" } else { "" });
        series.entry(name).or_default().push((x, d.unwrap_or(last), None));
    }
    let mut series: Vec<uavca_plots::Series> =
        series.into_iter().map(|(label, points)| uavca_plots::Series { label, points }).collect();
    let n = families.len() as f64;
    series.push(uavca_plots::Series {
        label: format!("physical budget (head-on from R_d), {budget:.3} s"),
        points: vec![(1.0, budget, None), (n, budget, None)],
    });
    let axis = families.iter().enumerate().map(|(i, f)| format!("{} {f}", i + 1)).collect::<Vec<_>>().join(", ");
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
pub(super) fn plot_metrics(out: &Path, by_delay: &ByDelay) -> Result<()> {
    type Metric = (&'static str, &'static str, fn(&Aggregate) -> f64);
    let metrics: [Metric; 9] = [
        ("los-share", "share of runs with LoS (raw)", Aggregate::los_share),
        ("attributable-share", "share of runs with attributable LoS", Aggregate::attributable_share),
        ("collisions", "collisions per run", |a| a.collisions.raw as f64 / a.runs.max(1) as f64),
        ("min-separation", "min separation [m]", |a| a.min_separation),
        ("arrivals", "share of vehicles arrived", Aggregate::arrival_share),
        ("path-ratio", "mean path ratio of the arrived", Aggregate::mean_path_ratio),
        ("switches", "mean mode switches per encounter", |a| a.switches.mean()),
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
