#!/usr/bin/env python3
"""The learning targets of a `hockey train --in-process --compare` directory, per algorithm:
mean ± population sd over seeds (worst seed) of the figures a real-robot user and the tables of
docs/exploration.md ask for, read from each run's episodes.csv and the comparison's budgets.csv.

  fixed start (--setting fixed, 300 episodes): episodes 251-300, the mean policy at the last
    budget, and the lowest mean of any 50 consecutive episodes after episode 100;
  random start (--setting random, 1500 episodes): the last 100, episodes 401-500, the mean policy
    at the last budget, and the lowest mean of any 100 consecutive episodes.

usage: targets.py DIR [--setting fixed|random]   (prints a Markdown table)
"""
import argparse
import csv
import math
import os
import sys


def rewards(path):
    with open(path, newline="") as f:
        return [float(row["reward"]) for row in csv.DictReader(f)]


def mean(values):
    return sum(values) / len(values)


def lowest_window(values, width, after):
    tail = values[after:]
    if len(tail) < width:
        return float("nan")
    return min(mean(tail[i:i + width]) for i in range(len(tail) - width + 1))


def cell(values):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return "–"
    m = mean(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / len(values))
    return f"{m:.2f} ± {sd:.2f} ({min(values):.2f})"


def mean_policy(budgets_csv):
    """label -> seed -> mean-policy reward at the largest budget."""
    out = {}
    if not os.path.exists(budgets_csv):
        return out
    with open(budgets_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        per_seed = out.setdefault(row.get("label", row.get("algorithm")), {})
        seed, budget = int(row["seed"]), int(row["budget"])
        value = row["mean_policy_reward"]
        if value and (seed not in per_seed or per_seed[seed][0] < budget):
            per_seed[seed] = (budget, float(value))
    return {label: {s: v for s, (_, v) in seeds.items()} for label, seeds in out.items()}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("dir")
    parser.add_argument("--setting", choices=["fixed", "random"], default="fixed")
    args = parser.parse_args()
    policies = mean_policy(os.path.join(args.dir, "budgets.csv"))
    if args.setting == "fixed":
        header = ["episodes 251-300", "mean policy", "lowest 50-window after 100"]
    else:
        header = ["episodes 401-500", "last 100", "mean policy", "lowest 100-window"]
    print("| algorithm | seeds | " + " | ".join(header) + " |")
    print("|---|---|" + "---|" * len(header))
    for label in sorted(os.listdir(args.dir)):
        seed_dirs = sorted(
            d for d in os.listdir(os.path.join(args.dir, label))
            if d.startswith("seed-")) if os.path.isdir(os.path.join(args.dir, label)) else []
        if not seed_dirs:
            continue
        runs = {int(d[5:]): rewards(os.path.join(args.dir, label, d, "episodes.csv"))
                for d in seed_dirs}
        policy = [policies.get(label, {}).get(s, float("nan")) for s in runs]
        if args.setting == "fixed":
            cells = [cell([mean(r[250:300]) for r in runs.values()]), cell(policy),
                     cell([lowest_window(r, 50, 100) for r in runs.values()])]
        else:
            cells = [cell([mean(r[400:500]) for r in runs.values()]),
                     cell([mean(r[-100:]) for r in runs.values()]), cell(policy),
                     cell([lowest_window(r, 100, 0) for r in runs.values()])]
        seeds = f"{min(runs)}-{max(runs)}"
        print(f"| {label} | {seeds} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    sys.exit(main())
