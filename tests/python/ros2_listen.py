"""A ROS 2 side stand-in for tests: joins a Zenoh router as rmw_zenoh's nodes
do, records every sample on a domain's `uavca` topics (payload decoded by
`rosbags` from CDR, attachment as bytes) and every liveliness token, until
its stdin closes; then prints them as one JSON document on stdout.

Usage: ros2_listen.py ENDPOINT DOMAIN
"""

import json
import sys
import threading

import zenoh
from rosbags.typesys import Stores, get_typestore

TYPES = {
    "geometry_msgs::msg::dds_::PoseStamped_": "geometry_msgs/msg/PoseStamped",
    "nav_msgs::msg::dds_::Odometry_": "nav_msgs/msg/Odometry",
    "std_msgs::msg::dds_::String_": "std_msgs/msg/String",
}


def main():
    endpoint, domain = sys.argv[1], sys.argv[2]
    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)
    lock = threading.Lock()
    samples, tokens = [], []

    def on_sample(s):
        attachment = s.attachment.to_bytes() if s.attachment is not None else b""
        with lock:
            samples.append((str(s.key_expr), s.payload.to_bytes(), attachment))

    def on_token(s):
        with lock:
            tokens.append({"key": str(s.key_expr), "kind": str(s.kind)})

    sub = session.declare_subscriber(f"{domain}/uavca/**", on_sample)
    live = session.liveliness().declare_subscriber(f"@ros2_lv/{domain}/**", on_token, history=True)
    print("ready", flush=True)
    sys.stdin.read()
    sub.undeclare()
    live.undeclare()
    session.close()

    store = get_typestore(Stores.ROS2_HUMBLE)
    out = {"samples": [], "tokens": tokens}
    for key, payload, attachment in samples:
        dds_type = key.split("/")[-2]
        msg = store.deserialize_cdr(payload, TYPES[dds_type])
        entry = {"key": key, "attachment": attachment.hex(), "header": payload[:4].hex()}
        if dds_type.startswith("std_msgs"):
            entry["data"] = msg.data
        else:
            pose = msg.pose.pose if dds_type.startswith("nav_msgs") else msg.pose
            entry.update(
                stamp=[msg.header.stamp.sec, msg.header.stamp.nanosec],
                frame_id=msg.header.frame_id,
                position=[pose.position.x, pose.position.y, pose.position.z],
                orientation=[pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w],
            )
            if dds_type.startswith("nav_msgs"):
                entry.update(
                    child_frame_id=msg.child_frame_id,
                    linear=[msg.twist.twist.linear.x, msg.twist.twist.linear.y],
                    angular_z=msg.twist.twist.angular.z,
                )
        out["samples"].append(entry)
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
