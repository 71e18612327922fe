//! What the Foxglove log draws, as Foxglove's messages: a vehicle's body,
//! goal and path in the scene, stamps and headings, and an event as a log
//! line. Pure: the log decides when to send each.

use foxglove::messages::{
    line_primitive, log, ArrowPrimitive, Color, LinePrimitive, Log, Point3, Pose, Quaternion, SceneEntity,
    SpherePrimitive, Timestamp, Vector3,
};
use uavca_common::model::modes::Mode;
use uavca_common::record::events::EventKind;
use uavca_common::record::ros2::msgs::WORLD_FRAME;
use uavca_common::record::rows::{push_event_row, EventRow};

use crate::run_folder::mcap::nanos;

/// Sim time `t` as a stamp.
pub fn stamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// The heading `psi` as a rotation about `z`.
pub fn yaw(psi: f64) -> Quaternion {
    let (s, c) = (psi / 2.0).sin_cos();
    Quaternion { x: 0.0, y: 0.0, z: s, w: c }
}

/// A body's colour: green in `safe`, red in `danger`.
pub fn color(mode: Mode) -> Color {
    match mode {
        Mode::Safe => Color { r: 0.1, g: 0.7, b: 0.3, a: 1.0 },
        Mode::Danger => Color { r: 0.9, g: 0.2, b: 0.1, a: 1.0 },
    }
}

/// A circle of radius `r` about the origin of its frame.
pub fn circle(r: f64, c: Color) -> LinePrimitive {
    let points = (0..48)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 48.0;
            Point3 { x: r * a.cos(), y: r * a.sin(), z: 0.0 }
        })
        .collect();
    LinePrimitive {
        r#type: line_primitive::Type::LineLoop as i32,
        thickness: 0.03,
        points,
        color: Some(c),
        ..Default::default()
    }
}

/// The vehicle's body in its own frame: an arrow and its two circles.
pub fn body(id: u32, mode: Mode, t: f64, r_safe: f64, r_detect: f64) -> SceneEntity {
    let c = color(mode);
    let faint = Color { a: 0.35, ..c };
    SceneEntity {
        timestamp: Some(stamp(t)),
        frame_id: format!("vehicle_{id}"),
        id: format!("vehicle_{id}"),
        frame_locked: true,
        arrows: vec![ArrowPrimitive {
            pose: Some(Pose { position: Some(Vector3 { x: -0.4, y: 0.0, z: 0.0 }), orientation: Some(yaw(0.0)) }),
            shaft_length: 0.5,
            shaft_diameter: 0.1,
            head_length: 0.3,
            head_diameter: 0.3,
            color: Some(c),
        }],
        lines: vec![circle(r_safe, c), circle(r_detect, faint)],
        ..Default::default()
    }
}

/// Vehicle `id`'s flown path, in the world frame.
pub fn path(id: u32, points: &[Point3], t: f64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(t)),
        frame_id: WORLD_FRAME.into(),
        id: format!("path_{id}"),
        lines: vec![LinePrimitive {
            r#type: line_primitive::Type::LineStrip as i32,
            thickness: 0.04,
            points: points.to_vec(),
            color: Some(Color { r: 0.3, g: 0.4, b: 0.9, a: 0.8 }),
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// Vehicle `id`'s goal, in the world frame.
pub fn goal(id: u32, (x, y): (f64, f64), t: f64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(t)),
        frame_id: WORLD_FRAME.into(),
        id: format!("goal_{id}"),
        spheres: vec![SpherePrimitive {
            pose: Some(Pose { position: Some(Vector3 { x, y, z: 0.0 }), orientation: Some(yaw(0.0)) }),
            size: Some(Vector3 { x: 0.3, y: 0.3, z: 0.3 }),
            color: Some(Color { r: 0.9, g: 0.7, b: 0.1, a: 1.0 }),
        }],
        ..Default::default()
    }
}

/// An event as a log line: its `events.csv` line; collisions as errors,
/// losses of separation, departures and mismatched states as warnings.
pub fn log_line(e: &EventRow) -> Log {
    let mut line = String::new();
    push_event_row(&mut line, e);
    let level = match e.kind {
        EventKind::Collision => log::Level::Error,
        EventKind::LosStart | EventKind::AgentLeft | EventKind::StateMismatch => log::Level::Warning,
        _ => log::Level::Info,
    };
    Log {
        timestamp: Some(stamp(e.t)),
        level: level as i32,
        message: line.trim_end().to_string(),
        name: format!("vehicle_{}", e.id),
        ..Default::default()
    }
}
