//! The turn of the relative velocity over a maneuver, to check the paper's
//! (28): it says the relative velocity `W = V_i - V_j` turns by
//! `u_i + u_j = pi/2` under the maneuver. For equal speeds the direction of
//! `v (e(psi_i) - e(psi_j))` is the mean heading plus `pi/2`, so two turns of
//! `u_i` and `u_j` in one sense turn `W` by `(u_i + u_j) / 2`.
//!
//! Measured from a run's tracks and events: for each vehicle pair that a
//! vehicle enters danger with, `W` at the entry tick and at the exit tick
//! (or the last tick both fly), and the signed angle between them.

use crate::model::geometry::wrap_angle;
use crate::model::modes::Other;
use crate::proto::to_world::StateReport;
use crate::record::events::EventKind;
use crate::record::rows::EventRow;
use std::collections::BTreeMap;

/// One maneuver of vehicle `id` against vehicle `other`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maneuver {
    pub id: u32,
    pub other: u32,
    /// Entry and exit ticks.
    pub from: u64,
    pub to: u64,
    /// The signed turn of `W = V_id - V_other` from entry to exit [rad].
    pub rotation: f64,
    /// The turns of the two headings over the same ticks [rad].
    pub turn_own: f64,
    pub turn_other: f64,
}

/// Every maneuver against another vehicle in `events`, with the turn of `W` from `rows`.
pub fn maneuvers(rows: &[StateReport], events: &[EventRow]) -> Vec<Maneuver> {
    let mut state: BTreeMap<(u32, u64), StateReport> = BTreeMap::new();
    for r in rows {
        state.insert((r.id, r.tick), *r);
    }
    let last_tick = rows.iter().map(|r| r.tick).max().unwrap_or(0);
    let mut open: BTreeMap<(u32, u32), u64> = BTreeMap::new();
    let mut windows = Vec::new();
    for e in events {
        let Some(Other::Vehicle(other)) = e.other else { continue };
        match e.kind {
            EventKind::DangerEnter | EventKind::DangerEnterClose => {
                open.entry((e.id, other)).or_insert(e.tick);
            }
            EventKind::DangerExit | EventKind::NeighbourForgotten => {
                if let Some(from) = open.remove(&(e.id, other)) {
                    windows.push((e.id, other, from, e.tick));
                }
            }
            _ => {}
        }
    }
    windows.extend(open.into_iter().map(|((id, other), from)| (id, other, from, last_tick)));
    windows
        .into_iter()
        .filter_map(|(id, other, from, to)| {
            // The last tick at or before `to` at which both still fly.
            let to = (from..=to).rev().find(|t| state.contains_key(&(id, *t)) && state.contains_key(&(other, *t)))?;
            let (a0, b0) = (state.get(&(id, from))?, state.get(&(other, from))?);
            let (a1, b1) = (state[&(id, to)], state[&(other, to)]);
            let w = |a: &StateReport, b: &StateReport| a.kin.velocity() - b.kin.velocity();
            let (w0, w1) = (w(a0, b0), w(&a1, &b1));
            let rotation = wrap_angle(w1.y.atan2(w1.x) - w0.y.atan2(w0.x));
            Some(Maneuver {
                id,
                other,
                from,
                to,
                rotation,
                turn_own: wrap_angle(a1.kin.psi - a0.kin.psi),
                turn_other: wrap_angle(b1.kin.psi - b0.kin.psi),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::Kinematics;
    use crate::model::modes::Mode;
    use std::f64::consts::PI;

    /// A state of vehicle `id` at `tick` with heading `psi` (position and time do not matter here).
    fn row(tick: u64, id: u32, psi: f64) -> StateReport {
        let kin = Kinematics { x: 0.0, y: 0.0, psi, v: 5.0 };
        StateReport { tick, t: 0.0, id, kin, omega: 0.0, mode: Mode::Danger }
    }

    fn event(tick: u64, id: u32, kind: EventKind, other: Other) -> EventRow {
        EventRow { tick, t: 0.0, id, kind, other: Some(other), detail: String::new() }
    }

    #[test]
    fn equal_speeds_turn_the_relative_velocity_by_half_the_sum() {
        // Head-on, both turn by pi/4 in one (world) sense: W turns by pi/4, not pi/2.
        let rows = [row(0, 0, 0.0), row(0, 1, PI), row(10, 0, -PI / 4.0), row(10, 1, PI - PI / 4.0)];
        let events = [
            event(0, 0, EventKind::DangerEnter, Other::Vehicle(1)),
            event(10, 0, EventKind::DangerExit, Other::Vehicle(1)),
        ];
        let m = maneuvers(&rows, &events);
        assert_eq!(m.len(), 1);
        assert!((m[0].rotation + PI / 4.0).abs() < 1e-12, "{m:?}");
        assert!((m[0].turn_own + PI / 4.0).abs() < 1e-12);
        // An obstacle is no vehicle pair; an unclosed window runs to the last tick.
        let events = [
            event(0, 0, EventKind::DangerEnter, Other::Obstacle(0)),
            event(0, 1, EventKind::DangerEnter, Other::Vehicle(0)),
        ];
        let m = maneuvers(&rows, &events);
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].id, m[0].to), (1, 10));
    }
}
