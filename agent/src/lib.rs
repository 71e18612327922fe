//! The uavca agent: one UAV flown as its own process over Zenoh.

pub mod error;
pub mod flight;
pub mod floor;
pub mod fly;

pub use error::AgentError;
pub use floor::echo_probes;
pub use fly::{fly, AgentConfig};
