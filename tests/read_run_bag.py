#!/usr/bin/env python3
"""Reads a bag of `hockey train --record DIR` with rosbags (an independent reader): message
counts per topic, the episode rewards in order, and the joint names of the trajectories, as JSON
on stdout. Custom types (hockey_msgs) are read from the bag's own ros2msg schemas."""

import json
import sys
from pathlib import Path

from rosbags.highlevel import AnyReader


def main() -> int:
    bag = Path(sys.argv[1])
    counts: dict[str, int] = {}
    # Payloads per topic: a transient-local sample that DDS delivered twice is one message.
    unique: dict[str, set[bytes]] = {}
    rewards = []
    joint_names = None
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
            unique.setdefault(connection.topic, set()).add(bytes(raw))
            if connection.topic == '/episode_manager/episode_result':
                message = reader.deserialize(raw, connection.msgtype)
                if message.valid:
                    rewards.append((message.episode, message.reward))
            elif connection.topic == '/joint_trajectory_controller/joint_trajectory':
                message = reader.deserialize(raw, connection.msgtype)
                joint_names = list(message.joint_names)
    rewards = sorted(set(rewards))
    print(json.dumps({
        'counts': counts,
        'unique': {topic: len(payloads) for topic, payloads in unique.items()},
        'episode_rewards': [r for _, r in rewards],
        'joint_names': joint_names,
    }))
    return 0


if __name__ == '__main__':
    sys.exit(main())
