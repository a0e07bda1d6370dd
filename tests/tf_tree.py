"""The tf tree as tf2 composes it, in numpy (independent of the project's Rust kinematics): edges
child -> (parent, translation, rotation as quaternion x, y, z, w), and a frame's pose in the
root composed along its parents. Shared by read_visualization_bag.py and visualization_peer.py."""

import numpy as np


def quat_mul(a, b):
    """Hamilton product of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def rotate(q, v):
    """v rotated by the unit quaternion q."""
    p = quat_mul(quat_mul(q, np.array([v[0], v[1], v[2], 0.0])), q * np.array([-1, -1, -1, 1]))
    return p[:3]


def edge(transform):
    """A geometry_msgs/TransformStamped as (parent, translation, rotation)."""
    t = transform.transform.translation
    r = transform.transform.rotation
    return (transform.header.frame_id, np.array([t.x, t.y, t.z]), np.array([r.x, r.y, r.z, r.w]))


def lookup(edges, root, frame):
    """(translation, rotation) of `frame` in `root`: the chain of parent edges composed."""
    t, q = np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])
    while frame != root:
        parent, et, eq = edges[frame]
        # parent_T_frame * frame_T_x: t' = et + R(eq) t, q' = eq q
        t, q = et + rotate(eq, t), quat_mul(eq, q)
        frame = parent
    return t, q


def stamp_ns(stamp):
    """A builtin_interfaces/Time in nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def marker_json(marker):
    """A visualization_msgs/Marker as JSON."""
    p = marker.pose.position
    return {
        'ns': marker.ns, 'id': int(marker.id), 'type': int(marker.type),
        'stamp': stamp_ns(marker.header.stamp),
        'action': int(marker.action), 'frame': marker.header.frame_id,
        'position': [p.x, p.y, p.z], 'scale': [marker.scale.x, marker.scale.y, marker.scale.z],
        'points': [[q.x, q.y, q.z] for q in marker.points], 'text': marker.text,
    }


def stick_pose(dynamic, statics, stamp):
    """The stick's pose in world at `stamp`, or None while its chain is incomplete (the /tf
    message of that stamp or a static transform has not come yet)."""
    if 'lwr_link_7' not in dynamic.get(stamp, {}):
        return None
    edges = dict(statics)
    edges.update(dynamic[stamp])
    try:
        return lookup(edges, 'world', 'hockey_stick')
    except KeyError:
        return None


def stick_samples(joint_states, dynamic, statics, limit=300):
    """For the joint states (stamp, names, positions) with the stick's pose in world known
    (`dynamic`: stamp -> child -> edge), that pose, at most `limit` of them."""
    posed = [(js, stick_pose(dynamic, statics, js[0])) for js in joint_states]
    posed = [(js, pose) for js, pose in posed if pose is not None]
    matched = [js for js, _ in posed]
    step = max(1, len(posed) // limit)
    samples = []
    for (stamp, names, positions), (t, q) in posed[::step]:
        samples.append({'stamp': stamp, 'names': names, 'positions': positions,
                        't': t.tolist(), 'q': q.tolist()})
    return matched, samples
