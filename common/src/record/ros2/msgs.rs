//! The ROS 2 messages of a run (`geometry_msgs/PoseStamped`,
//! `nav_msgs/Odometry`, `std_msgs/String`) built from its rows, and their
//! one encoding: CDR, little-endian, behind the 4-byte encapsulation header
//! `00 01 00 00` (the body's alignment counts from after the header).

use crate::record::rows::{push_event_row, EventRow, TrajectoryRow};
use serde::Serialize;

/// The world-fixed frame every pose is given in (REP 105's name for it).
pub const WORLD_FRAME: &str = "map";

/// The CDR encapsulation header: little-endian plain CDR.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// `seconds` since the clock's origin (sim time, or the epoch in realtime).
    pub fn from_seconds(seconds: f64) -> Time {
        let sec = seconds.floor();
        let nanosec = ((seconds - sec) * 1e9).round().min(999_999_999.0) as u32;
        Time { sec: sec as i32, nanosec }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

/// `geometry_msgs/Pose` (its `Point` has the fields of a `Vector3`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    #[serde(serialize_with = "fixed_array")]
    pub covariance: [f64; 36],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    #[serde(serialize_with = "fixed_array")]
    pub covariance: [f64; 36],
}

/// A `float64[36]`: a fixed-size array, its elements only, no length (serde
/// derives arrays up to 32 only).
fn fixed_array<S: serde::Serializer>(a: &[f64; 36], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeTuple;
    let mut t = s.serialize_tuple(a.len())?;
    for x in a {
        t.serialize_element(x)?;
    }
    t.end()
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

/// `std_msgs/String`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RosString {
    pub data: String,
}

/// A vehicle's pose on the plane: `z` = 0, heading `psi` as a rotation about `z`.
pub fn pose_of(row: &TrajectoryRow) -> Pose {
    let (s, c) = (row.kin.psi / 2.0).sin_cos();
    Pose {
        position: Vector3 { x: row.kin.x, y: row.kin.y, z: 0.0 },
        orientation: Quaternion { x: 0.0, y: 0.0, z: s, w: c },
    }
}

/// The pose of a trajectory row, stamped at `stamp` seconds.
pub fn pose_stamped(row: &TrajectoryRow, stamp: f64) -> PoseStamped {
    PoseStamped {
        header: Header { stamp: Time::from_seconds(stamp), frame_id: WORLD_FRAME.into() },
        pose: pose_of(row),
    }
}

/// The odometry of a trajectory row: pose in the world frame, speed and turn
/// rate in the vehicle's own frame `vehicle_<id>` (forward `x`, up `z`);
/// covariances zero (the world's truth).
pub fn odometry(row: &TrajectoryRow, stamp: f64) -> Odometry {
    Odometry {
        header: Header { stamp: Time::from_seconds(stamp), frame_id: WORLD_FRAME.into() },
        child_frame_id: format!("vehicle_{}", row.id),
        pose: PoseWithCovariance { pose: pose_of(row), covariance: [0.0; 36] },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3 { x: row.kin.v, y: 0.0, z: 0.0 },
                angular: Vector3 { x: 0.0, y: 0.0, z: row.omega },
            },
            covariance: [0.0; 36],
        },
    }
}

/// An event as text: its `events.csv` line (`tick,t,id,kind,other,detail`).
pub fn event_text(e: &EventRow) -> RosString {
    let mut data = String::new();
    push_event_row(&mut data, e);
    data.truncate(data.trim_end().len());
    RosString { data }
}

/// Why a message could not be encoded.
#[derive(Debug, thiserror::Error)]
#[error("encoding a ROS 2 message as CDR: {0}")]
pub struct CdrError(String);

/// A message as CDR: the header, then the body.
pub fn cdr<T: Serialize>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let body = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg).map_err(|e| CdrError(e.to_string()))?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::Kinematics;
    use crate::model::modes::Mode;

    fn row() -> TrajectoryRow {
        TrajectoryRow {
            tick: 3,
            t: 0.03,
            id: 2,
            kin: Kinematics { x: 1.5, y: -2.0, psi: 1.0, v: 5.0 },
            omega: 0.5,
            mode: Mode::Safe,
        }
    }

    #[test]
    fn a_pose_stamped_is_laid_out_as_cdr_says() {
        let b = cdr(&pose_stamped(&row(), 1.25)).unwrap();
        assert_eq!(b[..4], CDR_LE_HEADER);
        let body = &b[4..];
        assert_eq!(i32::from_le_bytes(body[0..4].try_into().unwrap()), 1);
        assert_eq!(u32::from_le_bytes(body[4..8].try_into().unwrap()), 250_000_000);
        // The frame id: its length with the terminating NUL, then the bytes.
        assert_eq!(u32::from_le_bytes(body[8..12].try_into().unwrap()), 4);
        assert_eq!(&body[12..16], b"map\0");
        // Then the doubles, aligned to 8 from the start of the body (16 is).
        let f = |at: usize| f64::from_le_bytes(body[at..at + 8].try_into().unwrap());
        assert_eq!([f(16), f(24), f(32)], [1.5, -2.0, 0.0]);
        assert_eq!([f(56), f(64)], [(0.5f64).sin(), (0.5f64).cos()]);
        assert_eq!(body.len(), 16 + 7 * 8);
    }

    #[test]
    fn an_odometry_pads_to_the_doubles_after_its_child_frame() {
        let b = cdr(&odometry(&row(), 0.0)).unwrap();
        let body = &b[4..];
        // header 16 bytes, child_frame_id "vehicle_2\0" = 4 + 10, padded to 32.
        assert_eq!(u32::from_le_bytes(body[16..20].try_into().unwrap()), 10);
        assert_eq!(&body[20..30], b"vehicle_2\0");
        assert_eq!(f64::from_le_bytes(body[32..40].try_into().unwrap()), 1.5);
        // pose 7 doubles + 36, twist 6 + 36.
        assert_eq!(body.len(), 32 + (7 + 36 + 6 + 36) * 8);
        let twist_at = 32 + (7 + 36) * 8;
        assert_eq!(f64::from_le_bytes(body[twist_at..twist_at + 8].try_into().unwrap()), 5.0);
    }

    #[test]
    fn stamps_split_into_seconds_and_nanoseconds() {
        assert_eq!(Time::from_seconds(0.03), Time { sec: 0, nanosec: 30_000_000 });
        assert_eq!(Time::from_seconds(2.9999999999), Time { sec: 2, nanosec: 999_999_999 });
    }
}
