//! The run's MCAP log, written as the run flies, in one of two profiles:
//! Foxglove's (`foxglove`, the default: its own schemas through the Foxglove
//! SDK, with JSON plot channels) or ROS 2's (`ros2`: CDR messages with
//! `ros2msg` schemas, which `ros2 bag` and the ROS 2 MCAP readers open).

pub mod foxglove;
pub mod live;
pub mod plots_json;
pub mod ros2;
mod scene;

use anyhow::Result;
use std::path::{Path, PathBuf};
use uavca_common::record::metrics::Sample;
use uavca_common::record::rows::{EventRow, TrajectoryRow};
use uavca_common::score::summary::LiveViewStats;
use uavca_common::Scenario;

/// The profile of the MCAP log (`--mcap-profile`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum McapProfile {
    /// Foxglove's scene, transforms and log, and JSON plot channels per vehicle.
    #[default]
    Foxglove,
    /// ROS 2: per vehicle `PoseStamped` and `Odometry`, events as `String`, CDR.
    Ros2,
}

/// Where the log goes and in which profile: `--mcap FILE` (else `run.mcap`
/// in the run folder) and `--mcap-profile`; and `--live ADDR`, Foxglove's
/// WebSocket server publishing the same channels while the run flies.
#[derive(Debug, Clone, Default)]
pub struct McapSpec {
    pub path: Option<PathBuf>,
    pub profile: McapProfile,
    pub live: Option<std::net::SocketAddr>,
}

/// A log being written: whole ticks in, chunks out.
pub trait McapLog: Send {
    /// Logs whole ticks: their rows, metric samples and events.
    fn put_records(&mut self, rows: &[TrajectoryRow], samples: &[Sample], events: &[EventRow]) -> Result<()>;
    /// Closes the current chunk and writes it to disk.
    fn flush(&mut self) -> Result<()>;
    /// Writes the summary and index sections: the file is complete. With a
    /// live view, stops it and hands back its counts.
    fn finish(self: Box<Self>) -> Result<Option<LiveViewStats>>;
}

/// Starts the log of `scenario` at `path` as `spec` says (its path aside).
pub fn create(path: &Path, scenario: &Scenario, spec: &McapSpec) -> Result<Box<dyn McapLog>> {
    Ok(match spec.profile {
        McapProfile::Foxglove => Box::new(foxglove::FoxgloveLog::create(path, scenario, spec.live)?),
        McapProfile::Ros2 if spec.live.is_some() => {
            anyhow::bail!("--live serves Foxglove's channels: it goes with --mcap-profile foxglove, not ros2")
        }
        McapProfile::Ros2 => Box::new(ros2::Ros2Log::create(path, scenario)?),
    })
}

/// Sim time as MCAP's nanoseconds (the link's conversion: negative and NaN give 0).
pub(crate) use uavca_common::engine::link::nanos;
