//! The uavca agent: one UAV flown as its own process over Zenoh.

pub mod error;
pub mod fly;

pub use error::AgentError;
pub use fly::{fly, AgentConfig};
