//! The plot channels of the Foxglove log, as JSON with JSON schemas: each
//! vehicle's state with the command it flies on and its metrics (32)–(33)
//! (one message per vehicle-tick, written straight into a buffer: it is
//! most of what logging costs), and its mode on each change.

use serde::Serialize;
use uavca_common::record::metrics::Sample;
use uavca_common::record::rows::TrajectoryRow;

pub const STATE_SCHEMA: &str = r#"{"type":"object","title":"uavca.VehicleState","properties":{"tick":{"type":"integer"},"t":{"type":"number","description":"sim time [s]"},"id":{"type":"integer"},"x":{"type":"number","description":"[m]"},"y":{"type":"number","description":"[m]"},"psi":{"type":"number","description":"heading [rad]"},"v":{"type":"number","description":"speed [m/s]"},"omega":{"type":"number","description":"turn rate commanded from this tick to the next, after saturation [rad/s]"},"d_tsd":{"type":["number","null"],"description":"shortest distance (32) [m]; null when nothing else is there"},"eta_sf":{"type":["number","null"],"description":"safety value (33) [s]; null at zero relative speed"}}}"#;
pub const MODE_SCHEMA: &str = r#"{"type":"object","title":"uavca.Mode","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"id":{"type":"integer"},"mode":{"type":"string","enum":["safe","danger"]},"danger":{"type":"boolean"}}}"#;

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
/// With the row's metrics sample, its `d_tsd` (32) and `eta_sf` (33) ride
/// in the same message (`null` when infinite), for the same reason.
pub fn state_json(buf: &mut Vec<u8>, r: &TrajectoryRow, sample: Option<&Sample>) {
    let k = &r.kin;
    let json = FlatJson::new(buf)
        .int("tick", r.tick)
        .num("t", r.t)
        .int("id", r.id)
        .num("x", k.x)
        .num("y", k.y)
        .num("psi", k.psi)
        .num("v", k.v)
        .num("omega", r.omega);
    match sample {
        Some(s) => json.num("d_tsd", s.d_tsd).num("eta_sf", s.eta_sf).end(),
        None => json.end(),
    }
}

/// `uavca.Mode`: a vehicle's mode, logged when it changes.
#[derive(Serialize)]
pub struct ModeMsg<'a> {
    pub tick: u64,
    pub t: f64,
    pub id: u32,
    pub mode: &'a str,
    pub danger: bool,
}

/// Topic names, in one place.
pub fn state_topic(id: u32) -> String {
    format!("/vehicle/{id}/state")
}
pub fn mode_topic(id: u32) -> String {
    format!("/vehicle/{id}/mode")
}

#[cfg(test)]
mod tests {
    use super::*;
    use uavca_common::model::dynamics::Kinematics;
    use uavca_common::model::modes::Mode;

    #[test]
    fn the_flat_messages_are_the_json_serde_writes() {
        let kin = Kinematics { x: -1.5e-7, y: 3.0, psi: std::f64::consts::PI, v: 5.0 };
        let r = TrajectoryRow { tick: 12, t: 0.12, id: 4_000_000_000, kin, omega: -0.0, mode: Mode::Danger };
        let mut buf = Vec::new();
        state_json(&mut buf, &r, None);
        let got: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        let want = serde_json::json!({"tick": 12, "t": 0.12, "id": 4_000_000_000u32, "x": -1.5e-7, "y": 3.0, "psi": std::f64::consts::PI, "v": 5.0, "omega": -0.0});
        assert_eq!(got, want);
        let s = Sample { tick: 12, t: 0.12, id: 4_000_000_000, d_tsd: 1.25, eta_sf: f64::INFINITY, nearest: None };
        state_json(&mut buf, &r, Some(&s));
        let got: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!((&got["d_tsd"], &got["eta_sf"]), (&serde_json::json!(1.25), &serde_json::Value::Null));
        state_json(&mut buf, &TrajectoryRow { omega: f64::NAN, ..r }, None);
        let got: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(got["omega"], serde_json::Value::Null);
        assert_eq!(got["psi"], serde_json::json!(std::f64::consts::PI));
    }
}
