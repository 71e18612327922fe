//! The field tables of the ROS 2 types the world publishes, from their
//! `.msg` definitions: one source for the type hashes (checked in a test)
//! and the `ros2msg` schemas of a ROS 2 MCAP file.

use std::collections::BTreeSet;

/// rosidl's field type ids.
pub const NESTED: u8 = 1;
pub const INT32: u8 = 6;
pub const UINT32: u8 = 7;
pub const DOUBLE: u8 = 11;
pub const STRING_T: u8 = 17;
/// A fixed-size array of a type: its id plus this.
pub const ARRAY: u8 = 48;

/// A field: name, type id, array capacity, nested type.
pub type Field = (&'static str, u8, u32, &'static str);

/// Every type the world's messages reference, from their `.msg` files.
pub fn definition(name: &str) -> &'static [Field] {
    match name {
        "builtin_interfaces/msg/Time" => &[("sec", INT32, 0, ""), ("nanosec", UINT32, 0, "")],
        "std_msgs/msg/Header" => &[("stamp", NESTED, 0, "builtin_interfaces/msg/Time"), ("frame_id", STRING_T, 0, "")],
        "std_msgs/msg/String" => &[("data", STRING_T, 0, "")],
        "geometry_msgs/msg/Point" | "geometry_msgs/msg/Vector3" => {
            &[("x", DOUBLE, 0, ""), ("y", DOUBLE, 0, ""), ("z", DOUBLE, 0, "")]
        }
        "geometry_msgs/msg/Quaternion" => {
            &[("x", DOUBLE, 0, ""), ("y", DOUBLE, 0, ""), ("z", DOUBLE, 0, ""), ("w", DOUBLE, 0, "")]
        }
        "geometry_msgs/msg/Pose" => &[
            ("position", NESTED, 0, "geometry_msgs/msg/Point"),
            ("orientation", NESTED, 0, "geometry_msgs/msg/Quaternion"),
        ],
        "geometry_msgs/msg/PoseStamped" => {
            &[("header", NESTED, 0, "std_msgs/msg/Header"), ("pose", NESTED, 0, "geometry_msgs/msg/Pose")]
        }
        "geometry_msgs/msg/PoseWithCovariance" => {
            &[("pose", NESTED, 0, "geometry_msgs/msg/Pose"), ("covariance", DOUBLE + ARRAY, 36, "")]
        }
        "geometry_msgs/msg/Twist" => {
            &[("linear", NESTED, 0, "geometry_msgs/msg/Vector3"), ("angular", NESTED, 0, "geometry_msgs/msg/Vector3")]
        }
        "geometry_msgs/msg/TwistWithCovariance" => {
            &[("twist", NESTED, 0, "geometry_msgs/msg/Twist"), ("covariance", DOUBLE + ARRAY, 36, "")]
        }
        "nav_msgs/msg/Odometry" => &[
            ("header", NESTED, 0, "std_msgs/msg/Header"),
            ("child_frame_id", STRING_T, 0, ""),
            ("pose", NESTED, 0, "geometry_msgs/msg/PoseWithCovariance"),
            ("twist", NESTED, 0, "geometry_msgs/msg/TwistWithCovariance"),
        ],
        // Only the types above are ever asked for (the world publishes no other).
        other => unreachable!("no definition of {other}"),
    }
}

/// The names of every type `name` references, directly or not, sorted.
pub fn referenced(name: &str) -> BTreeSet<&'static str> {
    let mut into = BTreeSet::new();
    let mut todo = vec![name];
    while let Some(n) = todo.pop() {
        for &(_, _, _, nested) in definition(n) {
            if !nested.is_empty() && into.insert(nested) {
                todo.push(nested);
            }
        }
    }
    into
}

/// `pkg/msg/Name` as a `.msg` file names it: `pkg/Name`.
fn short(name: &str) -> String {
    name.replacen("/msg/", "/", 1)
}

/// A type's fields as `.msg` text.
fn msg_text(name: &str) -> String {
    let mut out = String::new();
    for &(field, id, capacity, nested) in definition(name) {
        let ty = match id % ARRAY {
            NESTED => short(nested),
            INT32 => "int32".into(),
            UINT32 => "uint32".into(),
            DOUBLE => "float64".into(),
            STRING_T => "string".into(),
            other => unreachable!("no .msg name for type id {other}"),
        };
        let array = if id >= ARRAY { format!("[{capacity}]") } else { String::new() };
        out.push_str(&format!("{ty}{array} {field}\n"));
    }
    out
}

/// The `ros2msg` schema of a type, as MCAP's ROS 2 profile wants it: the
/// type's `.msg` text, then each type it references after a line of 80 `=`
/// and `MSG: pkg/Name`.
pub fn ros2msg(name: &str) -> String {
    let mut out = msg_text(name);
    for r in referenced(name) {
        out.push_str(&format!("{}\nMSG: {}\n{}", "=".repeat(80), short(r), msg_text(r)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schema_is_the_root_then_each_dependency() {
        let s = ros2msg("geometry_msgs/msg/PoseStamped");
        assert!(s.starts_with("std_msgs/Header header\ngeometry_msgs/Pose pose\n"), "{s}");
        assert_eq!(s.matches(&"=".repeat(80)).count(), 5, "{s}");
        assert!(s.contains("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"), "{s}");
        assert!(ros2msg("nav_msgs/msg/Odometry").contains("float64[36] covariance\n"));
    }
}
