//! The mathematics: what a vehicle is, how it flies, how it decides, what a
//! scenario holds. Imports no other room.

pub mod by_id;
pub mod dynamics;
pub mod feasibility;
pub mod geometry;
pub mod modes;
pub mod named;
pub mod params;
pub mod policy;
pub mod rng;
pub mod scenario;
pub mod spatial;
