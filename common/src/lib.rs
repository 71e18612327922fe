//! The pure core of uavca: no tokio, no zenoh, no I/O, no clock. Its rooms, from
//! the bottom up (each imports only the rooms above it in this list; ARCHITECTURE.md):
//!
//! - [`model`]: the mathematics of the paper and beyond: parameters, geometry,
//!   dynamics, the mode machine, the avoidance laws, the physical limit, the
//!   scenario schema, the seeded randomness, the spatial index;
//! - [`proto`]: what world and agents say to each other: the messages by
//!   direction, their one wire encoding, the keys, the access rules, drop reasons;
//! - [`record`]: what a run writes each tick: rows, events, metrics (32)–(33);
//! - [`engine`]: the one tick loop, the world's state, the link, the agent's
//!   core around its pilot, the in-process fleet on a virtual clock;
//! - [`score`]: what is read from a flown run: its summary, rescoring from the
//!   rows on disk, attribution of losses, the (28) rotation, the plots' trace.

pub mod engine;
pub mod flags;
pub mod model;
pub mod proto;
pub mod record;
pub mod score;

pub use model::scenario::Scenario;
