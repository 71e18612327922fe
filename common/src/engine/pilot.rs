//! The agent's core: what one vehicle knows and decides, tick by tick.
//!
//! The in-process reference and the `uavca-agent` process both drive this
//! same type, so the distributed run equals the reference by construction.

use crate::model::dynamics::{integrate, Command, Kinematics};
use crate::model::geometry::Vec2;
use crate::model::modes::Mode;
use crate::model::params::Params;
use crate::model::policy::{policy_for, Memory, Neighbour, Policy, Situation};
use crate::model::scenario::{Obstacle, Scenario};
use crate::proto::drops::{DropCounts, DropReason};
use crate::proto::to_agent::Truth;
use crate::proto::to_world::{CommandReply, StateReport};
use std::collections::BTreeSet;
use std::sync::Arc;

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

/// What a pilot needs of its scenario, the same for every vehicle of it. Not
/// the other vehicles: a fleet of N pilots holding a copy each would hold N²
/// of them. An in-process fleet's pilots share one ([`Airspace::of`]), not a
/// copy each of the parameters, obstacles and intruders.
pub struct Airspace {
    params: Params,
    dt: f64,
    ticks: u64,
    obstacles: Vec<Obstacle>,
    intruders: BTreeSet<u32>,
}

impl Airspace {
    /// The airspace of `scenario`, to share among its pilots.
    pub fn of(scenario: &Scenario) -> Arc<Airspace> {
        Arc::new(Airspace {
            params: scenario.params.clone(),
            dt: scenario.sim.dt,
            ticks: scenario.ticks(),
            obstacles: scenario.obstacles.clone(),
            intruders: scenario.intruders.iter().map(|t| t.id).collect(),
        })
    }
}

/// Is a state stamped at `t` still fresh at `now`? Neighbours not heard
/// from for `stale_after` are forgotten (docs/MODEL.md §5).
fn fresh(now: f64, t: f64, stale_after: f64) -> bool {
    now - t <= stale_after + 1e-9
}

/// One vehicle's avoidance brain.
pub struct Pilot {
    id: u32,
    airspace: Arc<Airspace>,
    route: Vec<Vec2>,
    policy: Box<dyn Policy>,
    memory: Memory,
    /// Newest state heard from each neighbour, by id: a short list kept in
    /// one piece (a map's nodes, one allocation each, cost a cache miss per
    /// vehicle and tick in a fleet of thousands).
    heard: Vec<StateReport>,
    own: Option<Truth>,
    /// Truths, pictures and neighbour states dropped for a tick that makes no sense.
    drops: DropCounts,
    mode: Mode,
    /// Every neighbour ever heard: tells a neighbour heard again from a new one.
    known: BTreeSet<u32>,
    /// What the last picture changed in `heard` (cleared by the next one).
    roster: Vec<RosterChange>,
}

/// A change in the neighbours a pilot holds, for the agent to log: a
/// partition shows up as its neighbours forgetting it and hearing it again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RosterChange {
    /// First state heard from `id`.
    Heard { id: u32 },
    /// `id` was not heard for more than `stale_after`: forgotten at sim time
    /// `at`. `silent` is the age of its newest state then [s].
    Forgotten { id: u32, silent: f64, at: f64 },
    /// `id`, once forgotten, is heard again at sim time `at`.
    HeardAgain { id: u32, at: f64 },
}

/// The longest jump forward a truth may make [s]: a vehicle may miss ticks
/// (a partition, a slow host), but a truth from further ahead is nonsense, and
/// adopting it would make the pilot drop every real truth until then.
const MAX_TRUTH_JUMP_SECONDS: f64 = 10.0;

impl Pilot {
    pub fn new(scenario: &Scenario, id: u32) -> Result<Self, PilotError> {
        Pilot::in_airspace(scenario, id, Airspace::of(scenario))
    }

