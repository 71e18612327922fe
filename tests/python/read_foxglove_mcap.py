"""Reads the Foxglove MCAP log of a run with the `mcap` reader and decodes
its Foxglove-schema messages with `foxglove-schemas-protobuf`; prints what it
found as one JSON document: each channel's schema and encodings, and the
decoded scene, frames and log messages in brief.

Usage: read_foxglove_mcap.py FILE
"""

import json
import sys

from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

DECODE = {"foxglove.SceneUpdate": SceneUpdate, "foxglove.FrameTransforms": FrameTransforms, "foxglove.Log": Log}


def main():
    out = {"channels": {}, "tf": [], "scene": [], "log": []}
    with open(sys.argv[1], "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            out["channels"][channel.topic] = [schema.name, schema.encoding, channel.message_encoding]
            if schema.name not in DECODE:
                continue
            msg = DECODE[schema.name].FromString(message.data)
            if schema.name == "foxglove.FrameTransforms":
                out["tf"].append([[t.child_frame_id, t.parent_frame_id, t.translation.x, t.translation.y] for t in msg.transforms])
            elif schema.name == "foxglove.SceneUpdate":
                out["scene"].append([[e.id, e.frame_id, len(e.arrows), len(e.lines), len(e.spheres), [len(l.points) for l in e.lines]] for e in msg.entities])
            else:
                out["log"].append([msg.level, msg.message, msg.name])
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
