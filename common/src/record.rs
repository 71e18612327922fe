//! What a run records, and its text forms: `trajectory.csv`, `events.csv`, `metrics.csv` (docs/MODEL.md §10).
//! Numbers print in Rust's shortest round-trip form, so they read back to the same f64.

use crate::events::EventKind;
use crate::metrics::Sample;
use std::fmt::Write;

/// One `trajectory.csv` row: the state at `tick` and the saturated command
/// that drives it to `tick + 1`. These are exactly the fields of a state
/// report, so it is one: the row of a tick is what the link carried for it.
pub type TrajectoryRow = crate::messages::StateReport;

/// One `events.csv` row.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    pub tick: u64,
    pub t: f64,
    pub id: u32,
    pub kind: EventKind,
    /// The other vehicle's id, `obstacle<k>`, or empty.
    pub other: String,
    pub detail: String,
}

pub const TRAJECTORY_HEADER: &str = "tick,t,id,x,y,psi,v,omega,mode";
pub const EVENTS_HEADER: &str = "tick,t,id,kind,other,detail";
pub const METRICS_HEADER: &str = "tick,t,id,d_tsd,eta_sf,nearest";

pub fn trajectory_csv(rows: &[TrajectoryRow]) -> String {
    let mut out = String::with_capacity(rows.len() * 96 + 64);
    out.push_str(TRAJECTORY_HEADER);
    out.push('\n');
    for r in rows {
        let k = &r.kin;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            r.tick,
            r.t,
            r.id,
            k.x,
            k.y,
            k.psi,
            k.v,
            r.omega,
            r.mode.as_str()
        );
    }
    out
}

/// Quotes a CSV field when it needs it.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

pub fn events_csv(rows: &[EventRow]) -> String {
    let mut out = String::from(EVENTS_HEADER);
    out.push('\n');
    for e in rows {
        let _ =
            writeln!(out, "{},{},{},{},{},{}", e.tick, e.t, e.id, e.kind, csv_field(&e.other), csv_field(&e.detail));
    }
    out
}

pub fn metrics_csv(samples: &[Sample]) -> String {
    let mut out = String::with_capacity(samples.len() * 48 + 64);
    out.push_str(METRICS_HEADER);
    out.push('\n');
    for s in samples {
        let nearest = s.nearest.map(|o| o.to_string()).unwrap_or_default();
        let _ = writeln!(out, "{},{},{},{},{},{}", s.tick, s.t, s.id, s.d_tsd, s.eta_sf, nearest);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Kinematics;
    use crate::modes::Mode;

    #[test]
    fn numbers_round_trip_and_inf_prints() {
        let row = TrajectoryRow {
            tick: 3,
            t: 0.03,
            id: 1,
            kin: Kinematics { x: 0.1 + 0.2, y: -1e-17, psi: std::f64::consts::PI, v: 5.0 },
            omega: -5.0,
            mode: Mode::Danger,
        };
        let text = trajectory_csv(&[row]);
        let line = text.lines().nth(1).unwrap();
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[3].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(f[4].parse::<f64>().unwrap(), -1e-17);
        assert_eq!(f[5].parse::<f64>().unwrap(), std::f64::consts::PI);
        assert_eq!(f[8], "danger");
        let s = Sample { tick: 0, t: 0.0, id: 0, d_tsd: 2.0, eta_sf: f64::INFINITY, nearest: None };
        assert!(metrics_csv(&[s]).contains(",2,inf,"));
        let e =
            EventRow { tick: 0, t: 0.0, id: 0, kind: EventKind::Arrived, other: String::new(), detail: "a, b".into() };
        assert!(events_csv(&[e]).contains("\"a, b\""));
    }
}
