//! The run as an MCAP log for Foxglove (profile `foxglove`, the default),
//! through the Foxglove SDK and its own schemas, so the 3D panel shows the
//! swarm without a line of user code: each vehicle's frame `vehicle_<id>` in
//! `/tf` (`foxglove.FrameTransforms`, every tick up to [`TF_VEHICLES`]
//! vehicles, every `N / TF_VEHICLES` ticks above), and in `/scene`
//! (`foxglove.SceneUpdate`) an arrow with its `R_s` and `R_d` circles locked
//! to that frame (coloured by mode, sent again when the mode changes), its
//! goal, and its flown path (every [`PATH_EVERY`] s, in at most
//! [`PATHS_BUDGET`] points for the whole fleet, so the file stays linear in the run). The events go to `/events`
//! as `foxglove.Log`; per-vehicle plots (state, command and metrics (32)–(33)
//! in one message, and the mode) are JSON channels (`plots_json`). Stamped
//! with sim time.

use crate::run_folder::mcap::live::LiveView;
use crate::run_folder::mcap::plots_json::{mode_topic, state_json, state_topic, ModeMsg, MODE_SCHEMA, STATE_SCHEMA};
use crate::run_folder::mcap::scene;
use crate::run_folder::mcap::{nanos, McapLog};
use anyhow::{Context as _, Result};
use foxglove::messages::{FrameTransform, FrameTransforms, Log, Point3, SceneEntity, SceneUpdate, Vector3};
use foxglove::{Channel, Context, McapWriterHandle, PartialMetadata, RawChannel, Schema};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use uavca_common::model::modes::Mode;
use uavca_common::record::metrics::Sample;
use uavca_common::record::ros2::msgs::WORLD_FRAME;
use uavca_common::record::rows::{EventRow, TrajectoryRow};
use uavca_common::score::summary::LiveViewStats;
use uavca_common::Scenario;

/// The fleet size up to which `/tf` and the state plots carry every tick; a
/// larger fleet's frames and plot messages go every `ceil(N / TF_VEHICLES)`
/// ticks (20 Hz for 1000 vehicles at `dt` = 0.01 s; every tick stays in
/// `trajectory.csv` and `metrics.csv`). Measured: frames every tick made
/// writing a 1000-vehicle run cost 110 % of the loop, against 75 % without
/// them; with frames thinned, plot messages every tick still cost 67 %.
pub const TF_VEHICLES: usize = 200;

/// How often a vehicle's flown path is sent again [s of sim time].
pub const PATH_EVERY: f64 = 1.0;
/// The points all paths together keep, at most [`PATH_POINTS`] and at least
/// 32 each: when a path is full, every other point goes. A scene update of
/// every path is then about the same size whatever the fleet.
pub const PATHS_BUDGET: usize = 65_536;
pub const PATH_POINTS: usize = 512;

/// A tick's `/tf` entries, and whose each is (an index into `drawn`).
type Frames = (Vec<FrameTransform>, Vec<usize>);

/// One vehicle as the log draws it.
struct Drawn {
    id: u32,
    goal: (f64, f64),
    state: Arc<RawChannel>,
    mode: Arc<RawChannel>,
    /// Its `/tf` entry, kept from tick to tick (the names are not made again).
    frame: FrameTransform,
    last_mode: Option<Mode>,
    /// The flown path, every `stride`-th tick.
    path: Vec<Point3>,
    stride: u64,
}

/// The Foxglove log of one run, written as the run flies.
pub struct FoxgloveLog {
    /// The live view's server, stopped when the log is finished.
    live: Option<LiveView>,
    path: PathBuf,
    _ctx: Arc<Context>,
    mcap: McapWriterHandle<BufWriter<File>>,
    scene: Channel<SceneUpdate>,
    tf: Channel<FrameTransforms>,
    events: Channel<Log>,
    drawn: Vec<Drawn>,
    r_safe: f64,
    r_detect: f64,
    /// The points one path keeps.
    path_points: usize,
    /// `/tf` and the state plots every this many ticks.
    tf_every: u64,
    /// Sim time the paths were last sent at, and of the last tick logged.
    paths_at: f64,
    last_t: f64,
    buf: Vec<u8>,
}

