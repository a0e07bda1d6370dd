#!/usr/bin/env python3
"""Foreign parts of the hockey node set in rclpy (rmw_fastrtps_cpp, a ROS 2 environment of
scripts/ros2-env.sh: Jazzy's or Kilted's wheels, or an installed ROS 2), for tests/ros2_cli.rs.
Needs hockey_msgs built with colcon on the path (target/ros2ws-<environment>/env.sh).

  arm --limits FILE              a stand-in for ros2_control's joint_trajectory_controller: subscribes
                                 /joint_trajectory_controller/joint_trajectory with the controller's
                                 QoS, follows each trajectory by linear interpolation (an empty one
                                 stops and holds, as the controller does), publishes /joint_states
                                 at 100 Hz with joint_state_broadcaster's QoS. Prints a JSON line
                                 per trajectory received and per trajectory finished; runs until
                                 SIGINT/SIGTERM.
  command --episode E --omega JSON --joints JSON --duration D [--timeout T]
                                 publishes PrimitiveParameters (as the learner does) until the
                                 executor's ExecutorStatus for it arrives; prints it.
  estop --data true|false [--seconds S]
                                 an e-stop node with rclpy's default QoS (reliable, volatile,
                                 keep-last 10): waits for the executor's subscription, then publishes
                                 std_msgs/Bool at 10 Hz for S seconds; prints when it first did.
  params --node NAME ... [--timeout T]
                                 every parameter of every node, each asked by a new client: prints,
                                 per node, each value and whether the first request was answered.
  hashes --topic NAME=TYPE ...   the type hash of every endpoint on the topics (rclpy's graph API),
                                 an rclpy publisher of each type among them (node hash_prober).
  qos --topic NAME=TYPE ...      for each topic, a reader and a writer with rclpy's default QoS
                                 (reliable, volatile, keep-last 10: `ros2 topic pub`, a plain
                                 create_subscription; also what ros2_control's controllers and
                                 broadcasters use) and with the sensor-data profile: which of the
                                 nodes' endpoints each matched (yes: all, no: none, partly, or -
                                 when the nodes have no endpoint on that side).

One JSON object per line on stdout; diagnostics on stderr. The DDS domain is ROS_DOMAIN_ID.
NETWORK RULE: run only inside a loopback-only network namespace (the test checks it).
"""

import argparse
import json
import signal
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)

ARM_TOPIC = '/joint_trajectory_controller/joint_trajectory'

# What joint_trajectory_controller subscribes with and joint_state_broadcaster publishes with:
# rclcpp::SystemDefaultsQoS(), which under rmw_fastrtps is reliable, volatile, keep-last 1.
CONTROLLER_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE,
                            history=HistoryPolicy.KEEP_LAST, depth=1)
# The learner's commands() profile: reliable, transient-local, keep-last 1.
COMMANDS_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL,
                          history=HistoryPolicy.KEEP_LAST, depth=1)
RESULTS_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST, depth=100)


def emit(obj):
    print(json.dumps(obj), flush=True)


def seconds(duration):
    return duration.sec + duration.nanosec * 1e-9


class ArmStandIn(Node):
    """Follows trajectories like joint_trajectory_controller and checks them against limits."""

    def __init__(self, limits):
        super().__init__('arm_standin')
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory
        self.JointState = JointState
        self.limits = limits  # {joint: {"lower", "upper", "velocity", "acceleration"}}
        self.joints = list(limits)
        self.positions = [limits[j]['rest'] for j in self.joints]
        self.trajectory = None  # (start wall time, [(t, positions)])
        self.create_subscription(JointTrajectory, ARM_TOPIC, self.on_trajectory, CONTROLLER_QOS)
        self.states = self.create_publisher(JointState, '/joint_states', CONTROLLER_QOS)
        self.create_timer(0.01, self.tick)

    def check(self, msg):
        """The worst ratio of each quantity to its limit over the points (<= 1 is within)."""
        index = [self.joints.index(n) if n in self.joints else None for n in msg.joint_names]
        if None in index or len(set(index)) != len(self.joints):
            return {'unknown_joints': list(msg.joint_names)}
        worst = {'position': 0.0, 'velocity': 0.0, 'acceleration': 0.0}
        for point in msg.points:
            for k, j in enumerate(self.joints[i] for i in index):
                lim = self.limits[j]
                p = point.positions[k]
                outside = max(lim['lower'] - p, p - lim['upper'], 0.0)
                worst['position'] = max(worst['position'], 1.0 + outside)
                if point.velocities:
                    worst['velocity'] = max(worst['velocity'],
                                            abs(point.velocities[k]) / lim['velocity'])
                if point.accelerations:
                    worst['acceleration'] = max(worst['acceleration'],
                                                abs(point.accelerations[k]) / lim['acceleration'])
        return worst

    def on_trajectory(self, msg):
        now = time.time()
        record = {'event': 'received', 'wall_time': now, 'points': len(msg.points)}
        if msg.points:
            record['worst'] = self.check(msg)
            record['duration'] = seconds(msg.points[-1].time_from_start)
            order = [msg.joint_names.index(j) for j in self.joints]
            path = [(seconds(p.time_from_start), [p.positions[i] for i in order])
                    for p in msg.points]
            self.trajectory = (now, path)
        else:
            # joint_trajectory_controller: an empty trajectory cancels the active one and holds.
            self.trajectory = None
        emit(record)

    def tick(self):
        if self.trajectory is not None:
            start, path = self.trajectory
            t = time.time() - start
            if t >= path[-1][0]:
                self.positions = list(path[-1][1])
                self.trajectory = None
                emit({'event': 'finished', 'wall_time': time.time(), 'positions': self.positions})
            else:
                k = next(i for i, (tk, _) in enumerate(path) if tk > t)
                (t0, p0), (t1, p1) = path[max(k - 1, 0)], path[k]
                a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
                self.positions = [x0 + a * (x1 - x0) for x0, x1 in zip(p0, p1)]
        state = self.JointState()
        state.header.stamp = self.get_clock().now().to_msg()
        state.name = self.joints
        state.position = self.positions
        self.states.publish(state)


