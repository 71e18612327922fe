//! RESULTS.md beyond the paper: the physical limit (feasibility) and the
//! policy suite, with every reading computed from the tables beside it — the
//! crossover angle, the goals of the `cone` law, the critical delays against
//! the budget, non-monotone delay effects, the paper law's losses checked case
//! by case against the limit, and where ORCA's collisions are.

use crate::lab::bench_policies::aggregate::Aggregate;
use crate::lab::bench_policies::runs::BenchRun;
use crate::lab::bench_policies::suite::BenchOutput;
use crate::lab::report::claims::{crossover, Claims};
use crate::lab::report::inputs::{f3, scenario};
use anyhow::Result;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;
use uavca_common::model::params::PolicyName;
use uavca_common::score::classify::{classify_from, Recoverable};

/// The physical limit and the policy suite, side by side.
pub fn beyond_the_paper(repo: &Path, out: &Path, quick: bool, md: &mut String, claims: &mut Claims) -> Result<()> {
    physical_limit(repo, out, md, claims)?;
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let b = crate::lab::bench_policies::suite::bench(repo, &out.join("bench"), quick, jobs)?;
    ranking(&b, quick, md);
    headline(&b, md, claims);
    paper_losses(&b, repo, quick, md, claims)?;
    orca_circles(&b, md, claims);
    Ok(())
}

/// The feasibility table and figure, where the paper's law first acts against
/// the limit, and the delay budget of a law acting from detection.
fn physical_limit(repo: &Path, out: &Path, md: &mut String, claims: &mut Claims) -> Result<()> {
    let base = scenario(repo, "paper-5.2", &[])?;
    let p = &base.params;
    let _ = writeln!(md, "## Beyond the paper: what is physically possible\n");
    let _ = writeln!(md, "`uavca-world feasibility scenarios/paper-5.2.toml`: the minimum start distance from which two vehicles on a collision course can still keep R_s by turning at full rate at once (method in `common/src/model/feasibility.rs`: closed forms where they exist, else a bisection over exact arcs and every turn sense).\n");
    let (text, rows) = crate::lab::feasibility::feasibility_rows(&base, &out.join("feasibility"))?;
    let _ = writeln!(md, "```text\n{}```\n", text);
    let _ = writeln!(md, "![feasibility](results/feasibility/feasibility.png)\n");
    let (sentence, holds) = crossover(&rows, p.r_conflict_in, "R_c^i");
    claims.say(md, format!("The paper's law first acts at R_c^i: {sentence}. "), holds);
    let head_on = rows.last().map_or(f64::NAN, |r| r.cooperative);
    let budget = uavca_common::model::feasibility::max_recoverable_delay(p.speed, p.omega_max, p.r_safe, p.r_detect);
    claims.say(
        md,
        format!(
            "A law acting from detection (R_d = {} m) has {} m of room over the head-on limit ({} m), which a closing speed of 2v = {} m/s eats in {} s: the delay budget.\n\n",
            p.r_detect,
            f3(p.r_detect - head_on),
            f3(head_on),
            2.0 * p.speed,
            f3(budget)
        ),
        ((p.r_detect - head_on) / (2.0 * p.speed) - budget).abs() < 1e-9,
    );
    Ok(())
}

/// What the suite flies and counts, its tables and its figures.
fn ranking(b: &BenchOutput, quick: bool, md: &mut String) {
    let _ = writeln!(md, "## Ranking the laws: one suite for every policy\n");
    let delays: Vec<String> = b.delays.iter().map(|d| d.to_string()).collect();
    let _ = writeln!(
        md,
        "`uavca-world bench-policies{}`: {} runs per policy — the paper's scenarios, head-on (one started inside the limit), crossings, circles, seeded random crossings, an obstacle and three intruder cases (one through an obstacle) — each at link delays {} s, with and without compensation. Every run is in `results/bench/bench.csv`.\n",
        if quick { " --quick" } else { "" },
        b.runs.len() / PolicyName::ALL.len(),
        delays.join(", ")
    );
    if quick {
        let _ = writeln!(md, "*(This file was generated with the quick suite: the numbers below are a subset.)*\n");
    }
    let _ = writeln!(md, "Raw figures count every entry into `d < R_s`. Attributable figures count only what a law answers for (docs/MODEL.md §14): the entries of pairs with a cooperative vehicle, in cases labelled recoverable from detection by the physical limit. \"Switches per encounter\" divides the cooperative vehicles' mode switches by their encounters, each vehicle and every party that came within R_d of it (2 is one clean avoidance; an encounter that needs none costs none).\n");
    let _ = writeln!(md, "{}\n", b.table);
    for m in [
        "critical-delay",
        "attributable-share",
        "los-share",
        "collisions",
        "min-separation",
        "arrivals",
        "path-ratio",
        "switches",
        "time-to-goal",
        "control-effort",
    ] {
        let _ = writeln!(md, "![{m}](results/bench/bench-{m}.png)");
    }
    md.push('\n');
}

