//! `report`: RESULTS.md and its figures under `results/`, each section beside
//! the claims it may make.

pub mod claims;
pub mod delay;
pub mod inputs;
pub mod rotation;
pub mod suite;
pub mod write;