/// A JSON channel of the log.
fn json_channel(ctx: &Arc<Context>, topic: String, schema: &'static str, title: &str) -> Result<Arc<RawChannel>> {
    let schema = Schema::new(title, "jsonschema", schema.as_bytes());
    ctx.channel_builder(topic).message_encoding("json").schema(schema).build_raw().context("declaring a log channel")
}

impl FoxgloveLog {
    /// Starts the log at `path` with channels for every vehicle and intruder
    /// of `scenario`, and with `live`, Foxglove's WebSocket server there.
    pub fn create(path: &Path, scenario: &Scenario, live: Option<std::net::SocketAddr>) -> Result<Self> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let ctx = Context::new();
        let live = live.map(|addr| LiveView::start(&ctx, addr, &scenario.name)).transpose()?;
        let options = foxglove::McapWriteOptions::new()
            .compression(None)
            .profile("")
            .library(concat!("uavca ", env!("CARGO_PKG_VERSION")));
        let mcap = ctx
            .mcap_writer_with_options(options)
            .create(BufWriter::new(file))
            .with_context(|| format!("starting MCAP file {}", path.display()))?;
        let mut drawn = Vec::new();
        let mut bodies: Vec<(u32, (f64, f64))> = scenario
            .vehicles
            .iter()
            .map(|v| (v.id, (v.goal().x, v.goal().y)))
            .chain(scenario.intruders.iter().map(|t| (t.id, (t.goal.x, t.goal.y))))
            .collect();
        bodies.sort_by_key(|b| b.0);
        for (id, goal) in bodies {
            drawn.push(Drawn {
                id,
                goal,
                state: json_channel(&ctx, state_topic(id), STATE_SCHEMA, "uavca.VehicleState")?,
                mode: json_channel(&ctx, mode_topic(id), MODE_SCHEMA, "uavca.Mode")?,
                frame: FrameTransform {
                    parent_frame_id: WORLD_FRAME.into(),
                    child_frame_id: format!("vehicle_{id}"),
                    ..Default::default()
                },
                last_mode: None,
                path: Vec::new(),
                stride: 1,
            });
        }
        let drawn_len = drawn.len();
        let path_points = (PATHS_BUDGET / drawn_len.max(1)).clamp(32, PATH_POINTS);
        Ok(FoxgloveLog {
            live,
            path: path.to_path_buf(),
            scene: ctx.channel_builder("/scene").build(),
            tf: ctx.channel_builder("/tf").build(),
            events: ctx.channel_builder("/events").build(),
            _ctx: ctx,
            mcap,
            drawn,
            path_points,
            tf_every: drawn_len.div_ceil(TF_VEHICLES).max(1) as u64,
            r_safe: scenario.params.r_safe,
            r_detect: scenario.params.r_detect,
            paths_at: f64::NEG_INFINITY,
            last_t: 0.0,
            buf: Vec::new(),
        })
    }

    fn index(&self, id: u32) -> Option<usize> {
        uavca_common::model::by_id::position_by_id(&self.drawn, id, |d| d.id)
    }

    /// The body of vehicle `id` in `mode`.
    fn body(&self, id: u32, mode: Mode, t: f64) -> SceneEntity {
        scene::body(id, mode, t, self.r_safe, self.r_detect)
    }

    /// Every vehicle's body in its last mode.
    fn bodies(&self, t: f64) -> Vec<SceneEntity> {
        self.drawn.iter().filter_map(|d| d.last_mode.map(|m| self.body(d.id, m, t))).collect()
    }

    /// Goals (when asked) and each path as flown so far.
    fn paths(&self, t: f64, with_goals: bool) -> SceneUpdate {
        let mut entities = Vec::new();
        for d in &self.drawn {
            entities.push(scene::path(d.id, &d.path, t));
            if with_goals {
                entities.push(scene::goal(d.id, d.goal, t));
            }
        }
        SceneUpdate { deletions: vec![], entities }
    }

    fn event(&mut self, e: &EventRow) {
        self.events.log_with_time(&scene::log_line(e), nanos(e.t));
    }

    /// One row (with its metrics sample): its frame, its plot messages, its
    /// path point; its body again on a mode change.
    fn row(
        &mut self,
        r: &TrajectoryRow,
        sample: Option<&Sample>,
        bodies: &mut Vec<SceneEntity>,
        frames: Option<&mut Frames>,
    ) {
        let Some(k) = self.index(r.id) else { return };
        let d = &mut self.drawn[k];
        if let Some(frames) = frames {
            d.frame.timestamp = Some(scene::stamp(r.t));
            d.frame.translation = Some(Vector3 { x: r.kin.x, y: r.kin.y, z: 0.0 });
            d.frame.rotation = Some(scene::yaw(r.kin.psi));
            frames.0.push(std::mem::take(&mut d.frame));
            frames.1.push(k);
        }
        let meta = PartialMetadata { log_time: Some(nanos(r.t)) };
        let changed = d.last_mode != Some(r.mode);
        // A mode change is plotted whatever the stride: the plot shows where it happened.
        if changed || r.tick.is_multiple_of(self.tf_every) {
            state_json(&mut self.buf, r, sample);
            d.state.log_with_meta(&self.buf, meta);
        }
        if changed {
            d.last_mode = Some(r.mode);
            let msg = ModeMsg { tick: r.tick, t: r.t, id: r.id, mode: r.mode.as_str(), danger: r.mode == Mode::Danger };
            if let Ok(json) = serde_json::to_vec(&msg) {
                d.mode.log_with_meta(&json, meta);
            }
            bodies.push(self.body(r.id, r.mode, r.t));
        }
        let d = &mut self.drawn[k];
        if r.tick.is_multiple_of(d.stride) {
            d.path.push(Point3 { x: r.kin.x, y: r.kin.y, z: 0.0 });
            if d.path.len() >= self.path_points {
                // Keep every other point and halve the rate: bounded, and still the whole path.
                d.path = d.path.iter().step_by(2).copied().collect();
                d.stride *= 2;
            }
        }
    }

    /// Gives each vehicle its `/tf` entry back after the tick's message is written.
    fn keep_frames(&mut self, frames: Vec<FrameTransform>, owners: Vec<usize>) {
        for (f, k) in frames.into_iter().zip(owners) {
            self.drawn[k].frame = f;
        }
    }
}

