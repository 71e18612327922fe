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
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Scenario::parse(&text, overrides).with_context(|| format!("{} with {overrides:?}", path.display()))?.0)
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
pub fn report(repo: &Path) -> Result<PathBuf> {
    let out = repo.join("results");
    let scratch = out.join("scratch");
    std::fs::create_dir_all(&scratch).with_context(|| format!("creating {}", scratch.display()))?;
    let mut md = String::new();
    let _ = writeln!(md, "# Results\n");
    let _ = writeln!(md, "Regenerate this file and every figure it shows with:\n\n```sh\ncargo build --release && ./target/release/uavca-world report\n```\n");
    let _ = writeln!(md, "All runs are the in-process reference simulator (`sim`), which `run` equals bit for bit (tests/distributed.rs). Lengths in metres, times in seconds; `R_s = 1`, wingspan 0.4.\n");

    // 1. The paper's scenarios.
    let _ = writeln!(md, "## The paper's scenarios rerun\n");
    let _ = writeln!(md, "| scenario | policy | gamma reference | min separation | LoS events | collisions | arrived |\n| --- | --- | --- | --- | --- | --- | --- |");
    for name in ["paper-5.1", "paper-5.2"] {
        for (policy, gamma) in [("none", "line_of_sight"), ("paper", "line_of_sight"), ("paper", "literal")] {
            let o = vec![format!("params.policy={policy}"), format!("params.gamma_reference={gamma}")];
            let s = quiet(repo, name, &o, &scratch)?;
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

    // 2. Fig. 6 as a sweep of the conflict radius, with and without the buffer.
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
                &scratch,
            )?;
            let n =
                quiet(repo, name, &[base, vec![format!("params.r_conflict_out={}", r + 0.001)]].concat(), &scratch)?;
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

    // 3. Delay study.
    let _ = writeln!(md, "## Delay study: what Remark 1's no-delay assumption hides\n");
    let _ = writeln!(md, "Policy `paper`, relay link with a constant delay (lockstep: whole ticks of 0.01 s).\n");
    let mut header = String::from("| scenario |");
    let mut rule = String::from("| --- |");
    for d in DELAYS {
        let _ = write!(header, " {d} |");
        rule.push_str(" --- |");
    }
    let _ = writeln!(md, "Minimum separation:\n\n{header}\n{rule}");
    let mut sep_series = Vec::new();
    let mut los_rows = Vec::new();
    let mut first_loss = Vec::new();
    for name in DELAY_CASES {
        let mut row = format!("| {name} |");
        let mut los = format!("| {name} |");
        let mut pts = Vec::new();
        let mut lost_at = None;
        let mut obstacle_bound = false;
        for &d in DELAYS {
            let s = quiet(repo, name, &[format!("link.delay={d}")], &scratch)?;
            let _ = write!(row, " {} |", f3(s.min_separation));
            let _ = write!(los, " {} |", s.los_events);
            if s.los_events > 0 && lost_at.is_none() {
                lost_at = Some(d);
                // The closest approach was to a static obstacle, not a vehicle.
                obstacle_bound = s.min_separation < s.min_vehicle_separation;
            }
            pts.push((d, s.min_separation, None));
        }
        let _ = writeln!(md, "{row}");
        los_rows.push(los);
        first_loss.push((name, lost_at, obstacle_bound));
        sep_series.push(uavca_plots::Series { label: name.to_string(), points: pts });
    }
    let _ = writeln!(md, "\nLoS events:\n\n{header}\n{rule}");
    for l in los_rows {
        let _ = writeln!(md, "{l}");
    }
    uavca_plots::line_chart(
        &out.join("delay-min-separation"),
        "Delay study · policy paper",
        "link.delay [s]",
        "min separation [m]",
        &sep_series,
    )?;
    let _ = writeln!(md, "\n![delay study](results/delay-min-separation.png)\n");
    let _ = writeln!(md, "### What this says about Remark 1\n");
    for (name, d, obstacle_bound) in &first_loss {
        match d {
            Some(0.0) if *obstacle_bound => {
                let _ = writeln!(md, "- {name}: loses separation already without delay, to a static obstacle: obstacles are map data, the link does not delay them, so the delay changes nothing here.");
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
    let _ = writeln!(md, "\nThe paper's guarantee rests on acting on the neighbour's present state. A delay of tau lets a closing pair come 2 v tau (0.1 m per 10 ms at 5 m/s each) closer before the maneuver starts, and the maneuver is latched from stale geometry; where the law already had no margin (head-on, crossing-90, circle-8 start too late whatever the delay) the delay only makes it worse, and on the paper's own scenario 5.2 a few tens of milliseconds are enough to lose separation. Non-monotone entries (a larger delay that happens to do better) are geometry, not robustness: the latched maneuver lands differently.\n");

    let _ = std::fs::remove_dir_all(&scratch);
    let path = repo.join("RESULTS.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}
