//! The summary table printed after a run.

use uavca_common::score::summary::Summary;

fn num(x: f64, decimals: usize) -> String {
    if x.is_finite() {
        format!("{x:.decimals$}")
    } else {
        "inf".into()
    }
}

/// A fixed-width table: one row per vehicle, then the run's headline.
pub fn render(s: &Summary) -> String {
    let mut out = String::new();
    let wall =
        if s.wall_seconds.is_finite() { format!("{:.3} s wall", s.wall_seconds) } else { "wall time unknown".into() };
    out.push_str(&format!(
        "{} · policy {} · {} · {} ticks ({:.2} s sim, {wall})\n",
        s.scenario, s.policy, s.engine, s.ticks, s.sim_time
    ));
    if let Some(why) = &s.stopped {
        out.push_str(&format!("did not complete: {why}\n"));
    }
    let header = format!(
        "{:>6} {:>5} {:>10} {:>10} {:>4} {:>8} {:>8} {:>8} {:>7}",
        "id", "kind", "min d [m]", "min η [s]", "LoS", "switches", "arrived", "t goal", "path×"
    );
    out.push_str(&header);
    out.push('\n');
    out.push_str(&"-".repeat(header.chars().count()));
    out.push('\n');
    for v in &s.vehicles {
        out.push_str(&format!(
            "{:>6} {:>5} {:>10} {:>10} {:>4} {:>8} {:>8} {:>8} {:>7}\n",
            v.id,
            if v.cooperative { "uav" } else { "intr" },
            num(v.min_d_tsd, 3),
            num(v.min_eta_sf, 3),
            v.los_events,
            v.mode_switches,
            if v.arrived { "yes" } else { "no" },
            v.time_to_goal.map(|t| format!("{t:.2}")).unwrap_or_else(|| "-".into()),
            num(v.path_ratio, 3),
        ));
    }
    out.push_str(&format!(
        "min separation {} m (vehicles {} m) · LoS events {} · collisions {} · arrived {}/{}\n",
        num(s.min_separation, 3),
        num(s.min_vehicle_separation, 3),
        s.los_events,
        s.collisions,
        s.arrived,
        s.vehicles.iter().filter(|v| v.cooperative).count()
    ));
    let c = &s.commands;
    let dropped: u64 = s.wire_dropped.total();
    if c.missing + c.rejected + c.states_missing + c.states_mismatched + c.late + dropped > 0 {
        // A lockstep run with any of these is no longer equal to `sim`: say so.
        out.push_str(&format!(
            "warning: commands missing {} · rejected {} · late {} · states missing {} · mismatched {} · wire payloads dropped {}\n",
            c.missing, c.rejected, c.late, c.states_missing, c.states_mismatched, dropped
        ));
    }
    out
}
