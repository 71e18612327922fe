//! `orca`: ORCA (optimal reciprocal collision avoidance, reciprocal velocity
//! obstacles) through the maintained crate `dodgy_2d`, mapped to the unicycle
//! by heading (docs/MODEL.md §9).
//!
//! The mapping, per tick:
//! - the deciding vehicle is a `dodgy_2d::Agent` at the origin (positions are
//!   taken relative to it, so `f32` loses nothing at scenario scale) with its
//!   current velocity `V_i` and radius `R_s / 2`;
//! - every neighbour within `R_d` is an agent of radius `R_s / 2` (so the
//!   pair's combined radius is the separation `R_s`, docs/MODEL.md §3) with its current
//!   velocity; a cooperative one takes half the avoidance (responsibility 1,
//!   ORCA's reciprocity), a non-cooperative intruder none (responsibility 0:
//!   the deciding vehicle takes it all);
//! - every disc obstacle within `R_d` is an agent of radius `radius + R_s / 2`,
//!   zero velocity, responsibility 0 (a disc is exactly a round agent, no polygon needed);
//! - preferred velocity: cruise speed towards the waypoint; time horizon
//!   `orca_time_horizon`; ORCA's `time_step` (used only for pairs already
//!   overlapping, as the time to resolve the overlap) is the heading law's time
//!   constant `1 / K_psi`, the time scale on which the unicycle can act;
//! - ORCA's velocity `u` becomes a heading target `atan2(u)` and a speed
//!   `|u|` held within `[v_min, v_max]`; `omega = sat(K_psi wrap(atan2(u) - psi), omega_max)`.
//!   Mode `danger` when `u` differs from the preferred velocity (some
//!   constraint acted); otherwise the mission law flies unchanged.
//!
//! What the mapping loses, so ORCA's guarantees do not carry over:
//! - ORCA assumes each agent can take its new velocity at once (holonomic);
//!   the unicycle needs `|angle| / omega_max` to turn to it, and flies a
//!   curve meanwhile, so the half-planes it was promised are violated during
//!   every turn;
//! - ORCA may ask to slow down or stop (the velocity obstacle's cheapest exit
//!   is often a shorter vector); a fixed-wing cannot fly below `v_min` (at the
//!   paper's numbers speed is constant), so only the direction is kept and the
//!   avoidance relies on turning alone;
//! - when ORCA's linear program is infeasible `dodgy_2d` falls back to a
//!   least-violating velocity, and when it asks for (nearly) zero velocity the
//!   unicycle has no heading to take: this law then turns right at full rate,
//!   the rules-of-the-air choice of the `cone` law.
//!
//! Purity: `dodgy_2d` draws a random direction in one degenerate case (a
//! neighbour already overlapping whose relative velocity is exactly the
//! overlap-resolving one, so a zero vector must be normalised). That case is
//! detected here, with the same `f32` arithmetic, before calling it, and handled
//! by the deterministic right turn; so the crate's random draw is never reached
//! and the policy stays a pure, bit-deterministic function (docs/MODEL.md §9).

use crate::model::dynamics::Command;
use crate::model::modes::Mode;
use crate::model::policy::decision::Decision;
use crate::model::policy::mission::{mission_omega, steer_to};
use crate::model::policy::situation::{Memory, Policy, Situation};
use dodgy_2d::{Agent, AvoidanceOptions, Vec2 as V32};
use std::borrow::Cow;

/// A velocity change smaller than this fraction of the cruise speed is `f32`
/// noise, not avoidance: the mission law flies.
const UNCHANGED: f32 = 1e-4;
/// An ORCA velocity shorter than this fraction of the cruise speed is "stop".
const STOPPED: f32 = 1e-3;

fn v32(x: f64, y: f64) -> V32 {
    V32::new(x as f32, y as f32)
}