/// The aggregate of one policy's runs, optionally at one delay and compensation setting.
fn agg(b: &BenchOutput, policy: PolicyName, delay: Option<f64>, comp: Option<bool>) -> Aggregate {
    let mut a = Aggregate::default();
    for r in b
        .runs
        .iter()
        .filter(|r| r.policy == policy && delay.is_none_or(|d| r.delay == d) && comp.is_none_or(|c| r.compensate == c))
    {
        a.add(r);
    }
    a
}

/// The delays of the suite a lockstep link fits into the budget: `delay + dt <= budget`.
fn within_budget(b: &BenchOutput) -> Vec<f64> {
    b.delays.iter().copied().filter(|d| d + 0.01 <= b.budget + 1e-12).collect()
}

/// The headline per law: raw and attributable losses, the goals of `cone`, non-monotone steps.
fn headline(b: &BenchOutput, md: &mut String, claims: &mut Claims) {
    let _ = writeln!(md, "### Headline\n");
    let within = within_budget(b);
    let within_text: Vec<String> = within.iter().map(|d| d.to_string()).collect();
    for &policy in PolicyName::ALL {
        let all = agg(b, policy, None, None);
        let budget_losses: u64 = within.iter().map(|&d| agg(b, policy, Some(d), None).attributable_los_events).sum();
        let line = format!(
            "- **{policy}**: {} LoS events raw, {} attributable over the suite; {} attributable at the delays within the budget ({} s, both compensation settings); mean path ratio {}; {:.2} mode switches per encounter (at most {:.1} in one run).\n",
            all.los_events,
            all.attributable_los_events,
            budget_losses,
            within_text.join(", "),
            f3(all.mean_path_ratio()),
            all.switches_per_encounter(),
            all.max_switches_per_encounter
        );
        claims.say(md, line, all.attributable_los_events <= all.los_events);
    }
    // The goals of `cone`, each stated as met or missed from the data.
    let cone = agg(b, PolicyName::Cone, None, None);
    let losses: Vec<String> = within
        .iter()
        .flat_map(|&d| [false, true].map(move |c| (d, c)))
        .filter_map(|(d, c)| {
            let n = agg(b, PolicyName::Cone, Some(d), Some(c)).attributable_los_events;
            (n > 0).then(|| format!("{n} at {d} s{}", if c { " compensated" } else { "" }))
        })
        .collect();
    let goals = [
        (
            losses.is_empty(),
            "zero attributable losses at every delay within the budget, with and without compensation".to_string(),
            format!("attributable losses within the budget: {}", losses.join(", ")),
        ),
        (
            cone.mean_path_ratio() <= 1.15,
            format!("mean path ratio {} <= 1.15", f3(cone.mean_path_ratio())),
            format!("mean path ratio {} > 1.15", f3(cone.mean_path_ratio())),
        ),
        (
            cone.max_switches_per_encounter <= 4.0,
            format!("at most {:.1} mode switches per encounter in any run (goal 4)", cone.max_switches_per_encounter),
            format!("up to {:.1} mode switches per encounter in one run (goal 4)", cone.max_switches_per_encounter),
        ),
    ];
    let met: Vec<&str> = goals.iter().filter(|g| g.0).map(|g| g.1.as_str()).collect();
    let missed: Vec<&str> = goals.iter().filter(|g| !g.0).map(|g| g.2.as_str()).collect();
    let verdict = match (met.is_empty(), missed.is_empty()) {
        (_, true) => format!("all met: {}", met.join("; ")),
        (true, false) => format!("none met; missed: {}", missed.join("; ")),
        (false, false) => format!("met: {}; missed: {}", met.join("; "), missed.join("; ")),
    };
    let _ = writeln!(md, "\nThe goals of `cone` over the suite — {verdict}.\n");
    non_monotone(b, md, claims);
}

/// Names every law and setting whose attributable losses fall as the delay grows.
fn non_monotone(b: &BenchOutput, md: &mut String, claims: &mut Claims) {
    let mut found = Vec::new();
    for &policy in PolicyName::ALL {
        for comp in [false, true] {
            let series: Vec<(f64, u64)> =
                b.delays.iter().map(|&d| (d, agg(b, policy, Some(d), Some(comp)).attributable_los_events)).collect();
            for w in series.windows(2).filter(|w| w[1].1 < w[0].1) {
                found.push(format!(
                    "{policy}{} {} at {} s → {} at {} s",
                    if comp { " compensated" } else { "" },
                    w[0].1,
                    w[0].0,
                    w[1].1,
                    w[1].0
                ));
            }
        }
    }
    let text = if found.is_empty() {
        "Attributable losses never fall as the delay grows, for any law or setting of the suite.\n\n".to_string()
    } else {
        format!("Non-monotone delay effects (attributable losses falling as the delay grows): {}. A larger delay changes where the maneuver starts, not only how late; these are geometry, not robustness.\n\n", found.join("; "))
    };
    claims.say(md, text, true);
}

