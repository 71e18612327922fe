//! RESULTS.md's delay study (Remark 1): the paper's law under a constant link
//! delay, and a reading of it in which every statement is computed from the
//! table above it (first loss, recoveries at larger delays, non-monotone steps,
//! and whether the limit predicts a loss without delay).

use crate::lab::markdown::Table;
use crate::lab::report::claims::{improvements, Claims};
use crate::lab::report::inputs::{f3, quiet, scenario};
use anyhow::Result;
use std::fmt::Write;
use std::path::Path;
use uavca_common::score::classify::{classify_from, Recoverable};

/// The delays of the delay study [s].
const DELAYS: &[f64] = &[0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2];
const DELAY_CASES: &[&str] = &["paper-5.1", "paper-5.2", "head-on", "crossing-90", "circle-8"];

/// One case of the delay study: per delay its minimum separation and LoS events.
pub struct DelayCase {
    pub name: String,
    /// `(delay, min separation, LoS events)` per delay, in delay order.
    pub rows: Vec<(f64, f64, u32)>,
    /// Without delay the closest approach is to a static obstacle.
    pub obstacle_bound: bool,
    /// The label of the case for a law first acting at `R_c^i`.
    pub at_conflict_radius: Recoverable,
}

fn delay_case(repo: &Path, name: &str, scratch: &Path) -> Result<DelayCase> {
    let mut rows = Vec::new();
    let mut obstacle_bound = false;
    for &d in DELAYS {
        let s = quiet(repo, name, &[format!("link.delay={d}")], scratch)?;
        if d == 0.0 {
            obstacle_bound = s.min_separation < s.min_vehicle_separation;
        }
        rows.push((d, s.min_separation, s.los_events));
    }
    let sc = scenario(repo, name, &[])?;
    let at_conflict_radius = classify_from(&sc, sc.params.r_conflict_in)?;
    Ok(DelayCase { name: name.into(), rows, obstacle_bound, at_conflict_radius })
}

/// A table of the delay study: a row per case, a column per delay, each cell `cell` of its row.
fn delay_table(cases: &[DelayCase], cell: fn(&(f64, f64, u32)) -> String) -> String {
    let mut table = Table::new(std::iter::once("scenario".to_string()).chain(DELAYS.iter().map(|d| d.to_string())));
    for c in cases {
        table.row(std::iter::once(c.name.clone()).chain(c.rows.iter().map(cell)));
    }
    table.render()
}

/// 3. The delay study: minimum separation and LoS events against a constant link delay.
pub fn delay_study(repo: &Path, out: &Path, scratch: &Path, md: &mut String, claims: &mut Claims) -> Result<()> {
    let _ = writeln!(md, "## Delay study: what Remark 1's no-delay assumption hides\n");
    let _ = writeln!(md, "Policy `paper`, relay link with a constant delay (lockstep: whole ticks of 0.01 s).\n");
    let cases = DELAY_CASES.iter().map(|&name| delay_case(repo, name, scratch)).collect::<Result<Vec<_>>>()?;
    let separation = delay_table(&cases, |r| f3(r.1));
    let los = delay_table(&cases, |r| r.2.to_string());
    let _ = write!(md, "Minimum separation:\n\n{separation}\nLoS events:\n\n{los}");
    let sep_series: Vec<uavca_plots::Series> = cases
        .iter()
        .map(|c| uavca_plots::Series {
            label: c.name.clone(),
            points: c.rows.iter().map(|r| (r.0, r.1, None)).collect(),
        })
        .collect();
    uavca_plots::line_chart(
        &out.join("delay-min-separation"),
        "Delay study · policy paper",
        "link.delay [s]",
        "min separation [m]",
        &sep_series,
    )?;
    let _ = writeln!(md, "\n![delay study](results/delay-min-separation.png)\n");
    remark1(&cases, md, claims);
    Ok(())
}

