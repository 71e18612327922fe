//! The mission law (safe mode) and the `none` policy that flies only it.

use crate::model::dynamics::{Command, Kinematics};
use crate::model::geometry::{wrap_angle, Vec2};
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

/// Does the heading law, turning at full rate `omega` towards `goal`, circle
/// it for ever? It does when the goal lies inside the circle that turn flies
/// (radius `v / omega_max`, centre abeam on the turn's side) by more than
/// `goal_radius`: every point of the circle stays too far from it, and the
/// bearing stays too far off the heading for the law to leave full rate.
/// Only `cone` asks: the paper's mission law (section 5) is flown as written.
pub(super) fn circles_goal(own: &Kinematics, goal: Vec2, omega: f64, p: &Params) -> bool {
    if omega.abs() < p.omega_max || p.omega_max <= 0.0 {
        return false;
    }
    let r = own.v / p.omega_max;
    let abeam = Vec2::new(-own.psi.sin(), own.psi.cos()) * (r * omega.signum());
    (goal - (own.position() + abeam)).norm() < r - p.goal_radius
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_goal_inside_the_full_rate_turn_circle_is_circled_and_one_outside_is_not() {
        let p = Params::default();
        // Heading east at 5 m/s, omega_max 5: the left turn's circle has centre (0, 1), radius 1.
        let own = Kinematics { x: 0.0, y: 0.0, psi: 0.0, v: 5.0 };
        let left = p.omega_max;
        assert!(circles_goal(&own, Vec2::new(0.0, 0.9), left, &p), "0.1 m from the centre");
        // Within goal_radius of the circle itself: the orbit arrives.
        assert!(!circles_goal(&own, Vec2::new(0.0, 1.0 + 0.8), left, &p), "0.8 m from the centre");
        assert!(!circles_goal(&own, Vec2::new(0.0, 2.5), left, &p), "outside");
        // The circle of the turn flown, not the other one; and never below full rate.
        assert!(!circles_goal(&own, Vec2::new(0.0, 0.9), -left, &p));
        assert!(circles_goal(&own, Vec2::new(0.0, -0.9), -left, &p));
        assert!(!circles_goal(&own, Vec2::new(0.0, 0.9), 0.99 * left, &p));
    }
}
