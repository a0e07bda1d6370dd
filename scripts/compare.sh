#!/usr/bin/env bash
# The README's learning results, reproduced: every learner and CMA-ES (pycma through
# `hockey evaluate`, scripts/cmaes.py) at the same budgets, in one table per setting:
#   random start: seeds 0-9, 1500 episodes  ->  runs/compare/random/table.md
#   fixed start:  seeds 0-4,  300 episodes  ->  runs/compare/fixed/table.md
# usage: scripts/compare.sh [SEEDS_RANDOM [SEEDS_FIXED]]   (about 40 min on 2 idle cores)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds_random=${1:-10}
seeds_fixed=${2:-5}
cargo build --release -p hockey
hockey=$PWD/target/release/hockey
# pycma in a virtual environment of its own (needs the network the first time).
env_dir=target/cmaenv
if [ ! -x "$env_dir/bin/python" ]; then
  python3 -m venv "$env_dir"
  "$env_dir/bin/pip" install --quiet cma==4.6.0 numpy
fi
run() { # setting episodes seeds
  local out=runs/compare/$1
  "$env_dir/bin/python" scripts/cmaes.py --hockey "$hockey" --out "$out/cma-es" \
    --seeds "$3" --episodes "$2" --target-start "$1"
  "$hockey" train --in-process --compare --seeds "$3" --episodes "$2" --target-start "$1" \
    --peer "$out/cma-es/budgets.csv" --out "$out"
}
run random 1500 "$seeds_random"
run fixed 300 "$seeds_fixed"
# The fixed-start budget is 6 updates at 50 episodes each; with 10 episodes per update (the
# last 5 updates' episodes reused, so 50 in each update) it is 30.
mkdir -p runs/compare/fixed-short-batches
cat >runs/compare/fixed-short-batches/learner.json <<'JSON'
{"options": 1, "episodes_per_iteration": 10, "reuse_iterations": 5, "feature_degree": 4,
 "covariance_shrinkage": 0.3}
JSON
"$hockey" train --in-process --compare --seeds "$seeds_fixed" --episodes 300 --target-start fixed \
  --algorithms time-indexed,model-based \
  --learner-config runs/compare/fixed-short-batches/learner.json --out runs/compare/fixed-short-batches
