//! A path flown step by step as [`integrate`] would, with each step's trigonometry kept for the next.

use crate::model::dynamics::{integrate, Command, Kinematics, STRAIGHT_EPS};
use crate::model::geometry::wrap_angle;

/// [`integrate`] step after step along one path, bit for bit, with the sine
/// and cosine of each step's end heading kept for the next step's start: a
/// step's end heading is the next one's start unless it was wrapped, so half
/// the trigonometry of the flown margin (the law's hot spot) is a lookup.
pub(super) struct Arc {
    /// The heading the kept values belong to, and its sine and cosine.
    psi: f64,
    sin: f64,
    cos: f64,
}

impl Arc {
    #[inline]
    pub(super) fn new(k: &Kinematics) -> Arc {
        Arc { psi: k.psi, sin: k.psi.sin(), cos: k.psi.cos() }
    }

    /// `integrate(k, omega at own speed, dt)`.
    #[inline]
    pub(super) fn step(&mut self, k: &Kinematics, omega: f64, dt: f64) -> Kinematics {
        if k.psi.to_bits() != self.psi.to_bits() {
            *self = Arc::new(k);
        }
        if omega.abs() <= STRAIGHT_EPS {
            return integrate(k, &Command { omega, v: k.v }, dt);
        }
        let psi1 = k.psi + omega * dt;
        let (sin1, cos1) = (psi1.sin(), psi1.cos());
        let r = k.v / omega;
        let next = Kinematics {
            x: k.x + r * (sin1 - self.sin),
            y: k.y - r * (cos1 - self.cos),
            psi: wrap_angle(psi1),
            v: k.v,
        };
        *self = Arc { psi: psi1, sin: sin1, cos: cos1 };
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::Command;
    use proptest::prelude::*;

    proptest! {
        /// The kept trigonometry changes no bit: steps along a path equal `integrate`'s,
        /// across the wrap at ±pi and through straight steps.
        #[test]
        fn arc_steps_are_integrate_bit_for_bit(
            psi in -3.2..3.2f64,
            omegas in proptest::collection::vec(prop_oneof![-5.0..5.0f64, Just(0.0)], 1..40),
        ) {
            let mut k = Kinematics { x: 1.0, y: -2.0, psi, v: 5.0 };
            let mut reference = k;
            let mut arc = Arc::new(&k);
            for omega in omegas {
                k = arc.step(&k, omega, 0.02);
                reference = integrate(&reference, &Command { omega, v: 5.0 }, 0.02);
                prop_assert_eq!([k.x, k.y, k.psi].map(f64::to_bits), [reference.x, reference.y, reference.psi].map(f64::to_bits));
            }
        }
    }
}
