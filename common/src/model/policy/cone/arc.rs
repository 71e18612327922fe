//! The heading law flown step by step for the flown margin: each step an exact unicycle arc, its trigonometry by rotation.

use crate::model::dynamics::Kinematics;
use crate::model::geometry::{wrap_angle, Vec2};
use crate::model::params::Params;

/// Step turns up to this [rad] take their sine and cosine from the series of
/// [`step_trig`]; larger ones (only with a turn rate far above the paper's:
/// `omega_max FLOWN_DT` is 0.1 at the defaults) from the library.
const SERIES_UP_TO: f64 = 0.5;

/// A flight of the heading law `omega = sat(K_psi wrap(h - psi))` (docs/MODEL.md
/// §5) towards `h` on the unicycle (1), at constant speed, from one state:
/// the arcs that stepping [`crate::model::dynamics::integrate`] flies, without a
/// sine and cosine of the heading per step. The heading's cosine and sine
/// are carried and turned by each step's small angle, whose own sine and
/// cosine come from a short series; the heading error is carried too, so a
/// step wraps no angle (but where a gain above `2 / dt` overshoots by more
/// than a half turn). Rounding apart (within `1e-12` m over a flight, tested),
/// the positions are the dynamics' exact ones. This is
/// the law's hot spot: the rescue flies up to 301 headings of 30 steps.
#[derive(Debug, Clone, Copy)]
pub(super) struct HeadingFlight {
    /// Displacement from the start [m].
    x: f64,
    y: f64,
    /// Cosine and sine of the present heading.
    cos: f64,
    sin: f64,
    /// `h - psi`, wrapped [rad].
    error: f64,
    speed: f64,
    k_heading: f64,
    omega_max: f64,
}

impl HeadingFlight {
    #[inline]
    pub(super) fn new(h: f64, own: &Kinematics, p: &Params) -> Self {
        let (sin, cos) = own.psi.sin_cos();
        HeadingFlight {
            x: 0.0,
            y: 0.0,
            cos,
            sin,
            error: wrap_angle(h - own.psi),
            speed: own.v,
            k_heading: p.k_heading,
            omega_max: p.omega_max,
        }
    }

    /// One step of `dt` [s] at the heading law's rate, constant over the step.
    #[inline]
    pub(super) fn step(&mut self, dt: f64) {
        let turn = (self.k_heading * self.error).clamp(-self.omega_max, self.omega_max) * dt;
        let (sinc, cosc) = step_trig(turn);
        // The arc of (1): `v / omega (sin(psi + turn) - sin psi, cos psi - cos(psi + turn))`,
        // written with `sin(turn) / turn` and `(1 - cos(turn)) / turn`, exact as the turn goes to 0.
        let run = self.speed * dt;
        self.x += run * (self.cos * sinc - self.sin * cosc);
        self.y += run * (self.sin * sinc + self.cos * cosc);
        let (s, one_less_c) = (turn * sinc, turn * cosc);
        let cos = self.cos - self.cos * one_less_c - self.sin * s;
        self.sin = self.sin - self.sin * one_less_c + self.cos * s;
        self.cos = cos;
        self.error -= turn;
        // Only a gain with `K_psi dt` above 2 can throw the error past a half turn.
        if self.error.abs() > std::f64::consts::PI {
            self.error = wrap_angle(self.error);
        }
    }