/// Every case where the paper's law loses separation at zero delay without
/// compensation, checked against the limit at `R_c^i`, where that law first acts.
fn paper_losses(b: &BenchOutput, repo: &Path, quick: bool, md: &mut String, claims: &mut Claims) -> Result<()> {
    let lost: Vec<&BenchRun> = b
        .runs
        .iter()
        .filter(|r| r.policy == PolicyName::Paper && r.delay == 0.0 && !r.compensate)
        .filter(|r| r.result.as_ref().is_ok_and(|f| f.summary.cooperative_los_events > 0))
        .collect();
    let cases = crate::lab::bench_policies::cases::suite(repo, quick)?;
    let mut predicted = Vec::new();
    let mut not_predicted = Vec::new();
    for r in &lost {
        let Some(c) = cases.iter().find(|c| c.name == r.case) else { continue };
        let label = classify_from(&c.scenario, c.scenario.params.r_conflict_in)?;
        if label == Recoverable::FromDetection {
            not_predicted.push(r.case.clone());
        } else {
            predicted.push(format!("{} ({})", r.case, label.as_str()));
        }
    }
    let text = format!(
        "The paper's law loses separation between cooperative pairs at zero delay in {} cases of the suite. Checked case by case against the limit from R_c^i, where it first acts: {} predicted by the limit ({}); {} not predicted, where every pair could still recover from R_c^i and the law's own choice fails ({}).\n\n",
        lost.len(),
        predicted.len(),
        if predicted.is_empty() { "none".into() } else { predicted.join(", ") },
        not_predicted.len(),
        if not_predicted.is_empty() { "none".into() } else { not_predicted.join(", ") }
    );
    claims.say(md, text, predicted.len() + not_predicted.len() == lost.len());
    Ok(())
}

/// Where ORCA's collisions are, uncompensated, at each delay: by family.
fn orca_circles(b: &BenchOutput, md: &mut String, claims: &mut Claims) {
    let mut by: BTreeMap<(u64, &str), u64> = BTreeMap::new();
    for r in b.runs.iter().filter(|r| r.policy == PolicyName::Orca && !r.compensate) {
        if let Ok(f) = &r.result {
            *by.entry(((r.delay * 1000.0).round() as u64, r.group)).or_default() += f.summary.collisions as u64;
        }
    }
    let mut parts = Vec::new();
    for &d in &b.delays {
        let ms = (d * 1000.0).round() as u64;
        let total: u64 = by.iter().filter(|(k, _)| k.0 == ms).map(|(_, v)| v).sum();
        let circle = by.get(&(ms, "circle")).copied().unwrap_or(0);
        parts.push(format!("{total} at {d} s ({circle} of them in the circles)"));
    }
    let _ = writeln!(md, "### ORCA on the circles\n");
    let _ = writeln!(md, "`orca`'s collisions without compensation: {}.\n", parts.join(", "));
    let circles_recoverable = b.labels.iter().filter(|l| l.1 == "circle").all(|l| l.2 == Recoverable::FromDetection);
    let cone_circle_losses: u64 = b
        .runs
        .iter()
        .filter(|r| r.policy == PolicyName::Cone && r.group == "circle")
        .filter(|r| within_budget(b).contains(&r.delay))
        .filter_map(|r| r.attributable())
        .map(u64::from)
        .sum();
    let _ = writeln!(md, "What happens there (`common/src/model/policy/orca.rs`, test `on_a_converging_circle_orca_asks_for_speed_alone`): on a circle every vehicle flies at the centre, and each pair of neighbours converges symmetrically. ORCA answers such a pair with a change of speed along the track, which a fixed-wing at v_min = v_max cannot fly, so the mapping to a heading leaves the heading unchanged; without delay, rounding asymmetries grow into a late turn. With the neighbours' states two ticks old and uncompensated, each neighbour appears to pass behind and ORCA asks for nothing at all, so the vehicles fly straight to the centre. Compensation restores the present geometry, and with it the late turn. It is a defect of the mapping (velocity obstacles answered in speed, which the unicycle lacks), not of physics.");
    let verdict = match (circles_recoverable, cone_circle_losses) {
        (true, 0) => "The limit labels every circle recoverable from detection, and `cone` has no attributable loss on them at any delay within the budget.\n\n".to_string(),
        (true, n) => format!("The limit labels every circle recoverable from detection; `cone` has {n} attributable losses on them within the budget.\n\n"),
        (false, _) => "The limit does not label every circle recoverable from detection (see the labels above).\n\n".to_string(),
    };
    claims.say(md, verdict, true);
}
