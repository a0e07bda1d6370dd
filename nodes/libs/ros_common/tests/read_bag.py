"""Reads a bag written by ros_common::bag with two independent readers; prints JSON.

Usage: read_bag.py BAG_DIR

- "rosbags": rosbags' AnyReader on the rosbag2 directory (metadata.yaml, then the MCAP), with
  no typestore: every type, the project's own included, comes from the ros2msg schemas in the
  bag, and AnyReader checks each against its RIHS01 hash.
- "mcap_ros2": the mcap reader with mcap_ros2's decoder on the .mcap file alone.

For each: the topics (type, count, ...) and every message, decoded into plain JSON values, with
its times. The Rust test (bag_rosbags.rs) compares them with what it wrote.
"""

import dataclasses
import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader


def plain(value):
    """A decoded message (rosbags dataclass, mcap_ros2 object, numpy array) as JSON values."""
    if dataclasses.is_dataclass(value):
        # rosbags' types carry their type name as a field `__msgtype__`.
        names = [f.name for f in dataclasses.fields(value) if not f.name.startswith("__")]
        return {name: plain(getattr(value, name)) for name in names}
    if hasattr(value, "__slots__") and not isinstance(value, (str, bytes)):
        return {name: plain(getattr(value, name)) for name in value.__slots__}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if isinstance(value, (list, tuple)):
        return [plain(item) for item in value]
    return value


def qos(profile):
    return {
        "history": profile.history.name.lower(),
        "depth": profile.depth,
        "reliability": profile.reliability.name.lower(),
        "durability": profile.durability.name.lower(),
        "deadline": [profile.deadline.sec, profile.deadline.nsec],
        "liveliness": profile.liveliness.name.lower(),
    }


def read_rosbags(bag):
    topics = {}
    with AnyReader([bag]) as reader:
        for connection in reader.connections:
            topics[connection.topic] = {
                "type": connection.msgtype,
                "count": connection.msgcount,
                "digest": connection.digest,
                "offered_qos_profiles": [qos(q) for q in connection.ext.offered_qos_profiles],
                "messages": [],
            }
        for connection, timestamp, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            topics[connection.topic]["messages"].append(
                {"log_time": timestamp, "message": plain(message)}
            )
        return {
            "ros_distro": reader.readers[0].ros_distro,
            "message_count": reader.message_count,
            "start_time": reader.start_time,
            "end_time": reader.end_time,
            "topics": topics,
        }


def read_mcap_ros2(path):
    topics = {}
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            topic = topics.setdefault(
                channel.topic,
                {
                    "type": schema.name,
                    "schema_encoding": schema.encoding,
                    "message_encoding": channel.message_encoding,
                    "channel_metadata": channel.metadata,
                    "messages": [],
                },
            )
            topic["messages"].append(
                {
                    "log_time": message.log_time,
                    "publish_time": message.publish_time,
                    "message": plain(decoded),
                }
            )
        metadata = {record.name: dict(record.metadata) for record in reader.iter_metadata()}
    return {
        "profile": header.profile,
        "library": header.library,
        "chunk_compression": sorted({index.compression for index in summary.chunk_indexes}),
        "message_count": summary.statistics.message_count,
        "metadata": metadata,
        "topics": topics,
    }


def main():
    bag = Path(sys.argv[1])
    (mcap_file,) = bag.glob("*.mcap")
    print(json.dumps({"rosbags": read_rosbags(bag), "mcap_ros2": read_mcap_ros2(mcap_file)}))


if __name__ == "__main__":
    main()
