//! Sides, pass sides and what `cone` remembers between ticks.

use crate::model::geometry::Vec2;
use crate::model::modes::Other;
use std::collections::BTreeMap;

/// Which side of the goal bearing a deviation lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    /// Clockwise of the bearing: `wrap(heading - bearing) < 0`.
    Right,
    /// Counter-clockwise of the bearing.
    Left,
}

/// The side on which a pair passes, a property of the pair: with `L = p_j - p_i`
/// and `W = V_i - V_j`, the sign of `L x W` is the same seen from i and from j
/// (both vectors change sign), so both vehicles agree on it without talking.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// `L x W <= 0`: each keeps the other on its left (port to port), the
    /// rules of the air: head-on both turn right; converging, the one that has
    /// the other on its right passes behind it.
    Port,
    /// `L x W >= 0`: starboard to starboard, kept only when the pair was
    /// already passing that way by a clear margin when the conflict began.
    Starboard,
    /// No convention: obstacles and non-cooperative intruders, which do not take part.
    Either,
}

/// What `cone` remembers between ticks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConeMemory {
    /// The side of the current deviation; `None` while the mission law flies.
    pub side: Option<Side>,
    /// Pairs in conflict, each with what was latched when its conflict began
    /// (like (23)'s maneuver, latched at entry); a pair leaves when it diverges.
    pub conflicts: BTreeMap<Other, Conflict>,
    /// The guard's agreed escape per pair within `R_d` (step 8).
    pub escapes: BTreeMap<Other, Escape>,
    /// The plan out of a stalled deviation, while it flies (step 5, `plan.rs`).
    pub plan: Option<Plan>,
    /// The sense of the long way round while it turns (left: counter-clockwise;
    /// step 6b, `long_way.rs`).
    pub long_way: Option<Side>,
}

/// A plan out of a stalled deviation: fly `heading` (world frame) until
/// `until` (the decision clock), when the goal's heading was predicted clear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    pub heading: f64,
    pub until: f64,
}

/// A pair's agreed escape (step 8): its turn senses in the pair's order
/// (smaller id first; the vehicle first against a party that takes no part),
/// and since when it flies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Escape {
    pub turns: (crate::model::feasibility::Turn, crate::model::feasibility::Turn),
    /// Since when it flies [s]; `None` while the law's command flies.
    pub since: Option<f64>,
}

/// A pair in conflict, as latched when the conflict began.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conflict {
    /// The side on which the pair passes.
    pub pass: Pass,
    /// The other party's velocity at entry: what a cooperative partner flies
    /// again if it turns back before the conflict is over ([`credited`]).
    pub entry_v: Vec2,
    /// Own heading at entry [rad]: a deviation keeps to the pass side's
    /// world sense from it ([`super::fan`]'s `turns_as`).
    pub entry_psi: f64,
}
