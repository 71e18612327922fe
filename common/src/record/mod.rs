//! What a run writes as it flies: trajectory, metric and event rows, the
//! event kinds, and the metrics (32)–(33). Imports [`crate::model`] and [`crate::proto`].

pub mod events;
pub mod metrics;
pub mod ros2;
pub mod rows;
