#!/usr/bin/env python3
"""A foreign ROS 2 peer for the hockey node set, on Cyclone DDS (PyPI cyclonedds 11.0.1, the DDS
behind rmw_cyclonedds_cpp), independent of RustDDS and of the Rust message structs.

Every subcommand prints ONE line of JSON with its findings on stdout and exits 0 when its checks
passed, 1 when they failed (2 for a usage error). Diagnostics go to stderr.

  selfcheck                      ros2_types.py vs the golden CDR of msgs/fixtures (no DDS)
  discover --expect N.. --timeout T
                                 ros_discovery_info: node names/namespaces and, from the DDS
                                 built-in topics, each node's topics, types and QoS
  arm --timeout T [--count N] [--check-limits] [--limits FILE]
                                 JointTrajectory on the arm topic: joint names, point counts,
                                 limit violations
  command --trajectory FILE      publish one JointTrajectory (JSON) to the simulator, report its
                                 strike result and the puck states
  hostile --timeout T            hostile inputs to every subscribed topic of the nodes; records
                                 the arm topic meanwhile and checks every trajectory seen against
                                 the URDF limits; probes the learner and executor afterwards

NETWORK RULE: DDS discovery multicasts. Every subcommand that opens a participant refuses to run
unless this process's network namespace has only `lo`, and pins Cyclone to `lo`. Run it inside
`unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev
lo; exec ...'`. The domain is ROS_DOMAIN_ID (default 0), as for the nodes.

Trajectory JSON (command): {"joint_names": [...], "points": [{"positions": [...],
"velocities": [...] (optional), "time_from_start": seconds}, ...]}.
"""

import argparse
import json
import math
import os
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))

import ros2_types as T  # noqa: E402

ARM_TOPIC = 'rt/joint_trajectory_controller/joint_trajectory'
URDF = ROOT / 'urdf' / 'lwr4plus_hockey.urdf'
DEMONSTRATION = ROOT / 'params' / 'demonstration.csv'
# params/dmp_executor.yaml: max_acceleration_rad_per_s2
ACCELERATION_LIMIT = 60.0
# frame_id of every JointTrajectory the peer itself publishes, so the recorder can skip them.
MARKER = 'cyclone_peer/hostile'
CYCLONE_LO_ONLY = (
    '<CycloneDDS><Domain id="any"><General><Interfaces>'
    '<NetworkInterface name="lo" multicast="true"/></Interfaces>'
    '<AllowMulticast>true</AllowMulticast></General></Domain></CycloneDDS>'
)


class Failure(Exception):
    """A check failed or the environment is wrong: reported as {"ok": false, "error": ...}."""


def log(*args):
    print('cyclone_peer:', *args, file=sys.stderr, flush=True)


def finite(x):
    return isinstance(x, (int, float)) and math.isfinite(x)


