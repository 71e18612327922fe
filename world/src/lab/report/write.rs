//! `uavca-world report`: regenerates `RESULTS.md` and its figures — the
//! paper's two scenarios rerun, its Fig. 6 as a sweep of the conflict radius
//! with and without the buffer, the rotation of (28), a delay study
//! (Remark 1, [`crate::lab::report::delay`]) and the policy suite
//! ([`crate::lab::report::suite`]). Every sentence with a number or a comparison
//! goes through [`Claims`], and the file is not written when one fails.

use crate::fly::sim::simulate;
use crate::lab::markdown::Table;
use crate::lab::report::claims::Claims;
use crate::lab::report::inputs::{f3, quiet, scenario};
use anyhow::{Context, Result};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use uavca_common::score::summary::Summary;

fn total_switches(s: &Summary) -> u32 {
    s.vehicles.iter().map(|v| v.mode_switches).sum()
}

/// The conflict radii of the Fig. 6 sweep.
const R_IN: &[f64] = &[1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2, 2.4];

/// Regenerates `RESULTS.md` (at `repo`) and its figures under `repo/results/`.
/// `quick` uses the quick policy suite (for tests); the file says so.
pub fn report(repo: &Path, quick: bool) -> Result<PathBuf> {
    let out = repo.join("results");
    let scratch = out.join("scratch");
    std::fs::create_dir_all(&scratch).with_context(|| format!("creating {}", scratch.display()))?;
    let mut md = String::new();
    let mut claims = Claims::default();
    preamble(&mut md);
    paper_scenarios(repo, &out, &scratch, &mut md)?;
    fig6_sweep(repo, &out, &scratch, &mut md, &mut claims)?;
    crate::lab::report::rotation::rotation(repo, &mut md, &mut claims)?;
    crate::lab::report::delay::delay_study(repo, &out, &scratch, &mut md, &mut claims)?;
    crate::lab::report::suite::beyond_the_paper(repo, &out, quick, &mut md, &mut claims)?;
    let _ = std::fs::remove_dir_all(&scratch);
    claims.finish()?;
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
    let mut table =
        Table::new(["scenario", "policy", "gamma reference", "min separation", "LoS events", "collisions", "arrived"]);
    for name in ["paper-5.1", "paper-5.2"] {
        for (policy, gamma) in [("none", "line_of_sight"), ("paper", "line_of_sight"), ("paper", "literal")] {
            let o = vec![format!("params.policy={policy}"), format!("params.gamma_reference={gamma}")];
            let s = quiet(repo, name, &o, scratch)?;
            table.row([
                name.to_string(),
                policy.to_string(),
                gamma.to_string(),
                f3(s.min_separation),
                s.los_events.to_string(),
                s.collisions.to_string(),
                format!("{}/{}", s.arrived, s.vehicles.iter().filter(|v| v.cooperative).count()),
            ]);
        }
    }
    md.push_str(&table.render());
    md.push('\n');
    for name in ["paper-5.1", "paper-5.2"] {
        let dir = out.join(name);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        simulate(&scenario(repo, name, &[])?, &dir, &Default::default(), 1)?;
        let _ = writeln!(md, "**{name}** (policy `paper`): trajectories (the paper's Fig. {}), shortest distance and safety value (Fig. {}).\n", if name == "paper-5.1" { 5 } else { 7 }, if name == "paper-5.1" { 6 } else { 8 });
        let _ = writeln!(md, "![{name} trajectories](results/{name}/trajectories.png)\n![{name} distance](results/{name}/distance.png)\n![{name} safety](results/{name}/safety.png)\n");
    }
    Ok(())
}