/// The neighbour agents (vehicles by id, then obstacles by index), relative to
/// the deciding vehicle.
fn agents(s: &Situation<'_>) -> Vec<Agent> {
    let half = s.params.r_safe / 2.0;
    crate::model::policy::situation::contacts(s)
        .iter()
        .map(|c| Agent {
            // Relative to the deciding vehicle: the contact's position is `-P`.
            position: v32(-c.p.x, -c.p.y),
            velocity: v32(c.v.x, c.v.y),
            radius: (c.radius + half) as f32,
            avoidance_responsibility: if c.cooperative { 1.0 } else { 0.0 },
        })
        .collect()
}

/// The one input on which `dodgy_2d` would draw a random direction: a
/// neighbour inside the combined radius whose relative velocity equals
/// `relative position / time_step` exactly (its `get_line_for_neighbour`).
fn degenerate(me: &Agent, others: &[Agent], time_step: f32) -> bool {
    others.iter().any(|n| {
        let rel = n.position - me.position;
        let sum = me.radius + n.radius;
        if rel.length_squared() > sum * sum {
            return false;
        }
        let w = (me.velocity - n.velocity) - rel / time_step;
        let recip = w.length_recip();
        !(recip.is_finite() && recip > 0.0)
    })
}

/// `orca`: ORCA through `dodgy_2d`, steered by heading.
pub struct OrcaPolicy;

