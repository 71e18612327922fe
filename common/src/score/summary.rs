//! `summary.json` (docs/MODEL.md §10): the headline numbers of a run.

use crate::engine::link::{AgePercentiles, LinkStats};
use crate::engine::world_core::{CommandStats, WorldCore};
use crate::model::named::named_enum;
use crate::model::params::PolicyName;
use crate::model::scenario::{Clock, Scenario};
use crate::proto::drops::DropCounts;
use crate::record::metrics::{Metrics, VehicleStats};
use serde::Serialize;

named_enum! {
    /// What flew a run: `summary.json`'s `engine`, the run folder's name, `sweep --engine`.
    Engine {
        /// The in-process reference on a virtual clock (`uavca-world sim`).
        Sim => "sim",
        /// Agent processes over Zenoh (`uavca-world run`, `serve`).
        Run => "run",
        /// Rebuilt from a run folder's rows (`uavca-world summarize`) after its world was killed.
        Rebuilt => "rebuilt",
    }
}

/// Link statistics with delivered-age percentiles [s].
#[derive(Debug, Clone, Default, Serialize)]
pub struct LinkSummary {
    #[serde(flatten)]
    pub counts: LinkStats,
    pub age: AgePercentiles,
}

/// The summary of one run. Infinite numbers serialize as JSON `null`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub policy: PolicyName,
    pub engine: Engine,
    /// The clock that paced the run: `lockstep`, or `realtime` (on a virtual
    /// clock with engine `sim`, on the wall clock with `run`).
    pub clock: Clock,
    /// Did the run fly to its end? `false` for an interrupted, failed or killed run.
    pub completed: bool,
    /// Why the run stopped early (absent when it completed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
    /// Ticks flown (recorded) [-].
    pub ticks: u64,
    pub sim_time: f64,
    /// Minimum over the run of every vehicle's shortest distance (32): vehicle
    /// pairs (centre to centre) and obstacles (to the surface) [m].
    pub min_separation: f64,
    /// Minimum centre distance between two vehicles [m].
    pub min_vehicle_separation: f64,
    /// Entries into `d < R_s`, each pair (vehicle-vehicle or vehicle-obstacle) once per entry.
    pub los_events: u32,
    /// Of those, the entries of pairs with a cooperative vehicle (intruder–obstacle
    /// and intruder–intruder pairs left out: no law of ours flies them).
    pub cooperative_los_events: u32,
    pub collisions: u32,
    /// Cooperative vehicles that reached their goal.
    pub arrived: usize,
    pub all_arrived: bool,
    pub vehicles: Vec<VehicleStats>,
    pub link: LinkSummary,
    pub commands: CommandStats,
    /// Messages dropped by the world, by reason (malformed, wrong version, stale tick, ...).
    pub wire_dropped: DropCounts,
    pub wall_seconds: f64,
    /// What the live view (`--live`) sent its viewers and dropped for them
    /// (absent without a live view).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub live_view: Option<LiveViewStats>,
}

/// The live view's counts over a run: viewers that connected, data messages
/// queued for them, and of those the ones dropped because a viewer read too
/// slowly (its oldest first). The run itself never waits for a viewer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct LiveViewStats {
    pub viewers: u64,
    pub queued: u64,
    pub dropped: u64,
}

/// The books a summary is made from: a live world's, or ones rebuilt from a run folder.
pub struct Books<'a> {
    pub scenario: &'a Scenario,
    pub metrics: &'a Metrics,
    pub ticks: u64,
    pub link: LinkSummary,
    pub commands: CommandStats,
    pub drops: DropCounts,
}

impl Summary {
    /// The summary of a world that flew to its end.
    pub fn new(core: &WorldCore, engine: Engine, wall_seconds: f64) -> Self {
        let link = core.link();
        let books = Books {
            scenario: core.scenario(),
            metrics: core.metrics(),
            ticks: core.tick(),
            link: LinkSummary { counts: link.stats.clone(), age: link.stats.age_percentiles() },
            commands: core.commands().clone(),
            drops: core.drops().clone(),
        };
        Summary::from_books(books, engine, wall_seconds)
    }

    pub fn from_books(books: Books<'_>, engine: Engine, wall_seconds: f64) -> Self {
        let (scenario, m) = (books.scenario, books.metrics);
        let vehicles: Vec<VehicleStats> = m.vehicles().to_vec();
        let coop: Vec<&VehicleStats> = vehicles.iter().filter(|v| v.cooperative).collect();
        let arrived = coop.iter().filter(|v| v.arrived).count();
        Summary {
            scenario: scenario.name.clone(),
            policy: scenario.params.policy,
            engine,
            clock: scenario.sim.clock,
            completed: true,
            stopped: None,
            ticks: books.ticks,
            sim_time: books.ticks as f64 * scenario.sim.dt,
            min_separation: m.min_separation,
            min_vehicle_separation: m.min_vehicle_separation,
            los_events: m.los_events,
            cooperative_los_events: m.cooperative_los_events,
            collisions: m.collisions,
            arrived,
            all_arrived: arrived == coop.len(),
            vehicles,
            link: books.link,
            commands: books.commands,
            wire_dropped: books.drops,
            wall_seconds,
            live_view: None,
        }
    }

    /// The same summary, marked as a run that stopped early, and why.
    pub fn stopped(self, why: impl Into<String>) -> Self {
        Summary { completed: false, stopped: Some(why.into()), ..self }
    }

    /// With the live view's counts.
    pub fn with_live_view(self, live_view: Option<LiveViewStats>) -> Self {
        Summary { live_view, ..self }
    }
}
