//! The scenario schema (docs/MODEL.md §8): the file as written, the validated
//! scenario, and their one error type.
//!
//! A scenario file is TOML; unknown keys are refused, and every default lives
//! in one place: the `Default` impls here and in [`crate::model::params`].

use crate::model::geometry::Vec2;
use crate::model::params::Params;
use serde::{Deserialize, Serialize};

/// Intruders without an explicit `id` number on from here, or from just
/// after the largest vehicle id when that is larger ([`intruder_id_base`]).
/// An intruder is an intruder by its kind (`[[intruders]]`), never by its id.
pub const INTRUDER_ID_BASE: u32 = 1000;

/// Where the default intruder ids start: 1000, as in every file written
/// before vehicle ids could reach it, or just after the largest vehicle id
/// (`None` when that is the largest id there is).
pub fn intruder_id_base(vehicle_ids: impl IntoIterator<Item = u32>) -> Option<u32> {
    let largest = vehicle_ids.into_iter().max().unwrap_or(0);
    largest.checked_add(1).map(|after| after.max(INTRUDER_ID_BASE))
}

/// The default id of intruder `index`, if there is one.
pub(crate) fn default_intruder_id(base: Option<u32>, index: usize) -> Option<u32> {
    base?.checked_add(u32::try_from(index).ok()?)
}

/// Why a scenario was refused. Every variant names the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("scenario is not valid TOML: {0}")]
    Syntax(String),
    #[error("{key}: {message}")]
    Schema { key: String, message: String },
    #[error("{key} = {value}: {expected}")]
    Invalid { key: String, value: String, expected: String },
    #[error("override `{0}`: expected KEY=VALUE, e.g. params.policy=none")]
    OverrideSyntax(String),
}

/// The clock a run is paced by (docs/MODEL.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Clock {
    /// Deterministic ticks of one round trip each; the default for experiments.
    Lockstep,
    /// The world ticks on the wall clock at `dt`.
    Realtime,
}

/// How neighbour states travel (docs/MODEL.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinkMode {
    /// Through the world, with injected delay, jitter and loss.
    Relay,
    /// Agent to agent over Zenoh (realtime only): the real network is the delay.
    Direct,
}

/// `[sim]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sim {
    /// Tick length [s]; required.
    pub dt: f64,
    /// Stop after this much sim time, or when every cooperative vehicle arrived [s]; required.
    pub duration: f64,
    /// Default `lockstep`.
    #[serde(default = "default_clock")]
    pub clock: Clock,
    /// Seed of the link model and generators; default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// In-process realtime only: how long each agent takes to answer a
    /// message, in virtual time [s]; default 0 (docs/MODEL.md §7).
    #[serde(default)]
    pub turnaround: f64,
}

fn default_clock() -> Clock {
    Clock::Lockstep
}
fn default_seed() -> u64 {
    1
}

/// `[link]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Link {
    /// Default `relay`.
    pub mode: LinkMode,
    /// Constant delay [s]; lockstep rounds to whole ticks; default 0.
    pub delay: f64,
    /// Uniform extra delay in `[0, jitter]` [s]; default 0.
    pub jitter: f64,
    /// Probability that a state is dropped; default 0.
    pub loss: f64,
}

impl Default for Link {
    fn default() -> Self {
        Link { mode: LinkMode::Relay, delay: 0.0, jitter: 0.0, loss: 0.0 }
    }
}

/// `[[vehicles]]` as written: a cooperative UAV, flown by its own agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    pub id: u32,
    pub start: [f64; 2],
    /// The goal; give either this or `waypoints`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<[f64; 2]>,
    /// Waypoints flown in order, the last one the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<[f64; 2]>>,
    /// Initial heading [rad]; default: towards the first waypoint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

/// `[[obstacles]]`: a static disc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    pub center: [f64; 2],
    /// Default 0: a point obstacle, as in the paper.
    #[serde(default)]
    pub radius: f64,
}

impl Obstacle {
    pub fn center(&self) -> Vec2 {
        Vec2::new(self.center[0], self.center[1])
    }
}

/// `[[intruders]]` as written: scripted, non-cooperative, straight from start to goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntruderSpec {
    /// Default `1000 + index`, or (largest vehicle id + 1) + index when that is larger.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<u32>,
    pub start: [f64; 2],
    pub goal: [f64; 2],
    /// Default `params.speed`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

/// A scenario file as written, before validation: what serde reads and writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    pub sim: Sim,
    #[serde(default)]
    pub params: Params,
    #[serde(default)]
    pub link: Link,
    pub vehicles: Vec<VehicleSpec>,
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    #[serde(default)]
    pub intruders: Vec<IntruderSpec>,
}