impl Policy for OrcaPolicy {
    fn decide(&self, s: &Situation<'_>, memory: &mut Memory) -> Decision {
        let p = s.params;
        // ORCA keeps no per-pair state; stale state of another law must not linger.
        memory.pairs.clear();
        let others = agents(s);
        let mission =
            Decision { command: Command { omega: mission_omega(s), v: p.speed }, mode: Mode::Safe, events: Vec::new() };
        if others.is_empty() {
            return mission;
        }
        let own_v = s.own.velocity();
        let me = Agent {
            position: V32::ZERO,
            velocity: v32(own_v.x, own_v.y),
            radius: (p.r_safe / 2.0) as f32,
            avoidance_responsibility: 1.0,
        };
        let to_goal = s.target - s.own.position();
        let preferred = if to_goal.norm() > 0.0 { to_goal * (p.speed / to_goal.norm()) } else { own_v };
        let preferred = v32(preferred.x, preferred.y);
        let time_step = (1.0 / p.k_heading) as f32;
        let right_turn =
            Decision { command: Command { omega: -p.omega_max, v: p.speed }, mode: Mode::Danger, events: Vec::new() };
        if degenerate(&me, &others, time_step) {
            return right_turn;
        }
        let neighbours: Vec<Cow<'_, Agent>> = others.iter().map(Cow::Borrowed).collect();
        let horizon = p.orca_time_horizon as f32;
        let options = AvoidanceOptions { obstacle_margin: 0.0, time_horizon: horizon, obstacle_time_horizon: horizon };
        let u = me.compute_avoiding_velocity(&neighbours, &[], preferred, p.v_max as f32, time_step, &options);
        let cruise = p.speed as f32;
        if !(u.x.is_finite() && u.y.is_finite()) || u.length() < STOPPED * cruise {
            return right_turn;
        }
        if (u - preferred).length() <= UNCHANGED * cruise {
            return mission;
        }
        let heading = (u.y as f64).atan2(u.x as f64);
        let omega = steer_to(heading, s.own.psi, p);
        let v = (u.length() as f64).clamp(p.v_min, p.v_max);
        Decision { command: Command { omega, v }, mode: Mode::Danger, events: Vec::new() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::Kinematics;
    use crate::model::geometry::Vec2;
    use crate::model::params::{Params, PolicyName};
    use crate::model::policy::{policy_for, Neighbour};
    use std::f64::consts::PI;

    fn kin(x: f64, y: f64, psi: f64) -> Kinematics {
        Kinematics { x, y, psi, v: 5.0 }
    }

    fn decide(me: Kinematics, others: &[(u32, Kinematics, bool)]) -> Decision {
        decide_to(me, Vec2::new(10.0, 0.0), others)
    }

    fn decide_to(me: Kinematics, target: Vec2, others: &[(u32, Kinematics, bool)]) -> Decision {
        let params = Params { policy: PolicyName::Orca, ..Params::default() };
        let neighbours: Vec<Neighbour> =
            others.iter().map(|&(id, kin, cooperative)| Neighbour::current(id, kin, cooperative)).collect();
        let s = Situation { id: 0, t: 0.0, own: me, target, neighbours: &neighbours, obstacles: &[], params: &params };
        policy_for(PolicyName::Orca).decide(&s, &mut Memory::default())
    }

    #[test]
    fn alone_it_flies_the_mission() {
        let d = decide(kin(0.0, 0.0, 0.3), &[]);
        assert_eq!(d.mode, Mode::Safe);
        assert_eq!(d.command.omega, (10.0f64 * -0.3).clamp(-5.0, 5.0));
    }

    #[test]
    fn head_on_it_turns_and_stays_within_bounds() {
        let d = decide(kin(0.0, 0.0, 0.0), &[(1, kin(2.5, 0.1, PI), true)]);
        assert_eq!(d.mode, Mode::Danger);
        assert!(d.command.omega != 0.0 && d.command.omega.abs() <= 5.0, "{:?}", d.command);
        assert_eq!(d.command.v, 5.0);
        // Deterministic: the same inputs give the same bits.
        assert_eq!(d, decide(kin(0.0, 0.0, 0.0), &[(1, kin(2.5, 0.1, PI), true)]));
    }

    #[test]
    fn a_far_or_diverging_neighbour_changes_nothing() {
        let d = decide(kin(0.0, 0.0, 0.0), &[(1, kin(-2.0, 0.0, PI), true)]);
        assert_eq!(d.mode, Mode::Safe);
    }

    #[test]
    fn the_random_branch_is_detected() {
        let me =
            Agent { position: V32::ZERO, velocity: V32::new(1.0, 0.0), radius: 0.5, avoidance_responsibility: 1.0 };
        // Overlapping, relative velocity (1, 0) = relative position (0.1, 0) / 0.1.
        let other =
            Agent { position: V32::new(0.1, 0.0), velocity: V32::ZERO, radius: 0.5, avoidance_responsibility: 1.0 };
        assert!(degenerate(&me, std::slice::from_ref(&other), 0.1));
        let moved = Agent { position: V32::new(0.2, 0.0), ..other };
        assert!(!degenerate(&me, &[moved], 0.1));
    }

    #[test]
    fn on_a_converging_circle_orca_asks_for_speed_alone() {
        // The suite's circle of 32 (radius 16): vehicle 0 at 6 m from the centre,
        // heading in, its four nearest on the circle converging with it. ORCA's
        // answer is a change of speed along the track, which a fixed-wing at
        // v_min = v_max cannot fly, so the heading it steers is unchanged (the
        // mapping's defect); with the neighbours' states two ticks (0.1 m) old,
        // as a 0.02 s link delivers them uncompensated, each appears to pass
        // behind, and ORCA asks for nothing at all. Either way no turn: the 32
        // meet at the centre (bench: 496 collisions at 0.02 s).
        let a = 2.0 * PI / 32.0;
        let on = |r: f64, k: f64| kin(r * (k * a).cos(), r * (k * a).sin(), k * a + PI);
        let centre = Vec2::new(0.0, 0.0);
        let ring = |r: f64| -> Vec<(u32, Kinematics, bool)> {
            [1.0, -1.0, 2.0, -2.0].iter().enumerate().map(|(i, &k)| (i as u32 + 1, on(r, k), true)).collect()
        };
        let fresh = decide_to(on(6.0, 0.0), centre, &ring(6.0));
        assert!(fresh.command.omega.abs() < 1e-9, "{fresh:?}");
        let stale = decide_to(on(6.0, 0.0), centre, &ring(6.1));
        assert_eq!(stale.mode, Mode::Safe, "{stale:?}");
    }
}