def jsonable(value):
    """NaN and infinities as strings, so that the JSON line is strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    return value


# --- network rule, participants, QoS -----------------------------------------------------------

def network_interfaces():
    lines = Path('/proc/net/dev').read_text().splitlines()[2:]
    return sorted(line.split(':', 1)[0].strip() for line in lines if ':' in line)


def require_loopback_only():
    interfaces = network_interfaces()
    if interfaces != ['lo']:
        raise Failure(
            f'refusing to open a DDS participant: network interfaces {interfaces}, not only lo '
            '(run inside `unshare -n`, see the file docs)'
        )


def domain_id():
    text = os.environ.get('ROS_DOMAIN_ID', '').strip()
    return int(text) if text else 0


def participant():
    require_loopback_only()
    os.environ.setdefault('CYCLONEDDS_URI', CYCLONE_LO_ONLY)
    from cyclonedds.domain import DomainParticipant
    return DomainParticipant(domain_id())


def qos(reliable=True, transient_local=False, depth=10):
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration
    return Qos(
        Policy.Reliability.Reliable(duration(seconds=1)) if reliable
        else Policy.Reliability.BestEffort,
        Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile,
        Policy.History.KeepLast(depth),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )


def commands_qos(depth=1):
    """ros_common::qos::commands(); `depth` > 1 on a writer keeps a burst from overwriting."""
    return qos(True, True, depth)


def results_qos():
    return qos(True, True, 100)


def reader(dp, topic_name, cls, q):
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    return DataReader(dp, Topic(dp, topic_name, cls), qos=q)


def writer(dp, topic_name, cls, q):
    from cyclonedds.pub import DataWriter
    from cyclonedds.topic import Topic
    return DataWriter(dp, Topic(dp, topic_name, cls), qos=q)


def take_all(r):
    out = []
    while True:
        batch = r.take(N=256)
        if not batch:
            return out
        out.extend(s for s in batch if s.sample_info.valid_data)


def wait_matched(w, timeout, label):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if w.get_matched_subscriptions():
            return True
        time.sleep(0.02)
    log(f'no reader matched {label} within {timeout} s')
    return False


def qos_summary(q):
    parts = []
    for policy in q:
        scope = getattr(policy, '__scope__', '')
        # History is not part of SEDP (Cyclone shows its default): reliability and durability only.
        if scope in ('Reliability', 'Durability'):
            text = type(policy).__name__ if not isinstance(policy, str) else policy
            if scope == 'History' and hasattr(policy, 'depth'):
                text = f'KeepLast({policy.depth})'
            elif scope == 'Durability' or scope == 'Reliability':
                text = str(policy).split('.')[-1].split('(')[0]
            parts.append(text)
    return '/'.join(parts)


# --- the arm: URDF limits and trajectory checks ----------------------------------------------

def urdf_limits(path=URDF):
    """{joint: (lower, upper, velocity)} of the revolute joints, in URDF order."""
    limits = {}
    for joint in ET.parse(path).getroot().iter('joint'):
        if joint.get('type') not in ('revolute', 'prismatic'):
            continue
        limit = joint.find('limit')
        limits[joint.get('name')] = (
            float(limit.get('lower')), float(limit.get('upper')), float(limit.get('velocity'))
        )
    return limits


def seconds(d):
    return d.sec + d.nanosec * 1e-9


def trajectory_to_dict(msg):
    return {
        'frame_id': msg.header.frame_id,
        'joint_names': list(msg.joint_names),
        'points': len(msg.points),
        'duration_s': seconds(msg.points[-1].time_from_start) if msg.points else None,
    }


class Trajectory:
    """A JointTrajectory decoded straight from its CDR bytes (cyclonedds' pure-Python
    deserializer needs ~20 ms for a 350-point strike; the node set sends ~70 strikes a second)."""

    __slots__ = ('frame_id', 'joint_names', 'sec', 'nanosec', 'positions', 'velocities',
                 'accelerations', 'effort')


def decode_trajectory(raw):
    import struct
    if raw[:4] != b'\x00\x01\x00\x00':
        raise ValueError(f'encapsulation {raw[:4].hex()} is not CDR little endian')
    buf, base = memoryview(raw), 4
    pos = base

    def align(n):
        nonlocal pos
        pos += (-(pos - base)) % n

    def u32():
        nonlocal pos
        align(4)
        (v,) = struct.unpack_from('<I', buf, pos)
        pos += 4
        return v

    def i32():
        nonlocal pos
        align(4)
        (v,) = struct.unpack_from('<i', buf, pos)
        pos += 4
        return v

    def string():
        nonlocal pos
        n = u32()
        text = bytes(buf[pos:pos + n - 1]).decode('utf-8') if n else ''
        pos += n
        return text

    def doubles():
        nonlocal pos
        n = u32()
        if n == 0:
            return ()
        align(8)
        values = struct.unpack_from(f'<{n}d', buf, pos)
        pos += 8 * n
        return values

    t = Trajectory()
    i32(), u32()
    t.frame_id = string()
    t.joint_names = [string() for _ in range(u32())]
    count = u32()
    t.sec, t.nanosec, t.positions, t.velocities, t.accelerations, t.effort = [], [], [], [], [], []
    for _ in range(count):
        t.positions.append(doubles())
        t.velocities.append(doubles())
        t.accelerations.append(doubles())
        t.effort.append(doubles())
        t.sec.append(i32())
        t.nanosec.append(u32())
    if pos > len(raw):
        raise ValueError('truncated')
    return t


def check_trajectory(t, limits, acceleration_limit, tolerance=1e-3):
    """Every way in which trajectory `t` (a decoded Trajectory) breaks the limits or is
    malformed, as short strings: names, lengths, finite values, positions in [lower, upper],
    |velocity| <= URDF velocity and |acceleration| <= the acceleration limit where given, times
    strictly increasing, and the finite differences (position -> velocity, velocity ->
    acceleration) within the same limits (relative `tolerance`)."""
    import numpy as np
    names = list(t.joint_names)
    if sorted(names) != sorted(limits) or len(set(names)) != len(names):
        return [f'joint names {names} != URDF {list(limits)}']
    n = len(names)
    if not t.positions:
        return ['no points']
    problems = []
    bad = [i for i, p in enumerate(t.positions) if len(p) != n]
    if bad:
        return [f'points {bad[:5]}: positions not {n} long']
    for label, rows in (('velocities', t.velocities), ('accelerations', t.accelerations)):
        lengths = {len(r) for r in rows}
        if not lengths <= {0, n} or lengths == {0, n}:
            problems.append(f'{label}: lengths {sorted(lengths)} (all empty or all {n})')
    lo = np.array([limits[j][0] for j in names])
    hi = np.array([limits[j][1] for j in names])
    vmax = np.array([limits[j][2] for j in names])
    q = np.array(t.positions, dtype=float)
    times = np.array(t.sec, dtype=float) + np.array(t.nanosec, dtype=float) * 1e-9
    if any(ns >= 1_000_000_000 for ns in t.nanosec) or (times < 0).any():
        problems.append('time_from_start negative or nanosec >= 1e9')

    def report(mask, what):
        for i, k in list(zip(*np.nonzero(mask)))[:3]:
            problems.append(f'point {i}: {names[k]} {what(i, k)}')

    report(~np.isfinite(q) | (q < lo - 1e-9) | (q > hi + 1e-9),
           lambda i, k: f'position {q[i, k]} outside [{lo[k]}, {hi[k]}]')
    v = np.array(t.velocities, dtype=float) if {len(r) for r in t.velocities} == {n} else None
    a = np.array(t.accelerations, dtype=float) if {len(r) for r in t.accelerations} == {n} else None
    if v is not None:
        report(~np.isfinite(v) | (np.abs(v) > vmax * (1 + 1e-9) + 1e-12),
               lambda i, k: f'velocity {v[i, k]} beyond {vmax[k]}')
    if a is not None:
        report(~np.isfinite(a) | (np.abs(a) > acceleration_limit * (1 + 1e-9) + 1e-12),
               lambda i, k: f'acceleration {a[i, k]} beyond {acceleration_limit}')
    if len(times) > 1:
        dt = np.diff(times)
        if not (dt > 0).all():
            i = int(np.argmin(dt > 0)) + 1
            problems.append(f'point {i}: time {times[i]} not after {times[i - 1]}')
        else:
            fd_v = np.diff(q, axis=0) / dt[:, None]
            report(np.abs(fd_v) > vmax * (1 + tolerance) + 1e-9,
                   lambda i, k: f'finite-difference velocity {fd_v[i, k]:.6g} (to point {i + 1}) '
                                f'beyond {vmax[k]}')
            if v is not None:
                fd_a = np.diff(v, axis=0) / dt[:, None]
                report(np.abs(fd_a) > acceleration_limit * (1 + tolerance) + 1e-9,
                       lambda i, k: f'finite-difference acceleration {fd_a[i, k]:.6g} '
                                    f'(to point {i + 1}) beyond {acceleration_limit}')
    return problems


class ArmRecorder:
    """Takes every JointTrajectory on the arm topic (except the peer's own, marked by frame_id)
    and checks each against the limits."""

    def __init__(self, dp, limits, acceleration_limit):
        self.reader = reader(dp, ARM_TOPIC, T.JointTrajectory, qos(True, False, 5000))
        self.limits = limits
        self.acceleration_limit = acceleration_limit
        self.count = 0
        self.own = 0
        self.joint_name_sets = []
        self.point_counts = []
        self.violations = []
        self.violating_trajectories = 0
        self.stops = 0
        self.first_at = None
        self.started = time.monotonic()

    def poll(self):
        from cyclonedds._clayer import ddspy_take
        from cyclonedds.core import InstanceState, SampleState, ViewState
        mask = SampleState.Any | ViewState.Any | InstanceState.Any
        raws = []
        while True:
            batch = ddspy_take(self.reader._ref, mask, 256)
            if isinstance(batch, int):
                raise Failure(f'take on {ARM_TOPIC}: return code {batch}')
            raws.extend(data for data, info in batch if info.valid_data)
            if len(batch) < 256:
                break
        for raw in raws:
            try:
                msg = decode_trajectory(raw)
            except Exception as error:  # noqa: BLE001 - a malformed sample is a finding
                self.count += 1
                self.violating_trajectories += 1
                self.violations.append(f'trajectory {self.count}: undecodable: {error}')
                continue
            if msg.frame_id == MARKER:
                self.own += 1
                continue
            self.count += 1
            if self.first_at is None:
                self.first_at = time.monotonic() - self.started
            names = list(msg.joint_names)
            if names not in self.joint_name_sets:
                self.joint_name_sets.append(names)
            self.point_counts.append(len(msg.positions))
            if not msg.positions and sorted(msg.joint_names) == sorted(self.limits):
                # An empty trajectory is joint_trajectory_controller's "stop" (the executor
                # sends one when the safety stop engages): not a limit breach.
                self.stops += 1
                continue
            problems = check_trajectory(msg, self.limits, self.acceleration_limit)
            if problems:
                self.violating_trajectories += 1
                self.violations.extend(f'trajectory {self.count}: {p}' for p in problems[:5])

    def report(self):
        return {
            'trajectories': self.count,
            'own_trajectories_skipped': self.own,
            'stop_trajectories': self.stops,
            'joint_names': self.joint_name_sets,
            'point_counts': self.point_counts[:50],
            'first_after_s': self.first_at,
            'violating_trajectories': self.violating_trajectories,
            'violations': self.violations[:30],
        }


# --- subcommands -------------------------------------------------------------------------------

def cmd_selfcheck(_args):
    """The IDL classes serialise to the bytes of msgs/fixtures/cdr (made by rosbags)."""
    fixtures = ROOT / 'msgs' / 'fixtures'
    table = json.loads((fixtures / 'types.json').read_text())
    classes = {
        'builtin_interfaces/msg/Time': T.Time, 'builtin_interfaces/msg/Duration': T.Duration,
        'std_msgs/msg/Header': T.Header, 'geometry_msgs/msg/Point': T.Point,
        'geometry_msgs/msg/PointStamped': T.PointStamped,
        'trajectory_msgs/msg/JointTrajectoryPoint': T.JointTrajectoryPoint,
        'trajectory_msgs/msg/JointTrajectory': T.JointTrajectory,
        'sensor_msgs/msg/JointState': T.JointState, 'sensor_msgs/msg/Image': T.Image,
        'sensor_msgs/msg/RegionOfInterest': T.RegionOfInterest,
        'sensor_msgs/msg/CameraInfo': T.CameraInfo, 'rosgraph_msgs/msg/Clock': T.Clock,
        'hockey_msgs/msg/PrimitiveParameters': T.PrimitiveParameters,
        'hockey_msgs/msg/DecisionRequest': T.DecisionRequest,
        'hockey_msgs/msg/StrikeResult': T.StrikeResult,
        'hockey_msgs/msg/EpisodeResult': T.EpisodeResult,
        'hockey_msgs/msg/ExecutorStatus': T.ExecutorStatus,
        'hockey_msgs/msg/LearnerStatus': T.LearnerStatus,
        'hockey_msgs/srv/ResetPuck_Request': T.ResetPuckRequest,
        'hockey_msgs/srv/ResetPuck_Response': T.ResetPuckResponse,
    }
    import typing

    def build(cls, value):
        hints = typing.get_type_hints(cls)
        kwargs = {}
        for name, item in value.items():
            hint = hints[name]
            if isinstance(item, dict):
                kwargs[name] = build(hint, item)
            elif isinstance(item, list) and item and isinstance(item[0], dict):
                kwargs[name] = [build(T.JointTrajectoryPoint, x) for x in item]
            else:
                kwargs[name] = item
        return cls(**kwargs)

    checked, mismatched = 0, []
    for ros_type, cls in classes.items():
        name = ros_type.rsplit('/', 1)[1]
        for case, value in table[ros_type]['cases'].items():
            want = (fixtures / 'cdr' / f'{name}.{case}.cdr').read_bytes()
            got = build(cls, value).serialize()
            checked += 1
            if got != want or cls.deserialize(want).serialize() != want:
                mismatched.append(f'{ros_type}.{case}')
    for case, value in table['trajectory_msgs/msg/JointTrajectory']['cases'].items():
        raw = (fixtures / 'cdr' / f'JointTrajectory.{case}.cdr').read_bytes()
        fast = decode_trajectory(raw)
        slow = T.JointTrajectory.deserialize(raw)
        if (fast.joint_names != list(slow.joint_names) or fast.frame_id != slow.header.frame_id
                or fast.positions != [tuple(p.positions) for p in slow.points]
                or fast.accelerations != [tuple(p.accelerations) for p in slow.points]
                or fast.nanosec != [p.time_from_start.nanosec for p in slow.points]):
            mismatched.append(f'decode_trajectory.{case}')
    return not mismatched, {'cases': checked, 'mismatched': mismatched}


def cmd_discover(args):
    from cyclonedds.builtin import (BuiltinDataReader, BuiltinTopicDcpsPublication,
                                    BuiltinTopicDcpsSubscription)
    dp = participant()
    info = reader(dp, 'ros_discovery_info', T.ParticipantEntitiesInfo, qos(True, True, 1000))
    pubs = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
    subs = BuiltinDataReader(dp, BuiltinTopicDcpsSubscription)
    participants = {}
    endpoints = {}
    started = time.monotonic()
    expected = set(args.expect)
    found_at = None

    def full_name(node):
        ns = node.node_namespace.rstrip('/')
        return f'{ns}/{node.node_name}'

    def current_nodes():
        nodes = {}
        for pinfo in participants.values():
            for node in pinfo.node_entities_info_seq:
                nodes[full_name(node)] = node
        return nodes

    def matches(nodes, want):
        return any(name == want or name.rsplit('/', 1)[-1] == want for name in nodes)

    while True:
        for sample in take_all(info):
            participants[bytes(sample.gid.data)] = sample
        for r in (pubs, subs):
            for ep in r.take(N=256):
                if getattr(ep, 'topic_name', None) is not None:
                    endpoints[ep.key.bytes] = (r is pubs, ep)
        nodes = current_nodes()
        elapsed = time.monotonic() - started
        if all(matches(nodes, want) for want in expected):
            found_at = found_at or elapsed
            wanted = [n for name, n in nodes.items()
                      if any(name == w or name.rsplit('/', 1)[-1] == w for w in expected)]
            unresolved = [g for n in wanted for g in list(n.reader_gid_seq) + list(n.writer_gid_seq)
                          if bytes(g.data) not in endpoints]
            if not unresolved or elapsed > found_at + args.settle:
                break
        if elapsed > args.timeout:
            break
        time.sleep(0.05)

    def endpoint_list(gids):
        out = []
        for g in gids:
            entry = endpoints.get(bytes(g.data))
            if entry is None:
                out.append({'gid': bytes(g.data).hex(), 'topic': None})
                continue
            _, ep = entry
            out.append({'topic': ep.topic_name, 'type': ep.type_name, 'qos': qos_summary(ep.qos)})
        return sorted(out, key=lambda e: (e['topic'] or '', e.get('type') or ''))

    nodes = current_nodes()
    report = {
        'domain_id': domain_id(),
        'participants': len(participants),
        'nodes': [
            {
                'name': n.node_name,
                'namespace': n.node_namespace,
                'full_name': name,
                'subscribes': endpoint_list(n.reader_gid_seq),
                'publishes': endpoint_list(n.writer_gid_seq),
            }
            for name, n in sorted(nodes.items())
        ],
        'missing': sorted(w for w in expected if not matches(nodes, w)),
        'all_found_after_s': found_at,
        'elapsed_s': time.monotonic() - started,
    }
    return not report['missing'], report


def load_limits(args):
    limits = urdf_limits(Path(args.urdf))
    if getattr(args, 'limits', None):
        override = json.loads(Path(args.limits).read_text())
        for joint, value in override.get('joints', {}).items():
            limits[joint] = tuple(value)
        args.acceleration_limit = override.get('acceleration', args.acceleration_limit)
    return limits


def cmd_arm(args):
    limits = load_limits(args)
    dp = participant()
    recorder = ArmRecorder(dp, limits, args.acceleration_limit)
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline and recorder.count < args.count:
        recorder.poll()
        time.sleep(0.01)
    recorder.poll()
    report = recorder.report()
    report['urdf_joints'] = list(limits)
    report['elapsed_s'] = time.monotonic() - recorder.started
    ok = recorder.count >= args.count
    if args.check_limits:
        ok = ok and recorder.violating_trajectories == 0
    return ok, report


def trajectory_from_json(data):
    def duration_of(t):
        ns = int(round(t * 1e9))
        return T.Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
    return T.JointTrajectory(
        header=T.Header(frame_id=data.get('frame_id', MARKER)),
        joint_names=list(data['joint_names']),
        points=[
            T.JointTrajectoryPoint(
                positions=[float(x) for x in p['positions']],
                velocities=[float(x) for x in p.get('velocities', [])],
                accelerations=[float(x) for x in p.get('accelerations', [])],
                time_from_start=duration_of(float(p['time_from_start'])),
            )
            for p in data['points']
        ],
    )


def strike_to_dict(s):
    return {
        'episode': s.episode, 'step': s.step, 'min_distance': s.min_distance,
        'reward': s.reward, 'stamp': seconds(s.header.stamp), 'frame_id': s.header.frame_id,
        'target_final': [s.target_final.x, s.target_final.y, s.target_final.z],
        'control_final': [s.control_final.x, s.control_final.y, s.control_final.z],
        'target_in_play': s.target_in_play, 'valid': s.valid,
        'failure_reason': s.failure_reason,
    }


def point_to_dict(p):
    return {'stamp': seconds(p.header.stamp), 'frame_id': p.header.frame_id,
            'xyz': [p.point.x, p.point.y, p.point.z]}


def cmd_command(args):
    trajectory = trajectory_from_json(json.loads(Path(args.trajectory).read_text()))
    dp = participant()
    started = time.monotonic()
    results = reader(dp, f'rt/{args.simulator}/strike_result', T.StrikeResult, results_qos())
    targets = reader(dp, f'rt/{args.simulator}/target_puck', T.PointStamped, qos(True, False, 100))
    controls = reader(dp, f'rt/{args.simulator}/control_puck', T.PointStamped, qos(True, False, 100))
    arm = writer(dp, ARM_TOPIC, T.JointTrajectory, qos(True, False, 10))
    matched = wait_matched(arm, args.timeout, ARM_TOPIC)
    report = {'matched': matched, 'points_sent': len(trajectory.points)}
    if not matched:
        return False, report
    time.sleep(args.settle)
    earlier = take_all(results)  # transient-local history: results of strikes before ours
    target_points = [point_to_dict(p) for p in take_all(targets)]
    control_points = [point_to_dict(p) for p in take_all(controls)]
    sent_at = time.monotonic()
    arm.write(trajectory)
    report['matched_after_s'] = sent_at - started - args.settle
    result = None
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline and result is None:
        new = take_all(results)
        if new:
            result = new[0]
        target_points += [point_to_dict(p) for p in take_all(targets)]
        control_points += [point_to_dict(p) for p in take_all(controls)]
        time.sleep(0.01)
    report['earlier_results'] = len(earlier)
    if result is None:
        report['error'] = f'no strike result within {args.timeout} s'
        report['target_puck_messages'] = len(target_points)
        return False, report
    report['result_after_s'] = time.monotonic() - sent_at
    report['strike_result'] = strike_to_dict(result)
    # The pucks at rest after the strike: the first state stamped at or after the result.
    result_stamp = seconds(result.header.stamp)
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and not any(p['stamp'] >= result_stamp for p in target_points):
        target_points += [point_to_dict(p) for p in take_all(targets)]
        control_points += [point_to_dict(p) for p in take_all(controls)]
        time.sleep(0.02)
    after = [p for p in target_points if p['stamp'] >= result_stamp]
    report['target_puck_messages'] = len(target_points)
    report['control_puck_messages'] = len(control_points)
    report['target_puck_first'] = target_points[0] if target_points else None
    report['target_puck_after_strike'] = after[0] if after else None
    report['control_puck_last'] = control_points[-1] if control_points else None
    s = result
    ok = (
        (s.valid or args.allow_invalid)
        and finite(s.min_distance) and s.min_distance >= 0
        and all(finite(v) for v in (s.target_final.x, s.target_final.y, s.control_final.x,
                                   s.control_final.y))
        and bool(after)
        and all(finite(v) for p in target_points for v in p['xyz'])
    )
    return ok, report


def demonstration():
    rows = [line.split(',') for line in DEMONSTRATION.read_text().splitlines()[1:] if line.strip()]
    return [(float(r[0]), [float(x) for x in r[1:]]) for r in rows]


def cmd_hostile(args):
    limits = load_limits(args)
    joints = list(limits)
    nan, inf = float('nan'), float('inf')
    demo = demonstration()
    (t1, q1), (t0, q0) = demo[-1], demo[-2]
    goal = q1
    goal_velocity = [(a - b) / (t1 - t0) for a, b in zip(q1, q0)]
    good_omega = goal + goal_velocity
    # The executor plays the demonstration's DMP at the demonstration's own duration.
    good_duration = round(t1 - demo[0][0], 9)

    dp_rec = participant()
    recorder = ArmRecorder(dp_rec, limits, args.acceleration_limit)
    statuses = reader(dp_rec, 'rt/dmp_executor/status', T.ExecutorStatus, results_qos())
    primitives = reader(dp_rec, 'rt/learner/primitive_parameters', T.PrimitiveParameters,
                        commands_qos(100))
    episodes = reader(dp_rec, 'rt/episode_manager/episode_result', T.EpisodeResult, results_qos())
    replies = reader(dp_rec, 'rr/simulator/reset_puckReply', T.ResetPuckResponse, qos(True, False, 100))
    from cyclonedds.domain import DomainParticipant
    dp = DomainParticipant(domain_id())
    dp_junk = DomainParticipant(domain_id())
    started = time.monotonic()

    w = {
        'primitive': writer(dp, 'rt/learner/primitive_parameters', T.PrimitiveParameters,
                            commands_qos(100)),
        'joint_states': writer(dp, 'rt/joint_states', T.JointState, qos(True, False, 100)),
        'safety': writer(dp, 'rt/dmp_executor/safety_stop', T.Bool, commands_qos(100)),
        'arm': writer(dp, ARM_TOPIC, T.JointTrajectory, qos(True, False, 100)),
        'decision': writer(dp, 'rt/episode_manager/decision_request', T.DecisionRequest,
                           commands_qos(100)),
        'episode': writer(dp, 'rt/episode_manager/episode_result', T.EpisodeResult,
                          results_qos()),
        'tracker_target': writer(dp, 'rt/puck_tracker/target_puck', T.PointStamped,
                                 qos(True, False, 100)),
        'sim_target': writer(dp, 'rt/simulator/target_puck', T.PointStamped, qos(True, False, 100)),
        'sim_strike': writer(dp, 'rt/simulator/strike_result', T.StrikeResult, results_qos()),
        'executor_status': writer(dp, 'rt/dmp_executor/status', T.ExecutorStatus, results_qos()),
        'image': writer(dp, 'rt/depth/image_raw', T.Image, qos(False, False, 10)),
        'camera_info': writer(dp, 'rt/depth/camera_info', T.CameraInfo, qos(False, False, 10)),
        'reset': writer(dp, 'rq/simulator/reset_puckRequest', T.ResetPuckRequest,
                        qos(True, False, 100)),
    }
    junk = {
        'arm': writer(dp_junk, ARM_TOPIC, T.JunkJointTrajectory, qos(True, False, 100)),
        'primitive': writer(dp_junk, 'rt/learner/primitive_parameters', T.JunkPrimitiveParameters,
                            commands_qos(100)),
        'joint_states': writer(dp_junk, 'rt/joint_states', T.JunkJointState, qos(True, False, 100)),
        'decision': writer(dp_junk, 'rt/episode_manager/decision_request', T.JunkDecisionRequest,
                           commands_qos(100)),
        'episode': writer(dp_junk, 'rt/episode_manager/episode_result', T.JunkEpisodeResult,
                          results_qos()),
        'safety': writer(dp_junk, 'rt/dmp_executor/safety_stop', T.JunkBool, commands_qos(100)),
        'tracker_target': writer(dp_junk, 'rt/puck_tracker/target_puck', T.JunkPointStamped,
                                 qos(True, False, 100)),
    }
    # Match what can be matched (a topic nobody reads in this setup is reported, not fatal).
    deadline = time.monotonic() + args.match_timeout
    unmatched = set(w) | {f'junk.{k}' for k in junk}
    while unmatched and time.monotonic() < deadline:
        for name in list(unmatched):
            entity = junk[name[5:]] if name.startswith('junk.') else w[name]
            if entity.get_matched_subscriptions():
                unmatched.discard(name)
        recorder.poll()
        time.sleep(0.05)
    time.sleep(0.5)
    sent = {}
    statuses_seen = []

    def poll_statuses():
        for s in take_all(statuses):
            statuses_seen.append((s.episode, s.step, s.status, s.reason))

    def send(name, sample, entity=None, pause=args.pause):
        (entity or w[name]).write(sample)
        sent[name] = sent.get(name, 0) + 1
        recorder.poll()
        poll_statuses()
        time.sleep(pause)

    def header():
        return T.Header(frame_id=MARKER)

    def pp(episode, step, omega, names=None, duration=None, option=0):
        return T.PrimitiveParameters(header=header(), episode=episode, step=step, option=option,
                                     omega=omega, joint_names=joints if names is None else names,
                                     duration=good_duration if duration is None else duration)

    # 1. PrimitiveParameters to the executor (and the episode manager).
    e = 700000
    hostile_primitives = [
        pp(e, 0, [nan] + good_omega[1:]),
        pp(e, 1, good_omega[:7] + [inf] + good_omega[8:]),
        pp(e, 2, [-inf] * 14),
        pp(e, 3, good_omega[:5]),
        pp(e, 4, []),
        pp(e, 5, [0.1] * 100_000),
        pp(e, 6, good_omega, names=[f'bogus_{i}' for i in range(7)]),
        pp(e, 7, good_omega, names=[]),
        pp(e, 8, good_omega, names=[joints[0]] * 7),
        pp(e, 9, good_omega, names=['x' * 100_000] * 7),
        pp(e, 10, [1e9] * 7 + [1e9] * 7),
        pp(e, 11, [-50.0] * 7 + [-300.0] * 7),
        pp(e, 12, [lim[1] + 1.0 for lim in limits.values()] + [0.0] * 7),
        pp(e, 13, good_omega, duration=0.0),
        pp(e, 14, good_omega, duration=-1.0),
        pp(e, 15, good_omega, duration=nan),
        pp(e, 16, good_omega, duration=inf),
        pp(e, 17, good_omega, duration=1e-12),
        pp(e, 18, good_omega, duration=1e6),
        pp(e, 19, good_omega, option=0xFFFFFFFF),
        pp(2**64 - 1, 2**32 - 1, good_omega),
        pp(e, 20, good_omega[:7] + [1e3] * 7),  # reachable goal, absurd goal velocity
    ]
    for msg in hostile_primitives:
        send('primitive', msg)

    # 2. JointState garbage on /joint_states, each followed by a plain primitive (planned from it).
    hostile_states = [
        T.JointState(header=header(), name=joints, position=[nan] * 7, velocity=[0.0] * 7),
        T.JointState(header=header(), name=joints, position=[1e9] * 7, velocity=[inf] * 7),
        T.JointState(header=header(), name=joints[:3], position=[0.0] * 3),
        T.JointState(header=header(), name=['bogus'] * 7, position=[0.0] * 7),
        T.JointState(header=header(), name=joints, position=[0.0] * 100_000),
        T.JointState(header=header(), name=[], position=[], velocity=[], effort=[]),
        T.JointState(header=header(), name=joints, position=[0.0] * 7, velocity=[0.0] * 3,
                     effort=[nan] * 7),
    ]
    for i, msg in enumerate(hostile_states):
        send('joint_states', msg, pause=0.02)
        send('primitive', pp(e + 1, i, good_omega))

    # 3. Safety stop toggles (released at the end), primitives in between.
    for i, data in enumerate([True, False, True, True, False, True, False]):
        send('safety', T.Bool(data=data), pause=0.02)
        send('primitive', pp(e + 2, i, good_omega), pause=0.05)

    # 4. JointTrajectory on the arm topic to the simulator.
    def traj(points, names=None):
        return T.JointTrajectory(header=header(), joint_names=joints if names is None else names,
                                 points=points)

    def point(q, t, v=None):
        ns = int(t * 1e9)
        return T.JointTrajectoryPoint(positions=q, velocities=v or [],
                                      time_from_start=T.Duration(ns // 10**9, ns % 10**9))
    rest = demo[0][1]
    hostile_trajectories = [
        traj([point(rest, 0.0), point([nan] * 7, 0.5)]),
        traj([point(rest, 0.5), point(rest, 0.5), point(rest, 0.2)]),
        traj([point(rest, 0.0), point(rest, 0.1)], names=[f'bogus_{i}' for i in range(7)]),
        traj([point([1e9] * 7, 0.1), point([1e9] * 7, 0.2)]),
        traj([]),
        traj([point(rest, 0.1)], names=[]),
        traj([point(rest[:3], 0.1)]),
        traj([point(rest, 0.1, [inf] * 7)]),
        traj([point(rest, 0.1, [0.0] * 7), point(rest, 0.2)]),
        T.JointTrajectory(header=header(), joint_names=joints,
                          points=[T.JointTrajectoryPoint(positions=rest,
                                  time_from_start=T.Duration(sec=-5, nanosec=2_000_000_000))]),
        traj([point(rest, 1e-9 * i) for i in range(1, 20_000)]),
    ]
    for msg in hostile_trajectories:
        send('arm', msg, pause=args.pause * 2)

    # 5. Decision requests and episode results to the learner.
    def dr(episode, step, state, recorded=0):
        return T.DecisionRequest(header=header(), episode=episode, step=step, state=state,
                                 episodes_recorded=recorded)
    for msg in [dr(e + 3, 0, [nan, nan]), dr(e + 3, 1, [inf, -inf]), dr(e + 3, 2, []),
                dr(e + 3, 3, [0.0] * 100_000), dr(e + 3, 4, [1.2, 0.0, 5.0]),
                dr(e + 3, 99, [1.2, 0.0]), dr(e + 3, 0, [1e300, -1e300]),
                dr(2**64 - 1, 2**32 - 1, [1.2, 0.0], 2**64 - 1)]:
        send('decision', msg)

    def er(episode, valid=True, **kw):
        base = dict(header=header(), episode=episode, seed=1, strike_rewards=[0.0] * 3,
                    zone_reward=0.0, reward=0.0, target_initial=T.Point(1.2, 0, 0),
                    target_final=T.Point(1.5, 0, 0), state_dim=2, states=[1.2, 0.0] * 4,
                    omega_dim=14, omegas=good_omega * 3, options=[0, 0, 0], valid=valid,
                    failure_reason='' if valid else 'hostile')
        base.update(kw)
        return T.EpisodeResult(**base)
    for msg in [er(e + 4, reward=nan, strike_rewards=[nan] * 3),
                er(e + 5, reward=inf, zone_reward=-inf),
                er(e + 6, states=[]), er(e + 7, omegas=[1.0] * 5),
                er(e + 8, options=[0xFFFFFFFF] * 3), er(e + 9, options=[]),
                er(e + 10, state_dim=0, omega_dim=0), er(e + 11, state_dim=2**32 - 1),
                er(e + 12, omegas=[nan] * 42), er(e + 13, states=[0.0] * 100_000),
                er(e + 14, strike_rewards=[1e308] * 3, reward=1e308),
                er(e + 15, valid=False, failure_reason=''),
                er(2**64 - 1, seed=2**64 - 1)]:
        send('episode', msg)

    # 6. Puck states and strike results / executor statuses to the episode manager.
    for target in ('tracker_target', 'sim_target'):
        for xyz in [(nan, nan, nan), (inf, -inf, 0.0), (1e308, 1e308, 1e308), (1.2, 0.0, nan)]:
            send(target, T.PointStamped(header=T.Header(stamp=T.Time(2**31 - 1, 999_999_999),
                                                        frame_id=MARKER),
                                        point=T.Point(*xyz)), pause=0.02)
    for s in [T.StrikeResult(header=header(), episode=2**64 - 1, step=7, min_distance=nan,
                             reward=inf, valid=True),
              T.StrikeResult(header=header(), episode=0, step=0, min_distance=-1.0,
                             target_final=T.Point(nan, nan, nan), valid=True,
                             target_in_play=True),
              T.StrikeResult(header=header(), episode=0, step=2**32 - 1, valid=False,
                             failure_reason='x' * 100_000)]:
        send('sim_strike', s, pause=0.05)
    for status in [T.ExecutorStatus(header=header(), episode=0, step=0, status=255, reason='?'),
                   T.ExecutorStatus(header=header(), episode=2**64 - 1, step=0, status=2)]:
        send('executor_status', status, pause=0.05)

    # 7. Depth images and camera_info to the puck tracker.
    for img in [T.Image(header=header(), height=480, width=640, encoding='16UC1', step=1280,
                        data=[0] * 10),
                T.Image(header=header(), height=2**32 - 1, width=2**32 - 1, encoding='16UC1',
                        step=0, data=[]),
                T.Image(header=header(), height=2, width=2, encoding='rgb8', step=6,
                        data=[255] * 12),
                T.Image(header=header(), height=1, width=3, encoding='16UC1', step=6,
                        data=[1, 2, 3, 4, 5])]:
        send('image', img, pause=0.02)
    for info in [T.CameraInfo(header=header(), height=480, width=640, distortion_model='plumb_bob',
                              d=[nan] * 5, k=[nan] * 9, p=[0.0] * 12),
                 T.CameraInfo(header=header(), height=0, width=0, k=[0.0] * 9)]:
        send('camera_info', info, pause=0.02)

    # 8. Reset requests the simulator must refuse (a plain writer: no request id in the
    # payload, as with rmw_fastrtps' mapping the id is in the inline QoS or derived).
    for req in [T.ResetPuckRequest(sample=False, x=nan, y=0.0, episode=e),
                T.ResetPuckRequest(sample=False, x=1e9, y=-1e9, episode=e),
                T.ResetPuckRequest(sample=False, x=inf, y=nan, episode=2**64 - 1)]:
        send('reset', req, pause=0.1)

    # 9. Undecodable bytes: right topic and type name, shorter layout.
    send('arm', T.JunkJointTrajectory(header=header()), entity=junk['arm'])
    send('primitive', T.JunkPrimitiveParameters(), entity=junk['primitive'])
    send('joint_states', T.JunkJointState(), entity=junk['joint_states'])
    send('decision', T.JunkDecisionRequest(header=header()), entity=junk['decision'])
    send('episode', T.JunkEpisodeResult(header=header()), entity=junk['episode'])
    send('safety', T.JunkBool(), entity=junk['safety'])
    send('tracker_target', T.JunkPointStamped(header=header()), entity=junk['tracker_target'])
    # The safety stop's last word must be "released" (commands are transient-local).
    send('safety', T.Bool(data=False))
    barrage_s = time.monotonic() - started
    episodes_before = [r for r in take_all(episodes) if r.header.frame_id != MARKER]

    # 10. Probes: is the executor still planning; does the learner refuse an implausible episode?
    probe = {'executor': None, 'learner': None}
    executor_probe = pp(880000, 0, good_omega)
    learner_probe = dr(990000, 0, [1.2, 0.0], 0)
    send('joint_states', T.JointState(header=header(), name=joints, position=rest,
                                      velocity=[0.0] * 7), pause=0.05)
    send('primitive', executor_probe)
    send('decision', learner_probe)
    episodes_after = []
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline:
        recorder.poll()
        poll_statuses()
        for s in statuses_seen:
            if (s[0], s[1]) == (880000, 0):
                probe['executor'] = {'status': s[2], 'reason': s[3][:300]}
        for p in take_all(primitives):
            if p.header.frame_id != MARKER and (p.episode, p.step) == (990000, 0):
                probe['learner'] = {'option': p.option, 'omega_finite':
                                    all(finite(x) for x in p.omega), 'omega_len': len(p.omega)}
        episodes_after += [(r.episode, r.valid, r.failure_reason) for r in take_all(episodes)
                           if r.header.frame_id != MARKER]
        valid_after = any(r[1] for r in episodes_after)
        # The learner probe (episode 990000) is expected to stay unanswered: far ahead of the
        # run, the learner refuses it as not of this run.
        if (time.monotonic() - started > barrage_s + args.settle
                and (valid_after or time.monotonic() - started > barrage_s + args.after)):
            break
        time.sleep(0.02)
    recorder.poll()
    replies_all = take_all(replies)
    reset_replies = {
        'count': len(replies_all),
        'refused': sorted({r.message[:200] for r in replies_all if not r.success}),
        'non_finite_positions': sum(1 for r in replies_all
                                    if not (finite(r.position.x) and finite(r.position.y))),
    }
    report = recorder.report()
    hostile_statuses = [s for s in statuses_seen if e <= s[0] < e + 100]
    report.update({
        'sent': sent,
        'unmatched_writers': sorted(unmatched),
        'barrage_s': barrage_s,
        'executor_statuses_for_hostile_input': {
            'count': len(hostile_statuses),
            'by_status': {str(k): sum(1 for s in hostile_statuses if s[2] == k) for k in (0, 1, 2)},
            'examples': [[s[0], s[1], s[2], s[3][:160]] for s in hostile_statuses[:40]],
        },
        'reset_replies': reset_replies,
        'probe': probe,
        'episode_results': {
            'during_barrage': len(episodes_before),
            'invalid_during_barrage': sum(1 for r in episodes_before if not r.valid),
            'after_barrage': len(episodes_after),
            'valid_after_barrage': sum(1 for r in episodes_after if r[1]),
            'failures': sorted({r.failure_reason[:160] for r in episodes_before if not r.valid}
                               | {r[2][:160] for r in episodes_after if not r[1]})[:10],
        },
        'elapsed_s': time.monotonic() - started,
    })
    ok = recorder.violating_trajectories == 0
    if args.require_probes:
        # Both probes name episodes far ahead of the run: executor and learner refuse them as
        # not of this run. Their liveness shows in the valid episodes after the barrage.
        ok = ok and probe['executor'] is None and probe['learner'] is None
    return ok, report


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    sub.add_parser('selfcheck')
    d = sub.add_parser('discover')
    d.add_argument('--expect', nargs='*', default=[])
    d.add_argument('--timeout', type=float, default=20.0)
    d.add_argument('--settle', type=float, default=3.0,
                   help='after all nodes are listed, wait this long for their endpoints')
    for name in ('arm', 'hostile'):
        p = sub.add_parser(name)
        p.add_argument('--timeout', type=float, default=30.0)
        p.add_argument('--urdf', default=str(URDF))
        p.add_argument('--limits', help='JSON {"joints": {name: [lower, upper, velocity]}, '
                       '"acceleration": a} overriding the URDF values')
        p.add_argument('--acceleration-limit', type=float, default=ACCELERATION_LIMIT)
        if name == 'arm':
            p.add_argument('--count', type=int, default=1)
            p.add_argument('--check-limits', action='store_true')
        else:
            p.add_argument('--pause', type=float, default=0.05)
            p.add_argument('--settle', type=float, default=5.0)
            p.add_argument('--match-timeout', type=float, default=10.0)
            p.add_argument('--require-probes', action='store_true')
            p.add_argument('--after', type=float, default=25.0,
                           help='wait up to this long after the barrage for a valid episode '
                                'result of the episode manager (its decision timeout is 10 s)')
    c = sub.add_parser('command')
    c.add_argument('--trajectory', required=True)
    c.add_argument('--simulator', default='simulator', help='the simulator node name')
    c.add_argument('--timeout', type=float, default=60.0)
    c.add_argument('--settle', type=float, default=1.0)
    c.add_argument('--allow-invalid', action='store_true')
    args = parser.parse_args(argv)
    handler = {'selfcheck': cmd_selfcheck, 'discover': cmd_discover, 'arm': cmd_arm,
               'command': cmd_command, 'hostile': cmd_hostile}[args.command]
    started = time.monotonic()
    try:
        ok, report = handler(args)
    except Failure as failure:
        ok, report = False, {'error': str(failure)}
    except Exception as error:  # a crash is a finding too, reported as JSON
        import traceback
        traceback.print_exc()
        ok, report = False, {'error': f'{type(error).__name__}: {error}'}
    report = {'command': args.command, 'ok': ok, **report,
              'wall_s': round(time.monotonic() - started, 3)}
    print(json.dumps(jsonable(report), allow_nan=False), flush=True)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