impl McapLog for FoxgloveLog {
    fn put_records(&mut self, rows: &[TrajectoryRow], samples: &[Sample], events: &[EventRow]) -> Result<()> {
        let mut samples = samples.iter().peekable();
        for tick in rows.chunk_by(|a, b| a.tick == b.tick) {
            let t = tick[0].t;
            let mut bodies = Vec::new();
            let mut frames =
                tick[0].tick.is_multiple_of(self.tf_every).then(|| (Vec::with_capacity(tick.len()), Vec::new()));
            for r in tick {
                // Samples come in the rows' order (tick, then id); a row may have none.
                while samples.next_if(|s| (s.tick, s.id) < (r.tick, r.id)).is_some() {}
                let sample = samples.next_if(|s| (s.tick, s.id) == (r.tick, r.id));
                self.row(r, sample, &mut bodies, frames.as_mut());
            }
            if let Some((transforms, owners)) = frames {
                let message = FrameTransforms { transforms };
                self.tf.log_with_time(&message, nanos(t));
                self.keep_frames(message.transforms, owners);
            }
            if !bodies.is_empty() {
                self.scene.log_with_time(&SceneUpdate { deletions: vec![], entities: bodies }, nanos(t));
            }
            if t >= self.paths_at + PATH_EVERY {
                // Goals once in the file; with a live view every time, with the
                // bodies, so a viewer that joins late sees the whole scene.
                let first = self.paths_at == f64::NEG_INFINITY;
                let mut update = self.paths(t, first || self.live.is_some());
                if self.live.is_some() && !first {
                    update.entities.extend(self.bodies(t));
                }
                self.scene.log_with_time(&update, nanos(t));
                self.paths_at = t;
            }
            self.last_t = t;
        }
        for e in events {
            self.event(e);
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.mcap.flush().with_context(|| format!("writing {}", self.path.display()))
    }

    fn finish(self: Box<Self>) -> Result<Option<LiveViewStats>> {
        // The whole paths, as flown to the end.
        self.scene.log_with_time(&self.paths(self.last_t, false), nanos(self.last_t));
        let FoxgloveLog { mcap, path, live, .. } = *self;
        let live_view = live.map(LiveView::stop);
        if let Some(s) = live_view {
            eprintln!(
                "live view: {} viewer(s), {} messages queued for them, {} dropped for reading too slowly",
                s.viewers, s.queued, s.dropped
            );
        }
        mcap.close().with_context(|| format!("finishing MCAP file {}", path.display()))?;
        Ok(live_view)
    }
}
