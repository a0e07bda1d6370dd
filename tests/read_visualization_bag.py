#!/usr/bin/env python3
"""Reads what a 3D viewer replays from a bag of `hockey train --record DIR`, with two independent
readers: mcap (the MCAP library, its ROS 2 decoder) and rosbags. Prints JSON on stdout:

- mcap: messages and schema per topic, and /robot_description and /tf_static decoded by
  mcap_ros2 (compared with rosbags' by the Rust test);
- robot_description, tf_static: as rosbags decodes them;
- stick: for joint states of the bag (up to 300, spread over the run), the joint positions and
  the pose of `hockey_stick` in `world` composed here, as tf2 would, from /tf_static and the
  /tf message of the same stamp (quaternions multiplied in numpy, not by the project's code);
- markers: every MarkerArray of /game_markers/markers, its markers by namespace and id.
"""

import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from tf_tree import edge, marker_json, stamp_ns, stick_samples


def read_mcap(bag: Path):
    files = sorted(bag.glob('*.mcap'))
    counts, schemas, decoded = {}, {}, {}
    for path in files:
        with path.open('rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            for channel in summary.channels.values():
                schemas[channel.topic] = summary.schemas[channel.schema_id].name
            for _, channel, _, message in reader.iter_decoded_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                if channel.topic == '/robot_description' and channel.topic not in decoded:
                    decoded[channel.topic] = message.data
                elif channel.topic == '/tf_static' and channel.topic not in decoded:
                    decoded[channel.topic] = sorted(
                        [t.header.frame_id, t.child_frame_id] for t in message.transforms)
    return {'counts': counts, 'schemas': schemas, 'decoded': decoded}


def main() -> int:
    bag = Path(sys.argv[1])
    description = None
    statics = {}
    static_list = []
    joint_states = []
    dynamic = {}
    markers = []
    with AnyReader([bag]) as reader:
        for connection, log_time, raw in reader.messages():
            topic = connection.topic
            if topic not in ('/robot_description', '/tf_static', '/tf', '/joint_states',
                             '/game_markers/markers'):
                continue
            message = reader.deserialize(raw, connection.msgtype)
            if topic == '/robot_description':
                description = message.data
            elif topic == '/tf_static':
                for transform in message.transforms:
                    statics[transform.child_frame_id] = edge(transform)
                    parent, t, q = edge(transform)
                    static_list.append({'parent': parent, 'child': transform.child_frame_id,
                                        't': t.tolist(), 'q': q.tolist()})
            elif topic == '/tf':
                for transform in message.transforms:
                    key = stamp_ns(transform.header.stamp)
                    dynamic.setdefault(key, {})[transform.child_frame_id] = edge(transform)
            elif topic == '/joint_states':
                joint_states.append((stamp_ns(message.header.stamp), list(message.name),
                                     [float(p) for p in message.position]))
            else:
                markers.append({
                    'log_time': log_time,
                    'markers': [marker_json(m) for m in message.markers],
                })
    matched, stick = stick_samples(joint_states, dynamic, statics)
    print(json.dumps({
        'mcap': read_mcap(bag),
        'robot_description': description,
        'tf_static': static_list,
        'joint_states': len(joint_states),
        'joint_states_with_tf': len(matched),
        'stick': stick,
        'markers': markers,
    }))
    return 0


if __name__ == '__main__':
    sys.exit(main())
