//! Feasibility of avoidance: how close two vehicles on a collision course may
//! start and still keep `R_s` by turning at full rate at once (docs/MODEL.md §5's
//! "about 2.24 m head-on"), and how much link delay a detection at `R_d` can afford.
//!
//! The encounter (docs/MODEL.md §2 dynamics, docs/MODEL.md §3 separation): two vehicles at the
//! same speed `v` on straight tracks that meet, each the same distance `s`
//! from the crossing point, so that they would collide there. `theta` is the
//! angle between their headings (`pi` = head-on); their start distance is
//! `D = 2 s sin(theta / 2)`. The maneuver: from `t = 0` each turning vehicle
//! holds `|omega| = omega_max` in its chosen sense until the pair is clear in
//! Theorem 1's sense with separation `R_s` (docs/MODEL.md §4: diverging, or straight-line
//! miss distance at least `R_s`), then flies straight; straight flight from a
//! clear state never comes closer than `R_s`, so the pair keeps `R_s` exactly
//! when its distance stays at least `R_s` during the turn.
//!
//! Method. Head-on and cooperative has a closed form
//! ([`head_on_cooperative_limit`]): `D = sqrt(R_s^2 + 4 R_s v / omega_max)`;
//! so has the cooperative turn to parallel flight ([`parallel_turn_limit`]),
//! which the search finds best up to 120 degrees and matches.
//! Every other case is searched: the exact arcs of [`crate::model::dynamics::integrate`]
//! at a small step, for every combination of turn senses (cooperative: both
//! turn, four combinations; non-cooperative: one turns, the other flies
//! straight, two), bisecting on `D` for the smallest start distance that keeps
//! `R_s`; the best combination gives the limit.

use crate::model::dynamics::{integrate, Command, Kinematics};
use crate::model::geometry::{closest_approach, is_clear};
use std::f64::consts::PI;

/// Integration step of the search, as a fraction of `R_s / v`: at the paper's
/// numbers 4e-5 s, so the pair moves at most 4e-4 `R_s` per step and the
/// sampled minimum distance is within ~1e-8 `R_s` of the true one.
const STEP_FRACTION: f64 = 2e-4;
/// Bisection stops when the bracket on `D` is this narrow [m].
const TOLERANCE: f64 = 1e-6;

/// The sense a vehicle turns in during the maneuver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// `omega = -omega_max` (clockwise).
    Right,
    /// `omega = +omega_max` (counter-clockwise).
    Left,
    /// `omega = 0`: the non-cooperative party.
    Straight,
}

impl Turn {
    /// The turn rate of this sense at full rate.
    pub fn omega(self, omega_max: f64) -> f64 {
        match self {
            Turn::Right => -omega_max,
            Turn::Left => omega_max,
            Turn::Straight => 0.0,
        }
    }
}

/// One line of the feasibility table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Encounter angle between the headings [deg] (180 = head-on).
    pub angle_deg: f64,
    /// Minimum start distance when both turn, each in its best sense [m].
    pub cooperative: f64,
    /// The senses that achieve it (vehicle A, vehicle B); right first on ties.
    pub cooperative_turns: (Turn, Turn),
    /// Minimum start distance when only one turns and the other flies straight [m].
    pub non_cooperative: f64,
    /// The sense of the turning vehicle that achieves it.
    pub non_cooperative_turn: Turn,
}

/// Start states of the encounter at start distance `d`: crossing point at the
/// origin, vehicle A from `(-s, 0)` heading 0, vehicle B from
/// `-s (cos theta, sin theta)` heading `theta`, `s = d / (2 sin(theta / 2))`.
pub fn collision_course(v: f64, encounter_angle: f64, d: f64) -> (Kinematics, Kinematics) {
    let s = d / (2.0 * (encounter_angle / 2.0).sin());
    let a = Kinematics { x: -s, y: 0.0, psi: 0.0, v };
    let b = Kinematics { x: -s * encounter_angle.cos(), y: -s * encounter_angle.sin(), psi: encounter_angle, v };
    (a, b)
}