    /// Displacement from the start [m].
    #[inline]
    pub(super) fn displacement(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// The present velocity [m/s].
    #[inline]
    pub(super) fn velocity(&self) -> Vec2 {
        Vec2::new(self.speed * self.cos, self.speed * self.sin)
    }
}

/// `(sin(a) / a, (1 - cos(a)) / a)`, with their limits `(1, 0)` at `a = 0`:
/// Taylor series to the 14th order within [`SERIES_UP_TO`], where the first
/// term left out is below `1e-16` of the sum; the library beyond.
#[inline]
pub(super) fn step_trig(a: f64) -> (f64, f64) {
    // (A NaN turn takes the library's way too, and stays NaN.)
    if a.abs() > SERIES_UP_TO || a.is_nan() {
        let (s, c) = a.sin_cos();
        return (s / a, (1.0 - c) / a);
    }
    let x2 = a * a;
    // sin(a) / a = sum (-1)^n a^(2n) / (2n + 1)!, n = 0..=6, by Horner in a^2.
    const S: [f64; 7] =
        [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0, 1.0 / 6227020800.0];
    // (1 - cos(a)) / a = a sum (-1)^n a^(2n) / (2n + 2)!, n = 0..=6.
    const C: [f64; 7] =
        [0.5, -1.0 / 24.0, 1.0 / 720.0, -1.0 / 40320.0, 1.0 / 3628800.0, -1.0 / 479001600.0, 1.0 / 87178291200.0];
    let horner = |k: &[f64; 7]| k.iter().rev().fold(0.0, |acc, &c| acc * x2 + c);
    let (sinc, cosc) = (horner(&S), a * horner(&C));
    (sinc, cosc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::policy::mission::steer_to;
    use proptest::prelude::*;

    #[test]
    fn the_series_meets_the_library() {
        for i in -1000..=1000 {
            let a = f64::from(i) * 1e-3 * (SERIES_UP_TO + 0.1);
            let (sinc, cosc) = step_trig(a);
            let (s, c) = a.sin_cos();
            assert!((a * sinc - s).abs() <= 2e-16, "sin at {a}: {} against {s}", a * sinc);
            assert!((1.0 - a * cosc - c).abs() <= 2e-16, "cos at {a}: {} against {c}", 1.0 - a * cosc);
        }
        assert_eq!(step_trig(0.0), (1.0, 0.0));
    }

    /// Stepping as [`integrate`] does with the library's sine and cosine of
    /// each step's heading, the arc written as [`HeadingFlight`] writes it
    /// (`integrate`'s `v / omega (sin psi1 - sin psi)` cancels as the rate
    /// goes to 0: a step at a rate just above its straight threshold is off
    /// by up to about `1e-6` m, so it is no reference to rounding).
    fn reference_step(k: &mut Kinematics, h: f64, p: &Params, dt: f64) {
        let turn = steer_to(h, k.psi, p) * dt;
        let (sp, cp) = k.psi.sin_cos();
        let (sinc, cosc) =
            if turn == 0.0 { (1.0, 0.0) } else { (turn.sin() / turn, 2.0 * (turn / 2.0).sin().powi(2) / turn) };
        k.x += k.v * dt * (cp * sinc - sp * cosc);
        k.y += k.v * dt * (sp * sinc + cp * cosc);
        k.psi = wrap_angle(k.psi + turn);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// The flight is the dynamics stepped at the heading law's rate, to
        /// rounding: across the wrap at ±pi, from saturated turns to straight
        /// flight, at gains that overshoot and turn rates beyond the series.
        #[test]
        fn the_flight_is_the_dynamics_to_rounding(
            psi in -3.2..3.2f64,
            h in -3.2..3.2f64,
            k_heading in prop_oneof![Just(10.0), 0.0..80.0f64],
            omega_max in prop_oneof![Just(5.0), 0.5..40.0f64],
            // `K_psi dt` up to 2: beyond, the law's own loop amplifies any rounding.
            dt in prop_oneof![Just(0.02), 0.001..0.025f64],
        ) {
            let p = Params { k_heading, omega_max, ..Params::default() };
            let own = Kinematics { x: 3.0, y: -1.0, psi, v: p.speed };
            let mut flight = HeadingFlight::new(h, &own, &p);
            let mut reference = own;
            for _ in 0..30 {
                flight.step(dt);
                reference_step(&mut reference, h, &p, dt);
                let off = (own.position() + flight.displacement() - reference.position()).norm();
                prop_assert!(off <= 1e-12, "{off} m off");
                prop_assert!((flight.velocity() - reference.velocity()).norm() <= 1e-11);
            }
        }
    }
}
