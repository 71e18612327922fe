//! What a run records, and its text forms: `trajectory.csv`, `events.csv`, `metrics.csv` (docs/MODEL.md §10).
//! Numbers print in their shortest round-trip form (`5.0`, `0.1`, `1e-7`), so
//! they read back to the same f64; formatting them is most of what writing a
//! run folder costs, so it goes through a fast formatter, not `Display`.

use crate::model::dynamics::Kinematics;
use crate::model::modes::{Mode, Other};
use crate::record::events::EventKind;
use crate::record::metrics::Sample;
use std::fmt::Write;

/// One `trajectory.csv` row: the state at `tick` and the saturated command
/// that drives it to `tick + 1`. These are exactly the fields of a state
/// report, so it is one: the row of a tick is what the link carried for it.
pub type TrajectoryRow = crate::proto::to_world::StateReport;

/// One `events.csv` row.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    pub tick: u64,
    pub t: f64,
    pub id: u32,
    pub kind: EventKind,
    /// The other party of a pair event (a vehicle, or obstacle `k`); `None`
    /// for an event of the vehicle alone. Written as its id, `obstacle<k>`, or empty.
    pub other: Option<Other>,
    pub detail: String,
}

pub const TRAJECTORY_HEADER: &str = "tick,t,id,x,y,psi,v,omega,mode";
pub const EVENTS_HEADER: &str = "tick,t,id,kind,other,detail";
pub const METRICS_HEADER: &str = "tick,t,id,d_tsd,eta_sf,nearest";

/// Appends `x` in its shortest round-trip form (`NaN`, `inf`, `-inf` as Rust prints them).
fn push_f64(out: &mut String, x: f64) {
    out.push_str(zmij::Buffer::new().format(x));
}

fn push_int(out: &mut String, x: impl itoa::Integer) {
    out.push_str(itoa::Buffer::new().format(x));
}

/// Appends one `trajectory.csv` line.
pub fn push_trajectory_row(out: &mut String, r: &TrajectoryRow) {
    let k = &r.kin;
    push_int(out, r.tick);
    out.push(',');
    push_f64(out, r.t);
    out.push(',');
    push_int(out, r.id);
    for x in [k.x, k.y, k.psi, k.v, r.omega] {
        out.push(',');
        push_f64(out, x);
    }
    out.push(',');
    out.push_str(r.mode.as_str());
    out.push('\n');
}

/// Appends one `events.csv` line.
pub fn push_event_row(out: &mut String, e: &EventRow) {
    let _ = write!(out, "{},{},{},{},", e.tick, e.t, e.id, e.kind);
    if let Some(other) = e.other {
        // An id or `obstacle<k>`: nothing a CSV field would need to quote.
        let _ = write!(out, "{other}");
    }
    let _ = writeln!(out, ",{}", csv_field(&e.detail));
}

/// Appends one `metrics.csv` line.
pub fn push_metric_row(out: &mut String, s: &Sample) {
    push_int(out, s.tick);
    out.push(',');
    push_f64(out, s.t);
    out.push(',');
    push_int(out, s.id);
    for x in [s.d_tsd, s.eta_sf] {
        out.push(',');
        push_f64(out, x);
    }
    out.push(',');
    if let Some(o) = s.nearest {
        let _ = write!(out, "{o}");
    }
    out.push('\n');
}

fn csv_text<T>(header: &str, rows: &[T], per_row: usize, push: fn(&mut String, &T)) -> String {
    let mut out = String::with_capacity(rows.len() * per_row + 64);
    out.push_str(header);
    out.push('\n');
    for r in rows {
        push(&mut out, r);
    }
    out
}

pub fn trajectory_csv(rows: &[TrajectoryRow]) -> String {
    csv_text(TRAJECTORY_HEADER, rows, 96, push_trajectory_row)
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
    csv_text(EVENTS_HEADER, rows, 48, push_event_row)
}

pub fn metrics_csv(samples: &[Sample]) -> String {
    csv_text(METRICS_HEADER, samples, 48, push_metric_row)
}

/// A record file that does not read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    #[error("line 1: expected the header `{expected}`, found `{found}`")]
    Header { expected: &'static str, found: String },
    #[error("line {line}: field `{field}` = `{value}`: expected {expected}")]
    Field { line: usize, field: &'static str, value: String, expected: &'static str },
}

