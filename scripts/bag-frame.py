#!/usr/bin/env python3
"""Renders one moment of a bag of `hockey train --record DIR` in 3D, from what the bag holds for a
viewer: the arm from /tf_static and /tf (the state publisher's frames), the zones, pucks, path
and score from /game_markers/markers. The moment: a strike (default: the first) of an episode
(default: the last), where the stick's blade comes lowest (the hit). Needs rosbags and matplotlib:

  python3 -m venv target/pyenv-render
  target/pyenv-render/bin/pip install rosbags==0.11.9 matplotlib
  target/pyenv-render/bin/python scripts/bag-frame.py BAG OUT.png [EPISODE [STRIKE [AFTER_S]]]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402

ARM = ['world', 'pedestal', 'lwr_base_link'] + [f'lwr_link_{i}' for i in range(1, 8)]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])


def rotate(q, v):
    return quat_mul(quat_mul(q, np.array([*v, 0.0])), q * np.array([-1, -1, -1, 1]))[:3]


def edge(t):
    v, r = t.transform.translation, t.transform.rotation
    return t.header.frame_id, np.array([v.x, v.y, v.z]), np.array([r.x, r.y, r.z, r.w])


def pose(edges, frame):
    """(translation, rotation) of `frame` in world."""
    t, q = np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])
    while frame != 'world':
        parent, et, eq = edges[frame]
        t, q = et + rotate(eq, t), quat_mul(eq, q)
        frame = parent
    return t, q


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def circle(cx, cy, r, z, n=96):
    a = np.linspace(0, 2 * np.pi, n)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a), np.full(n, z)])


def main() -> int:
    bag, out = Path(sys.argv[1]), Path(sys.argv[2])
    wanted = int(sys.argv[3]) if len(sys.argv) > 3 else None
    strike = int(sys.argv[4]) - 1 if len(sys.argv) > 4 else 0
    after_ns = int(float(sys.argv[5]) * 1e9) if len(sys.argv) > 5 else 0
    statics, dynamic, decisions, arrays, control = {}, {}, [], [], []
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            topic = connection.topic
            if topic not in ('/tf_static', '/tf', '/episode_manager/decision_request',
                             '/game_markers/markers', '/simulator/control_puck'):
                continue
            message = reader.deserialize(raw, connection.msgtype)
            if topic == '/tf_static':
                statics.update({t.child_frame_id: edge(t) for t in message.transforms})
            elif topic == '/tf':
                for t in message.transforms:
                    dynamic.setdefault(ns(t.header.stamp), {})[t.child_frame_id] = edge(t)
            elif topic == '/simulator/control_puck':
                control.append((ns(message.header.stamp), np.array([message.point.x,
                                                                   message.point.y,
                                                                   message.point.z])))
            elif topic == '/episode_manager/decision_request':
                decisions.append((message.episode, message.step, ns(message.header.stamp)))
            elif message.markers:
                arrays.append((ns(message.markers[0].header.stamp), message.markers))
    last = max(e for e, _, _ in decisions) if wanted is None else wanted
    starts = sorted({s: t for e, s, t in decisions if e == last}.items())
    begin = starts[strike][1]
    later = [t for e, _, t in decisions if e > last]
    end = starts[strike + 1][1] if len(starts) > strike + 1 else min(later, default=max(dynamic))
    # Where the control puck waits for the strike: its first position in the strike.
    puck = min((c for c in control if c[0] > begin), key=lambda c: c[0])[1]
    candidates = []
    for stamp, frames in dynamic.items():
        if begin <= stamp <= end and 'lwr_link_7' in frames:
            edges = dict(statics)
            edges.update(frames)
            t, q = pose(edges, 'hockey_stick')
            blade = t + rotate(q, [0.0, 0.0, 0.375])
            candidates.append((np.linalg.norm(blade - puck), stamp, edges))
    _, hit, _ = min(candidates, key=lambda c: c[0])
    _, stamp, edges = min(candidates, key=lambda c: abs(c[1] - hit - after_ns))
    markers = max((a for a in arrays if a[0] <= stamp), key=lambda a: a[0])[1]

    fig = plt.figure(figsize=(14, 6.4), dpi=100)
    ax = fig.add_subplot(1, 2, 1, projection='3d', computed_zorder=False)
    top = fig.add_subplot(1, 2, 2)
    # Zones as rings (the markers' discs, stacked in RViz), cut to the floor in front of the
    # robot: the sector where the outer border stays within |y| <= 1.6 m.
    discs = sorted((m for m in markers if m.ns == 'zones'), key=lambda m: m.scale.x)
    for i, m in enumerate(discs):
        cx, cy = m.pose.position.x, m.pose.position.y
        outer = m.scale.x / 2
        inner = discs[i - 1].scale.x / 2 if i else 0.0
        limit = np.arcsin(min(1.0, 1.6 / outer))
        a = np.linspace(-limit, limit, 80)
        ring = np.concatenate([np.column_stack([outer * np.cos(a), outer * np.sin(a)]),
                               np.column_stack([inner * np.cos(a[::-1]), inner * np.sin(a[::-1])])])
        ring += [cx, cy]
        colour = (m.color.r, m.color.g, m.color.b)
        ax.add_collection3d(Poly3DCollection([np.column_stack([ring, np.zeros(len(ring))])],
                                             facecolor=colour, alpha=0.6, edgecolor='0.3',
                                             linewidth=0.4))
        top.fill(ring[:, 0], ring[:, 1], color=colour, alpha=0.8, ec='0.3', lw=0.5)
        if i:
            label = f'zone {i}'
            top.text(cx + (inner + outer) / 2, cy - 1.45, label, ha='center', fontsize=9)
    for m in markers:
        colour = (m.color.r, m.color.g, m.color.b)
        if m.ns in ('pucks_truth', 'pucks_tracked'):
            p, r, h = m.pose.position, m.scale.x / 2, m.scale.z
            disc = circle(p.x, p.y, r, p.z + h / 2, 32)
            ax.add_collection3d(Poly3DCollection([disc], facecolor=colour, edgecolor='k',
                                                 linewidth=0.6))
            ax.scatter([p.x], [p.y], [p.z + h], color=colour, s=25, edgecolors='k')
            top.add_patch(plt.Circle((p.x, p.y), r, color=colour, ec='k', lw=0.6, zorder=4))
            if m.ns == 'pucks_truth':
                name = 'target' if m.id == 0 else 'control'
                top.annotate(name, (p.x, p.y), xytext=(6, 6), textcoords='offset points',
                             fontsize=9)
        elif m.ns == 'target_path' and len(m.points) > 1:
            pts = np.array([[q.x, q.y, q.z] for q in m.points])
            ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=colour, linewidth=1.6)
            top.plot(pts[:, 0], pts[:, 1], color=colour, lw=1.6, zorder=3, label='target path')
        elif m.ns == 'status':
            fig.suptitle(m.text, fontsize=12)
    # The arm: link origins from world, then the stick's shaft and blade.
    chain = np.array([pose(edges, link)[0] for link in ARM])
    ax.plot([0, 0], [0, 0], [0.0, 0.6], color='0.45', linewidth=9)
    ax.plot(chain[2:, 0], chain[2:, 1], chain[2:, 2], color=(1.0, 0.45, 0.0), linewidth=6,
            marker='o', markersize=4)
    t, q = pose(edges, 'hockey_stick')
    shaft = np.array([t, t + rotate(q, [0, 0, 0.35])])
    ax.plot(shaft[:, 0], shaft[:, 1], shaft[:, 2], color='0.1', linewidth=3)
    blade = np.array([t + rotate(q, c) for c in ([0, -0.08, 0.35], [0, 0.08, 0.35],
                                                  [0, 0.08, 0.40], [0, -0.08, 0.40])])
    ax.add_collection3d(Poly3DCollection([blade], facecolor='0.1', edgecolor='0.1'))
    top.plot(chain[2:, 0], chain[2:, 1], color=(1.0, 0.45, 0.0), lw=5, zorder=5)
    top.plot(shaft[:, 0], shaft[:, 1], color='0.1', lw=3, zorder=6)
    top.fill(blade[:, 0], blade[:, 1], color='0.1', zorder=6)
    top.add_patch(plt.Circle((0, 0), 0.12, color='0.45', zorder=4))
    # The camera's optical frame, its z axis (the view direction) drawn.
    c, cq = pose(edges, 'kinect_camera_optical')
    view = np.array([c, c + rotate(cq, [0, 0, 0.4])])
    ax.scatter(*c, color='purple', s=30)
    ax.plot(view[:, 0], view[:, 1], view[:, 2], color='purple', linewidth=1.5)
    ax.text(c[0], c[1], c[2] + 0.08, 'kinect_camera_optical', fontsize=8, color='purple')
    top.plot([c[0]], [c[1]], marker='x', color='purple', ms=8, zorder=7)
    ax.set_xlim(-0.4, 2.8)
    ax.set_ylim(-1.6, 1.6)
    ax.set_zlim(0.0, 2.4)
    ax.set_box_aspect((3.2, 3.2, 2.4))
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.set_zlabel('z (m)')
    ax.view_init(elev=24, azim=-62)
    top.set_xlim(-0.4, 2.8)
    top.set_ylim(-1.6, 1.6)
    top.set_aspect('equal')
    top.set_xlabel('x (m)')
    top.set_ylabel('y (m)')
    top.set_title('from above (pucks: tracked and true; the line: the target this episode)',
                  fontsize=10)
    fig.text(0.01, 0.01, f'{bag.name}: /tf + /tf_static + /game_markers/markers at '
             f't = {stamp / 1e9:.3f} s (sim time)', fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    print(f'wrote {out} (t = {stamp / 1e9:.3f} s)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
