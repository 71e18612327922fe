//! Avoidance policies (SPEC 9): pure functions of what a vehicle knows.
//!
//! `(own state, neighbour picture, params, per-pair memory) -> command`.
//! No I/O, no clock, no randomness: the same inputs give the same bits in
//! every process, which is what makes a distributed run equal the reference.

mod cone;
mod mission;
mod orca;
mod paper;

pub use cone::{ConeMemory, Pass, Side};
pub use mission::mission_omega;

use crate::dynamics::Kinematics;
use crate::geometry::Vec2;
use crate::messages::Decision;
use crate::modes::{Latched, Other};
use crate::params::{Params, PolicyName};
use crate::scenario::Obstacle;
use std::collections::BTreeMap;

/// A neighbour as the policy sees it (after any delay compensation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    pub id: u32,
    pub kin: Kinematics,
    /// False for scripted intruders: they will not do their half of a maneuver.
    pub cooperative: bool,
}

/// Everything a policy may look at for one decision.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    pub id: u32,
    pub own: Kinematics,
    /// The waypoint being flown to.
    pub target: Vec2,
    /// Neighbours within `R_d` and not stale, sorted by id.
    pub neighbours: &'a [Neighbour],
    /// All static obstacles of the scenario (the policy applies `R_d`).
    pub obstacles: &'a [Obstacle],
    pub params: &'a Params,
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

/// The policy of a given name.
pub fn policy_for(name: PolicyName) -> Box<dyn Policy> {
    match name {
        PolicyName::None => Box::new(mission::MissionOnly),
        PolicyName::Paper => Box::new(paper::PaperPolicy),
        PolicyName::Cone => Box::new(cone::ConePolicy),
        PolicyName::Orca => Box::new(orca::OrcaPolicy),
    }
}

#[cfg(test)]
mod tests;