def spin_until(node, done, timeout):
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.time() + timeout
    while not done() and time.time() < deadline:
        executor.spin_once(timeout_sec=0.05)
    executor.remove_node(node)
    return done()


def cmd_arm(args):
    with open(args.limits) as f:
        limits = json.load(f)
    node = ArmStandIn(limits)
    stop = []
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda *_: stop.append(True))
    emit({'event': 'ready'})
    spin_until(node, lambda: bool(stop), 1e9)
    return 0


def cmd_command(args):
    from hockey_msgs.msg import ExecutorStatus, PrimitiveParameters
    node = Node('commander')
    got = []

    def on_status(msg):
        if msg.episode == args.episode and msg.step == args.step:
            got.append(msg)

    node.create_subscription(ExecutorStatus, '/dmp_executor/status', on_status, RESULTS_QOS)
    publisher = node.create_publisher(PrimitiveParameters, '/learner/primitive_parameters',
                                      COMMANDS_QOS)
    spin_until(node, lambda: publisher.get_subscription_count() > 0, args.timeout)
    msg = PrimitiveParameters()
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.episode = args.episode
    msg.step = args.step
    msg.omega = json.loads(args.omega)
    msg.joint_names = json.loads(args.joints)
    msg.duration = args.duration
    publisher.publish(msg)
    sent = time.time()
    # Transient-local: a late-matching executor still gets it; one message only.
    if not spin_until(node, lambda: bool(got), args.timeout):
        emit({'error': f'no status for episode {args.episode} within {args.timeout} s'})
        return 1
    status = got[0]
    emit({'sent_wall_time': sent, 'status': status.status, 'reason': status.reason})
    return 0


def cmd_estop(args):
    from std_msgs.msg import Bool
    node = Node('estop')
    publisher = node.create_publisher(Bool, '/dmp_executor/safety_stop', 10)
    if not spin_until(node, lambda: publisher.get_subscription_count() > 0, 10.0):
        emit({'error': 'no subscription to /dmp_executor/safety_stop within 10 s'})
        return 1
    first = time.time()
    end = first + args.seconds
    while True:
        publisher.publish(Bool(data=args.data == 'true'))
        if time.time() >= end:
            break
        spin_until(node, lambda: False, 0.1)
    emit({'first_publish_wall_time': first, 'data': args.data == 'true'})
    return 0


def parameter_value(value):
    from rclpy.parameter import parameter_value_to_python
    v = parameter_value_to_python(value)
    return list(v) if isinstance(v, (list, tuple)) or hasattr(v, 'tolist') else v


def ask(node, service_type, name, request, timeout):
    """One request from a new client; (response or None, seconds)."""
    client = node.create_client(service_type, name)
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            return None, timeout
        started = time.time()
        future = client.call_async(request)
        spin_until(node, future.done, timeout)
        return (future.result() if future.done() else None), time.time() - started
    finally:
        node.destroy_client(client)


def cmd_params(args):
    from rcl_interfaces.srv import GetParameters, ListParameters
    node = Node('param_prober')
    report = {}
    failures = 0
    for name in args.node:
        listing, _ = ask(node, ListParameters, f'{name}/list_parameters',
                         ListParameters.Request(), args.timeout)
        if listing is None:
            report[name] = {'error': 'list_parameters: no answer'}
            failures += 1
            continue
        values = {}
        for param in listing.result.names:
            response, took = ask(node, GetParameters, f'{name}/get_parameters',
                                 GetParameters.Request(names=[param]), args.timeout)
            if response is None or len(response.values) != 1:
                values[param] = {'answered': False}
                failures += 1
            else:
                values[param] = {'answered': True, 'seconds': round(took, 4),
                                 'value': parameter_value(response.values[0])}
        report[name] = values
    emit(report)
    return 1 if failures else 0


