//! Plane geometry: angle wrapping and Theorem 1's closest-approach test (19)–(22).

use crate::model::params::GammaReference;
use nalgebra::Vector2;
use std::f64::consts::PI;

/// A point or vector in the plane [m] or [m/s].
pub type Vec2 = Vector2<f64>;

/// Relative speeds below this are "the distance never changes" (docs/MODEL.md §4).
pub const STILL_EPS: f64 = 1e-12;

/// Wraps an angle to (-pi, pi].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if !a.is_finite() {
        return a;
    }
    let mut r = remainder_2pi(a); // in (-2pi, 2pi)
    if r <= -PI {
        r += 2.0 * PI;
    } else if r > PI {
        r -= 2.0 * PI;
    }
    r
}

/// `a % 2pi`, bit for bit, without the cost of `fmod` on the angles a
/// controller sees (within two turns): below `2pi` the remainder is `a`; up
/// to `4pi` it is `a - 2pi`, which is exact (Sterbenz), as `fmod` is, and
/// keeps `fmod`'s sign of zero.
fn remainder_2pi(a: f64) -> f64 {
    const TAU: f64 = 2.0 * PI;
    if a.abs() < TAU {
        a
    } else if a.abs() < 2.0 * TAU {
        let r = if a > 0.0 { a - TAU } else { a + TAU };
        if r == 0.0 {
            0.0f64.copysign(a)
        } else {
            r
        }
    } else {
        a % TAU
    }
}

/// Velocity vector `V = v (cos psi, sin psi)`.
pub fn velocity(v: f64, psi: f64) -> Vec2 {
    Vec2::new(v * psi.cos(), v * psi.sin())
}

/// The straight-line closest approach of a pair, seen from i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Approach {
    /// `t*` of (19) [s]; `None` when the relative speed is zero.
    pub t_star: Option<f64>,
    /// The distance at `max(t*, 0)`: the closest the tracks will come [m].
    pub miss: f64,
}

/// Closest approach of `P = p_i - p_j` (9) moving at `W = V_i - V_j`:
/// `t* = -(P . W) / |W|^2` (19), miss `|P + W t*|` (21).
pub fn closest_approach(p: Vec2, w: Vec2) -> Approach {
    let w2 = w.norm_squared();
    if w2 < STILL_EPS {
        return Approach { t_star: None, miss: p.norm() };
    }
    let t_star = -p.dot(&w) / w2;
    let miss = if t_star <= 0.0 { p.norm() } else { (p + w * t_star).norm() };
    Approach { t_star: Some(t_star), miss }
}

/// Theorem 1's clear test (docs/MODEL.md §4): the pair diverges (`t* <= 0`), or its
/// miss distance is at least `separation`, or the closest approach is beyond
/// the horizon. `separation` is `R_s` (plus an obstacle's radius). A pair
/// whose distance never changes is clear when it is already at separation.
pub fn is_clear(p: Vec2, w: Vec2, separation: f64, horizon: f64) -> bool {
    let a = closest_approach(p, w);
    match a.t_star {
        None => p.norm() >= separation,
        Some(t) if t <= 0.0 => true,
        Some(t) if t > horizon => true,
        Some(_) => a.miss >= separation,
    }
}

