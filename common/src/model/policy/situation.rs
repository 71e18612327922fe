//! What a policy is given (the vehicle's situation, its neighbours, its memory)
//! and the one trait every law implements.

use crate::model::dynamics::Kinematics;
use crate::model::geometry::Vec2;
use crate::model::modes::{Latched, Other};
use crate::model::params::Params;
use crate::model::policy::cone::memory::ConeMemory;
use crate::model::policy::decision::{Decision, PairEvent, PairEventKind};
use crate::model::scenario::Obstacle;
use std::collections::BTreeMap;

/// A neighbour as the policy sees it (after any delay compensation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    pub id: u32,
    /// Its state now: the stamped state, extrapolated when `params.compensate` is set.
    pub kin: Kinematics,
    /// False for scripted intruders: they will not do their half of a maneuver.
    pub cooperative: bool,
    /// The state as stamped by the neighbour, `age` seconds ago.
    pub stamped: Kinematics,
    /// The turn rate the neighbour reported with it [rad/s].
    pub omega: f64,
    /// How old the stamped state is at the decision [s]: the link's delay.
    pub age: f64,
}

impl Neighbour {
    /// A neighbour whose state is fresh (age zero, reported flying straight).
    pub fn current(id: u32, kin: Kinematics, cooperative: bool) -> Self {
        Neighbour { id, kin, cooperative, stamped: kin, omega: 0.0, age: 0.0 }
    }
}

/// Everything a policy may look at for one decision.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    pub id: u32,
    /// The time of the decision [s] (sim time, or the run's clock in realtime).
    pub t: f64,
    pub own: Kinematics,
    /// The waypoint being flown to.
    pub target: Vec2,
    /// Neighbours within `R_d` and not stale, sorted by id.
    pub neighbours: &'a [Neighbour],
    /// All static obstacles of the scenario (the policy applies `R_d`).
    pub obstacles: &'a [Obstacle],
    pub params: &'a Params,
}

/// A neighbour or obstacle within `R_d`, as every law sees it (one place for
/// the detection region (3) and obstacle surface distances).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contact {
    pub other: Other,
    /// `P = p_i - p_j` (9).
    pub p: Vec2,
    /// The contact's velocity `V_j` (zero for an obstacle).
    pub v: Vec2,
    /// Distance: centre to centre, or to an obstacle's surface [m].
    pub d: f64,
    /// Obstacle radius, 0 for vehicles.
    pub radius: f64,
    /// A cooperative vehicle, which follows the same pass convention.
    pub cooperative: bool,
    /// How far the contact may be from where it is believed to be [m] (0
    /// unless a law widens for the age of the state, as `cone` does).
    pub uncertainty: f64,
    /// How old the state behind it is [s] (0 for an obstacle).
    pub age: f64,
}

/// Every neighbour and obstacle within `R_d`: vehicles by id, then obstacles by index.
pub(crate) fn contacts(s: &Situation<'_>) -> Vec<Contact> {
    let own_p = s.own.position();
    let r_d = s.params.r_detect;
    let mut out = Vec::new();
    for n in s.neighbours {
        let p = own_p - n.kin.position();
        let d = p.norm();
        if d < r_d {
            out.push(Contact {
                other: Other::Vehicle(n.id),
                p,
                v: n.kin.velocity(),
                d,
                radius: 0.0,
                cooperative: n.cooperative,
                uncertainty: 0.0,
                age: n.age,
            });
        }
    }
    for (k, o) in s.obstacles.iter().enumerate() {
        let p = own_p - o.center();
        let d = p.norm() - o.radius;
        if d < r_d {
            out.push(Contact {
                other: Other::Obstacle(k as u32),
                p,
                v: Vec2::zeros(),
                d,
                radius: o.radius,
                cooperative: false,
                uncertainty: 0.0,
                age: 0.0,
            });
        }
    }
    out
}

/// Drops what is remembered about every pair whose other party is not among
/// `contacts` (stale, or beyond `R_d`): a pair must not act on a neighbour
/// no longer heard. Returns a `Forgotten` event for each, in the map's order.
pub(crate) fn forget_unseen<V>(pairs: &mut BTreeMap<Other, V>, contacts: &[Contact]) -> Vec<PairEvent> {
    let mut events = Vec::new();
    pairs.retain(|other, _| {
        let seen = contacts.iter().any(|c| c.other == *other);
        if !seen {
            events.push(PairEvent { other: *other, kind: PairEventKind::Forgotten });
        }
        seen
    });
    events
}

/// Per-pair memory a policy keeps between ticks; owned by the agent.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Memory {
    /// Pairs in danger and their latched maneuvers; absent = safe.
    pub pairs: BTreeMap<Other, Latched>,
    /// `cone`'s side of deviation (its hysteresis) and its pairs in conflict
    /// with their latched pass sides.
    pub cone: ConeMemory,
}

/// An avoidance law.
pub trait Policy: Send + Sync {
    fn decide(&self, situation: &Situation<'_>, memory: &mut Memory) -> Decision;
}
