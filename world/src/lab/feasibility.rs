//! `uavca-world feasibility`: the physical limit of avoidance for a scenario's
//! speed, turn rate and separation (common::feasibility), as a table and a plot.

use anyhow::{Context, Result};
use std::fmt::Write;
use std::path::Path;
use uavca_common::model::feasibility::{max_recoverable_delay, table, Row};
use uavca_common::Scenario;

/// The table as text, with what it means for the scenario's radii.
pub fn render(s: &Scenario, rows: &[Row]) -> String {
    let p = &s.params;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "feasibility for v = {} m/s, omega_max = {} rad/s, R_s = {} m ({}):",
        p.speed, p.omega_max, p.r_safe, s.name
    );
    let _ = writeln!(
        out,
        "minimum start distance from which a collision course can still keep R_s by turning at full rate at once\n"
    );
    let _ = writeln!(
        out,
        "{:>10} {:>16} {:>20} {:>20}",
        "angle [°]", "cooperative [m]", "turns (A, B)", "one turns only [m]"
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{:>10.0} {:>16.3} {:>20} {:>20.3}",
            r.angle_deg,
            r.cooperative,
            format!("{:?}, {:?}", r.cooperative_turns.0, r.cooperative_turns.1),
            r.non_cooperative
        );
    }
    let head_on = rows.iter().find(|r| (r.angle_deg - 180.0).abs() < 1e-9);
    if let Some(h) = head_on {
        let verdict = if h.cooperative > p.r_conflict_in {
            format!("R_c_in = {} is inside it: a head-on pair that first reacts at R_c_in cannot keep R_s, whatever the law", p.r_conflict_in)
        } else {
            format!(
                "R_c_in = {} is outside it: a law that reacts at R_c_in has {:.3} m to spare head-on",
                p.r_conflict_in,
                p.r_conflict_in - h.cooperative
            )
        };
        let _ = writeln!(out, "\nhead-on, cooperative: {:.3} m; {verdict}.", h.cooperative);
    }
    let tau = max_recoverable_delay(p.speed, p.omega_max, p.r_safe, p.r_detect);
    let _ = writeln!(
        out,
        "with R_d = {} m, a head-on encounter detected at R_d is recoverable for a link delay up to {:.3} s (the pair closes at 2v = {} m/s meanwhile){}.",
        p.r_detect,
        tau,
        2.0 * p.speed,
        if tau < 0.0 { " — not even without delay" } else { "" }
    );
    out
}

/// Prints the table and writes `feasibility.{png,svg}` into `out`.
pub fn feasibility(s: &Scenario, out: &Path) -> Result<String> {
    Ok(feasibility_rows(s, out)?.0)
}

/// [`feasibility`], with the rows of the table.
pub fn feasibility_rows(s: &Scenario, out: &Path) -> Result<(String, Vec<Row>)> {
    let p = &s.params;
    let rows = table(p.speed, p.omega_max, p.r_safe);
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let line = |label: String, f: &dyn Fn(&Row) -> f64| uavca_plots::Series {
        label,
        points: rows.iter().map(|r| (r.angle_deg, f(r), None)).collect(),
    };
    let series = vec![
        line("cooperative (both turn)".into(), &|r| r.cooperative),
        line("non-cooperative (one turns)".into(), &|r| r.non_cooperative),
        line(format!("R_c_in = {}", p.r_conflict_in), &|_| p.r_conflict_in),
        line(format!("R_d = {}", p.r_detect), &|_| p.r_detect),
    ];
    uavca_plots::line_chart(
        &out.join("feasibility"),
        &format!("{} · minimum start distance to keep R_s = {}", s.name, p.r_safe),
        "encounter angle [deg]",
        "start distance [m]",
        &series,
    )?;
    Ok((render(s, &rows), rows))
}
