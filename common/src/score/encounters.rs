//! Mode switches per encounter: how often a law changes its mind while it
//! avoids. An encounter of a cooperative vehicle opens at the first tick some
//! vehicle or obstacle is within `R_d` of it (centre distance; an obstacle's
//! surface) and closes at the first tick after that when nothing is within
//! `R_d` and the vehicle flies in mode `safe` again: one clean avoidance is
//! two switches (into danger and back), an encounter that needs none costs none.

use crate::model::geometry::Vec2;
use crate::model::modes::Mode;
use crate::model::scenario::Scenario;
use crate::proto::to_world::StateReport;
use std::collections::BTreeMap;

/// The switches of a run's encounters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EncounterSwitches {
    /// Encounters, over every cooperative vehicle.
    pub encounters: u32,
    /// Mode switches made during them.
    pub switches: u32,
    /// The most switches one vehicle made in one encounter.
    pub max: u32,
}

impl EncounterSwitches {
    /// Mean switches per encounter (0 without encounters).
    pub fn mean(&self) -> f64 {
        if self.encounters == 0 {
            0.0
        } else {
            self.switches as f64 / self.encounters as f64
        }
    }

    /// Adds `other` into this one.
    pub fn add(&mut self, other: &EncounterSwitches) {
        self.encounters += other.encounters;
        self.switches += other.switches;
        self.max = self.max.max(other.max);
    }
}

/// One vehicle's walk through its ticks.
#[derive(Debug, Default)]
struct Walk {
    mode: Option<Mode>,
    /// Switches so far in the open encounter.
    open: Option<u32>,
}

impl Walk {
    fn close(&mut self, out: &mut EncounterSwitches) {
        if let Some(n) = self.open.take() {
            out.encounters += 1;
            out.switches += n;
            out.max = out.max.max(n);
        }
    }
}

/// The encounters of the run recorded in `rows` (tick order) and their switches.
pub fn encounter_switches(s: &Scenario, rows: &[StateReport]) -> EncounterSwitches {
    let r_d = s.params.r_detect;
    let obstacles: Vec<(Vec2, f64)> = s.obstacles.iter().map(|o| (o.center(), o.radius)).collect();
    let mut walks: BTreeMap<u32, Walk> = BTreeMap::new();
    let mut out = EncounterSwitches::default();
    for tick in rows.chunk_by(|a, b| a.tick == b.tick) {
        for a in tick.iter().filter(|a| !s.is_intruder(a.id)) {
            let p = a.kin.position();
            let near = tick.iter().any(|b| b.id != a.id && (b.kin.position() - p).norm() < r_d)
                || obstacles.iter().any(|(c, r)| (c - p).norm() - r < r_d);
            let w = walks.entry(a.id).or_default();
            if near && w.open.is_none() {
                w.open = Some(0);
            }
            let switched = w.mode.is_some_and(|m| m != a.mode);
            w.mode = Some(a.mode);
            if let Some(n) = w.open.as_mut() {
                *n += switched as u32;
            }
            if !near && a.mode == Mode::Safe {
                w.close(&mut out);
            }
        }
    }
    for w in walks.values_mut() {
        w.close(&mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(tick: u64, id: u32, x: f64, mode: Mode) -> StateReport {
        StateReport::on_x_axis(id, tick, x, mode)
    }

    #[test]
    fn switches_are_counted_per_vehicle_and_encounter() {
        let s = Scenario::parse(
            "name = \"e\"\n[sim]\ndt = 0.01\nduration = 1.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [50.0, 0.0]\ngoal = [60.0, 0.0]\n",
            &[],
        )
        .unwrap()
        .0;
        use Mode::{Danger as D, Safe as S};
        // Vehicle 1 stays 50 m away, then comes within R_d twice; vehicle 0
        // switches four times in the first encounter and twice in the second.
        let plan: [(f64, Mode); 12] = [
            (50.0, S),
            (2.0, S),
            (2.0, D),
            (2.0, S),
            (2.0, D),
            (9.0, D),
            (9.0, S),
            (9.0, S),
            (2.0, D),
            (2.0, D),
            (9.0, S),
            (9.0, S),
        ];
        let mut rows = Vec::new();
        for (t, &(x1, m0)) in plan.iter().enumerate() {
            rows.push(row(t as u64, 0, 0.0, m0));
            rows.push(row(t as u64, 1, x1, S));
        }
        let e = encounter_switches(&s, &rows);
        // Vehicle 1 is in the same two encounters, without switching.
        assert_eq!(e, EncounterSwitches { encounters: 4, switches: 6, max: 4 });
        assert!((e.mean() - 1.5).abs() < 1e-12);
    }
}
