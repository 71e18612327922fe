//! The run as ROS 2 sees it over rmw_zenoh (docs/MODEL.md §11): topic names
//! and key expressions (`names`), the messages and their CDR encoding
//! (`msgs`), the attachment every sample carries (`attachment`), and the
//! liveliness tokens that put the world in the ROS graph (`names`). Pure:
//! the world's runtime publishes what these functions build.

pub mod attachment;
pub mod msgs;
pub mod names;
#[cfg(test)]
mod type_hash;
pub mod types;
