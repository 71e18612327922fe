//! The uavca agent: one UAV flown as its own process over Zenoh, and the Zenoh
//! plumbing the world shares with it.

pub mod fly;
pub mod net;

pub use fly::{fly, AgentConfig};