/// The fields of one line, for the columns that never hold a comma.
struct Line<'a> {
    number: usize,
    fields: Vec<&'a str>,
}

impl Line<'_> {
    fn get<T: std::str::FromStr>(
        &self,
        k: usize,
        field: &'static str,
        expected: &'static str,
    ) -> Result<T, RecordError> {
        self.get_with(k, field, expected, |v| v.parse().ok())
    }

    /// Field `k` read by `parse`; `None` is refused naming the field, its value and `expected`.
    fn get_with<T>(
        &self,
        k: usize,
        field: &'static str,
        expected: &'static str,
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<T, RecordError> {
        let value = self.fields.get(k).copied().unwrap_or("");
        parse(value).ok_or_else(|| RecordError::Field { line: self.number, field, value: value.to_string(), expected })
    }
}

/// The lines after `header`; a last line cut short by a crash (no newline) is left out.
fn lines<'a>(text: &'a str, header: &'static str, columns: usize) -> Result<Vec<Line<'a>>, RecordError> {
    let complete = match text.rfind('\n') {
        Some(end) => &text[..=end],
        None => "",
    };
    let mut it = complete.lines();
    let found = it.next().unwrap_or("");
    if found != header {
        return Err(RecordError::Header { expected: header, found: found.to_string() });
    }
    Ok(it.enumerate().map(|(k, l)| Line { number: k + 2, fields: l.splitn(columns, ',').collect() }).collect())
}

/// Reads `trajectory.csv` back (the complete lines only).
pub fn read_trajectory_csv(text: &str) -> Result<Vec<TrajectoryRow>, RecordError> {
    lines(text, TRAJECTORY_HEADER, 9)?
        .iter()
        .map(|l| {
            let number = "a number";
            let mode = l.get_with(8, "mode", "safe or danger", Mode::parse)?;
            Ok(TrajectoryRow {
                tick: l.get(0, "tick", "a tick number")?,
                t: l.get(1, "t", number)?,
                id: l.get(2, "id", "a vehicle id")?,
                kin: Kinematics {
                    x: l.get(3, "x", number)?,
                    y: l.get(4, "y", number)?,
                    psi: l.get(5, "psi", number)?,
                    v: l.get(6, "v", number)?,
                },
                omega: l.get(7, "omega", number)?,
                mode,
            })
        })
        .collect()
}

/// Reads the `tick,t,id,kind` columns of `events.csv` back (the complete lines only).
pub fn read_event_kinds(text: &str) -> Result<Vec<(u64, f64, u32, EventKind)>, RecordError> {
    lines(text, EVENTS_HEADER, 5)?
        .iter()
        .map(|l| {
            let kind = l.get_with(3, "kind", "an event kind", EventKind::parse)?;
            Ok((l.get(0, "tick", "a tick number")?, l.get(1, "t", "a number")?, l.get(2, "id", "a vehicle id")?, kind))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(metrics_csv(&[s]).contains(",2.0,inf,"), "{}", metrics_csv(&[s]));
        let e = EventRow { tick: 0, t: 0.0, id: 0, kind: EventKind::Arrived, other: None, detail: "a, b".into() };
        assert!(events_csv(std::slice::from_ref(&e)).contains("\"a, b\""));
        assert_eq!(read_trajectory_csv(&text).unwrap(), vec![row]);
        assert_eq!(read_event_kinds(&events_csv(&[e])).unwrap(), vec![(0, 0.0, 0, EventKind::Arrived)]);
    }

    #[test]
    fn a_line_cut_short_is_left_out_and_a_bad_field_is_named() {
        let row = |tick| TrajectoryRow {
            tick,
            t: tick as f64 * 0.1,
            id: 2,
            kin: Kinematics { x: 1.0, y: 2.0, psi: 0.5, v: 1.0 },
            omega: 0.0,
            mode: Mode::Safe,
        };
        let text = trajectory_csv(&[row(0), row(1)]);
        let cut = &text[..text.len() - 5];
        assert_eq!(read_trajectory_csv(cut).unwrap(), vec![row(0)]);
        let bad = text.replacen("0.5", "north", 1);
        let e = read_trajectory_csv(&bad).unwrap_err();
        assert_eq!(e, RecordError::Field { line: 2, field: "psi", value: "north".into(), expected: "a number" });
        assert!(matches!(read_trajectory_csv("tick,x\n"), Err(RecordError::Header { .. })));
    }
}
