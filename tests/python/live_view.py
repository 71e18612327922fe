"""A Foxglove WebSocket client for tests: connects to a live view, reads the
channel advertisement, subscribes to `/scene` and `/tf`, and decodes what
arrives with `foxglove-schemas-protobuf` until it has a SceneUpdate and a
FrameTransforms (or its time is up); prints what it saw as one JSON document.

Usage: live_view.py URL SECONDS [stall]

With `stall`, it subscribes to every channel and then never reads again for
SECONDS: the viewer that must not slow or stop the run.
"""

import asyncio
import json
import struct
import sys

import websockets
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

DECODE = {"/scene": SceneUpdate, "/tf": FrameTransforms}


async def watch(url, seconds, stall):
    out = {"topics": [], "scene": [], "tf": []}
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None) as ws:
        topic_of = {}

        async def read():
            while True:
                frame = await ws.recv()
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg.get("op") == "advertise":
                        subscribe = []
                        for c in msg["channels"]:
                            out["topics"].append([c["topic"], c.get("schemaName"), c.get("encoding")])
                            if c["topic"] in DECODE or stall:
                                topic_of[c["id"]] = c["topic"]
                                subscribe.append({"id": c["id"], "channelId": c["id"]})
                        if subscribe:
                            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscribe}))
                        if stall:
                            print("stalled", flush=True)
                            await asyncio.sleep(seconds)
                            return
                    continue
                if frame[0] != 0x01:
                    continue
                sub, stamp = struct.unpack_from("<IQ", frame, 1)
                topic = topic_of.get(sub)
                if topic is None:
                    continue
                msg = DECODE[topic].FromString(frame[13:])
                if topic == "/scene":
                    out["scene"].append([stamp, [e.id for e in msg.entities]])
                else:
                    out["tf"].append([stamp, [t.child_frame_id for t in msg.transforms]])
                if out["scene"] and out["tf"]:
                    return

        try:
            await asyncio.wait_for(read(), seconds)
        except asyncio.TimeoutError:
            out["timeout"] = True
    return out


def main():
    stall = sys.argv[3:] == ["stall"]
    print(json.dumps(asyncio.run(watch(sys.argv[1], float(sys.argv[2]), stall))))


if __name__ == "__main__":
    main()