/// Flies the maneuver from `a` and `b`: turn in the given senses until the pair
/// is clear (docs/MODEL.md §4, separation `r_safe`), then straight. True when the distance
/// never drops below `r_safe`. Gives up (false) after one full turn, `2 pi / omega_max`:
/// a pair not clear by then is back where it started.
pub fn keeps_separation(
    a: Kinematics,
    b: Kinematics,
    turns: (Turn, Turn),
    omega_max: f64,
    r_safe: f64,
    dt: f64,
) -> bool {
    escape_margin(a, b, turns, omega_max, r_safe, dt, 0.0) >= 0.0
}

/// The maneuver of [`keeps_separation`] sampled every `dt`: the smallest
/// sampled distance minus `r_safe` until the pair is clear, and then of the
/// straight flight after (its closest approach, the miss distance when that
/// lies ahead). Stops early, with
/// what it has, once that falls below `floor`; minus infinity when the pair
/// is not clear after one full turn. Between samples the distance, changing
/// at most at the closing speed `|V_a - V_b|`, can dip below the sampled
/// minimum by at most half a step of it.
pub fn escape_margin(
    a: Kinematics,
    b: Kinematics,
    turns: (Turn, Turn),
    omega_max: f64,
    r_safe: f64,
    dt: f64,
    floor: f64,
) -> f64 {
    let (ca, cb) =
        (Command { omega: turns.0.omega(omega_max), v: a.v }, Command { omega: turns.1.omega(omega_max), v: b.v });
    let (mut a, mut b) = (a, b);
    let steps = (2.0 * PI / omega_max / dt).ceil() as u64;
    let mut least = f64::INFINITY;
    for _ in 0..=steps {
        let p = a.position() - b.position();
        least = least.min(p.norm() - r_safe);
        if least < floor {
            return least;
        }
        let w = a.velocity() - b.velocity();
        if is_clear(p, w, r_safe, f64::INFINITY) {
            let ahead = closest_approach(p, w);
            let straight = if ahead.t_star.is_some_and(|t| t > 0.0) { ahead.miss } else { p.norm() };
            return least.min(straight - r_safe);
        }
        a = integrate(&a, &ca, dt);
        b = integrate(&b, &cb, dt);
    }
    f64::NEG_INFINITY
}

/// The closed form for head-on, cooperative: both turn right (the same sense
/// in the world frame: the encounter is symmetric under a half-turn about the
/// crossing point, which keeps senses), so `p_B = -p_A` throughout and the pair
/// distance is `2 |p_A|`. A turns on a circle of radius `r = v / omega_max`
/// centred at `(-s, -r)`, whose nearest point to the origin is
/// `sqrt(s^2 + r^2) - r` away, reached within the first half turn, where the
/// relative velocity is perpendicular to `P` (so the pair is clear from then
/// on). Keeping `2 (sqrt(s^2 + r^2) - r) >= R_s` with `D = 2 s` gives
/// `D >= sqrt(R_s^2 + 4 R_s r)`: `sqrt(5)` m for `v = 5`, `omega_max = 5`, `R_s = 1`.
pub fn head_on_cooperative_limit(v: f64, omega_max: f64, r_safe: f64) -> f64 {
    let r = v / omega_max;
    (r_safe * r_safe + 4.0 * r_safe * r).sqrt()
}

/// The closed form of the other cooperative maneuver, both turning towards
/// the bisector of their headings (A left, B right in [`collision_course`]'s
/// frame) until parallel: the segment AB is perpendicular to the bisector and
/// the two arcs are mirror images across it, each closing on it by
/// `r (1 - cos(theta / 2))` while its heading turns by `theta / 2`; then the
/// relative velocity is zero. Keeping `R_s` needs
/// `D >= R_s + 2 r (1 - cos(theta / 2))`. It beats the right-right turn for
/// encounters up to about 120 degrees, and leaves the pair flying side by side
/// at exactly the separation (which a law must then undo to reach its goals).
pub fn parallel_turn_limit(v: f64, omega_max: f64, r_safe: f64, encounter_angle: f64) -> f64 {
    r_safe + 2.0 * (v / omega_max) * (1.0 - (encounter_angle / 2.0).cos())
}

/// The turn-sense combinations a case may use, right first so that ties go
/// right: both turn when both cooperate, else the first turns and the other holds its course.
pub fn combinations(cooperative: bool) -> &'static [(Turn, Turn)] {
    if cooperative {
        &[(Turn::Right, Turn::Right), (Turn::Right, Turn::Left), (Turn::Left, Turn::Right), (Turn::Left, Turn::Left)]
    } else {
        &[(Turn::Right, Turn::Straight), (Turn::Left, Turn::Straight)]
    }
}

