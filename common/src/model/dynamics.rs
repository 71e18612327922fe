//! Unicycle dynamics (1) under the bounds (2): saturation and exact arc integration.

use crate::model::geometry::{velocity, wrap_angle, Vec2};
use serde::{Deserialize, Serialize};

/// Turn rates below this integrate as a straight line (docs/MODEL.md §2).
pub const STRAIGHT_EPS: f64 = 1e-9;

/// A vehicle's kinematic state: position [m], heading [rad, (-pi, pi]], speed [m/s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    pub v: f64,
}

impl Kinematics {
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
    /// `V = v (cos psi, sin psi)`.
    pub fn velocity(&self) -> Vec2 {
        velocity(self.v, self.psi)
    }
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.psi.is_finite() && self.v.is_finite()
    }
}

/// A command: turn rate `omega` [rad/s] and speed `v` [m/s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Command {
    pub omega: f64,
    pub v: f64,
}

/// The bounds of (2). The paper prints `omega_max <= omega <= omega_max`;
/// docs/MODEL.md §2 reads the lower bound as `-omega_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub omega_max: f64,
    pub v_min: f64,
    pub v_max: f64,
}

/// A command with a non-finite component: rejected, the last valid one holds.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("non-finite command (omega = {omega}, v = {v})")]
pub struct NonFiniteCommand {
    pub omega: f64,
    pub v: f64,
}

/// Saturates a command to (2): `omega` to `[-omega_max, omega_max]`, `v` to `[v_min, v_max]`.
pub fn saturate(cmd: Command, limits: &Limits) -> Result<Command, NonFiniteCommand> {
    if !cmd.omega.is_finite() || !cmd.v.is_finite() {
        return Err(NonFiniteCommand { omega: cmd.omega, v: cmd.v });
    }
    Ok(Command {
        omega: cmd.omega.clamp(-limits.omega_max, limits.omega_max),
        v: cmd.v.clamp(limits.v_min, limits.v_max),
    })
}

/// Integrates (1) exactly over `dt` for a constant command (the unicycle arc).
/// The command is taken as given: saturate it first.
pub fn integrate(s: &Kinematics, cmd: &Command, dt: f64) -> Kinematics {
    let v = cmd.v;
    let psi1 = s.psi + cmd.omega * dt;
    let (x, y) = if cmd.omega.abs() > STRAIGHT_EPS {
        let r = v / cmd.omega;
        (s.x + r * (psi1.sin() - s.psi.sin()), s.y - r * (psi1.cos() - s.psi.cos()))
    } else {
        (s.x + v * dt * s.psi.cos(), s.y + v * dt * s.psi.sin())
    };
    Kinematics { x, y, psi: wrap_angle(psi1), v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    const LIMITS: Limits = Limits { omega_max: 5.0, v_min: 4.0, v_max: 6.0 };

    #[test]
    fn non_finite_commands_are_rejected() {
        for (o, v) in [(f64::NAN, 5.0), (1.0, f64::INFINITY), (f64::NEG_INFINITY, 5.0)] {
            assert!(saturate(Command { omega: o, v }, &LIMITS).is_err());
        }
    }

    #[test]
    fn full_circle_returns_home() {
        let s = Kinematics { x: 1.0, y: 2.0, psi: 0.3, v: 5.0 };
        let omega = 5.0;
        let period = 2.0 * PI / omega;
        let mut t = s;
        let n = 1000;
        for _ in 0..n {
            t = integrate(&t, &Command { omega, v: 5.0 }, period / n as f64);
        }
        assert!((t.x - s.x).abs() < 1e-9 && (t.y - s.y).abs() < 1e-9, "{t:?}");
        // Quarter circle to the left from heading 0 at radius 1: (1, 1).
        let q =
            integrate(&Kinematics { x: 0.0, y: 0.0, psi: 0.0, v: 5.0 }, &Command { omega, v: 5.0 }, PI / 2.0 / omega);
        assert!((q.x - 1.0).abs() < 1e-12 && (q.y - 1.0).abs() < 1e-12 && (q.psi - PI / 2.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn saturation_always_holds(o in -1e9..1e9f64, v in -1e9..1e9f64) {
            let c = saturate(Command { omega: o, v }, &LIMITS).unwrap();
            prop_assert!(c.omega.abs() <= LIMITS.omega_max);
            prop_assert!(c.v >= LIMITS.v_min && c.v <= LIMITS.v_max);
            if o.abs() <= LIMITS.omega_max { prop_assert_eq!(c.omega, o); }
        }

        #[test]
        fn arc_matches_fine_euler(
            psi in -PI..PI, omega in -5.0..5.0f64, v in 0.5..10.0f64, dt in 0.001..0.2f64,
        ) {
            let s = Kinematics { x: 0.3, y: -1.2, psi, v };
            let cmd = Command { omega, v };
            let exact = integrate(&s, &cmd, dt);
            let mut errs = Vec::new();
            for n in [100usize, 1000, 10000] {
                let h = dt / n as f64;
                let (mut x, mut y, mut p) = (s.x, s.y, s.psi);
                for _ in 0..n {
                    x += v * p.cos() * h;
                    y += v * p.sin() * h;
                    p += omega * h;
                }
                errs.push(((x - exact.x).powi(2) + (y - exact.y).powi(2)).sqrt());
            }
            // Euler converges to the arc at first order: the error shrinks with the step.
            prop_assert!(errs[2] <= errs[0] + 1e-12, "{errs:?}");
            prop_assert!(errs[2] <= 1e-4 * v * dt * (1.0 + omega.abs() * dt) + 1e-12, "{errs:?}");
            prop_assert!((wrap_angle(psi + omega * dt) - exact.psi).abs() < 1e-12);
        }
    }
}