impl ScenarioFile {
    /// The file as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario file always serializes")
    }
}

/// A cooperative vehicle of a validated scenario: every default resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub id: u32,
    pub start: Vec2,
    /// The waypoints in order, the last one the goal; never empty.
    pub route: Vec<Vec2>,
    /// Initial heading [rad], in (-pi, pi].
    pub heading: f64,
}

impl Vehicle {
    pub fn goal(&self) -> Vec2 {
        self.route[self.route.len() - 1]
    }

    /// The heading a vehicle starts with when none is given: at its first waypoint.
    pub fn default_heading(&self) -> f64 {
        heading_towards(self.start, self.route[0])
    }
}

/// The heading from `from` to `to`, in (-pi, pi].
pub(crate) fn heading_towards(from: Vec2, to: Vec2) -> f64 {
    let d = to - from;
    crate::model::geometry::wrap_angle(d.y.atan2(d.x))
}

/// A scripted intruder of a validated scenario: every default resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Intruder {
    pub id: u32,
    pub start: Vec2,
    pub goal: Vec2,
    pub speed: f64,
}

/// A validated scenario. Build it with [`Scenario::load`] (or [`Scenario::parse`]);
/// it has no optional field left: after validation nothing re-checks.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub sim: Sim,
    pub params: Params,
    pub link: Link,
    pub vehicles: Vec<Vehicle>,
    pub obstacles: Vec<Obstacle>,
    pub intruders: Vec<Intruder>,
}

impl Scenario {
    /// The scenario as a file with every default written out: what `scenario.toml` holds.
    pub fn to_file(&self) -> ScenarioFile {
        let pair = |p: Vec2| [p.x, p.y];
        let base = intruder_id_base(self.vehicles.iter().map(|v| v.id));
        ScenarioFile {
            name: self.name.clone(),
            sim: self.sim.clone(),
            params: self.params.clone(),
            link: self.link.clone(),
            vehicles: self
                .vehicles
                .iter()
                .map(|v| VehicleSpec {
                    id: v.id,
                    start: pair(v.start),
                    goal: (v.route.len() == 1).then(|| pair(v.route[0])),
                    waypoints: (v.route.len() > 1).then(|| v.route.iter().map(|p| pair(*p)).collect()),
                    // Derived defaults stay derived, so an override of what they derive from applies.
                    heading: (v.heading != v.default_heading()).then_some(v.heading),
                })
                .collect(),
            obstacles: self.obstacles.clone(),
            intruders: self
                .intruders
                .iter()
                .enumerate()
                .map(|(i, t)| IntruderSpec {
                    id: (Some(t.id) != default_intruder_id(base, i)).then_some(t.id),
                    start: pair(t.start),
                    goal: pair(t.goal),
                    speed: (t.speed != self.params.speed).then_some(t.speed),
                })
                .collect(),
        }
    }

    /// The scenario as TOML with every default written out: what `scenario.toml` holds.
    pub fn to_toml(&self) -> String {
        self.to_file().to_toml()
    }

    /// Number of ticks the run lasts at most.
    pub fn ticks(&self) -> u64 {
        (self.sim.duration / self.sim.dt - 1e-9).ceil().max(0.0) as u64
    }

    /// Ids of the cooperative vehicles, in scenario order.
    pub fn vehicle_ids(&self) -> Vec<u32> {
        self.vehicles.iter().map(|v| v.id).collect()
    }

    pub fn vehicle(&self, id: u32) -> Option<&Vehicle> {
        self.vehicles.iter().find(|v| v.id == id)
    }

    /// The scenario as vehicle `id`'s agent needs it: every other cooperative
    /// vehicle left out (a pilot keeps only its own route; neighbours reach
    /// it as states), so the manifest of a fleet of N costs O(1), not O(N),
    /// to send and parse. `None` if `id` is not a cooperative vehicle.
    pub fn for_vehicle(&self, id: u32) -> Option<Scenario> {
        let own = self.vehicle(id)?.clone();
        Some(Scenario { vehicles: vec![own], ..self.clone_without_vehicles() })
    }

    fn clone_without_vehicles(&self) -> Scenario {
        Scenario {
            name: self.name.clone(),
            sim: self.sim.clone(),
            params: self.params.clone(),
            link: self.link.clone(),
            vehicles: Vec::new(),
            obstacles: self.obstacles.clone(),
            intruders: self.intruders.clone(),
        }
    }

    /// Is this id a scripted, non-cooperative intruder?
    pub fn is_intruder(&self, id: u32) -> bool {
        self.intruders.iter().any(|t| t.id == id)
    }
}