/// (23)'s `gamma` in [0, pi] for `P = p_i - p_j` and `W = V_i - V_j`.
///
/// `LineOfSight` measures from `L = -P` (docs/MODEL.md §4): 0 on a collision course.
/// `Literal` measures from `P` as (23) prints it: `pi - ` the former.
/// Both vehicles of a pair compute the same value (P and W both change sign).
/// With zero relative speed the angle is undefined; pi/2 (neither closing
/// nor opening) is returned.
pub fn gamma(p: Vec2, w: Vec2, reference: GammaReference) -> f64 {
    let denom = p.norm() * w.norm();
    if denom < STILL_EPS {
        return PI / 2.0;
    }
    let reference_vector = match reference {
        GammaReference::LineOfSight => -p,
        GammaReference::Literal => p,
    };
    (w.dot(&reference_vector) / denom).clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wrap_edges() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn head_on_is_not_clear_and_gamma_zero() {
        // i at origin flying +x at 5, j at (4,0) flying -x at 5.
        let p = Vec2::new(-4.0, 0.0);
        let w = Vec2::new(10.0, 0.0);
        assert!(!is_clear(p, w, 1.0, f64::INFINITY));
        assert!(gamma(p, w, GammaReference::LineOfSight).abs() < 1e-12);
        assert!((gamma(p, w, GammaReference::Literal) - PI).abs() < 1e-12);
        let a = closest_approach(p, w);
        assert!((a.t_star.unwrap() - 0.4).abs() < 1e-12);
        assert!(a.miss.abs() < 1e-12);
        // With a horizon shorter than t* the pair is clear.
        assert!(is_clear(p, w, 1.0, 0.3));
    }

    #[test]
    fn diverging_and_still_pairs() {
        assert!(is_clear(Vec2::new(-4.0, 0.0), Vec2::new(-1.0, 0.0), 1.0, f64::INFINITY));
        assert!(is_clear(Vec2::new(2.0, 0.0), Vec2::zeros(), 1.0, f64::INFINITY));
        assert!(!is_clear(Vec2::new(0.5, 0.0), Vec2::zeros(), 1.0, f64::INFINITY));
    }

    fn finite() -> impl Strategy<Value = f64> {
        -1e3..1e3f64
    }

    proptest! {
        #[test]
        fn the_fast_remainder_is_fmod_bit_for_bit(a in -30.0..30.0f64, k in -3i32..=3) {
            // Near and on the multiples of 2pi too, where the fast path's edges are.
            for x in [a, f64::from(k) * 2.0 * PI, f64::from(k) * 2.0 * PI + a * 1e-15, -a] {
                prop_assert_eq!(remainder_2pi(x).to_bits(), (x % (2.0 * PI)).to_bits(), "{}", x);
            }
        }

        #[test]
        fn wrap_is_idempotent_and_in_range(a in -1e6..1e6f64) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI && w <= PI, "{a} -> {w}");
            prop_assert_eq!(wrap_angle(w), w);
            // Same direction.
            prop_assert!((w.sin() - a.sin()).abs() < 1e-6 && (w.cos() - a.cos()).abs() < 1e-6);
        }

        #[test]
        fn clear_test_agrees_with_brute_force(
            px in finite(), py in finite(), wx in -20.0..20.0f64, wy in -20.0..20.0f64,
            sep in 0.1..50.0f64,
        ) {
            let p = Vec2::new(px, py);
            let w = Vec2::new(wx, wy);
            prop_assume!(w.norm() > 1e-3);
            // A diverging pair counts as clear even if already inside the
            // separation (docs/MODEL.md §4); compare on pairs that start separated.
            prop_assume!(p.norm() > sep);
            // Brute force: sample the straight tracks finely over the future.
            let a = closest_approach(p, w);
            let t_end = 2.0 * (p.norm() / w.norm()) + 1.0;
            let steps = 20_000;
            let mut best = f64::INFINITY;
            for k in 0..=steps {
                let t = t_end * k as f64 / steps as f64;
                best = best.min((p + w * t).norm());
            }
            // The sampled minimum is never below the analytic one and close to it.
            prop_assert!(best >= a.miss - 1e-9);
            let tol = w.norm() * t_end / steps as f64;
            prop_assert!(best - a.miss <= tol + 1e-9, "best {best} miss {}", a.miss);
            // Away from the boundary the clear test is exactly "brute-force minimum >= separation".
            if (best - sep).abs() > tol + 1e-6 {
                prop_assert_eq!(is_clear(p, w, sep, f64::INFINITY), best >= sep);
            }
        }

        #[test]
        fn both_sides_compute_the_same_gamma(
            xi in finite(), yi in finite(), xj in finite(), yj in finite(),
            psi_i in -PI..PI, psi_j in -PI..PI, vi in 0.5..10.0f64, vj in 0.5..10.0f64,
        ) {
            let (pi_, pj) = (Vec2::new(xi, yi), Vec2::new(xj, yj));
            prop_assume!((pi_ - pj).norm() > 1e-3);
            let (v_i, v_j) = (velocity(vi, psi_i), velocity(vj, psi_j));
            prop_assume!((v_i - v_j).norm() > 1e-3);
            for r in [GammaReference::LineOfSight, GammaReference::Literal] {
                let gi = gamma(pi_ - pj, v_i - v_j, r);
                let gj = gamma(pj - pi_, v_j - v_i, r);
                prop_assert!((gi - gj).abs() < 1e-9);
                prop_assert!((0.0..=PI).contains(&gi));
            }
            let los = gamma(pi_ - pj, v_i - v_j, GammaReference::LineOfSight);
            let lit = gamma(pi_ - pj, v_i - v_j, GammaReference::Literal);
            prop_assert!((los + lit - PI).abs() < 1e-9);
            // (21): for a closing pair the miss distance is |P| sin(gamma).
            let a = closest_approach(pi_ - pj, v_i - v_j);
            if los < PI / 2.0 - 1e-6 {
                prop_assert!((a.miss - (pi_ - pj).norm() * los.sin()).abs() < 1e-6 * (1.0 + (pi_ - pj).norm()));
            }
        }
    }
}
