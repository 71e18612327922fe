"""Reads a ROS 2 MCAP file with the ROS 2 MCAP readers (`mcap`,
`mcap-ros2-support`) and prints what they found as one JSON document:
the profile, each channel's schema and encodings, the summary's
statistics, and every message decoded.

Usage: read_ros2_mcap.py FILE
"""

import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main():
    with open(sys.argv[1], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        stats = summary.statistics
        out = {
            "profile": reader.get_header().profile,
            "channels": {
                c.topic: {
                    "schema": summary.schemas[c.schema_id].name,
                    "schema_encoding": summary.schemas[c.schema_id].encoding,
                    "message_encoding": c.message_encoding,
                    "count": stats.channel_message_counts.get(i, 0),
                }
                for i, c in summary.channels.items()
            },
            "message_count": stats.message_count,
            "messages": [],
        }
        for schema, channel, message, msg in reader.iter_decoded_messages():
            entry = {"topic": channel.topic, "log_time": message.log_time}
            if schema.name == "std_msgs/msg/String":
                entry["data"] = msg.data
            else:
                pose = msg.pose.pose if schema.name == "nav_msgs/msg/Odometry" else msg.pose
                entry["xy"] = [pose.position.x, pose.position.y]
                entry["stamp"] = [msg.header.stamp.sec, msg.header.stamp.nanosec]
            out["messages"].append(entry)
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
