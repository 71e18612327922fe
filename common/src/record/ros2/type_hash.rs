//! The type hashes of `names` computed, not trusted: RIHS01 is the SHA-256 of
//! a type's description (REP 2011) as `rosidl` serializes it — the type and
//! every type it references (sorted by name), each as its fields' names and
//! types, `default_value` left out, JSON with `", "` and `": "` separators —
//! here from the `.msg` definitions of the messages the world publishes.

use super::names::{RosType, ODOMETRY, POSE_STAMPED, STRING};
use sha2::{Digest, Sha256};

/// rosidl's field type ids.
const NESTED: u8 = 1;
const INT32: u8 = 6;
const UINT32: u8 = 7;
const DOUBLE: u8 = 11;
const STRING_T: u8 = 17;
/// A fixed-size array of a type: its id plus this.
const ARRAY: u8 = 48;

/// A field: name, type id, array capacity, nested type.
type Field = (&'static str, u8, u32, &'static str);

/// Every type the world's messages reference, from their `.msg` files.
fn definition(name: &str) -> &'static [Field] {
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
        other => panic!("no definition of {other}"),
    }
}

/// The names of every type `name` references, directly or not.
fn referenced(name: &str, into: &mut std::collections::BTreeSet<&'static str>) {
    for &(_, _, _, nested) in definition(name) {
        if !nested.is_empty() && into.insert(nested) {
            referenced(nested, into);
        }
    }
}

/// One type's description as rosidl's JSON writes it.
fn description(name: &str) -> String {
    let fields: Vec<String> = definition(name)
        .iter()
        .map(|(field, id, capacity, nested)| {
            format!(
                "{{\"name\": \"{field}\", \"type\": {{\"type_id\": {id}, \"capacity\": {capacity}, \"string_capacity\": 0, \"nested_type_name\": \"{nested}\"}}}}"
            )
        })
        .collect();
    format!("{{\"type_name\": \"{name}\", \"fields\": [{}]}}", fields.join(", "))
}

/// `RIHS01_` and the hex SHA-256 of the type's hashable description.
fn type_hash(name: &str) -> String {
    let mut refs = std::collections::BTreeSet::new();
    referenced(name, &mut refs);
    let refs: Vec<String> = refs.iter().map(|r| description(r)).collect();
    let json = format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
        description(name),
        refs.join(", ")
    );
    let digest = Sha256::digest(json.as_bytes());
    format!("RIHS01_{}", digest.iter().map(|b| format!("{b:02x}")).collect::<String>())
}

#[test]
fn the_published_types_carry_the_hashes_of_their_definitions() {
    for ty in [POSE_STAMPED, ODOMETRY, STRING] {
        let RosType { name, hash, .. } = ty;
        assert_eq!(type_hash(name), hash, "{name}");
    }
}
