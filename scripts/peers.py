#!/usr/bin/env python3
"""Black-box optimizers on robot hockey through `hockey evaluate`: the peers a user would pick
instead of HiREPS, measured as `hockey train --in-process --compare` measures its learners.

  cma-es: pycma 4.6's CMAEvolutionStrategy, started at the demonstration's 42 parameters (three
    strikes of 7 goal positions and 7 goal velocities), per-coordinate initial step sizes equal
    to the learners' per-joint exploration times --step (CMA_stds; sigma0 = --step), pycma's
    default population (4 + 3 ln 42 = 15), no restarts; its mean is the mean policy.
  ngopt: nevergrad 1.0's NGOpt with its default settings, on the 42 parameters scaled by the
    learners' per-joint exploration (x = demonstration + exploration * u, u starting at 0) and
    told the budget; its recommendation is the mean policy.

Every evaluated candidate is one episode (its target puck start drawn per episode, or fixed with
--target-start fixed), in the order evaluated: the exploring reward at a budget is the mean of
the --tail episodes up to it, as for the learners. The mean policy is evaluated at each budget
on the same 100 held-out starts as the learners' (`hockey evaluate --print-heldout-starts`).

Writes OUT/budgets.csv (label,seed,budget,exploring_reward,mean_policy_reward), which
`hockey train --in-process --compare --peer OUT/budgets.csv` puts in its tables, and
OUT/LABEL/seed-S/episodes.csv (episode,reward) for scripts/targets.py.

usage: peers.py --optimizer cma-es|ngopt --hockey target/release/hockey --out runs/cmaes
                [--seeds 10] [--first-seed 0] [--episodes 1500] [--target-start random|fixed]
                [--tail 100] [--step 1.0]
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

BUDGETS = [300, 500, 1000, 1500]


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


class CmaEs:
    def __init__(self, x0, stds, seed, args):
        import cma
        self.es = cma.CMAEvolutionStrategy(
            x0, args.step, {"CMA_stds": stds, "seed": seed + 1, "verbose": -9})

    def ask(self):
        return [(x, x) for x in self.es.ask()]

    def tell(self, asked, fitness):
        self.es.tell([x for x, _ in asked], fitness)

    def mean(self):
        return self.es.mean


class NgOpt:
    def __init__(self, x0, stds, seed, args):
        import nevergrad as ng
        self.x0, self.stds = x0, stds
        parametrization = ng.p.Array(init=np.zeros(len(x0)))
        parametrization.random_state = np.random.RandomState(seed + 1)
        self.opt = ng.optimizers.NGOpt(parametrization=parametrization, budget=args.episodes)

    def ask(self):
        candidate = self.opt.ask()
        return [(candidate, self.x0 + self.stds * candidate.value)]

    def tell(self, asked, fitness):
        for (candidate, _), f in zip(asked, fitness):
            self.opt.tell(candidate, f)

    def mean(self):
        return self.x0 + self.stds * self.opt.provide_recommendation().value


OPTIMIZERS = {"cma-es": CmaEs, "ngopt": NgOpt}


def run(args, seed, x0, stds, heldout):
    evaluator = Evaluator(args.hockey, args.target_start)
    optimizer = OPTIMIZERS[args.optimizer](x0, stds, seed, args)
    rewards, rows, episode = [], [], 0
    wanted = budgets(args.episodes)

    def mean_policy_reward():
        values = [evaluator.reward(optimizer.mean(), 0, start) for start in heldout]
        values = [v for v in values if v is not None]
        return sum(values) / len(values) if values else float("nan")

    while len(rewards) < args.episodes:
        asked = optimizer.ask()
        fitness = []
        for _, x in asked:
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
                tail = rewards[max(0, b - args.tail):b]
                rows.append((b, sum(tail) / len(tail), mean_policy_reward()))
            if len(rewards) >= args.episodes:
                break
        if len(fitness) == len(asked):
            optimizer.tell(asked, fitness)
    evaluator.close()
    return rows, rewards


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--optimizer", choices=sorted(OPTIMIZERS), default="cma-es")
    parser.add_argument("--hockey", required=True, help="the hockey binary")
    parser.add_argument("--out", required=True)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=1500)
    parser.add_argument("--target-start", choices=["random", "fixed"], default="random")
    parser.add_argument("--tail", type=int, default=100)
    parser.add_argument("--step", type=float, default=1.0,
                        help="CMA-ES's sigma0, in units of the per-joint exploration")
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
        rows, rewards = run(args, seed, x0, stds, heldout)
        for b, exploring, mean_policy in rows:
            lines.append(f"{args.optimizer},{seed},{b},{exploring},{mean_policy}")
        run_dir = os.path.join(args.out, args.optimizer, f"seed-{seed}")
        os.makedirs(run_dir, exist_ok=True)
        with open(os.path.join(run_dir, "episodes.csv"), "w") as f:
            f.write("episode,reward\n")
            f.writelines(f"{i},{r}\n" for i, r in enumerate(rewards))
        print(f"{args.optimizer} seed {seed}: {lines[-1]}", file=sys.stderr)
    with open(os.path.join(args.out, "budgets.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {os.path.join(args.out, 'budgets.csv')}")


if __name__ == "__main__":
    main()
