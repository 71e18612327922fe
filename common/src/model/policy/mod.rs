//! Avoidance policies (docs/MODEL.md §9): pure functions of what a vehicle knows.
//!
//! `(own state, neighbour picture, params, per-pair memory) -> command`.
//! No I/O, no clock, no randomness: the same inputs give the same bits in
//! every process, which is what makes a distributed run equal the reference.

mod cone;
pub mod decision;
mod mission;
mod orca;
mod paper;
pub mod situation;

pub use cone::{ConeMemory, Pass, Side};
pub use decision::{Decision, PairEvent, PairEventKind};
pub use mission::mission_omega;
pub use situation::{Memory, Neighbour, Policy, Situation};

use crate::model::params::PolicyName;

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
