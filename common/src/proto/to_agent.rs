//! What the world says to an agent each tick (docs/MODEL.md §7), as plain data.
//! The wire encoding of these lives in [`crate::proto::wire`].

use crate::model::dynamics::Kinematics;
use crate::model::modes::Mode;
use crate::proto::to_world::StateReport;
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
    /// [`crate::engine::pilot::advance_waypoint`]), so a restarted agent resumes the route.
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