/// 2. Fig. 6 as a sweep of the conflict radius, with the paper's buffer and without any.
fn fig6_sweep(repo: &Path, out: &Path, scratch: &Path, md: &mut String, claims: &mut Claims) -> Result<()> {
    let _ = writeln!(md, "## Fig. 6: the conflict radius, with and without the buffer\n");
    let _ = writeln!(md, "`r_conflict_in` swept; with the buffer `r_conflict_out = r_conflict_in + 0.5` (the paper's 1.5/2.0), without it `r_conflict_out = r_conflict_in` (a buffer of width zero: a pair leaves danger as soon as it is beyond the radius it entered at). Minimum separation (32), LoS events and total mode switches (chattering).\n");
    let mut table = fig6_table();
    let mut fig6 = Vec::new();
    let (mut switches_with, mut switches_without) = (0, 0);
    let mut best_lines = Vec::new();
    for name in ["paper-5.1", "paper-5.2"] {
        let mut with = Vec::new();
        let mut without = Vec::new();
        for &r in R_IN {
            let (b, n) = with_and_without_buffer(repo, name, r, scratch)?;
            table.row([
                name.to_string(),
                r.to_string(),
                f3(b.min_separation),
                f3(n.min_separation),
                b.los_events.to_string(),
                n.los_events.to_string(),
                total_switches(&b).to_string(),
                total_switches(&n).to_string(),
            ]);
            switches_with += total_switches(&b);
            switches_without += total_switches(&n);
            with.push((r, b.min_separation, None, b.los_events));
            without.push((r, n.min_separation, None));
        }
        best_lines.push(best_radius(name, &with));
        fig6.push(uavca_plots::Series {
            label: format!("{name}, buffer 0.5 m"),
            points: with.iter().map(|w| (w.0, w.1, w.2)).collect(),
        });
        fig6.push(uavca_plots::Series { label: format!("{name}, no buffer"), points: without });
    }
    md.push_str(&table.render());
    uavca_plots::line_chart(
        &out.join("fig6-conflict-radius"),
        "Fig. 6 rerun · min separation against R_c^i",
        "r_conflict_in [m]",
        "min separation [m]",
        &fig6,
    )?;
    let (more, fewer) = if switches_with < switches_without { ("fewer", true) } else { ("not fewer", false) };
    claims.say(
        md,
        format!("\nOver the whole sweep the buffer gives {more} mode switches than no buffer: {switches_with} against {switches_without}.\n"),
        fewer == (switches_with < switches_without),
    );
    for (text, holds) in best_lines {
        claims.say(md, text, holds);
    }
    let _ = writeln!(md, "\nR_d is raised to 3.5 m in this sweep so that `r_conflict_out` up to 2.9 m stays within detection.\n\n![Fig. 6 rerun](results/fig6-conflict-radius.png)\n");
    Ok(())
}

/// The Fig. 6 table's columns: per scenario and radius, each figure with the buffer and without.
fn fig6_table() -> Table {
    Table::new([
        "scenario",
        "r_conflict_in",
        "min sep, buffer",
        "min sep, no buffer",
        "LoS, buffer",
        "LoS, no buffer",
        "switches, buffer",
        "switches, no buffer",
    ])
}

/// `name` flown at `r_conflict_in = r` (and `R_d` 3.5 m) with the paper's 0.5 m buffer, then without any.
fn with_and_without_buffer(repo: &Path, name: &str, r: f64, scratch: &Path) -> Result<(Summary, Summary)> {
    let base = vec![format!("params.r_conflict_in={r}"), "params.r_detect=3.5".to_string()];
    let b = quiet(repo, name, &[base.clone(), vec![format!("params.r_conflict_out={}", r + 0.5)]].concat(), scratch)?;
    let n = quiet(repo, name, &[base, vec![format!("params.r_conflict_out={r}")]].concat(), scratch)?;
    Ok((b, n))
}

/// Whether the paper's `r_conflict_in = 1.5` (with its 0.5 m buffer) is the best
/// radius of the sweep on `name`: fewest LoS events, then the largest minimum
/// separation. The sentence and its check, against the rows `(r, min sep, _, LoS)`.
fn best_radius(name: &str, rows: &[(f64, f64, Option<f64>, u32)]) -> (String, bool) {
    let better =
        |a: &(f64, f64, Option<f64>, u32), b: &(f64, f64, Option<f64>, u32)| a.3 < b.3 || (a.3 == b.3 && a.1 > b.1);
    let mut best = rows[0];
    for r in rows {
        if better(r, &best) {
            best = *r;
        }
    }
    let Some(paper) = rows.iter().find(|r| r.0 == 1.5) else {
        return (format!("- {name}: the sweep has no r_conflict_in = 1.5 row.\n"), true);
    };
    let is_best = !rows.iter().any(|r| better(r, paper));
    let text = if is_best {
        format!("- {name}: the paper's 1.5/2.0 m is the best choice of the sweep (fewest LoS events, {}, then the largest minimum separation, {} m).\n", paper.3, f3(paper.1))
    } else {
        format!("- {name}: the paper's 1.5/2.0 m is not the best choice of the sweep: r_conflict_in = {} (with the 0.5 m buffer) has {} LoS events and minimum separation {} m, against {} and {} m at 1.5.\n", best.0, best.3, f3(best.1), paper.3, f3(paper.1))
    };
    // The check, independent of the search: 1.5 is best exactly when no row beats it.
    let holds = is_best == rows.iter().all(|r| r.3 > paper.3 || (r.3 == paper.3 && r.1 <= paper.1));
    (text, holds)
}
