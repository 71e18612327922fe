//! Rebuilds a run's books from its records on disk (`uavca-world summarize`):
//! a run killed before it could write `summary.json` still gets one, scored
//! with the same (32)–(33) over the rows that reached the disk.

use crate::engine::world_core::{registry, CommandStats};
use crate::model::dynamics::{integrate, Command};
use crate::model::modes::Mode;
use crate::model::scenario::Scenario;
use crate::record::events::EventKind;
use crate::record::metrics::{Metrics, Present};
use crate::record::rows::TrajectoryRow;

/// The books rebuilt from `trajectory.csv` and `events.csv`.
#[derive(Debug, Clone)]
pub struct Rescored {
    pub metrics: Metrics,
    /// Ticks with rows on disk.
    pub ticks: u64,
    /// Counted from the events (`command_missing`, ...).
    pub commands: CommandStats,
}

/// Rows that do not belong to their scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RescoreError {
    #[error("the row of tick {tick} is of vehicle {id}, which the scenario does not have")]
    UnknownVehicle { tick: u64, id: u32 },
}

/// Scores `rows` (in tick order, as `trajectory.csv` holds them) and counts
/// `events` (`(tick, t, id, kind)`) the way the world did while it flew.
/// A row of a vehicle the scenario does not have is refused (the metrics
/// score only registered vehicles).
pub fn rescore(
    scenario: &Scenario,
    rows: &[TrajectoryRow],
    events: &[(u64, f64, u32, EventKind)],
) -> Result<Rescored, RescoreError> {
    let p = &scenario.params;
    let dt = scenario.sim.dt;
    let mut metrics = Metrics::new(p.r_safe, p.wingspan, dt, &registry(scenario));
    if let Some(r) = rows.iter().find(|r| metrics.vehicle(r.id).is_none()) {
        return Err(RescoreError::UnknownVehicle { tick: r.tick, id: r.id });
    }
    let mut commands = CommandStats::default();
    for &(_, t, id, kind) in events {
        match kind {
            EventKind::Arrived => metrics.arrived(id, t),
            EventKind::CommandMissing => commands.missing += 1,
            EventKind::CommandRejected => commands.rejected += 1,
            EventKind::StateMissing => commands.states_missing += 1,
            EventKind::StateMismatch => commands.states_mismatched += 1,
            EventKind::CommandLate => commands.late += 1,
            _ => {}
        }
    }
    let ticks: Vec<&[TrajectoryRow]> = rows.chunk_by(|a, b| a.tick == b.tick).collect();
    for (k, tick) in ticks.iter().enumerate() {
        let present: Vec<Present> =
            tick.iter().map(|r| Present { id: r.id, p: r.kin.position(), v: r.kin.velocity() }).collect();
        let modes: Vec<Mode> = tick.iter().map(|r| r.mode).collect();
        metrics.observe(tick[0].tick, tick[0].t, &present, &modes, &scenario.obstacles);
        let next = ticks.get(k + 1).copied().unwrap_or(&[]);
        for r in tick.iter() {
            // The speed in force is the one the next row reports; the last row keeps its own.
            let v = next.iter().find(|n| n.id == r.id).map_or(r.kin.v, |n| n.kin.v);
            let to = integrate(&r.kin, &Command { omega: r.omega, v }, dt);
            metrics.flown(r.id, (to.position() - r.kin.position()).norm(), r.omega);
        }
    }
    metrics.finish(p.goal_radius);
    Ok(Rescored { metrics, ticks: ticks.last().map_or(0, |t| t[0].tick + 1), commands })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::flight::Flight;
    use crate::model::scenario::Scenario;
    use crate::record::rows::read_event_kinds;
    use crate::record::rows::{events_csv, read_trajectory_csv, trajectory_csv};

    fn paper(name: &str) -> Scenario {
        let path = format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        Scenario::load(&std::fs::read_to_string(path).unwrap(), &[]).unwrap().scenario
    }

    #[test]
    fn the_books_rebuilt_from_the_records_are_the_books_of_the_flight() {
        for name in ["paper-5.1.toml", "paper-5.2.toml", "crossing-90.toml"] {
            let s = paper(name);
            let core = Flight::new(&s).in_process().unwrap();
            let rows = read_trajectory_csv(&trajectory_csv(core.rows())).unwrap();
            let events = read_event_kinds(&events_csv(core.events())).unwrap();
            let r = rescore(&s, &rows, &events).unwrap();
            let (m, want) = (&r.metrics, core.metrics());
            assert_eq!(r.ticks, core.tick(), "{name}");
            assert_eq!(m.min_separation, want.min_separation, "{name}");
            assert_eq!(m.los_events, want.los_events, "{name}");
            assert_eq!(m.collisions, want.collisions, "{name}");
            assert_eq!(&r.commands, core.commands(), "{name}");
            for v in want.vehicles() {
                let got = m.vehicle(v.id).expect("a rescored vehicle");
                assert_eq!(
                    (got.arrived, got.time_to_goal, got.mode_switches),
                    (v.arrived, v.time_to_goal, v.mode_switches)
                );
                assert!(
                    (got.path_ratio - v.path_ratio).abs() < 1e-9,
                    "{name} {}: {} vs {}",
                    v.id,
                    got.path_ratio,
                    v.path_ratio
                );
            }
        }
    }

    #[test]
    fn a_prefix_of_the_rows_scores_as_a_shorter_run() {
        let s = paper("paper-5.2.toml");
        let core = Flight::new(&s).in_process().unwrap();
        let half: Vec<TrajectoryRow> = core.rows().iter().filter(|r| r.tick < 100).copied().collect();
        let r = rescore(&s, &half, &[]).unwrap();
        assert_eq!(r.ticks, 100);
        assert!(r.metrics.min_separation >= core.metrics().min_separation);
        assert!(r.metrics.vehicles().iter().all(|v| !v.arrived));
    }

    #[test]
    fn a_row_of_a_vehicle_the_scenario_does_not_have_is_refused() {
        let s = paper("paper-5.2.toml");
        let core = Flight::new(&s).in_process().unwrap();
        let mut rows: Vec<TrajectoryRow> = core.rows().iter().filter(|r| r.tick < 3).copied().collect();
        assert!(rescore(&s, &rows, &[]).is_ok());
        rows[4].id = 777;
        let e = rescore(&s, &rows, &[]).unwrap_err();
        assert_eq!(e, RescoreError::UnknownVehicle { tick: rows[4].tick, id: 777 });
        assert!(e.to_string().contains("vehicle 777"), "{e}");
    }
}