/// Bisection on the start distance for one combination of senses: the
/// smallest `D` in `[R_s, ...)` that keeps `R_s`, assuming (and checked by the
/// tests on a grid) that a larger start distance never does worse.
fn search_one(v: f64, omega_max: f64, r_safe: f64, encounter_angle: f64, turns: (Turn, Turn)) -> f64 {
    let dt = STEP_FRACTION * r_safe / v;
    let ok = |d: f64| {
        let (a, b) = collision_course(v, encounter_angle, d);
        keeps_separation(a, b, turns, omega_max, r_safe, dt)
    };
    let mut lo = r_safe;
    if ok(lo) {
        return lo;
    }
    // Start the bracket at Theorem 1's premise 1), `2 v / omega_max` (plus R_s), and widen.
    let mut hi = 2.0 * v / omega_max + 2.0 * r_safe;
    let mut widenings = 0;
    while !ok(hi) {
        lo = hi;
        hi *= 2.0;
        widenings += 1;
        if widenings > 40 {
            return f64::INFINITY;
        }
    }
    while hi - lo > TOLERANCE {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The search for any case: the best combination of turn senses and its limit.
pub fn search_min_start_distance(
    v: f64,
    omega_max: f64,
    r_safe: f64,
    encounter_angle: f64,
    cooperative: bool,
) -> (f64, (Turn, Turn)) {
    let mut best = (f64::INFINITY, combinations(cooperative)[0]);
    for &turns in combinations(cooperative) {
        let d = search_one(v, omega_max, r_safe, encounter_angle, turns);
        // Strictly less: on a tie the earlier (rightward) combination stays.
        if d < best.0 {
            best = (d, turns);
        }
    }
    best
}

/// The minimum start distance [m] from which the encounter of angle
/// `encounter_angle` [rad, in (0, pi]] still keeps `r_safe` by turning at full
/// rate at once: both turning (`cooperative`) or one only. Closed form for
/// head-on cooperative, the search otherwise (module documentation).
pub fn min_start_distance(v: f64, omega_max: f64, r_safe: f64, encounter_angle: f64, cooperative: bool) -> f64 {
    if cooperative && (encounter_angle - PI).abs() < 1e-12 {
        return head_on_cooperative_limit(v, omega_max, r_safe);
    }
    search_min_start_distance(v, omega_max, r_safe, encounter_angle, cooperative).0
}

/// The table for encounter angles 15, 30, ..., 180 degrees.
pub fn table(v: f64, omega_max: f64, r_safe: f64) -> Vec<Row> {
    (1..=12)
        .map(|k| {
            let angle_deg = 15.0 * k as f64;
            let theta = angle_deg.to_radians();
            let (coop, coop_turns) = search_min_start_distance(v, omega_max, r_safe, theta, true);
            let cooperative = if k == 12 { head_on_cooperative_limit(v, omega_max, r_safe) } else { coop };
            let (non_cooperative, nc_turns) = search_min_start_distance(v, omega_max, r_safe, theta, false);
            Row {
                angle_deg,
                cooperative,
                cooperative_turns: coop_turns,
                non_cooperative,
                non_cooperative_turn: nc_turns.0,
            }
        })
        .collect()
}

/// The largest link delay [s] at which a head-on encounter first heard of at
/// `r_detect` is still recoverable: during the delay the pair closes at `2 v`
/// on its straight tracks, so it is recoverable while
/// `R_d - 2 v tau >= sqrt(R_s^2 + 4 R_s v / omega_max)` (the cooperative
/// head-on limit). Negative when it is lost even over a perfect link. In
/// lockstep the decision of a tick also acts only from the next tick: a delay
/// of `n` ticks costs `n + 1` ticks of straight flight, so compare with `tau + dt`.
pub fn max_recoverable_delay(v: f64, omega_max: f64, r_safe: f64, r_detect: f64) -> f64 {
    (r_detect - head_on_cooperative_limit(v, omega_max, r_safe)) / (2.0 * v)
}

/// The distance between the two vehicles after flying `turns` for `duration`
/// with no clear-test stop, minimised over the flight: an independent check of the limits.
pub fn min_distance_turning(
    a: Kinematics,
    b: Kinematics,
    turns: (Turn, Turn),
    omega_max: f64,
    duration: f64,
    dt: f64,
) -> f64 {
    let (ca, cb) =
        (Command { omega: turns.0.omega(omega_max), v: a.v }, Command { omega: turns.1.omega(omega_max), v: b.v });
    let (mut a, mut b) = (a, b);
    let mut best = (a.position() - b.position()).norm();
    let steps = (duration / dt).ceil() as u64;
    for _ in 0..steps {
        a = integrate(&a, &ca, dt);
        b = integrate(&b, &cb, dt);
        best = best.min((a.position() - b.position()).norm());
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const V: f64 = 5.0;
    const W: f64 = 5.0;
    const RS: f64 = 1.0;

    #[test]
    fn head_on_cooperative_limit_is_sqrt5() {
        let limit = min_start_distance(V, W, RS, PI, true);
        assert!((limit - 5f64.sqrt()).abs() < 0.01, "{limit}");
        // The search finds the closed form too, turning right-right.
        let (searched, turns) = search_min_start_distance(V, W, RS, PI, true);
        assert!((searched - 5f64.sqrt()).abs() < 0.01, "{searched}");
        assert_eq!(turns, (Turn::Right, Turn::Right));
    }

    #[test]
    fn simulation_confirms_the_head_on_limit() {
        // Head-on, both at full rate for half a turn, no clear-test stop. Both
        // turn right, i.e. the same (clockwise) sense in the world frame: A
        // heading +x veers to -y, B heading -x veers to +y, and they separate.
        let limit = head_on_cooperative_limit(V, W, RS);
        let half_turn = PI / W;
        for (d, keeps) in [(limit + 0.02, true), (limit - 0.02, false)] {
            let (a, b) = collision_course(V, PI, d);
            assert!(((a.position() - b.position()).norm() - d).abs() < 1e-12);
            let m = min_distance_turning(a, b, (Turn::Right, Turn::Right), W, half_turn, 1e-4);
            assert_eq!(m >= RS, keeps, "start {d}: min distance {m}");
        }
        // Turning in opposite world senses (one left, one right) they turn into each other.
        let (a, b) = collision_course(V, PI, limit + 0.02);
        assert!(min_distance_turning(a, b, (Turn::Right, Turn::Left), W, half_turn, 1e-4) < RS);
    }

    #[test]
    fn search_matches_the_parallel_turn_closed_form() {
        for row in table(V, W, RS) {
            let closed = parallel_turn_limit(V, W, RS, row.angle_deg.to_radians());
            // The search never does worse than a maneuver it includes.
            assert!(row.cooperative <= closed + 1e-4, "{row:?} closed {closed}");
            if row.cooperative_turns == (Turn::Left, Turn::Right) {
                assert!((row.cooperative - closed).abs() < 1e-4, "{row:?} closed {closed}");
            }
        }
    }

    #[test]
    fn non_cooperative_needs_more_room_at_every_angle() {
        for row in table(V, W, RS) {
            assert!(row.non_cooperative > row.cooperative, "{row:?}");
            assert!(row.cooperative >= RS && row.non_cooperative.is_finite(), "{row:?}");
        }
    }

    #[test]
    fn success_is_monotone_in_start_distance() {
        // The bisection's premise, checked on a grid for every angle and combination.
        let dt = STEP_FRACTION * RS / V;
        for k in 1..=12 {
            let theta = (15.0 * k as f64).to_radians();
            for coop in [true, false] {
                for &turns in combinations(coop) {
                    let mut seen_ok = false;
                    for i in 0..40 {
                        let d = RS + 0.1 * i as f64;
                        let (a, b) = collision_course(V, theta, d);
                        let ok = keeps_separation(a, b, turns, W, RS, dt * 5.0);
                        assert!(!seen_ok || ok, "theta {k}x15 {turns:?}: fails at {d} after succeeding");
                        seen_ok |= ok;
                    }
                }
            }
        }
    }

    #[test]
    fn delay_budget_at_the_paper_numbers() {
        let tau = max_recoverable_delay(V, W, RS, 3.0);
        assert!((tau - (3.0 - 5f64.sqrt()) / 10.0).abs() < 1e-12);
        assert!(max_recoverable_delay(V, W, RS, 2.0) < 0.0);
    }
}
