//! What world and agents say to each other each tick (docs/MODEL.md §7), as plain data.
//! The wire encoding of these lives in [`crate::wire`].

use crate::dynamics::{Command, Kinematics};
use crate::modes::{Mode, Other};
use serde::{Deserialize, Serialize};

/// `truth/<id>`: the vehicle's own state at tick `tick`, from the world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    pub tick: u64,
    /// Sim time of the tick [s].
    pub t: f64,
    pub id: u32,
    pub kin: Kinematics,
    /// The waypoint the vehicle is flying to (the world advances it with
    /// [`crate::pilot::advance_waypoint`]), so a restarted agent resumes the route.
    pub waypoint: u32,
    /// The turn rate in force (the last valid command, saturated) [rad/s].
    pub omega: f64,
}

impl Truth {
    /// The state a vehicle flying in `mode` announces for this truth.
    pub fn report(&self, mode: Mode) -> StateReport {
        StateReport { tick: self.tick, t: self.t, id: self.id, kin: self.kin, omega: self.omega, mode }
    }
}

/// `state/<id>`: a vehicle's state as it announces it; what neighbours receive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StateReport {
    pub tick: u64,
    /// Sim time the state is valid at [s]: what compensation extrapolates from.
    pub t: f64,
    pub id: u32,
    pub kin: Kinematics,
    /// The turn rate it is flying now (its last command) [rad/s].
    pub omega: f64,
    pub mode: Mode,
}

/// What happened to one of an agent's pairs this tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PairEventKind {
    /// `safe -> danger`; `close` when the distance was under Theorem 1's `2 v / omega_max`.
    EnterDanger { distance: f64, close: bool },
    /// `danger -> safe` beyond `R_c_out`.
    ExitDanger { distance: f64 },
    /// A neighbour in danger went stale or out of `R_d`: its pair dropped to safe.
    Forgotten,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairEvent {
    pub other: Other,
    pub kind: PairEventKind,
}

/// A policy's output for one tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    pub command: Command,
    /// `danger` while any pair is in danger.
    pub mode: Mode,
    pub events: Vec<PairEvent>,
}

/// `cmd/<id>`: the agent's answer for tick `tick`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandReply {
    pub tick: u64,
    pub id: u32,
    pub decision: Decision,
}

/// An agent's answer as the world's loop sees it, whatever carried it.
#[derive(Debug, Clone, PartialEq)]
pub enum FromAgent {
    State(StateReport),
    Command(CommandReply),
    /// The merged lockstep answer: the state and the command of one tick.
    StepReply(StateReport, CommandReply),
}

impl FromAgent {
    pub fn tick(&self) -> u64 {
        match self {
            FromAgent::State(s) => s.tick,
            FromAgent::Command(c) | FromAgent::StepReply(_, c) => c.tick,
        }
    }

    pub fn id(&self) -> u32 {
        match self {
            FromAgent::State(s) => s.id,
            FromAgent::Command(c) | FromAgent::StepReply(_, c) => c.id,
        }
    }
}
