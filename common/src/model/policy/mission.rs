//! The mission law (safe mode) and the `none` policy that flies only it.

use crate::model::dynamics::Command;
use crate::model::geometry::wrap_angle;
use crate::model::modes::Mode;
use crate::model::params::Params;
use crate::model::policy::decision::Decision;
use crate::model::policy::situation::{Memory, Policy, Situation};

/// The heading law `omega = sat(K_psi * wrap(heading - psi), omega_max)` (docs/MODEL.md §5).
/// The mission law, `cone` and `orca` all steer with it, so a change to the law reaches all three.
#[inline]
pub(super) fn steer_to(heading: f64, psi: f64, p: &Params) -> f64 {
    (p.k_heading * wrap_angle(heading - psi)).clamp(-p.omega_max, p.omega_max)
}

/// Safe mode: the heading law towards the goal bearing, `heading = atan2(goal - p)` (docs/MODEL.md §5).
pub fn mission_omega(s: &Situation<'_>) -> f64 {
    let to_goal = s.target - s.own.position();
    let bearing = to_goal.y.atan2(to_goal.x);
    steer_to(bearing, s.own.psi, s.params)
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
