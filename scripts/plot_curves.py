#!/usr/bin/env python3
"""Learning curves of several runs over seeds in one picture: per label, the mean over seeds of
the reward averaged over a sliding window of episodes, with a band of ± one (population) sd
over seeds; a constant reference line (e.g. the demonstration's reward) if given.

Each LABEL=DIR names a directory holding seed-*/episodes.csv (a `hockey train --compare`
algorithm directory, or a scripts/peers.py optimizer directory).

usage: plot_curves.py OUT.png --title TITLE [--window 50] [--reference LABEL=VALUE]
                      LABEL=DIR [LABEL=DIR ...]
"""
import argparse
import csv
import glob
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def runs(directory):
    out = []
    for path in sorted(glob.glob(os.path.join(directory, "seed-*", "episodes.csv"))):
        with open(path, newline="") as f:
            out.append([float(row["reward"]) for row in csv.DictReader(f)])
    if not out:
        raise SystemExit(f"{directory}: no seed-*/episodes.csv")
    length = min(len(r) for r in out)
    return np.array([r[:length] for r in out])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--title", required=True)
    parser.add_argument("--window", type=int, default=50)
    parser.add_argument("--reference", action="append", default=[])
    parser.add_argument("runs", nargs="+")
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(9, 6.5), dpi=110)
    for spec in args.runs:
        label, directory = spec.split("=", 1)
        rewards = runs(directory)
        kernel = np.ones(args.window) / args.window
        smooth = np.array([np.convolve(r, kernel, mode="valid") for r in rewards])
        x = np.arange(args.window, rewards.shape[1] + 1)
        mean, sd = smooth.mean(axis=0), smooth.std(axis=0)
        line, = ax.plot(x, mean, label=f"{label} ({rewards.shape[0]} seeds)")
        ax.fill_between(x, mean - sd, mean + sd, color=line.get_color(), alpha=0.15)
    for spec in args.reference:
        label, value = spec.split("=", 1)
        ax.axhline(float(value), color="black", linestyle="--", linewidth=1, label=label)
    ax.set_xlabel(f"episode (reward averaged over the last {args.window})")
    ax.set_ylabel("reward")
    ax.set_title(args.title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
