//! The run as an MCAP log that Foxglove opens and plays back: per-vehicle
//! state, command and mode channels and one events channel, JSON-encoded with
//! JSON schemas, stamped with sim time.

use anyhow::{Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use uavca_common::modes::Mode;
use uavca_common::record::{EventRow, TrajectoryRow};
use uavca_common::Scenario;

const STATE_SCHEMA: &str = r#"{"type":"object","title":"uavca.VehicleState","properties":{"tick":{"type":"integer"},"t":{"type":"number","description":"sim time [s]"},"id":{"type":"integer"},"x":{"type":"number","description":"[m]"},"y":{"type":"number","description":"[m]"},"psi":{"type":"number","description":"heading [rad]"},"v":{"type":"number","description":"speed [m/s]"}}}"#;
const COMMAND_SCHEMA: &str = r#"{"type":"object","title":"uavca.Command","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"id":{"type":"integer"},"omega":{"type":"number","description":"turn rate after saturation [rad/s]"},"v":{"type":"number","description":"[m/s]"}}}"#;
const MODE_SCHEMA: &str = r#"{"type":"object","title":"uavca.Mode","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"id":{"type":"integer"},"mode":{"type":"string","enum":["safe","danger"]},"danger":{"type":"boolean"}}}"#;
const EVENT_SCHEMA: &str = r#"{"type":"object","title":"uavca.Event","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"id":{"type":"integer"},"kind":{"type":"string"},"other":{"type":"string"},"detail":{"type":"string"}}}"#;

#[derive(Serialize)]
struct StateMsg {
    tick: u64,
    t: f64,
    id: u32,
    x: f64,
    y: f64,
    psi: f64,
    v: f64,
}
#[derive(Serialize)]
struct CommandMsg {
    tick: u64,
    t: f64,
    id: u32,
    omega: f64,
    v: f64,
}
#[derive(Serialize)]
struct ModeMsg<'a> {
    tick: u64,
    t: f64,
    id: u32,
    mode: &'a str,
    danger: bool,
}
#[derive(Serialize)]
struct EventMsg<'a> {
    tick: u64,
    t: f64,
    id: u32,
    kind: &'a str,
    other: &'a str,
    detail: &'a str,
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// Topic names, in one place.
pub fn state_topic(id: u32) -> String {
    format!("/vehicle/{id}/state")
}
pub fn command_topic(id: u32) -> String {
    format!("/vehicle/{id}/command")
}
pub fn mode_topic(id: u32) -> String {
    format!("/vehicle/{id}/mode")
}
pub const EVENTS_TOPIC: &str = "/events";

/// The MCAP log of one run, written as the run flies: messages go into chunks
/// that [`McapLog::flush`] closes and writes out, so a killed run leaves every
/// flushed chunk readable (`mcap recover` restores the index a clean end writes).
pub struct McapLog {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    seq: u32,
    channels: BTreeMap<u32, (u16, u16, u16)>,
    events: u16,
    last_mode: BTreeMap<u32, Mode>,
}

impl McapLog {
    /// Starts the log at `path` with a channel set for every vehicle and intruder of `scenario`.
    pub fn create(path: &Path, scenario: &Scenario) -> Result<Self> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let options = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(concat!("uavca ", env!("CARGO_PKG_VERSION")));
        let mut w =
            options.create(BufWriter::new(file)).with_context(|| format!("starting MCAP file {}", path.display()))?;
        let mut schema = |name: &str, text: &str| w.add_schema(name, "jsonschema", text.as_bytes());
        let (s_state, s_cmd, s_mode, s_event) = (
            schema("uavca.VehicleState", STATE_SCHEMA)?,
            schema("uavca.Command", COMMAND_SCHEMA)?,
            schema("uavca.Mode", MODE_SCHEMA)?,
            schema("uavca.Event", EVENT_SCHEMA)?,
        );
        let meta = BTreeMap::from([("scenario".to_string(), scenario.name.clone())]);
        let mut ids = scenario.vehicle_ids();
        ids.extend(scenario.intruders.iter().map(|t| t.id));
        ids.sort_unstable();
        let mut channels = BTreeMap::new();
        for id in ids {
            let c = (
                w.add_channel(s_state, &state_topic(id), "json", &meta)?,
                w.add_channel(s_cmd, &command_topic(id), "json", &meta)?,
                w.add_channel(s_mode, &mode_topic(id), "json", &meta)?,
            );
            channels.insert(id, c);
        }
        let events = w.add_channel(s_event, EVENTS_TOPIC, "json", &meta)?;
        Ok(McapLog { path: path.to_path_buf(), w, seq: 0, channels, events, last_mode: BTreeMap::new() })
    }

    fn put(&mut self, channel: u16, t: f64, msg: &impl Serialize) -> Result<()> {
        let data = serde_json::to_vec(msg).context("encoding an MCAP message")?;
        self.seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        self.w.write_to_known_channel(&header, &data).with_context(|| format!("writing {}", self.path.display()))
    }

    /// Logs whole ticks: each tick's rows, then its events.
    pub fn put_records(&mut self, rows: &[TrajectoryRow], events: &[EventRow]) -> Result<()> {
        let mut ev = events.iter().peekable();
        for r in rows {
            while let Some(e) = ev.next_if(|e| e.tick < r.tick) {
                self.put_event(e)?;
            }
            let Some(&(cs, cc, cm)) = self.channels.get(&r.id) else { continue };
            let k = &r.kin;
            self.put(cs, r.t, &StateMsg { tick: r.tick, t: r.t, id: r.id, x: k.x, y: k.y, psi: k.psi, v: k.v })?;
            self.put(cc, r.t, &CommandMsg { tick: r.tick, t: r.t, id: r.id, omega: r.omega, v: k.v })?;
            if self.last_mode.insert(r.id, r.mode) != Some(r.mode) {
                let danger = r.mode == Mode::Danger;
                self.put(cm, r.t, &ModeMsg { tick: r.tick, t: r.t, id: r.id, mode: r.mode.as_str(), danger })?;
            }
        }
        for e in ev {
            self.put_event(e)?;
        }
        Ok(())
    }

    fn put_event(&mut self, e: &EventRow) -> Result<()> {
        let msg =
            EventMsg { tick: e.tick, t: e.t, id: e.id, kind: e.kind.as_str(), other: &e.other, detail: &e.detail };
        self.put(self.events, e.t, &msg)
    }

    /// Closes the current chunk and writes it to disk.
    pub fn flush(&mut self) -> Result<()> {
        self.w.flush().with_context(|| format!("writing {}", self.path.display()))
    }

    /// Writes the summary and index sections: the file is complete.
    pub fn finish(mut self) -> Result<()> {
        self.w.finish().with_context(|| format!("finishing MCAP file {}", self.path.display()))?;
        Ok(())
    }
}
