//! The mission law (safe mode) and the `none` policy that flies only it.

use super::{Memory, Policy, Situation};
use crate::dynamics::Command;
use crate::geometry::wrap_angle;
use crate::messages::Decision;
use crate::modes::Mode;

/// Safe mode: `omega = sat(K_psi * wrap(atan2(goal - p) - psi), omega_max)` (SPEC 5).
pub fn mission_omega(s: &Situation<'_>) -> f64 {
    let to_goal = s.target - s.own.position();
    let bearing = to_goal.y.atan2(to_goal.x);
    let p = s.params;
    (p.k_heading * wrap_angle(bearing - s.own.psi)).clamp(-p.omega_max, p.omega_max)
}

/// `none`: the mission only, the baseline that shows what avoidance buys.
pub struct MissionOnly;

impl Policy for MissionOnly {
    fn decide(&self, s: &Situation<'_>, memory: &mut Memory) -> Decision {
        memory.pairs.clear();
        Decision {
            command: Command { omega: mission_omega(s), v: s.params.speed },
            mode: Mode::Safe,
            events: Vec::new(),
        }
    }
}