def discover(node, topics, at_least, timeout):
    """Spins until each of `topics` has `at_least` endpoints of other nodes (a new participant
    learns a busy graph's endpoints over seconds), then a second more for the matches to
    settle; gives up after `timeout` s, leaving what is missing to the caller's report."""
    def others(topic):
        return [e for e in (node.get_publishers_info_by_topic(topic)
                            + node.get_subscriptions_info_by_topic(topic))
                if e.node_name != node.get_name()]
    spin_until(node, lambda: all(len(others(t)) >= at_least for t in topics), timeout)
    spin_until(node, lambda: False, 1.0)


def cmd_hashes(args):
    from rosidl_runtime_py.utilities import get_message
    node = Node('hash_prober')
    topics = [spec.split('=', 1) for spec in args.topic]
    # An rclpy endpoint of each type, so that its hash (from the type support) is compared too.
    publishers = [node.create_publisher(get_message(t), topic, QoSProfile(depth=1))
                  for topic, t in topics]
    discover(node, [topic for topic, _ in topics], 1, args.seconds)
    report = {}
    for topic, _ in topics:
        endpoints = (node.get_publishers_info_by_topic(topic)
                     + node.get_subscriptions_info_by_topic(topic))
        report[topic] = [{'node': e.node_name, 'type': e.topic_type,
                          'hash': str(e.topic_type_hash)} for e in endpoints]
    del publishers
    emit(report)
    return 0


def cmd_qos(args):
    from rclpy.qos import qos_profile_sensor_data
    from rosidl_runtime_py.utilities import get_message
    node = Node('qos_prober')
    profiles = {'default': QoSProfile(depth=10), 'sensor_data': qos_profile_sensor_data}
    topics = [spec.split('=', 1) for spec in args.topic]
    report = {topic: {} for topic, _ in topics}

    def verdict(matched, others):
        if not others:
            return '-'
        return 'yes' if matched >= len(others) else 'no' if matched == 0 else 'partly'

    # Readers first, then writers, so that the prober's own endpoints never match each other.
    for side in ('reader', 'writer'):
        probes = []
        for topic, type_name in topics:
            msg = get_message(type_name)
            for name, profile in profiles.items():
                if side == 'reader':
                    probes.append((topic, name, node.create_subscription(
                        msg, topic, lambda _m: None, profile)))
                else:
                    probes.append((topic, name, node.create_publisher(msg, topic, profile)))
        discover(node, [topic for topic, _ in topics], 1, args.seconds)
        for topic, name, probe in probes:
            if side == 'reader':
                others = [e for e in node.get_publishers_info_by_topic(topic)
                          if e.node_name != 'qos_prober']
                report[topic][f'{name}_reader'] = verdict(probe.get_publisher_count(), others)
                report[topic]['writers'] = sorted(e.node_name for e in others)
                node.destroy_subscription(probe)
            else:
                others = [e for e in node.get_subscriptions_info_by_topic(topic)
                          if e.node_name != 'qos_prober']
                report[topic][f'{name}_writer'] = verdict(probe.get_subscription_count(), others)
                report[topic]['readers'] = sorted(e.node_name for e in others)
                node.destroy_publisher(probe)
    emit(report)
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='cmd', required=True)
    p = sub.add_parser('arm')
    p.add_argument('--limits', required=True)
    p = sub.add_parser('command')
    p.add_argument('--episode', type=int, required=True)
    p.add_argument('--step', type=int, default=0)
    p.add_argument('--omega', required=True)
    p.add_argument('--joints', required=True)
    p.add_argument('--duration', type=float, required=True)
    p.add_argument('--timeout', type=float, default=10.0)
    p = sub.add_parser('estop')
    p.add_argument('--data', choices=['true', 'false'], required=True)
    p.add_argument('--seconds', type=float, default=1.0)
    p = sub.add_parser('params')
    p.add_argument('--node', nargs='+', required=True)
    p.add_argument('--timeout', type=float, default=5.0)
    p = sub.add_parser('hashes')
    p.add_argument('--topic', nargs='+', required=True)
    p.add_argument('--seconds', type=float, default=25.0)
    p = sub.add_parser('qos')
    p.add_argument('--topic', nargs='+', required=True)
    p.add_argument('--seconds', type=float, default=25.0)
    args = parser.parse_args()
    rclpy.init()
    try:
        return {'arm': cmd_arm, 'command': cmd_command, 'estop': cmd_estop,
                'params': cmd_params, 'hashes': cmd_hashes, 'qos': cmd_qos}[args.cmd](args)
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
