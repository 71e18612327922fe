//! The run as an MCAP log that Foxglove opens and plays back (profile
//! `foxglove`): per-vehicle state (with the command it flies on) and mode
//! channels and one events channel, JSON-encoded with JSON schemas, stamped
//! with sim time.

use crate::run_folder::mcap::{nanos, McapLog};
use anyhow::{Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use uavca_common::model::modes::Mode;
use uavca_common::record::rows::{EventRow, TrajectoryRow};
use uavca_common::Scenario;

const STATE_SCHEMA: &str = r#"{"type":"object","title":"uavca.VehicleState","properties":{"tick":{"type":"integer"},"t":{"type":"number","description":"sim time [s]"},"id":{"type":"integer"},"x":{"type":"number","description":"[m]"},"y":{"type":"number","description":"[m]"},"psi":{"type":"number","description":"heading [rad]"},"v":{"type":"number","description":"speed [m/s]"},"omega":{"type":"number","description":"turn rate commanded from this tick to the next, after saturation [rad/s]"}}}"#;
const MODE_SCHEMA: &str = r#"{"type":"object","title":"uavca.Mode","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"id":{"type":"integer"},"mode":{"type":"string","enum":["safe","danger"]},"danger":{"type":"boolean"}}}"#;
const EVENT_SCHEMA: &str = r#"{"type":"object","title":"uavca.Event","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"id":{"type":"integer"},"kind":{"type":"string"},"other":{"type":"string"},"detail":{"type":"string"}}}"#;

/// A flat JSON object of numbers written straight into a buffer: the state
/// messages, one per vehicle per tick, are most of what logging costs, so
/// they skip serde's general path. Equal, as JSON,
/// to what serde_json writes for the same fields (tested).
struct FlatJson<'a> {
    buf: &'a mut Vec<u8>,
    first: bool,
}

impl<'a> FlatJson<'a> {
    fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.clear();
        buf.push(b'{');
        FlatJson { buf, first: true }
    }

    fn key(&mut self, key: &str) {
        if !self.first {
            self.buf.push(b',');
        }
        self.first = false;
        self.buf.push(b'"');
        self.buf.extend_from_slice(key.as_bytes());
        self.buf.extend_from_slice(b"\":");
    }

    fn int(mut self, key: &str, x: impl itoa::Integer) -> Self {
        self.key(key);
        self.buf.extend_from_slice(itoa::Buffer::new().format(x).as_bytes());
        self
    }

    /// A number; `null` when not finite, as serde_json writes it.
    fn num(mut self, key: &str, x: f64) -> Self {
        self.key(key);
        if x.is_finite() {
            self.buf.extend_from_slice(zmij::Buffer::new().format_finite(x).as_bytes());
        } else {
            self.buf.extend_from_slice(b"null");
        }
        self
    }

    fn end(self) {
        self.buf.push(b'}');
    }
}

/// `uavca.VehicleState` of a row: the state and the command it flies on, as
/// one message. The MCAP writer's cost is mostly per message: with two
/// (state, command) per vehicle-tick it was the longest lane of a
/// 1000-vehicle run, 941 M instructions to the loop's 754 M; with one, 528 M
/// (BENCHMARKS.md).
fn state_json(buf: &mut Vec<u8>, r: &TrajectoryRow) {
    let k = &r.kin;
    FlatJson::new(buf)
        .int("tick", r.tick)
        .num("t", r.t)
        .int("id", r.id)
        .num("x", k.x)
        .num("y", k.y)
        .num("psi", k.psi)
        .num("v", k.v)
        .num("omega", r.omega)
        .end();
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
    other: String,
    detail: &'a str,
}

/// Topic names, in one place.
pub fn state_topic(id: u32) -> String {
    format!("/vehicle/{id}/state")
}
pub fn mode_topic(id: u32) -> String {
    format!("/vehicle/{id}/mode")
}
pub const EVENTS_TOPIC: &str = "/events";

/// One vehicle's channels in the log, and the mode it last logged.
struct VehicleChannels {
    id: u32,
    state: u16,
    mode: u16,
    last_mode: Option<Mode>,
}

/// The MCAP log of one run, written as the run flies: messages go into chunks
/// that [`McapLog::flush`] closes and writes out, so a killed run leaves every
/// flushed chunk readable (`mcap recover` restores the index a clean end writes).
pub struct JsonLog {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    seq: u32,
    /// Each vehicle's channels (state, mode) and the mode it last
    /// logged, by id: a lookup per row, where a map cost a tree walk and an insert.
    vehicles: Vec<VehicleChannels>,
    events: u16,
    /// The message being encoded.
    buf: Vec<u8>,
}

