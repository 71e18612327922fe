//! RESULTS.md beyond the paper: the physical limit (feasibility) and the
//! policy suite, with every reading computed from the tables beside it — the
//! crossover angle, the goals of the `cone` law, the critical delays against
//! the budget, non-monotone delay effects, the paper law's losses checked case
//! by case against the limit, and where ORCA's collisions are.

use crate::lab::bench_policies::aggregate::Aggregate;
use crate::lab::bench_policies::cases::Set;
use crate::lab::bench_policies::runs::BenchRun;
use crate::lab::bench_policies::suite::{BenchOutput, Selection};
use crate::lab::report::claims::{crossover, Claims};
use crate::lab::report::inputs::{f3, scenario};
use anyhow::Result;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;
use uavca_common::model::params::PolicyName;
use uavca_common::score::classify::{classify_from, Recoverable};

/// The physical limit and the policy suite, side by side: the evaluation
/// set as the headline, the tuning suite beside it.
pub fn beyond_the_paper(repo: &Path, out: &Path, quick: bool, md: &mut String, claims: &mut Claims) -> Result<()> {
    physical_limit(repo, out, md, claims)?;
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let fly = |set: Set| {
        let selection = Selection { set, quick, shard: None, overrides: vec![] };
        crate::lab::bench_policies::suite::bench(repo, &out.join(format!("bench-{}", set.as_str())), selection, jobs)
    };
    let (eval, tune) = (fly(Set::Eval)?, fly(Set::Tune)?);
    ranking(&eval, &tune, quick, md);
    headline(&eval, &tune, md, claims);
    non_monotone(&eval, md, claims);
    paper_losses(&tune, repo, quick, md, claims)?;
    orca_circles(&tune, md, claims);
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

/// What the two sets fly and count, their tables and their figures.
fn ranking(eval: &BenchOutput, tune: &BenchOutput, quick: bool, md: &mut String) {
    let _ = writeln!(
        md,
        "## Ranking the laws: tuned on one set, judged on another
"
    );
    let delays: Vec<String> = eval.delays.iter().map(|d| d.to_string()).collect();
    let seeds = uavca_common::model::scenario::EVAL_SEEDS;
    let _ = writeln!(
        md,
        "Two sets of cases, every law flying each case at link delays {} s, with and without compensation:\n\n- `tune` (`uavca-world bench-policies --cases tune{q}`): {} cases — the paper's scenarios, head-on (one started inside the limit), crossings, circles, seeded random crossings (seeds 1 to 100), an obstacle and three intruder cases. Every constant of every law was chosen looking at this set.\n- `eval` (`uavca-world bench-policies --cases eval{q}`): {} cases from one generator (`common/src/model/scenario/eval.rs`), seeds {} to {}, in eight families: random fleets of 2 to 20 at several densities, circles of 3 to 16 with jittered starts and goals, crossings from 10 to 170 degrees with the second vehicle up to 1.5 m late, head-on at lateral offsets and start distances, overtaking a slow intruder, overtaken by a fast one, intruders at 2 to 8 m/s from every bearing, obstacles. No law was tuned on it: it is flown only to report, and the headline below is its.\n",
        delays.join(", "),
        tune.pairs.len(),
        eval.pairs.len(),
        seeds.start,
        seeds.end - 1,
        q = if quick { " --quick" } else { "" },
    );
    if quick {
        let _ = writeln!(md, "*(This file was generated with the quick subsets: the numbers below are a subset.)*\n");
    }
    let _ = writeln!(md, "Raw figures count every entry into `d < R_s`. Attributable figures count what a law answers for (docs/MODEL.md §14), pair by pair: each pair that comes within R_d on the tracks flown without avoidance is judged from its state at first detection + delay/dt + 1 ticks, when a law can first act on it; a loss of a pair that a full-rate turn of its cooperative vehicles could still save from there is the law's, and so is any loss of a pair that the law itself brought together. The rest is shown by reason: not recoverable at that delay, intruder-intruder, intruder-obstacle. \"Switches per encounter\": an encounter of a vehicle runs from the first tick some party is within R_d until it is clear of R_d and flying `safe` again; mean over encounters, and the most one vehicle made in one encounter. Path ratio is over the vehicles that arrived, with the arrival rate beside it.\n");
    for b in [eval, tune] {
        let set = b.set.as_str();
        let _ = writeln!(md, "### The `{set}` set\n\n{}\n", b.table);
        let figures = [
            "critical-delay",
            "attributable-share",
            "collisions",
            "min-separation",
            "arrivals",
            "path-ratio",
            "switches",
        ];
        for m in figures {
            let _ = writeln!(md, "![{set} {m}](results/bench-{set}/bench-{m}.png)");
        }
        md.push('\n');
    }
}

/// The aggregate of one policy's runs, optionally at one delay and compensation setting.
fn agg(b: &BenchOutput, policy: PolicyName, delay: Option<f64>, comp: Option<bool>) -> Aggregate {
    agg_of(b, |r| r.policy == policy && delay.is_none_or(|d| r.delay == d) && comp.is_none_or(|c| r.compensate == c))
}

/// The aggregate of the runs that `keep` keeps.
fn agg_of(b: &BenchOutput, keep: impl Fn(&BenchRun) -> bool) -> Aggregate {
    let mut a = Aggregate::default();
    b.runs.iter().filter(|r| keep(r)).for_each(|r| a.add(r));
    a
}

/// The delays of the goals: those a lockstep link fits into the head-on budget, `delay + dt <= budget`.
fn within_budget(b: &BenchOutput) -> Vec<f64> {
    b.delays.iter().copied().filter(|d| d + 0.01 <= b.budget + 1e-12).collect()
}

/// One law's line of the headline on one set.
fn law_line(b: &BenchOutput, policy: PolicyName) -> String {
    let all = agg(b, policy, None, None);
    let by_delay: Vec<String> = b
        .delays
        .iter()
        .map(|&d| {
            let a = agg(b, policy, Some(d), None);
            format!("{} at {d} s", a.los.law + a.collisions.law)
        })
        .collect();
    format!(
        "{} LoS raw, {} attributable, {} attributable collisions; attributable LoS and collisions by delay (both compensation settings): {}; path ratio of the arrived {}, {:.1}% arrived; switches per encounter {:.2} mean, {} at most",
        all.los.raw,
        all.los.law,
        all.collisions.law,
        by_delay.join(", "),
        f3(all.mean_path_ratio()),
        100.0 * all.arrival_share(),
        all.switches.mean(),
        all.switches.max
    )
}

/// The headline per law on `eval` with `tune` beside it, and the goals of `cone` on `eval`.
fn headline(eval: &BenchOutput, tune: &BenchOutput, md: &mut String, claims: &mut Claims) {
    let _ = writeln!(md, "### Headline (on `eval`; `tune` beside it)\n");
    for &policy in PolicyName::ALL {
        let line = format!(
            "- **{policy}** on `eval`: {}.\n  On `tune`: {}.\n",
            law_line(eval, policy),
            law_line(tune, policy)
        );
        let a = agg(eval, policy, None, None);
        claims.say(md, line, a.los.law <= a.los.raw && a.collisions.law <= a.collisions.raw);
    }
    let within = within_budget(eval);
    let cone = agg(eval, PolicyName::Cone, None, None);
    let cone_within: Vec<Aggregate> = within.iter().map(|&d| agg(eval, PolicyName::Cone, Some(d), None)).collect();
    let losses: u32 = cone_within.iter().map(|a| a.los.law + a.collisions.law).sum();
    let within_text: Vec<String> = within.iter().map(|d| d.to_string()).collect();
    let goals = [
        (
            losses == 0,
            format!(
                "{losses} attributable losses and collisions at {} s, with and without compensation (goal 0)",
                within_text.join(", ")
            ),
        ),
        (
            cone.mean_path_ratio() <= 1.12,
            format!("path ratio of the arrived {} (goal at most 1.12)", f3(cone.mean_path_ratio())),
        ),
        (cone.arrival_share() >= 0.995, format!("{:.1}% arrived (goal at least 99.5%)", 100.0 * cone.arrival_share())),
        (cone.switches.max <= 4, format!("at most {} mode switches in one encounter (goal 4)", cone.switches.max)),
    ];
    let met: Vec<&str> = goals.iter().filter(|g| g.0).map(|g| g.1.as_str()).collect();
    let missed: Vec<&str> = goals.iter().filter(|g| !g.0).map(|g| g.1.as_str()).collect();
    let verdict = match (met.is_empty(), missed.is_empty()) {
        (_, true) => format!("all met: {}", met.join("; ")),
        (true, false) => format!("none met; missed: {}", missed.join("; ")),
        (false, false) => format!("met: {}; missed: {}", met.join("; "), missed.join("; ")),
    };
    let _ = writeln!(md, "\nThe goals of `cone` on `eval` — {verdict}.\n");
    crowding_line(eval, &within, md, claims);
}

/// Of `cone`'s attributable losses and collisions on `eval` within the
/// budget, how many had a third party near (docs/MODEL.md §14) and in which
/// families the rest, of pairs alone, fell.
fn crowding_line(eval: &BenchOutput, within: &[f64], md: &mut String, claims: &mut Claims) {
    let within_runs = |group: Option<&str>| {
        agg_of(eval, |r| {
            r.policy == PolicyName::Cone && within.contains(&r.delay) && group.is_none_or(|g| r.group == g)
        })
    };
    let count = |a: &Aggregate| (a.los.law + a.collisions.law, a.los.law_crowded + a.collisions.law_crowded);
    let (law, crowded) = count(&within_runs(None));
    let mut groups: Vec<&str> = eval.runs.iter().map(|r| r.group).collect();
    groups.sort_unstable();
    groups.dedup();
    let alone: Vec<(&str, u32)> = groups
        .iter()
        .map(|&g| (g, count(&within_runs(Some(g)))))
        .filter(|(_, (l, c))| l > c)
        .map(|(g, (l, c))| (g, l - c))
        .collect();
    let alone_sum: u32 = alone.iter().map(|a| a.1).sum();
    let where_alone = match alone.is_empty() {
        true => "none of them was of a pair alone".to_string(),
        false => {
            let parts: Vec<String> = alone.iter().map(|(g, n)| format!("{g} {n}")).collect();
            format!("the {} of pairs alone fell in: {}", law - crowded, parts.join(", "))
        }
    };
    let line = format!(
        "Of those {law} attributable losses and collisions of `cone` within the budget, {crowded} had a third party (a vehicle or an obstacle) within R_d of the pair during its approach, where the pairwise guarantee of docs/MODEL.md §9 does not reach; {where_alone}.\n\n"
    );
    claims.say(md, line, crowded <= law && alone_sum == law - crowded);
}

/// Names every law and setting whose attributable losses fall as the delay grows.
fn non_monotone(b: &BenchOutput, md: &mut String, claims: &mut Claims) {
    let mut found = Vec::new();
    for &policy in PolicyName::ALL {
        for comp in [false, true] {
            let series: Vec<(f64, u32)> =
                b.delays.iter().map(|&d| (d, agg(b, policy, Some(d), Some(comp)).los.law)).collect();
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
    let set = b.set.as_str();
    let text = if found.is_empty() {
        format!("On `{set}`, attributable losses never fall as the delay grows, for any law or setting.\n\n")
    } else {
        format!("Non-monotone delay effects on `{set}` (attributable losses falling as the delay grows): {}. A larger delay changes where the maneuver starts, not only how late, and excuses more pairs.\n\n", found.join("; "))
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
    let circles_recoverable =
        b.pairs.iter().filter(|c| c.group == "circle").all(|c| c.not_recoverable.iter().all(|&n| n == 0));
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
        (true, 0) => "The limit labels every pair of the circles of `tune` recoverable at every delay, and `cone` has no attributable loss on them at any delay within the budget.\n\n".to_string(),
        (true, n) => format!("The limit labels every pair of the circles of `tune` recoverable at every delay; `cone` has {n} attributable losses on them within the budget.\n\n"),
        (false, _) => "The limit does not label every pair of the circles of `tune` recoverable (see the labels of `tune`).\n\n".to_string(),
    };
    claims.say(md, verdict, true);
}
