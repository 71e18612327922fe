//! The run as a ROS 2 MCAP log (profile `ros2`): per vehicle
//! `geometry_msgs/msg/PoseStamped` and `nav_msgs/msg/Odometry`, the events as
//! `std_msgs/msg/String`, on the topics `--ros2` publishes, CDR-encoded
//! with `ros2msg` schemas, stamped with sim time, with a summary and
//! statistics, so `ros2 bag play` and the ROS 2 MCAP readers open it.

use crate::run_folder::mcap::{nanos, McapLog};
use anyhow::{Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use uavca_common::record::metrics::Sample;
use uavca_common::record::ros2::msgs::{cdr, event_text, odometry, pose_stamped};
use uavca_common::record::ros2::names::{
    events_topic, odom_topic, pose_topic, RosType, ODOMETRY, POSE_STAMPED, STRING,
};
use uavca_common::record::ros2::types::ros2msg;
use uavca_common::record::rows::{EventRow, TrajectoryRow};
use uavca_common::score::summary::LiveViewStats;
use uavca_common::Scenario;

/// The ROS 2 MCAP log of one run, written as it flies (chunks, as the JSON log).
pub struct Ros2Log {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    seq: u32,
    /// Per vehicle id: its pose and odometry channels.
    vehicles: BTreeMap<u32, (u16, u16)>,
    events: u16,
}

impl Ros2Log {
    /// Starts the log at `path` with channels for every vehicle and intruder of `scenario`.
    pub fn create(path: &Path, scenario: &Scenario) -> Result<Self> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let options = mcap::WriteOptions::new()
            .compression(None)
            .profile("ros2")
            .library(concat!("uavca ", env!("CARGO_PKG_VERSION")));
        let mut w =
            options.create(BufWriter::new(file)).with_context(|| format!("starting MCAP file {}", path.display()))?;
        let mut schema = |ty: &RosType| w.add_schema(ty.name, "ros2msg", ros2msg(ty.name).as_bytes());
        let (pose, odom, string) = (schema(&POSE_STAMPED)?, schema(&ODOMETRY)?, schema(&STRING)?);
        let meta = BTreeMap::new();
        let run = &scenario.name;
        let mut ids = scenario.vehicle_ids();
        ids.extend(scenario.intruders.iter().map(|t| t.id));
        let mut vehicles = BTreeMap::new();
        for id in ids {
            let p = w.add_channel(pose, &pose_topic(run, id), "cdr", &meta)?;
            let o = w.add_channel(odom, &odom_topic(run, id), "cdr", &meta)?;
            vehicles.insert(id, (p, o));
        }
        let events = w.add_channel(string, &events_topic(run), "cdr", &meta)?;
        Ok(Ros2Log { path: path.to_path_buf(), w, seq: 0, vehicles, events })
    }

    fn put(&mut self, channel: u16, t: f64, msg: &impl Serialize) -> Result<()> {
        let data = cdr(msg)?;
        self.seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        self.w.write_to_known_channel(&header, &data).with_context(|| format!("writing {}", self.path.display()))
    }
}

impl McapLog for Ros2Log {
    fn put_records(&mut self, rows: &[TrajectoryRow], _: &[Sample], events: &[EventRow]) -> Result<()> {
        for r in rows {
            let Some(&(pose, odom)) = self.vehicles.get(&r.id) else { continue };
            self.put(pose, r.t, &pose_stamped(r, r.t))?;
            self.put(odom, r.t, &odometry(r, r.t))?;
        }
        for e in events {
            self.put(self.events, e.t, &event_text(e))?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.w.flush().with_context(|| format!("writing {}", self.path.display()))
    }

    fn finish(mut self: Box<Self>) -> Result<Option<LiveViewStats>> {
        self.w.finish().with_context(|| format!("finishing MCAP file {}", self.path.display()))?;
        Ok(None)
    }
}