/// What the delay study says about Remark 1: a line per case, each computed
/// from its row and checked against it.
pub fn remark1(cases: &[DelayCase], md: &mut String, claims: &mut Claims) {
    let _ = writeln!(md, "### What this says about Remark 1\n");
    let mut non_monotone = Vec::new();
    for c in cases {
        claims.say(md, case_line(c), case_line_holds(c));
        let steps = improvements(&c.rows.iter().map(|r| (r.0, r.1)).collect::<Vec<_>>(), 1e-3);
        if !steps.is_empty() {
            non_monotone.push(c.name.clone());
        }
    }
    let text = if non_monotone.is_empty() {
        "\nIn every case of the study the minimum separation never grows with the delay.\n\n".to_string()
    } else {
        format!("\nThe delay's effect is not monotone in {} of {} cases ({}): there a larger delay does better, because the maneuver is latched from a different stale geometry; a delay that is survived does not make a smaller one safe, nor the reverse.\n\n", non_monotone.len(), cases.len(), non_monotone.join(", "))
    };
    let holds = cases.iter().all(|c| {
        let grows = c.rows.windows(2).any(|w| w[1].1 > w[0].1 + 1e-3);
        grows == non_monotone.contains(&c.name)
    });
    claims.say(md, text, holds);
}

/// The line of one case: where it first loses `R_s`, where it keeps it again,
/// where the separation grows with the delay, and for a loss without delay
/// whether the physical limit predicts it.
fn case_line(c: &DelayCase) -> String {
    let name = &c.name;
    let first = c.rows.iter().find(|r| r.2 > 0).map(|r| r.0);
    let mut line = match first {
        None => format!("- {name}: keeps R_s at every delay up to {} s", DELAYS[DELAYS.len() - 1]),
        Some(0.0) if c.obstacle_bound => format!("- {name}: loses separation already without delay, its closest approach to a static obstacle (map data, which the link does not delay)"),
        Some(0.0) => match c.at_conflict_radius {
            Recoverable::FromDetection => format!("- {name}: loses separation already without delay although every pair is recoverable from R_c^i, where the paper's law first acts: not predicted by the limit, the law's own choice fails"),
            other => format!("- {name}: loses separation already without delay, as the limit predicts: from R_c^i, where the paper's law first acts, it is {}", other.as_str()),
        },
        Some(d) => format!("- {name}: keeps R_s without delay and first loses it at {d} s"),
    };
    if let Some(d) = first {
        let kept: Vec<String> = c.rows.iter().filter(|r| r.0 > d && r.2 == 0).map(|r| r.0.to_string()).collect();
        if !kept.is_empty() {
            let _ = write!(line, "; it keeps R_s again at {} s", kept.join(", "));
        }
    }
    for (d0, s0, d1, s1) in improvements(&c.rows.iter().map(|r| (r.0, r.1)).collect::<Vec<_>>(), 1e-3) {
        let _ = write!(
            line,
            "; non-monotone: the minimum separation grows from {} m at {d0} s to {} m at {d1} s",
            f3(s0),
            f3(s1)
        );
    }
    line.push_str(".\n");
    line
}

/// The check of [`case_line`], from the row alone: every delay it names
/// with "keeps" has no LoS, the first loss has LoS and nothing before it, and a
/// "not predicted" verdict has the case recoverable from `R_c^i`.
fn case_line_holds(c: &DelayCase) -> bool {
    let line = case_line(c);
    let first = c.rows.iter().position(|r| r.2 > 0);
    let first_ok = match first {
        None => c.rows.iter().all(|r| r.2 == 0),
        Some(k) => c.rows[..k].iter().all(|r| r.2 == 0) && c.rows[k].2 > 0,
    };
    let predicted_ok = !line.contains("not predicted") || c.at_conflict_radius == Recoverable::FromDetection;
    let as_predicted_ok = !line.contains("as the limit predicts") || c.at_conflict_radius != Recoverable::FromDetection;
    first_ok && predicted_ok && as_predicted_ok
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(rows: Vec<(f64, f64, u32)>, label: Recoverable) -> DelayCase {
        DelayCase { name: "doctored".into(), rows, obstacle_bound: false, at_conflict_radius: label }
    }

    #[test]
    fn the_reading_follows_the_rows() {
        let c = case(vec![(0.0, 1.2, 0), (0.1, 0.9, 1), (0.2, 1.1, 0)], Recoverable::FromDetection);
        let line = case_line(&c);
        assert!(line.contains("first loses it at 0.1 s") && line.contains("keeps R_s again at 0.2 s"), "{line}");
        assert!(line.contains("non-monotone"), "{line}");
        assert!(case_line_holds(&c));
        // A loss without delay that the limit does not predict says so.
        let c = case(vec![(0.0, 0.9, 1)], Recoverable::FromDetection);
        assert!(case_line(&c).contains("not predicted"));
    }
}
