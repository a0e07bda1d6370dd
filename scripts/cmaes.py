#!/usr/bin/env python3
"""CMA-ES (pycma) on robot hockey through `hockey evaluate`: the peer a user would pick instead of
HiREPS, measured as `hockey train --in-process --compare` measures its learners.

Settings: the 42 parameters of the three strikes (per strike 7 goal positions, 7 goal
velocities), started at the demonstration's, per-coordinate initial step sizes equal to the
learners' initial exploration (0.05 rad, 0.25 rad/s; sigma0 = 1 with CMA_stds), pycma's default
population size (4 + 3 ln 42 = 15) and no restarts. Every evaluated candidate is one episode (its
target puck start drawn per episode, or fixed with --target-start fixed), in the order evaluated:
the exploring reward at a budget is the mean of the 100 episodes up to it, as for the learners.
The mean policy (CMA-ES's mean) is evaluated at each budget on the same 100 held-out starts as
the learners' (`hockey evaluate --print-heldout-starts`).

Writes OUT/budgets.csv (label,seed,budget,exploring_reward,mean_policy_reward), which
`hockey train --in-process --compare --peer OUT/budgets.csv` puts in its tables.

usage: cmaes.py --hockey target/release/hockey --out runs/cmaes [--seeds 10] [--first-seed 0]
                [--episodes 1500] [--target-start random|fixed]
"""
import argparse
import json
import os
import subprocess
import sys

import cma
import numpy as np

BUDGETS = [300, 500, 1000, 1500]
TAIL = 100


class Evaluator:
    """One `hockey evaluate` process, asked line by line."""

    def __init__(self, hockey, target_start):
        self.proc = subprocess.Popen(
            [hockey, "evaluate", "--target-start", target_start],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)

    def reward(self, omega, seed, start=None):
        request = {"seed": int(seed), "omega": [float(v) for v in omega]}
        if start is not None:
            request["start"] = start
        self.proc.stdin.write(json.dumps(request) + "\n")
        answer = json.loads(self.proc.stdout.readline())
        if "error" in answer:
            return None  # a refused strike: the episode is lost, as a learner's invalid one
        return answer["reward"]

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def budgets(episodes):
    return [b for b in BUDGETS if b < episodes] + [episodes]


def run(args, seed, x0, stds, heldout):
    evaluator = Evaluator(args.hockey, args.target_start)
    es = cma.CMAEvolutionStrategy(x0, 1.0, {"CMA_stds": stds, "seed": seed + 1, "verbose": -9})
    rewards, rows, episode = [], [], 0
    wanted = budgets(args.episodes)

    def mean_policy_reward():
        values = [evaluator.reward(es.mean, 0, start) for start in heldout]
        values = [v for v in values if v is not None]
        return sum(values) / len(values) if values else float("nan")

    while len(rewards) < args.episodes:
        candidates = es.ask()
        fitness = []
        for x in candidates:
            # Episode seeds distinct per run seed and episode, like the learners' episode streams.
            r = evaluator.reward(x, seed * 1_000_003 + episode)
            episode += 1
            if r is None:
                fitness.append(1e3)  # refused: worst possible
                continue
            rewards.append(r)
            fitness.append(-r)
            if len(rewards) in wanted:
                b = len(rewards)
                tail = rewards[b - TAIL:b]
                rows.append((b, sum(tail) / len(tail), mean_policy_reward()))
            if len(rewards) >= args.episodes:
                break
        if len(fitness) == len(candidates):
            es.tell(candidates, fitness)
    evaluator.close()
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hockey", required=True, help="the hockey binary")
    parser.add_argument("--out", required=True)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=1500)
    parser.add_argument("--target-start", choices=["random", "fixed"], default="random")
    parser.add_argument("--position-std", type=float, default=0.05)
    parser.add_argument("--velocity-std", type=float, default=0.25)
    args = parser.parse_args()
    demo = json.loads(subprocess.check_output([args.hockey, "evaluate", "--print-demonstration"]))
    heldout = json.loads(subprocess.check_output(
        [args.hockey, "evaluate", "--print-heldout-starts", "--target-start", args.target_start]))
    x0 = np.array(demo * 3)
    stds = np.array(([args.position_std] * 7 + [args.velocity_std] * 7) * 3)
    os.makedirs(args.out, exist_ok=True)
    lines = ["label,seed,budget,exploring_reward,mean_policy_reward"]
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        for b, exploring, mean_policy in run(args, seed, x0, stds, heldout):
            lines.append(f"cma-es,{seed},{b},{exploring},{mean_policy}")
        print(f"cma-es seed {seed}: {lines[-1]}", file=sys.stderr)
    with open(os.path.join(args.out, "budgets.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {os.path.join(args.out, 'budgets.csv')}")


if __name__ == "__main__":
    main()
