//! The run as an MCAP log that Foxglove opens and plays back: per-vehicle
//! state, command and mode channels and one events channel, JSON-encoded with
//! JSON schemas, stamped with sim time.

use anyhow::{Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;
use uavca_common::modes::Mode;
use uavca_common::record::{EventRow, TrajectoryRow};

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

struct Log<W: std::io::Write + std::io::Seek> {
    w: mcap::Writer<W>,
    seq: u32,
}

impl<W: std::io::Write + std::io::Seek> Log<W> {
    fn put(&mut self, channel: u16, t: f64, msg: &impl Serialize) -> Result<()> {
        let data = serde_json::to_vec(msg).context("encoding an MCAP message")?;
        self.seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        self.w.write_to_known_channel(&header, &data).context("writing an MCAP message")
    }
}

/// Writes the log of a run to `path`.
pub fn write_mcap(path: &Path, scenario_name: &str, rows: &[TrajectoryRow], events: &[EventRow]) -> Result<()> {
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let options =
        mcap::WriteOptions::new().compression(None).profile("").library(concat!("uavca ", env!("CARGO_PKG_VERSION")));
    let w = options.create(BufWriter::new(file)).with_context(|| format!("starting MCAP file {}", path.display()))?;
    let mut log = Log { w, seq: 0 };
    let schema = |log: &mut Log<_>, name: &str, text: &str| log.w.add_schema(name, "jsonschema", text.as_bytes());
    let s_state = schema(&mut log, "uavca.VehicleState", STATE_SCHEMA)?;
    let s_cmd = schema(&mut log, "uavca.Command", COMMAND_SCHEMA)?;
    let s_mode = schema(&mut log, "uavca.Mode", MODE_SCHEMA)?;
    let s_event = schema(&mut log, "uavca.Event", EVENT_SCHEMA)?;
    let meta = BTreeMap::from([("scenario".to_string(), scenario_name.to_string())]);
    let mut channels: BTreeMap<u32, (u16, u16, u16)> = BTreeMap::new();
    for r in rows {
        if let std::collections::btree_map::Entry::Vacant(slot) = channels.entry(r.id) {
            let c = (
                log.w.add_channel(s_state, &state_topic(r.id), "json", &meta)?,
                log.w.add_channel(s_cmd, &command_topic(r.id), "json", &meta)?,
                log.w.add_channel(s_mode, &mode_topic(r.id), "json", &meta)?,
            );
            slot.insert(c);
        }
    }
    let c_events = log.w.add_channel(s_event, EVENTS_TOPIC, "json", &meta)?;
    // Messages in time order: the rows (sorted by tick), with the events of each tick after its rows.
    let mut last_mode: BTreeMap<u32, Mode> = BTreeMap::new();
    let mut ev = events.iter().peekable();
    for r in rows {
        while let Some(e) = ev.next_if(|e| e.tick < r.tick) {
            log.put(
                c_events,
                e.t,
                &EventMsg { tick: e.tick, t: e.t, id: e.id, kind: e.kind.as_str(), other: &e.other, detail: &e.detail },
            )?;
        }
        let (cs, cc, cm) = channels[&r.id];
        let k = &r.kin;
        log.put(cs, r.t, &StateMsg { tick: r.tick, t: r.t, id: r.id, x: k.x, y: k.y, psi: k.psi, v: k.v })?;
        log.put(cc, r.t, &CommandMsg { tick: r.tick, t: r.t, id: r.id, omega: r.omega, v: k.v })?;
        if last_mode.insert(r.id, r.mode) != Some(r.mode) {
            log.put(
                cm,
                r.t,
                &ModeMsg { tick: r.tick, t: r.t, id: r.id, mode: r.mode.as_str(), danger: r.mode == Mode::Danger },
            )?;
        }
    }
    for e in ev {
        log.put(
            c_events,
            e.t,
            &EventMsg { tick: e.tick, t: e.t, id: e.id, kind: e.kind.as_str(), other: &e.other, detail: &e.detail },
        )?;
    }
    log.w.finish().with_context(|| format!("finishing MCAP file {}", path.display()))?;
    Ok(())
}