impl JsonLog {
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
        let (s_state, s_mode, s_event) = (
            schema("uavca.VehicleState", STATE_SCHEMA)?,
            schema("uavca.Mode", MODE_SCHEMA)?,
            schema("uavca.Event", EVENT_SCHEMA)?,
        );
        let meta = BTreeMap::from([("scenario".to_string(), scenario.name.clone())]);
        let mut ids = scenario.vehicle_ids();
        ids.extend(scenario.intruders.iter().map(|t| t.id));
        ids.sort_unstable();
        ids.dedup();
        let mut vehicles = Vec::with_capacity(ids.len());
        for id in ids {
            vehicles.push(VehicleChannels {
                id,
                state: w.add_channel(s_state, &state_topic(id), "json", &meta)?,
                mode: w.add_channel(s_mode, &mode_topic(id), "json", &meta)?,
                last_mode: None,
            });
        }
        let events = w.add_channel(s_event, EVENTS_TOPIC, "json", &meta)?;
        Ok(JsonLog { path: path.to_path_buf(), w, seq: 0, vehicles, events, buf: Vec::new() })
    }

    fn put(&mut self, channel: u16, t: f64, msg: &impl Serialize) -> Result<()> {
        // One buffer for every message: no allocation per message.
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg).context("encoding an MCAP message")?;
        self.put_encoded(channel, t)
    }

    /// Writes the message in `self.buf`.
    fn put_encoded(&mut self, channel: u16, t: f64) -> Result<()> {
        self.seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        self.w.write_to_known_channel(&header, &self.buf).with_context(|| format!("writing {}", self.path.display()))
    }

    /// Where vehicle `id` is in `vehicles`.
    fn vehicle(&self, id: u32) -> Option<usize> {
        uavca_common::engine::by_id::position_by_id(&self.vehicles, id, |v| v.id)
    }

    fn put_event(&mut self, e: &EventRow) -> Result<()> {
        let msg = EventMsg {
            tick: e.tick,
            t: e.t,
            id: e.id,
            kind: e.kind.as_str(),
            other: e.other.map(|o| o.to_string()).unwrap_or_default(),
            detail: &e.detail,
        };
        self.put(self.events, e.t, &msg)
    }
}

impl McapLog for JsonLog {
    /// Logs whole ticks: each tick's rows, then its events.
    fn put_records(&mut self, rows: &[TrajectoryRow], events: &[EventRow]) -> Result<()> {
        let mut ev = events.iter().peekable();
        for r in rows {
            while let Some(e) = ev.next_if(|e| e.tick < r.tick) {
                self.put_event(e)?;
            }
            let Some(k) = self.vehicle(r.id) else { continue };
            let v = &mut self.vehicles[k];
            let (cs, cm) = (v.state, v.mode);
            let mode_changed = v.last_mode.replace(r.mode) != Some(r.mode);
            state_json(&mut self.buf, r);
            self.put_encoded(cs, r.t)?;
            if mode_changed {
                let danger = r.mode == Mode::Danger;
                self.put(cm, r.t, &ModeMsg { tick: r.tick, t: r.t, id: r.id, mode: r.mode.as_str(), danger })?;
            }
        }
        for e in ev {
            self.put_event(e)?;
        }
        Ok(())
    }

    /// Closes the current chunk and writes it to disk.
    fn flush(&mut self) -> Result<()> {
        self.w.flush().with_context(|| format!("writing {}", self.path.display()))
    }

    /// Writes the summary and index sections: the file is complete.
    fn finish(mut self: Box<Self>) -> Result<()> {
        self.w.finish().with_context(|| format!("finishing MCAP file {}", self.path.display()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uavca_common::model::dynamics::Kinematics;

    #[test]
    fn the_flat_messages_are_the_json_serde_writes() {
        let kin = Kinematics { x: -1.5e-7, y: 3.0, psi: std::f64::consts::PI, v: 5.0 };
        let r = TrajectoryRow { tick: 12, t: 0.12, id: 4_000_000_000, kin, omega: -0.0, mode: Mode::Danger };
        let mut buf = Vec::new();
        state_json(&mut buf, &r);
        let got: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        let want = serde_json::json!({"tick": 12, "t": 0.12, "id": 4_000_000_000u32, "x": -1.5e-7, "y": 3.0, "psi": std::f64::consts::PI, "v": 5.0, "omega": -0.0});
        assert_eq!(got, want);
        state_json(&mut buf, &TrajectoryRow { omega: f64::NAN, ..r });
        let got: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(got["omega"], serde_json::Value::Null);
        assert_eq!(got["psi"], serde_json::json!(std::f64::consts::PI));
    }
}
