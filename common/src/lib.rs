//! The pure core of uavca: geometry, dynamics, the avoidance laws, the per-pair
//! mode machine, the link model, metrics, the scenario schema, the wire format
//! and the world's tick loop. No tokio, no zenoh, no I/O, no clock.

pub mod acl;
pub mod agent_core;
pub mod by_id;
pub mod classify;
pub mod dynamics;
pub mod events;
pub mod feasibility;
pub mod flags;
pub mod floor_wire;
pub mod geometry;
pub mod link;
pub mod messages;
pub mod metrics;
pub mod modes;
pub mod params;
pub mod pilot;
pub mod plot_trace;
pub mod policy;
pub mod record;
pub mod rescore;
pub mod rng;
pub mod rotation;
pub mod scenario;
pub mod summary;
pub mod tick_loop;
pub mod virtual_fleet;
pub mod world_core;

pub use scenario::Scenario;
pub mod keys;
pub mod spatial;
pub mod wire;
