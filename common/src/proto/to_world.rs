//! What an agent says to the world each tick (docs/MODEL.md §7), as plain data.
//! The wire encoding of these lives in [`crate::proto::wire`].

use crate::model::dynamics::Kinematics;
use crate::model::modes::Mode;
use crate::model::policy::Decision;
use serde::{Deserialize, Serialize};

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

#[cfg(test)]
impl StateReport {
    /// A state for tests: vehicle `id` at tick `tick` (0.01 s a tick) at `x` on the x axis, heading +x at 5 m/s.
    pub(crate) fn on_x_axis(id: u32, tick: u64, x: f64, mode: Mode) -> Self {
        let kin = Kinematics { x, y: 0.0, psi: 0.0, v: 5.0 };
        StateReport { tick, t: tick as f64 * 0.01, id, kin, omega: 0.0, mode }
    }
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
    /// The lockstep answer: the state and the command of one tick.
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
