"""The simulator's strike physics beside MuJoCo's: the same stick motion, the control puck's launch.

Reads what `cargo run --release --example launch_slices` wrote (rapier.csv, stick_poses.csv),
replays every replayable strike in MuJoCo and writes mujoco.csv (slice,t,launch_angle_rad,
travel_m), launch-slices.png and a table: per engine, the launch direction's slope along each
slice and how far it strays from a smooth (cubic) curve through it.

The MuJoCo scene copies the simulator's (params/simulator.yaml, urdf/lwr4plus_hockey.urdf): a
floor, the stick's blade (box 0.02 x 0.16 x 0.05 m) and shaft (cylinder r 0.015 m, 0.35 m) and a
puck (cylinder r 0.038 m, 0.025 m, 0.16 kg) free to slide and to turn about the vertical only, as
in rapier; friction puck-floor 0.25, puck-stick 0.2 (MuJoCo combines by maximum, so the geoms carry
these). The stick is a heavy body welded to a mocap body that follows the recorded poses every 1
ms: a mocap body itself has no velocity for the contact solver, the welded body does. MuJoCo's
soft contacts have no restitution coefficient (rapier's is 0.5), so the pucks' travel differs
between the engines; the launch direction is the quantity compared.

Usage: mujoco_launch.py DIR
"""

import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

SCENE = """
<mujoco>
 <option timestep="0.001" gravity="0 0 -9.81" cone="elliptic"/>
 <worldbody>
  <geom type="plane" size="5 5 0.1" friction="0.25 0.005 0.0001" contype="1" conaffinity="1"/>
  <body name="poses" mocap="true" pos="0 0 1"/>
  <body name="stick" pos="0 0 1" gravcomp="1">
   <freejoint/>
   <geom type="box" pos="0 0 0.375" size="0.01 0.08 0.025" mass="5"
         friction="0.2 0.005 0.0001" contype="2" conaffinity="0"/>
   <geom type="cylinder" pos="0 0 0.175" size="0.015 0.175" mass="1"
         friction="0.2 0.005 0.0001" contype="2" conaffinity="0"/>
  </body>
  <body name="puck" pos="0.6 0 0.0125">
   <joint type="slide" axis="1 0 0"/><joint type="slide" axis="0 1 0"/>
   <joint type="slide" axis="0 0 1"/><joint type="hinge" axis="0 0 1"/>
   <geom type="cylinder" size="0.038 0.0125" mass="0.16" friction="0.2 0.005 0.0001"
         contype="1" conaffinity="3"/>
  </body>
 </worldbody>
 <equality><weld body1="poses" body2="stick" solref="0.002 1"/></equality>
</mujoco>
"""
HOME = np.array([0.6, 0.0])
LAUNCHED_M = 0.08  # as examples/shared/mod.rs
REST_SPEED = 0.005  # m/s, params/simulator.yaml strike.rest_speed_m_per_s
SETTLE_S = 6.0  # after the stick's motion, at most


def replay(model, data, poses):
    """The puck's launch angle (nan if it never left home), its travel, the weld's worst lag."""
    mujoco.mj_resetData(model, data)
    data.mocap_pos[0], data.mocap_quat[0] = poses[0][:3], poses[0][3:]
    data.qpos[0:3], data.qpos[3:7] = poses[0][:3], poses[0][3:]
    mujoco.mj_forward(model, data)
    puck, stick = model.body("puck").id, model.body("stick").id
    angle, lag = float("nan"), 0.0
    for k in range(len(poses) + int(SETTLE_S / model.opt.timestep)):
        pose = poses[min(k, len(poses) - 1)]
        data.mocap_pos[0], data.mocap_quat[0] = pose[:3], pose[3:]
        mujoco.mj_step(model, data)
        lag = max(lag, float(np.linalg.norm(data.xpos[stick] - data.mocap_pos[0])))
        offset = data.xpos[puck][:2] - HOME
        if np.isnan(angle) and np.linalg.norm(offset) > LAUNCHED_M:
            angle = float(np.arctan2(offset[1], offset[0]))
        if k > len(poses) and np.linalg.norm(data.qvel[6:8]) < REST_SPEED:
            break
    return angle, float(np.linalg.norm(data.xpos[puck][:2] - HOME)), lag


def smoothness(t, angle):
    """Slope (rad per exploration sd), rms off a cubic, largest neighbour jump off the cubic."""
    ok = ~np.isnan(angle)
    t, angle = t[ok], angle[ok]
    slope = np.polyfit(t, angle, 1)[0]
    rough = angle - np.polyval(np.polyfit(t, angle, 3), t)
    return slope, np.sqrt(np.mean(rough**2)), np.max(np.abs(np.diff(rough)))


def main(directory):
    directory = Path(directory)
    with open(directory / "rapier.csv") as f:
        rapier = [r for r in csv.DictReader(f) if r["replayable"] == "true"]
    poses = defaultdict(list)
    with open(directory / "stick_poses.csv") as f:
        for r in csv.DictReader(f):
            poses[(r["slice"], r["t"])].append(
                [float(r[k]) for k in ("x", "y", "z", "qw", "qx", "qy", "qz")]
            )
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    rows, worst_lag = [], 0.0
    for r in rapier:
        angle, travel, lag = replay(model, data, np.array(poses[(r["slice"], r["t"])]))
        worst_lag = max(worst_lag, lag)
        rapier_angle = float(r["launch_angle_rad"]) if r["launch_angle_rad"] else float("nan")
        rows.append((r["slice"], float(r["t"]), rapier_angle, float(r["travel_m"]), angle, travel))
    with open(directory / "mujoco.csv", "w") as f:
        f.write("slice,t,launch_angle_rad,travel_m\n")
        for s, t, _, _, angle, travel in rows:
            f.write(f"{s},{t:.2f},{'' if np.isnan(angle) else f'{angle:.5f}'},{travel:.4f}\n")

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    print(f"MuJoCo {mujoco.__version__}; the welded stick lagged its poses by at most "
          f"{1000 * worst_lag:.1f} mm")
    print("| slice | engine | launched | slope (rad/sd) | rms off a cubic (rad) | "
          "largest jump (rad) |")
    print("|---|---|---|---|---|---|")
    for i, s in enumerate(sorted({row[0] for row in rows}, key=int)):
        part = np.array([row[1:] for row in rows if row[0] == s])
        t = part[:, 0]
        both = ~np.isnan(part[:, 1]) & ~np.isnan(part[:, 3])
        for engine, angle, travel, style in (
            ("rapier", part[:, 1], part[:, 2], ".-"),
            ("mujoco", part[:, 3], part[:, 4], "x--"),
        ):
            slope, rms, jump = smoothness(t[both], angle[both])
            print(f"| {s} | {engine} | {int(np.sum(~np.isnan(angle)))}/{len(t)} | {slope:.4f} | "
                  f"{rms:.4f} | {jump:.4f} |")
            top.plot(t, angle, style, color=f"C{i}", ms=3, lw=0.8, label=f"slice {s}, {engine}")
            bottom.plot(t, travel, style, color=f"C{i}", ms=3, lw=0.8)
    top.set_ylabel("launch direction (rad)")
    bottom.set_ylabel("control puck's travel (m)")
    bottom.set_xlabel("t: omega = base + t * direction (exploration standard deviations)")
    top.legend(fontsize=7, ncol=2)
    top.set_title("the same stick motion in rapier (the simulator) and MuJoCo")
    fig.tight_layout()
    fig.savefig(directory / "launch-slices.png", dpi=80)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: mujoco_launch.py DIR (the output directory of the launch_slices example)")
    main(sys.argv[1])
