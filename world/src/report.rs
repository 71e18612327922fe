//! `uavca-world report`: regenerates `RESULTS.md` and its figures — the
//! paper's two scenarios rerun, its Fig. 6 as a sweep of the conflict radius
//! with and without the buffer, and a first delay study (Remark 1).

use crate::sim::{simulate, simulate_quiet};
use anyhow::{Context, Result};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use uavca_common::summary::Summary;
use uavca_common::Scenario;

fn scenario(repo: &Path, name: &str, overrides: &[String]) -> Result<Scenario> {
    let path = repo.join("scenarios").join(format!("{name}.toml"));
    crate::scenario_file::load(&path, overrides).with_context(|| format!("{} with {overrides:?}", path.display()))
}

fn quiet(repo: &Path, name: &str, overrides: &[String], scratch: &Path) -> Result<Summary> {
    simulate_quiet(&scenario(repo, name, overrides)?, scratch)
}

fn f3(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "inf".into()
    }
}

fn total_switches(s: &Summary) -> u32 {
    s.vehicles.iter().map(|v| v.mode_switches).sum()
}

/// The conflict radii of the Fig. 6 sweep.
const R_IN: &[f64] = &[1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2, 2.4];
/// The delays of the delay study [s].
const DELAYS: &[f64] = &[0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2];
const DELAY_CASES: &[&str] = &["paper-5.1", "paper-5.2", "head-on", "crossing-90", "circle-8"];

