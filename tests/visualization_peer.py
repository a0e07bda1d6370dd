#!/usr/bin/env python3
"""The rclpy peer of tests/visualization.rs: what RViz reads from a running node set, with a ROS 2
distribution's own rclpy and message packages (tf2_msgs, visualization_msgs), over DDS.

usage: visualization_peer.py SECONDS

Subscribes /joint_states and /tf (reliable, volatile, as tf2's listener; depth 1000, so that
a peer slowed by a busy machine drops nothing),
/tf_static (reliable, transient local, as tf2's static listener) and /game_markers/markers,
until it has 50 joint states with the /tf message of their stamp, the static transforms and
MarkerArrays that show the results of 12 episodes (or SECONDS pass); then, as a late joiner,
subscribes /robot_description (reliable, transient local, as RViz's RobotModel display) and
waits for the description. Prints JSON: the stick's pose in world composed from the received
transforms (tests/tf_tree.py), the static edges, the description and the MarkerArrays (the
first to show each result, and the last 100).
"""

import json
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from tf_tree import edge, marker_json, stamp_ns, stick_pose, stick_samples

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     reliability=ReliabilityPolicy.RELIABLE)


def main() -> int:
    seconds = float(sys.argv[1])
    rclpy.init()
    node = Node('visualization_peer')
    joint_states, dynamic, statics, static_list, markers, description = [], {}, {}, [], [], []
    firsts = []

    def on_joint_state(message):
        joint_states.append((stamp_ns(message.header.stamp), list(message.name),
                             [float(p) for p in message.position]))

    def on_tf(message):
        for transform in message.transforms:
            dynamic.setdefault(stamp_ns(transform.header.stamp), {})[
                transform.child_frame_id] = edge(transform)

    def on_tf_static(message):
        for transform in message.transforms:
            statics[transform.child_frame_id] = edge(transform)
            parent, t, q = edge(transform)
            static_list.append({'parent': parent, 'child': transform.child_frame_id,
                                't': t.tolist(), 'q': q.tolist()})

    def on_markers(message):
        # Kept as received and converted at the end: a callback slower than the node set's
        # bursts would make the reader's history drop arrays.
        status = [m.text for m in message.markers if m.ns == 'status']
        lines = status[0].splitlines() if status else []
        if len(lines) < 2:
            return
        # Every array that shows a new result (the result's own array is the first of them),
        # and the latest ones; an episode makes about a hundred arrays, too many to print all.
        if not firsts or firsts[-1][0] != lines[1]:
            firsts.append((lines[1], len(markers)))
        markers.append(message)

    subscriptions = [
        node.create_subscription(JointState, '/joint_states', on_joint_state, 1000),
        node.create_subscription(TFMessage, '/tf', on_tf, 1000),
        node.create_subscription(TFMessage, '/tf_static', on_tf_static, LATCHED),
        node.create_subscription(MarkerArray, '/game_markers/markers', on_markers, 1000),
    ]
    deadline = time.monotonic() + seconds

    def enough():
        if len(firsts) < 12 or not statics:
            return False
        known = 0
        for stamp, _, _ in joint_states:
            known += stick_pose(dynamic, statics, stamp) is not None
            if known >= 50:
                return True
        return False

    # Checked a few times a second, not after every message: on a busy machine a peer that
    # spends its time checking falls behind and its readers drop samples.
    next_check = 0.0
    while time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        if time.monotonic() >= next_check:
            if enough():
                break
            next_check = time.monotonic() + 0.25
    # The late joiner: the description was published long before this subscription.
    late = time.monotonic()
    subscriptions.append(node.create_subscription(
        String, '/robot_description', lambda m: description.append(m.data), LATCHED))
    while time.monotonic() < late + 30 and not description:
        rclpy.spin_once(node, timeout_sec=0.05)
    matched, stick = stick_samples(joint_states, dynamic, statics)
    print(json.dumps({
        'joint_states': len(joint_states),
        'joint_states_with_tf': len(matched),
        'stick': stick,
        'tf_static': static_list,
        'robot_description': description[0] if description else None,
        'description_after_s': round(time.monotonic() - late, 3),
        'markers': [{'markers': [marker_json(m) for m in markers[i].markers]}
                    for i in sorted({i for _, i in firsts}
                                    | set(range(max(0, len(markers) - 100), len(markers))))],
    }))
    del subscriptions
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
