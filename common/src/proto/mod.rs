//! The protocol between world and agents: messages by direction, their one
//! wire encoding with its version, every key expression, the access rules
//! generated from the roster, the bench's floor probes, and why a message is
//! dropped. Imports only [`crate::model`].

pub mod acl;
pub mod drops;
pub mod floor;
pub mod keys;
pub mod to_agent;
pub mod to_world;
pub mod wire;
