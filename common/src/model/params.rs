//! The avoidance parameters: one struct whose `Default` is the paper's values.
//!
//! Every default of a scenario's `[params]` table is documented here, once.

use crate::model::named::named_enum;
use serde::{Deserialize, Serialize};

/// Which vector (23)'s `gamma` is measured from (docs/MODEL.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GammaReference {
    /// From the line of sight `L = p_j - p_i`: `gamma = 0` on a collision
    /// course. The reading under which Theorem 1 and (28) hold.
    LineOfSight,
    /// From `P_ij = p_i - p_j` as (23) prints it: `gamma = pi` on a collision
    /// course. Affects only the maneuver (23), not the clear test.
    Literal,
}

/// How the per-pair maneuvers are combined (30)–(31).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Influence {
    /// `k_hat_j = k_j / sum k`, so a single conflict gets its full maneuver.
    Normalized,
    /// (31) as printed: `U = sum k_j u_j`, no normalisation.
    Literal,
}

named_enum! {
    /// The avoidance law an agent runs (docs/MODEL.md §9): `params.policy`, and
    /// the same spelling in `summary.json`, the suite's tables and every flag.
    PolicyName {
        /// Mission law only: the baseline.
        None => "none",
        /// The paper's law, docs/MODEL.md §4–5.
        Paper => "paper",
        /// A signed collision-cone law: the reachable heading nearest the goal
        /// for which Theorem 1's clear test holds against every contact (docs/MODEL.md §9).
        Cone => "cone",
        /// ORCA (reciprocal velocity obstacles, crate `dodgy_2d`) mapped to the
        /// unicycle by heading (docs/MODEL.md §9).
        Orca => "orca",
    }
}

/// The scenario's `[params]`: what every agent and the world agree on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Avoidance law; default `paper`.
    pub policy: PolicyName,
    /// Cruise speed `v` [m/s]; default 5.0 (section 5 of the paper).
    pub speed: f64,
    /// `v_min` of (2) [m/s]; default 5.0 (constant speed).
    pub v_min: f64,
    /// `v_max` of (2) [m/s]; default 5.0.
    pub v_max: f64,
    /// `omega_max` of (2) [rad/s]; default 5.0, so `R_s = v / omega_max` meets Theorem 1 2).
    pub omega_max: f64,
    /// `R_d`, the detection radius (3) [m]; default 3.0.
    pub r_detect: f64,
    /// `R_c^i`, the conflict radius for entering danger (4.2) [m]; default 1.5.
    pub r_conflict_in: f64,
    /// `R_c^o`, the conflict radius for leaving danger (4.2) [m]; default 2.0.
    pub r_conflict_out: f64,
    /// `R_s`, the required separation (5) [m]; default 1.0. docs/MODEL.md §3: the
    /// separation is `R_s`, not `2 R_s`.
    pub r_safe: f64,
    /// `R_c^a`, the influence distance of (30) [m]; default 1.7.
    pub r_influence: f64,
    /// Wingspan `l_ws` [m]: a distance below it is a collision; default 0.4.
    pub wingspan: f64,
    /// `K_psi`, the heading gain [1/s]; default 10.0.
    pub k_heading: f64,
    /// A vehicle within this distance of its goal has arrived and leaves the airspace [m]; default 0.3.
    pub goal_radius: f64,
    /// Extrapolate neighbours from their stamped sim time (docs/MODEL.md §7); default false.
    pub compensate: bool,
    /// Combination of (31); default `normalized`.
    pub influence: Influence,
    /// Reference of (23)'s `gamma`; default `line_of_sight`.
    pub gamma_reference: GammaReference,
    /// A neighbour not heard from for this long is forgotten [s]; default 0.5.
    pub stale_after: f64,
    /// Optional horizon `T_h` of the clear test [s]: a closest approach later
    /// than this counts as clear; default infinite (no horizon).
    pub horizon: f64,
    /// `cone`: extra separation on top of `R_s` in its clear test [m]; it
    /// absorbs the heading lag (`1 / K_psi`) and the tick between decisions,
    /// during which the law's "velocity along the candidate" is not yet true;
    /// default 0.2 (0 is allowed: Theorem 1's bare test).
    pub cone_margin: f64,
    /// `cone`: look-ahead `T` [s]: the candidate headings are those reachable
    /// within `T` at full rate, `psi +- omega_max T`; default 0.3 (±1.5 rad
    /// at the paper's `omega_max = 5`).
    pub cone_lookahead: f64,
    /// `cone`: spacing of the candidate headings in the fan [rad]; default 0.01.
    pub cone_resolution: f64,
    /// `cone`: hysteresis [rad]: while a conflict persists, the side chosen
    /// (left or right of the goal bearing) is kept unless the other side's best
    /// heading is nearer the goal bearing by more than this; default 0.2.
    pub cone_switch_margin: f64,
    /// `cone`: the rules of the air [rad]: on a fresh conflict the law turns
    /// right unless the best left heading is nearer the goal bearing by more
    /// than this. Symmetric encounters give near ties, not exact ones (the two
    /// vehicles' frames round differently), so the right-hand rule needs a
    /// width to act on both; default 0.2.
    pub cone_right_bias: f64,
    /// `cone`: a bound on the link's delay [s] the law assumes on top of what
    /// it measures: it widens every neighbour's separation for the larger of
    /// the state's stamped age and this; default 0 (the stamped age alone).
    pub cone_delay_bound: f64,
    /// `cone`: fly the guard (docs/MODEL.md §9, step 8), a safety filter that
    /// keeps for each pair an escape the physical limit would fly and lets the
    /// law's command through only while that escape still works a tick later;
    /// default false: on the tuning suite it costs losses in fleets and path
    /// length (RESULTS.md), so it is an option to study, not the default.
    pub cone_guard: bool,
    /// `cone`: a pair in conflict deviates only in its pass side's world
    /// sense from the heading it entered with (port to port, right of it;
    /// starboard, left), so both vehicles turn the relative velocity instead
    /// of shrinking it into side-by-side flight (docs/MODEL.md §9, step 3);
    /// default false: on the tuning material it halves the losses beyond the
    /// delay budget, but within it trades losses for collisions and loses a
    /// tuning case the default keeps (docs/MODEL.md §9): an option to study.
    pub cone_pass_turns: bool,
    /// `orca`: ORCA's time horizon `tau` [s] for vehicles and obstacles: only
    /// collisions sooner than this constrain the velocity; default 2.0
    /// (longer than any closure inside `R_d` at the paper's speeds).
    pub orca_time_horizon: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            policy: PolicyName::Paper,
            speed: 5.0,
            v_min: 5.0,
            v_max: 5.0,
            omega_max: 5.0,
            r_detect: 3.0,
            r_conflict_in: 1.5,
            r_conflict_out: 2.0,
            r_safe: 1.0,
            r_influence: 1.7,
            wingspan: 0.4,
            k_heading: 10.0,
            goal_radius: 0.3,
            compensate: false,
            influence: Influence::Normalized,
            gamma_reference: GammaReference::LineOfSight,
            stale_after: 0.5,
            horizon: f64::INFINITY,
            cone_margin: 0.2,
            cone_lookahead: 0.3,
            cone_resolution: 0.01,
            cone_switch_margin: 0.2,
            cone_right_bias: 0.2,
            cone_delay_bound: 0.0,
            cone_guard: false,
            cone_pass_turns: false,
            orca_time_horizon: 2.0,
        }
    }
}
