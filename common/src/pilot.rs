//! The agent's core: what one vehicle knows and decides, tick by tick.
//!
//! The in-process reference and the `uavca-agent` process both drive this
//! same type, so the distributed run equals the reference by construction.

use crate::dynamics::{integrate, Command, Kinematics};
use crate::geometry::Vec2;
use crate::messages::{CommandReply, StateReport, Truth};
use crate::modes::Mode;
use crate::policy::{policy_for, Memory, Neighbour, Policy, Situation};
use crate::scenario::{Obstacle, Scenario};
use std::collections::BTreeMap;

/// Why a pilot could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PilotError {
    #[error("vehicle id {id} is not in scenario `{scenario}` (its vehicles: {known:?})")]
    UnknownId { id: u32, scenario: String, known: Vec<u32> },
}

/// Advances a route index past every waypoint already within `goal_radius`
/// (never past the last: reaching that is arrival). Shared by world and agent.
pub fn advance_waypoint(route: &[Vec2], mut index: usize, p: Vec2, goal_radius: f64) -> usize {
    while index + 1 < route.len() && (route[index] - p).norm() <= goal_radius {
        index += 1;
    }
    index
}

/// Delay compensation (docs/MODEL.md §7): the neighbour's state extrapolated from its
/// stamped time to `now` under its reported speed, heading and turn rate.
pub fn extrapolate(report: &StateReport, now: f64) -> Kinematics {
    let age = now - report.t;
    if age > 0.0 {
        integrate(&report.kin, &Command { omega: report.omega, v: report.kin.v }, age)
    } else {
        report.kin
    }
}

/// One vehicle's avoidance brain.
pub struct Pilot {
    id: u32,
    scenario: Scenario,
    route: Vec<Vec2>,
    policy: Box<dyn Policy>,
    memory: Memory,
    /// Newest state heard from each neighbour.
    heard: BTreeMap<u32, StateReport>,
    own: Option<Truth>,
    /// Truths and neighbour states dropped for a tick that makes no sense.
    dropped: u64,
    mode: Mode,
}

impl Pilot {
    pub fn new(scenario: &Scenario, id: u32) -> Result<Self, PilotError> {
        let spec = scenario.vehicle(id).ok_or_else(|| PilotError::UnknownId {
            id,
            scenario: scenario.name.clone(),
            known: scenario.vehicle_ids(),
        })?;
        Ok(Pilot {
            id,
            route: spec.route.clone(),
            policy: policy_for(scenario.params.policy),
            memory: Memory::default(),
            heard: BTreeMap::new(),
            own: None,
            dropped: 0,
            mode: Mode::Safe,
            scenario: scenario.clone(),
        })
    }

    pub fn id(&self) -> u32 {
        self.id
    }

    /// Messages dropped for a tick that makes no sense (stale truths, states from the future).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Phase 1: the vehicle's own state arrives; answer with the state it announces.
    pub fn on_truth(&mut self, truth: &Truth) -> StateReport {
        // Truths that are not newer than the last one make no sense: ignore them.
        if self.own.is_some_and(|o| truth.tick <= o.tick) {
            self.dropped += 1;
        } else {
            self.own = Some(*truth);
        }
        truth.report(self.mode)
    }

    /// Phase 2: the link's deliveries for this tick arrive; decide the command
    /// for the tick of the last truth. `None` before any truth has come.
    pub fn on_picture(&mut self, states: &[StateReport]) -> Option<CommandReply> {
        let own = self.own?;
        for s in states {
            // Our own echo, or a state from beyond the next tick (a tick that
            // makes no sense): dropped and counted. One tick ahead is normal in
            // realtime, where a neighbour's state can beat our own truth.
            if s.id == self.id || s.tick > own.tick + 1 {
                self.dropped += (s.id != self.id) as u64;
                continue;
            }
            match self.heard.get(&s.id) {
                Some(old) if old.tick >= s.tick => {}
                _ => {
                    self.heard.insert(s.id, *s);
                }
            }
        }
        let p = &self.scenario.params;
        // Forget neighbours not heard from for `stale_after` (docs/MODEL.md §5).
        let stale_after = p.stale_after;
        self.heard.retain(|_, s| own.t - s.t <= stale_after + 1e-9);
        let neighbours: Vec<Neighbour> = self
            .heard
            .values()
            .map(|s| Neighbour {
                id: s.id,
                kin: if p.compensate { extrapolate(s, own.t) } else { s.kin },
                cooperative: !self.scenario.is_intruder(s.id),
            })
            .filter(|n| (n.kin.position() - own.kin.position()).norm() < p.r_detect)
            .collect();
        let obstacles: &[Obstacle] = &self.scenario.obstacles;
        let situation = Situation {
            id: self.id,
            own: own.kin,
            target: self.route[(own.waypoint as usize).min(self.route.len() - 1)],
            neighbours: &neighbours,
            obstacles,
            params: p,
        };
        let decision = self.policy.decide(&situation, &mut self.memory);
        self.mode = decision.mode;
        Some(CommandReply { tick: own.tick, id: self.id, decision })
    }
}
