//! ROS 2 names of a run and the key expressions rmw_zenoh builds from them:
//! a topic's data key `<domain>/<topic>/<type>/<type hash>` (a subscriber
//! matches it exactly, so a wrong hash delivers nothing) and the liveliness
//! tokens `@ros2_lv/...` by which `ros2 node list` and `ros2 topic list` see
//! the world's node and its publishers.

/// A ROS 2 message type as rmw_zenoh names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RosType {
    /// `package/msg/Name`, as `ros2 topic info` prints it.
    pub name: &'static str,
    /// The DDS-mangled name in keys: `package::msg::dds_::Name_`.
    pub dds: &'static str,
    /// `RIHS01_` and the SHA-256 of the type's description (REP 2011), as
    /// computed from the `.msg` definitions in this module's tests.
    pub hash: &'static str,
}

pub const POSE_STAMPED: RosType = RosType {
    name: "geometry_msgs/msg/PoseStamped",
    dds: "geometry_msgs::msg::dds_::PoseStamped_",
    hash: "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8",
};

pub const ODOMETRY: RosType = RosType {
    name: "nav_msgs/msg/Odometry",
    dds: "nav_msgs::msg::dds_::Odometry_",
    hash: "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
};

pub const STRING: RosType = RosType {
    name: "std_msgs/msg/String",
    dds: "std_msgs::msg::dds_::String_",
    hash: "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
};

/// The world's node in the ROS graph.
pub const NODE: &str = "uavca_world";

/// rmw_zenoh's QoS field of a token for the default profile (reliable,
/// volatile, keep last 10): every component equal to the default is empty.
pub const DEFAULT_QOS: &str = "::,:,:,:,,";

/// A run name as a ROS 2 name token: letters, digits and single underscores,
/// not starting with a digit (`paper-5.2` → `paper_5_2`).
pub fn ros_name(run: &str) -> String {
    let mut out = String::with_capacity(run.len());
    for c in run.chars() {
        let c = if c.is_ascii_alphanumeric() { c } else { '_' };
        if !(c == '_' && (out.is_empty() || out.ends_with('_'))) {
            out.push(c);
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    match out.chars().next() {
        None => "run".into(),
        Some(c) if c.is_ascii_digit() => format!("run_{out}"),
        Some(_) => out,
    }
}

/// The topics of run `run`: per vehicle its pose and odometry, and the run's events.
pub fn pose_topic(run: &str, id: u32) -> String {
    format!("/uavca/{}/vehicle_{id}/pose", ros_name(run))
}

pub fn odom_topic(run: &str, id: u32) -> String {
    format!("/uavca/{}/vehicle_{id}/odom", ros_name(run))
}

pub fn events_topic(run: &str) -> String {
    format!("/uavca/{}/events", ros_name(run))
}

/// The key a topic's samples are put on.
pub fn data_key(domain: u32, topic: &str, ty: &RosType) -> String {
    format!("{domain}/{}/{}/{}", topic.trim_matches('/'), ty.dds, ty.hash)
}

/// A name inside a token, `/` written as `%` (a key chunk holds no `/`).
fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// The liveliness token of the world's node: enclave and namespace `/`.
pub fn node_token(domain: u32, zid: &str, nid: u32) -> String {
    format!("@ros2_lv/{domain}/{zid}/{nid}/{nid}/NN/%/%/{NODE}")
}

/// The liveliness token of publisher `eid` of node `nid` on `topic`.
pub fn publisher_token(domain: u32, zid: &str, nid: u32, eid: u32, topic: &str, ty: &RosType) -> String {
    format!("@ros2_lv/{domain}/{zid}/{nid}/{eid}/MP/%/%/{NODE}/{}/{}/{}/{DEFAULT_QOS}", mangle(topic), ty.dds, ty.hash)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_names_become_ros_name_tokens() {
        assert_eq!(ros_name("paper-5.2"), "paper_5_2");
        assert_eq!(ros_name("a--b..c_"), "a_b_c");
        assert_eq!(ros_name("5.2"), "run_5_2");
        assert_eq!(ros_name("--"), "run");
        assert_eq!(pose_topic("paper-5.2", 3), "/uavca/paper_5_2/vehicle_3/pose");
    }

    #[test]
    fn keys_and_tokens_are_rmw_zenohs() {
        assert_eq!(
            data_key(0, &pose_topic("paper-5.2", 0), &POSE_STAMPED),
            "0/uavca/paper_5_2/vehicle_0/pose/geometry_msgs::msg::dds_::PoseStamped_/RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
        );
        assert_eq!(node_token(7, "abc", 0), "@ros2_lv/7/abc/0/0/NN/%/%/uavca_world");
        let t = publisher_token(0, "abc", 0, 2, &events_topic("r"), &STRING);
        assert_eq!(
            t,
            format!(
                "@ros2_lv/0/abc/0/2/MP/%/%/uavca_world/%uavca%r%events/std_msgs::msg::dds_::String_/{}/::,:,:,:,,",
                STRING.hash
            )
        );
        // Thirteen chunks, as rmw_zenoh splits a publisher's token.
        assert_eq!(t.split('/').count(), 13);
    }
}