    /// [`Pilot::new`] in `airspace`, which must be [`Airspace::of`] `scenario`.
    pub fn in_airspace(scenario: &Scenario, id: u32, airspace: Arc<Airspace>) -> Result<Self, PilotError> {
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
            heard: Vec::new(),
            own: None,
            drops: DropCounts::default(),
            mode: Mode::Safe,
            known: BTreeSet::new(),
            roster: Vec::new(),
            airspace,
        })
    }

    pub fn id(&self) -> u32 {
        self.id
    }

    /// Messages dropped for a tick or a time that makes no sense, by reason.
    pub fn drops(&self) -> &DropCounts {
        &self.drops
    }

    /// Neighbours heard, forgotten and heard again by the last picture, once:
    /// taken, they are gone (and the next picture replaces what is not taken).
    pub fn take_roster_changes(&mut self) -> Vec<RosterChange> {
        std::mem::take(&mut self.roster)
    }

    /// Sim time of `tick`, as the world stamps it.
    fn time_of(&self, tick: u64) -> f64 {
        tick as f64 * self.airspace.dt
    }

    /// Is `truth` one this vehicle can expect next? Newer than the last one,
    /// not beyond the run, not an implausible jump ahead, and stamped with the
    /// sim time of its tick. Anything else is dropped, never adopted.
    fn check_truth(&self, truth: &Truth) -> Result<(), DropReason> {
        if truth.id != self.id {
            return Err(DropReason::IdMismatch);
        }
        if truth.t != self.time_of(truth.tick) {
            return Err(DropReason::InconsistentTime);
        }
        if truth.tick >= self.airspace.ticks {
            return Err(DropReason::FutureTick);
        }
        match self.own {
            Some(o) if truth.tick <= o.tick => Err(DropReason::StaleTick),
            Some(o) if truth.tick - o.tick > (MAX_TRUTH_JUMP_SECONDS / self.airspace.dt).ceil() as u64 => {
                Err(DropReason::FutureTick)
            }
            _ => Ok(()),
        }
    }

    /// Phase 1: the vehicle's own state arrives; answer with the state it
    /// announces. `None` (dropped and counted) for a truth it cannot expect.
    pub fn on_truth(&mut self, truth: &Truth) -> Option<StateReport> {
        if let Err(reason) = self.check_truth(truth) {
            self.drops.count(reason);
            return None;
        }
        self.own = Some(*truth);
        Some(truth.report(self.mode))
    }

    /// Is a picture stamped `tick` one for the current truth? Lockstep: its
    /// tick exactly. Realtime: its tick or the next (a delivery due at a
    /// tick's start goes out before that tick's truth).
    pub fn check_picture_tick(&self, tick: u64, realtime: bool) -> Result<(), DropReason> {
        let Some(own) = self.own else { return Ok(()) };
        if tick > own.tick + realtime as u64 {
            Err(DropReason::FutureTick)
        } else if !realtime && tick < own.tick {
            Err(DropReason::StaleTick)
        } else {
            Ok(())
        }
    }

    /// Counts a message dropped for `reason` outside the pilot's own checks.
    pub fn dropped(&mut self, reason: DropReason) {
        self.drops.count(reason);
    }

    /// Phase 2: the link's deliveries for this tick arrive; decide the command
    /// for the tick of the last truth. `None` before any truth has come.
    pub fn on_picture(&mut self, states: &[StateReport]) -> Option<CommandReply> {
        self.roster.clear();
        let own = self.own?;
        for s in states {
            self.hear(s, &own);
        }
        self.forget_stale(&own);
        let neighbours = self.neighbours(&own);
        let situation = Situation {
            id: self.id,
            t: own.t,
            own: own.kin,
            target: self.route[(own.waypoint as usize).min(self.route.len() - 1)],
            neighbours: &neighbours,
            obstacles: &self.airspace.obstacles,
            params: &self.airspace.params,
        };
        let decision = self.policy.decide(&situation, &mut self.memory);
        self.mode = decision.mode;
        Some(CommandReply { tick: own.tick, id: self.id, decision })
    }

    /// Adopts one delivered state if it is a neighbour's, plausible and newer
    /// than what we heard from it, noting a neighbour heard for the first time or again.
    fn hear(&mut self, s: &StateReport, own: &Truth) {
        // Our own echo: nothing to learn. A state from beyond the next tick,
        // or stamped with another time than its tick's (it would never go
        // stale): dropped and counted. One tick ahead is normal in
        // realtime, where a neighbour's state can beat our own truth.
        if s.id == self.id {
            return;
        }
        if s.tick > own.tick + 1 {
            self.drops.count(DropReason::FutureTick);
            return;
        }
        if s.t != self.time_of(s.tick) {
            self.drops.count(DropReason::InconsistentTime);
            return;
        }
        // Too old to use (a backlog after a partition): it would be
        // forgotten below before anyone used it, so it is never adopted.
        if !fresh(own.t, s.t, self.airspace.params.stale_after) {
            return;
        }
        match self.heard.binary_search_by_key(&s.id, |h| h.id) {
            Ok(k) if self.heard[k].tick >= s.tick => {}
            Ok(k) => self.heard[k] = *s,
            Err(k) => {
                self.heard.insert(k, *s);
                let id = s.id;
                self.roster.push(if self.known.insert(id) {
                    RosterChange::Heard { id }
                } else {
                    RosterChange::HeardAgain { id, at: own.t }
                });
            }
        }
    }

    /// Forgets the neighbours gone stale, noting each.
    fn forget_stale(&mut self, own: &Truth) {
        let stale_after = self.airspace.params.stale_after;
        let roster = &mut self.roster;
        self.heard.retain(|s| {
            let keep = fresh(own.t, s.t, stale_after);
            if !keep {
                roster.push(RosterChange::Forgotten { id: s.id, silent: own.t - s.t, at: own.t });
            }
            keep
        });
    }

    /// The neighbours within `R_d` as the policy sees them (extrapolated to
    /// now when `params.compensate` is set).
    fn neighbours(&self, own: &Truth) -> Vec<Neighbour> {
        let p = &self.airspace.params;
        self.heard
            .iter()
            .map(|s| Neighbour {
                id: s.id,
                kin: if p.compensate { extrapolate(s, own.t) } else { s.kin },
                cooperative: !self.airspace.intruders.contains(&s.id),
                stamped: s.kin,
                omega: s.omega,
                age: (own.t - s.t).max(0.0),
            })
            .filter(|n| (n.kin.position() - own.kin.position()).norm() < p.r_detect)
            .collect()
    }
}
