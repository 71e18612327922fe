//! `--ros2 [DOMAIN]`: the run published to ROS 2 as rmw_zenoh does it, on a
//! session of its own joined to the ROS side's Zenoh router (`rmw_zenohd`,
//! `tcp/127.0.0.1:7447` by default): per vehicle `PoseStamped` and
//! `Odometry`, the run's events as `String`, each sample with rmw_zenoh's
//! attachment, and liveliness tokens for the node and each publisher, so
//! `ros2 topic list` and `ros2 topic echo` see them. The session only puts
//! and declares tokens: nothing from the ROS side reaches the run, and a
//! slow subscriber never slows it (samples are dropped under congestion).

use crate::run_folder::output::RunFolder;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use uavca_common::engine::tick_loop::{FleetAbort, TickSink};
use uavca_common::engine::world_core::{Records, WorldCore};
use uavca_common::record::ros2::attachment::{attachment, gid_of};
use uavca_common::record::ros2::msgs::{cdr, event_text, odometry, pose_stamped};
use uavca_common::record::ros2::names::{
    data_key, events_topic, node_token, odom_topic, pose_topic, publisher_token, RosType, ODOMETRY, POSE_STAMPED,
    STRING,
};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::{Session, Wait};

/// rmw_zenohd's default endpoint, which ROS 2 nodes on a host join.
pub const DEFAULT_ROS2_ROUTER: &str = "tcp/127.0.0.1:7447";

/// The highest ROS 2 domain id (`ROS_DOMAIN_ID`).
pub const MAX_DOMAIN: u32 = 232;

/// Where and how to publish: `--ros2 [DOMAIN]` and `--ros2-router ENDPOINT`.
#[derive(Debug, Clone)]
pub struct Ros2Target {
    pub domain: u32,
    pub router: String,
}

/// One ROS 2 publisher: its key, GID, next sequence number and token.
struct RosPublisher {
    publisher: Publisher<'static>,
    gid: [u8; 16],
    seq: i64,
    _token: LivelinessToken,
}

/// The run's ROS 2 publishers on their own session.
pub struct Ros2Bridge {
    _session: Session,
    _node: LivelinessToken,
    poses: BTreeMap<u32, RosPublisher>,
    odoms: BTreeMap<u32, RosPublisher>,
    events: RosPublisher,
    /// Stamps from the wall clock (realtime) or the sim time (lockstep).
    wall_stamps: bool,
    /// Samples zenoh refused to take (counted, never fatal).
    failed: u64,
}

impl Ros2Bridge {
    /// Joins the ROS side's router and declares the node and its publishers
    /// for vehicles `ids` of run `run`.
    pub fn open(target: &Ros2Target, run: &str, ids: &[u32], wall_stamps: bool) -> Result<Ros2Bridge> {
        let where_ = format!("--ros2-router {}", target.router);
        let config = uavca_net::client_config(&target.router, &Default::default())?;
        let session = uavca_net::open_within(config, Duration::from_secs(5), &where_).with_context(|| {
            format!("--ros2: no Zenoh router at {} (start rmw_zenohd there, or give --ros2-router)", target.router)
        })?;
        let zid = session.zid().to_string();
        let d = target.domain;
        let node = session.liveliness().declare_token(node_token(d, &zid, 0)).wait().map_err(anyhow::Error::msg)?;
        let mut eid = 0;
        let mut declare = |topic: String, ty: &RosType| -> Result<RosPublisher> {
            eid += 1;
            let token = publisher_token(d, &zid, 0, eid, &topic, ty);
            let publisher = session
                .declare_publisher(data_key(d, &topic, ty))
                .congestion_control(CongestionControl::Drop)
                .wait()
                .map_err(anyhow::Error::msg)
                .with_context(|| format!("declaring the ROS 2 publisher of {topic}"))?;
            let gid = gid_of(&token);
            let _token = session.liveliness().declare_token(token).wait().map_err(anyhow::Error::msg)?;
            Ok(RosPublisher { publisher, gid, seq: 0, _token })
        };
        let mut poses = BTreeMap::new();
        let mut odoms = BTreeMap::new();
        for &id in ids {
            poses.insert(id, declare(pose_topic(run, id), &POSE_STAMPED)?);
            odoms.insert(id, declare(odom_topic(run, id), &ODOMETRY)?);
        }
        let events = declare(events_topic(run), &STRING)?;
        tracing::info!(domain = d, router = target.router, "publishing to ROS 2 as node uavca_world");
        Ok(Ros2Bridge { _session: session, _node: node, poses, odoms, events, wall_stamps, failed: 0 })
    }

    /// Publishes one tick's records.
    pub fn publish(&mut self, records: &Records) {
        let now = SystemTime::now().duration_since(UNIX_EPOCH).unwrap_or_default();
        let now_ns = i64::try_from(now.as_nanos()).unwrap_or(i64::MAX);
        let mut failed = 0;
        let mut put = |p: &mut RosPublisher, payload: Result<Vec<u8>, _>| {
            p.seq += 1;
            let sent = payload.map_err(|e: uavca_common::record::ros2::msgs::CdrError| e.to_string()).and_then(|b| {
                p.publisher
                    .put(b)
                    .attachment(attachment(p.seq, now_ns, &p.gid).to_vec())
                    .wait()
                    .map_err(|e| e.to_string())
            });
            if let Err(e) = sent {
                tracing::debug!("a ROS 2 sample was not sent: {e}");
                failed += 1;
            }
        };
        for row in &records.rows {
            let stamp = if self.wall_stamps { now.as_secs_f64() } else { row.t };
            if let Some(p) = self.poses.get_mut(&row.id) {
                put(p, cdr(&pose_stamped(row, stamp)));
            }
            if let Some(p) = self.odoms.get_mut(&row.id) {
                put(p, cdr(&odometry(row, stamp)));
            }
        }
        for e in &records.events {
            put(&mut self.events, cdr(&event_text(e)));
        }
        self.failed += failed;
    }
}

impl Drop for Ros2Bridge {
    fn drop(&mut self) {
        if self.failed > 0 {
            tracing::warn!("ROS 2: {} samples were not sent", self.failed);
        }
    }
}

/// The run folder's sink with the ROS 2 bridge beside it: each tick's
/// records published, then written.
pub struct WithRos2<'a> {
    pub folder: &'a mut RunFolder,
    pub bridge: &'a mut Ros2Bridge,
}

impl TickSink for WithRos2<'_> {
    fn tick_closed(&mut self, core: &mut WorldCore) -> Result<(), FleetAbort> {
        let records = core.take_records();
        self.bridge.publish(&records);
        self.folder.write(records)
    }
}
