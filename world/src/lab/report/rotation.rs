//! RESULTS.md's section on the paper's (28): the turn of the relative
//! velocity over every maneuver of the paper's law, on its two scenarios and
//! the suite's head-on and crossings, next to what (28) says.

use crate::lab::markdown::Table;
use crate::lab::report::claims::Claims;
use crate::lab::report::inputs::{f3, scenario};
use anyhow::{Context, Result};
use std::fmt::Write;
use std::path::Path;
use uavca_common::engine::flight::Flight;
use uavca_common::model::scenario::Override;
use uavca_common::score::rotation::{maneuvers, Maneuver};
use uavca_common::Scenario;

/// The cases measured: the paper's two scenarios, then the suite's head-on and crossings.
fn cases(repo: &Path) -> Result<Vec<(String, Scenario)>> {
    let mut out = vec![
        ("paper-5.1".to_string(), scenario(repo, "paper-5.1", &[])?),
        ("paper-5.2".to_string(), scenario(repo, "paper-5.2", &[])?),
    ];
    for c in crate::lab::bench_policies::cases::suite(repo, false)? {
        if c.group == "head-on" || c.group == "crossing" {
            out.push((c.name.clone(), c.scenario.with(&[Override::set("params.policy", "paper")])?));
        }
    }
    Ok(out)
}

/// Every vehicle-pair maneuver of the paper's law on `cases`, by case.
fn measure(cases: &[(String, Scenario)]) -> Result<Vec<(String, Maneuver)>> {
    let mut out = Vec::new();
    for (name, s) in cases {
        let core = Flight::new(s).in_process().with_context(|| format!("flying {name}"))?;
        out.extend(maneuvers(core.rows(), core.events()).into_iter().map(|m| (name.clone(), m)));
    }
    Ok(out)
}

/// The section: a row per maneuver, then the reading, each figure computed from the rows.
pub fn rotation(repo: &Path, md: &mut String, claims: &mut Claims) -> Result<()> {
    let all = measure(&cases(repo)?)?;
    let _ = writeln!(md, "## The paper's (28): how far the maneuver turns the relative velocity\n");
    let _ = writeln!(md, "(28) says the maneuver turns the relative velocity `W = V_i - V_j` by `u_i + u_j = pi/2` (90 degrees). For equal speeds the direction of `W` is the mean heading plus 90 degrees, so headings turned by `u_i` and `u_j` turn `W` by `(u_i + u_j) / 2`: 45 degrees for the paper's `u = pi/4` each. Measured under the paper's law from the entry into danger to the exit (`common/src/score/rotation.rs`), per vehicle and the neighbour it maneuvers against:\n");
    md.push_str(&maneuver_table(&all));
    if all.is_empty() {
        let _ = writeln!(md, "\nNo maneuver against a vehicle was flown.\n");
        return Ok(());
    }
    reading(&all, md, claims);
    Ok(())
}

/// A row per maneuver: the turn of `W`, the two heading turns, their half-sum, and whether `W` flipped.
fn maneuver_table(all: &[(String, Maneuver)]) -> String {
    let deg = f64::to_degrees;
    let mut table = Table::new([
        "case",
        "vehicle",
        "against",
        "entry → exit [s]",
        "turn of W [deg]",
        "own turn u_i [deg]",
        "other's turn u_j [deg]",
        "(u_i + u_j) / 2 [deg]",
        "sign flip of W",
    ]);
    for (name, m) in all {
        table.row([
            name.clone(),
            m.id.to_string(),
            m.other.to_string(),
            format!("{:.2} → {:.2}", m.from as f64 * 0.01, m.to as f64 * 0.01),
            format!("{:.1}", deg(m.rotation)),
            format!("{:.1}", deg(m.turn_own)),
            format!("{:.1}", deg(m.turn_other)),
            format!("{:.1}", deg(half_sum(m))),
            if flipped(m) { "yes" } else { "no" }.to_string(),
        ]);
    }
    table.render()
}

/// The reading under the table: the sign flips set apart, the mean turn of the rest against (28).
fn reading(all: &[(String, Maneuver)], md: &mut String, claims: &mut Claims) {
    let deg = f64::to_degrees;
    let worst_half_sum_gap = all.iter().map(|(_, m)| gap_mod_pi(m.rotation, half_sum(m))).fold(0.0f64, f64::max);
    let turned: Vec<f64> = all.iter().filter(|(_, m)| !flipped(m)).map(|(_, m)| m.rotation.abs()).collect();
    let flips = all.len() - turned.len();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let raw: Vec<f64> = all.iter().map(|(_, m)| m.rotation.abs()).collect();
    let (lo, hi) = turned.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let near_90 = turned.iter().filter(|&&r| (deg(r) - 90.0).abs() <= 5.0).count();
    claims.say(
        md,
        format!(
            "\nOf these {} maneuvers, {} end with `W` pointing away from where the heading turns put it by more than a quarter turn: `W` passed through zero and changed sign (the pair's speeds along the line of sight swapped), which is not a turn; they are marked \"sign flip\" above. Over the other {}, `W` turned by {} degrees on average (from {} to {}); {} of them within 5 degrees of (28)'s 90. Counting the sign flips as turns would give {} degrees. The half-sum of the two heading turns matches the measured turn of `W` (modulo a half turn) within {} degrees in every one.\n\n",
            all.len(),
            flips,
            turned.len(),
            f3(deg(mean(&turned))),
            f3(deg(lo)),
            f3(deg(hi)),
            near_90,
            f3(deg(mean(&raw))),
            f3(deg(worst_half_sum_gap))
        ),
        all.iter().all(|(_, m)| gap_mod_pi(m.rotation, half_sum(m)) <= worst_half_sum_gap + 1e-12)
            && flips + turned.len() == all.len(),
    );
}

/// `(u_i + u_j) / 2`: the turn of `W` the two heading turns give, up to its sign.
fn half_sum(m: &Maneuver) -> f64 {
    0.5 * (m.turn_own + m.turn_other)
}

/// Did `W` change sign over the maneuver? Its measured turn lies more than a
/// quarter turn from the half-sum of the heading turns, which fixes it up to sign.
fn flipped(m: &Maneuver) -> bool {
    uavca_common::model::geometry::wrap_angle(m.rotation - half_sum(m)).abs() > std::f64::consts::FRAC_PI_2
}

/// `|a - b|` modulo a half turn: the half-sum fixes the direction of `W` only
/// up to its sign (the mean of two headings is defined modulo pi).
fn gap_mod_pi(a: f64, b: f64) -> f64 {
    (0.5 * uavca_common::model::geometry::wrap_angle(2.0 * (a - b))).abs()
}