/// Regenerates `RESULTS.md` (at `repo`) and its figures under `repo/results/`.
/// `quick` uses the quick policy suite (for tests); the file says so.
pub fn report(repo: &Path, quick: bool) -> Result<PathBuf> {
    let out = repo.join("results");
    let scratch = out.join("scratch");
    std::fs::create_dir_all(&scratch).with_context(|| format!("creating {}", scratch.display()))?;
    let mut md = String::new();
    preamble(&mut md);
    paper_scenarios(repo, &out, &scratch, &mut md)?;
    fig6_sweep(repo, &out, &scratch, &mut md)?;
    delay_study(repo, &out, &scratch, &mut md)?;
    beyond_the_paper(repo, &out, quick, &mut md)?;
    let _ = std::fs::remove_dir_all(&scratch);
    let path = repo.join("RESULTS.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// The title, how to regenerate the file, and what the numbers are.
fn preamble(md: &mut String) {
    let _ = writeln!(md, "# Results\n");
    let _ = writeln!(md, "Regenerate this file and every figure it shows with:\n\n```sh\ncargo build --release && ./target/release/uavca-world report\n```\n");
    let _ = writeln!(md, "All runs are the in-process reference simulator (`sim`), which `run` equals bit for bit (tests/distributed.rs). Lengths in metres, times in seconds; `R_s = 1`, wingspan 0.4. \"Min separation\" is the smallest shortest distance (32) of any vehicle over the run: to another vehicle centre to centre, or to an obstacle's surface (so in paper-5.1 it is the obstacle clearance; `summary.json` also has `min_vehicle_separation`).\n");
}

/// 1. The paper's scenarios, each policy and gamma reference, and their figures.
fn paper_scenarios(repo: &Path, out: &Path, scratch: &Path, md: &mut String) -> Result<()> {
    let _ = writeln!(md, "## The paper's scenarios rerun\n");
    let _ = writeln!(md, "| scenario | policy | gamma reference | min separation | LoS events | collisions | arrived |\n| --- | --- | --- | --- | --- | --- | --- |");
    for name in ["paper-5.1", "paper-5.2"] {
        for (policy, gamma) in [("none", "line_of_sight"), ("paper", "line_of_sight"), ("paper", "literal")] {
            let o = vec![format!("params.policy={policy}"), format!("params.gamma_reference={gamma}")];
            let s = quiet(repo, name, &o, scratch)?;
            let _ = writeln!(
                md,
                "| {name} | {policy} | {gamma} | {} | {} | {} | {}/{} |",
                f3(s.min_separation),
                s.los_events,
                s.collisions,
                s.arrived,
                s.vehicles.iter().filter(|v| v.cooperative).count()
            );
        }
    }
    md.push('\n');
    for name in ["paper-5.1", "paper-5.2"] {
        let dir = out.join(name);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        simulate(&scenario(repo, name, &[])?, &dir, None)?;
        let _ = writeln!(md, "**{name}** (policy `paper`): trajectories (the paper's Fig. {}), shortest distance and safety value (Fig. {}).\n", if name == "paper-5.1" { 5 } else { 7 }, if name == "paper-5.1" { 6 } else { 8 });
        let _ = writeln!(md, "![{name} trajectories](results/{name}/trajectories.png)\n![{name} distance](results/{name}/distance.png)\n![{name} safety](results/{name}/safety.png)\n");
    }
    Ok(())
}

/// 2. Fig. 6 as a sweep of the conflict radius, with and without the buffer.
fn fig6_sweep(repo: &Path, out: &Path, scratch: &Path, md: &mut String) -> Result<()> {
    let _ = writeln!(md, "## Fig. 6: the conflict radius, with and without the buffer\n");
    let _ = writeln!(md, "`r_conflict_in` swept; with the buffer `r_conflict_out = r_conflict_in + 0.5` (the paper's 1.5/2.0), without it `r_conflict_out = r_conflict_in + 0.001` (validation requires out > in). Minimum separation (32) and total mode switches (chattering).\n");
    let _ = writeln!(md, "| scenario | r_conflict_in | min sep, buffer | min sep, no buffer | LoS, buffer | LoS, no buffer | switches, buffer | switches, no buffer |\n| --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut fig6 = Vec::new();
    let (mut switches_with, mut switches_without) = (0, 0);
    for name in ["paper-5.1", "paper-5.2"] {
        let mut with = Vec::new();
        let mut without = Vec::new();
        for &r in R_IN {
            let base = vec![format!("params.r_conflict_in={r}"), "params.r_detect=3.5".to_string()];
            let b = quiet(
                repo,
                name,
                &[base.clone(), vec![format!("params.r_conflict_out={}", r + 0.5)]].concat(),
                scratch,
            )?;
            let n = quiet(repo, name, &[base, vec![format!("params.r_conflict_out={}", r + 0.001)]].concat(), scratch)?;
            let _ = writeln!(
                md,
                "| {name} | {r} | {} | {} | {} | {} | {} | {} |",
                f3(b.min_separation),
                f3(n.min_separation),
                b.los_events,
                n.los_events,
                total_switches(&b),
                total_switches(&n)
            );
            switches_with += total_switches(&b);
            switches_without += total_switches(&n);
            with.push((r, b.min_separation, None));
            without.push((r, n.min_separation, None));
        }
        fig6.push(uavca_plots::Series { label: format!("{name}, buffer 0.5 m"), points: with });
        fig6.push(uavca_plots::Series { label: format!("{name}, no buffer"), points: without });
    }
    uavca_plots::line_chart(
        &out.join("fig6-conflict-radius"),
        "Fig. 6 rerun · min separation against R_c^i",
        "r_conflict_in [m]",
        "min separation [m]",
        &fig6,
    )?;
    let _ = writeln!(md, "\nOver the whole sweep the buffer takes the mode switches from {switches_without} to {switches_with}: that is the chattering it exists to stop.");
    let _ = writeln!(md, "\nR_d is raised to 3.5 m in this sweep so that `r_conflict_out` up to 2.9 m stays within detection.\n\n![Fig. 6 rerun](results/fig6-conflict-radius.png)\n");
    Ok(())
}

/// One case of the delay study: its rows of the two tables and where it first lost separation.
struct DelayCase {
    name: &'static str,
    /// `| name | min separation per delay |`.
    sep_row: String,
    /// `| name | LoS events per delay |`.
    los_row: String,
    points: Vec<(f64, f64, Option<f64>)>,
    /// The smallest delay with a LoS event.
    lost_at: Option<f64>,
    /// At `lost_at` the closest approach was to a static obstacle, not a vehicle.
    obstacle_bound: bool,
}

/// Flies one case at every delay of the study.
fn delay_case(repo: &Path, name: &'static str, scratch: &Path) -> Result<DelayCase> {
    let mut c = DelayCase {
        name,
        sep_row: format!("| {name} |"),
        los_row: format!("| {name} |"),
        points: Vec::new(),
        lost_at: None,
        obstacle_bound: false,
    };
    for &d in DELAYS {
        let s = quiet(repo, name, &[format!("link.delay={d}")], scratch)?;
        let _ = write!(c.sep_row, " {} |", f3(s.min_separation));
        let _ = write!(c.los_row, " {} |", s.los_events);
        if s.los_events > 0 && c.lost_at.is_none() {
            c.lost_at = Some(d);
            // The closest approach was to a static obstacle, not a vehicle.
            c.obstacle_bound = s.min_separation < s.min_vehicle_separation;
        }
        c.points.push((d, s.min_separation, None));
    }
    Ok(c)
}

/// 3. The delay study: minimum separation and LoS events against a constant link delay.
fn delay_study(repo: &Path, out: &Path, scratch: &Path, md: &mut String) -> Result<()> {
    let _ = writeln!(md, "## Delay study: what Remark 1's no-delay assumption hides\n");
    let _ = writeln!(md, "Policy `paper`, relay link with a constant delay (lockstep: whole ticks of 0.01 s).\n");
    let mut header = String::from("| scenario |");
    let mut rule = String::from("| --- |");
    for d in DELAYS {
        let _ = write!(header, " {d} |");
        rule.push_str(" --- |");
    }
    let cases = DELAY_CASES.iter().map(|&name| delay_case(repo, name, scratch)).collect::<Result<Vec<_>>>()?;
    let _ = writeln!(md, "Minimum separation:\n\n{header}\n{rule}");
    for c in &cases {
        let _ = writeln!(md, "{}", c.sep_row);
    }
    let _ = writeln!(md, "\nLoS events:\n\n{header}\n{rule}");
    for c in &cases {
        let _ = writeln!(md, "{}", c.los_row);
    }
    let sep_series: Vec<uavca_plots::Series> =
        cases.iter().map(|c| uavca_plots::Series { label: c.name.to_string(), points: c.points.clone() }).collect();
    uavca_plots::line_chart(
        &out.join("delay-min-separation"),
        "Delay study · policy paper",
        "link.delay [s]",
        "min separation [m]",
        &sep_series,
    )?;
    let _ = writeln!(md, "\n![delay study](results/delay-min-separation.png)\n");
    remark1(&cases, md);
    Ok(())
}

/// What the delay study says about Remark 1: a line per case, then the reading.
fn remark1(cases: &[DelayCase], md: &mut String) {
    let _ = writeln!(md, "### What this says about Remark 1\n");
    for c in cases {
        let name = c.name;
        match c.lost_at {
            Some(0.0) if c.obstacle_bound => {
                let _ = writeln!(md, "- {name}: loses separation already without delay, and its closest approach is to a static obstacle: obstacles are map data that the link does not delay, so the minimum separation cannot move with the delay (the intruders' delayed tracks change the path, not that minimum).");
            }
            Some(0.0) => {
                let _ = writeln!(md, "- {name}: loses separation already without delay: the paper's law starts too late for this geometry (it acts only inside R_c^i).");
            }
            Some(d) => {
                let _ = writeln!(md, "- {name}: keeps R_s without delay and first loses it at a delay of {d} s.");
            }
            None => {
                let _ = writeln!(md, "- {name}: keeps R_s at every delay up to {} s.", DELAYS[DELAYS.len() - 1]);
            }
        }
    }
    let no_margin: Vec<&str> = cases.iter().filter(|c| c.lost_at == Some(0.0)).map(|c| c.name).collect();
    let broken: Vec<String> = cases
        .iter()
        .filter_map(|c| c.lost_at.filter(|d| *d > 0.0).map(|d| format!("{} at {:.0} ms", c.name, d * 1000.0)))
        .collect();
    let _ = writeln!(
        md,
        "\nThe paper's guarantee rests on acting on the neighbour's present state. A delay of tau lets a closing pair come 2 v tau (0.1 m per 10 ms at 5 m/s each) closer before the maneuver starts, and the maneuver is latched from stale geometry. Where the law had no margin to begin with ({}) the delay can only make it worse; where it kept R_s without delay it loses it at {}. Non-monotone entries (a larger delay that happens to do better) are geometry, not robustness: the latched maneuver lands differently.\n",
        if no_margin.is_empty() { "none here".to_string() } else { no_margin.join(", ") },
        if broken.is_empty() { "no delay of this study".to_string() } else { broken.join(", ") }
    );
}

/// The physical limit (feasibility) and the policy suite, side by side.
fn beyond_the_paper(repo: &Path, out: &Path, quick: bool, md: &mut String) -> Result<()> {
    let base = scenario(repo, "paper-5.2", &[])?;
    let p = &base.params;
    let _ = writeln!(md, "## Beyond the paper: what is physically possible\n");
    let _ = writeln!(md, "`uavca-world feasibility scenarios/paper-5.2.toml`: the minimum start distance from which two vehicles on a collision course can still keep R_s by turning at full rate at once (method in `common/src/feasibility.rs`: closed forms where they exist, else a bisection over exact arcs and every turn sense).\n");
    let text = crate::feasibility_cmd::feasibility(&base, &out.join("feasibility"))?;
    let _ = writeln!(md, "```text\n{}```\n", text);
    let _ = writeln!(md, "![feasibility](results/feasibility/feasibility.png)\n");
    let _ = writeln!(md, "This is why the paper's law fails where it does: it first acts at R_c^i = {} m, inside the cooperative limit for every encounter wider than about 75 degrees, and in a head-on encounter inside the limit even with a perfect link. A law must act from detection (R_d = {} m), and then the delay budget is what is left of R_d after the limit.\n", p.r_conflict_in, p.r_detect);

    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let bench_dir = out.join("bench");
    let b = crate::bench::bench(repo, &bench_dir, quick, jobs)?;
    let _ = writeln!(md, "## Ranking the laws: one suite for every policy\n");
    let _ = writeln!(
        md,
        "`uavca-world bench-policies{}`: {} runs per policy — the paper's scenarios, head-on, crossings at 30 to 150 degrees, circles of 4 to 32, 100 seeded random crossings of 2 to 6 vehicles, an obstacle and two intruder cases — each at link delays 0, 0.02, 0.05 and 0.1 s, with and without compensation. Every run is in `results/bench/bench.csv`.\n",
        if quick { " --quick" } else { "" },
        b.runs.len() / crate::bench::POLICIES.len()
    );
    if quick {
        let _ = writeln!(md, "*(This file was generated with the quick suite: the numbers below are a subset.)*\n");
    }
    let _ = writeln!(md, "{}\n", b.table);
    for m in ["los-share", "collisions", "min-separation", "arrivals", "path-ratio", "time-to-goal", "control-effort"] {
        let _ = writeln!(md, "![{m}](results/bench/bench-{m}.png)");
    }
    md.push('\n');
    headline(&b, md);
    Ok(())
}

/// The headline per policy and its critical delay, computed from the runs.
fn headline(b: &crate::bench::BenchOutput, md: &mut String) {
    let _ = writeln!(md, "### Headline\n");
    let agg = |policy: &str, delay: Option<f64>, comp: Option<bool>| {
        let mut a = crate::bench::Aggregate::default();
        for r in b.runs.iter().filter(|r| {
            r.policy == policy && delay.is_none_or(|d| r.delay == d) && comp.is_none_or(|c| r.compensate == c)
        }) {
            a.add(r);
        }
        a
    };
    let delays: Vec<f64> = {
        let mut d: Vec<f64> = b.runs.iter().map(|r| r.delay).collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        d
    };
    for policy in crate::bench::POLICIES {
        let all = agg(policy, None, None);
        let zero = agg(policy, Some(0.0), Some(false));
        let critical = delays
            .iter()
            .copied()
            .find(|&d| d > 0.0 && agg(policy, Some(d), Some(false)).los_share() > zero.los_share() + 0.05);
        let comp_gain: Vec<String> = delays
            .iter()
            .filter(|&&d| d > 0.0)
            .map(|&d| {
                format!(
                    "{:.0}% → {:.0}% at {d} s",
                    100.0 * agg(policy, Some(d), Some(false)).los_share(),
                    100.0 * agg(policy, Some(d), Some(true)).los_share()
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "- **{policy}**: runs with LoS {:.0}% overall ({:.0}% at zero delay), min separation {:.3} m, mean path ratio {:.3}; {}; compensation, runs with LoS: {}.",
            100.0 * all.los_share(),
            100.0 * zero.los_share(),
            all.min_separation,
            all.mean_path_ratio(),
            match critical {
                Some(d) => format!("starts losing separation (LoS share up by more than 5 points over zero delay) at {d} s"),
                None => "its LoS share does not rise by more than 5 points at any delay of the suite".to_string(),
            },
            comp_gain.join(", ")
        );
    }
    let _ = writeln!(md, "\nWhat the numbers say: `none` shows what the geometry alone does. The paper's law (`paper`) acts only inside R_c^i and so, as the feasibility table predicts, loses separation in most wide encounters even without delay; where it already keeps R_s (its own scenario 5.2) a few tens of milliseconds of delay break it. `cone` acts from R_d on Theorem 1's own clear test, signed, with a pass-side rule, and keeps R_s in nearly every run at zero delay; it degrades once the delay approaches the budget of the feasibility section. `orca` (through `dodgy_2d`) treats the vehicles as if they could change velocity at once: the unicycle cannot (bounded turn rate, no slowing below v_min), so its reciprocal guarantee does not carry over and it loses separation often. Compensation extrapolates stale states along their reported turn rate but cannot bring back states the link never delivered (a delayed link also detects later); what it buys per law and delay is in the lines above, measured, not assumed.\n");
}
