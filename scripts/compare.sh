#!/usr/bin/env bash
# The learning results of docs/learning.md and docs/exploration.md, reproduced: every learner, CMA-ES (pycma) and NGOpt (nevergrad)
# through `hockey evaluate` (scripts/peers.py) at the same budgets, in one table per setting:
#   random start: seeds 0-9, 1500 episodes  ->  runs/compare/random/table.md
#   fixed start:  seeds 0-4,  300 episodes  ->  runs/compare/fixed/table.md
#   the real-robot preset, fixed start, seeds 0-9 and 10-19, 300 episodes, with the paper's
#   settings and both peers beside it  ->  runs/compare/real-robot/targets.md
# usage: scripts/compare.sh [SEEDS_RANDOM [SEEDS_FIXED]]   (about 45 min on 2 idle cores)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds_random=${1:-10}
seeds_fixed=${2:-5}
cargo build --release -p hockey
hockey=$PWD/target/release/hockey
# pycma and nevergrad in a virtual environment of their own (needs the network the first time).
env_dir=target/peersenv
if [ ! -x "$env_dir/bin/python" ]; then
  python3 -m venv "$env_dir"
  "$env_dir/bin/pip" install --quiet cma==4.6.0 nevergrad==1.0.12 numpy
fi
"$env_dir/bin/python" -c "import matplotlib" 2>/dev/null ||
  "$env_dir/bin/pip" install --quiet matplotlib==3.11.2
run() { # setting episodes seeds
  local out=runs/compare/$1
  "$env_dir/bin/python" scripts/peers.py --optimizer cma-es --hockey "$hockey" --out "$out/cma-es" \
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
# The real-robot preset (params/real_robot.yaml's learner section) beside the paper's settings
# with short batches, the paper's preset, episodic, and both peers (episodes 251-300: --tail 50);
# and the preset's candidates: without its distance bonus, and with importance-weighted reuse
# instead of it (all with the preset's task-space exploration, `--exploration task-space`).
out=runs/compare/real-robot
preset='"options": 1, "feature_degree": 4, "covariance_shrinkage": 0.3, "step_size_adaptation": true'
mkdir -p runs/compare/variants
echo "{$preset, \"episodes_per_iteration\": 10, \"reuse_iterations\": 5}" \
  >runs/compare/variants/without-bonus.json
echo "{$preset, \"episodes_per_iteration\": 10, \"reuse_iterations\": 5, \"reuse_weighting\": \"importance\"}" \
  >runs/compare/variants/importance-10x5.json
echo "{$preset, \"episodes_per_iteration\": 5, \"reuse_iterations\": 10, \"reuse_weighting\": \"importance\"}" \
  >runs/compare/variants/importance-5x10.json
for first in 0 10; do
  "$hockey" train --in-process --compare --seed "$first" --seeds 10 --episodes 300 --target-start fixed \
    --algorithms time-indexed --preset real-robot --out "$out/preset-$first"
  for variant in without-bonus importance-10x5 importance-5x10; do
    "$hockey" train --in-process --compare --seed "$first" --seeds 10 --episodes 300 \
      --target-start fixed --algorithms time-indexed --exploration task-space \
      --learner-config "runs/compare/variants/$variant.json" --out "$out/$variant-$first"
  done
  "$hockey" train --in-process --compare --seed "$first" --seeds 10 --episodes 300 --target-start fixed \
    --algorithms time-indexed,episodic --out "$out/paper-$first"
  "$hockey" train --in-process --compare --seed "$first" --seeds 10 --episodes 300 --target-start fixed \
    --algorithms time-indexed --learner-config runs/compare/fixed-short-batches/learner.json \
    --out "$out/paper-short-batches-$first"
  for optimizer in cma-es ngopt; do
    "$env_dir/bin/python" scripts/peers.py --optimizer "$optimizer" --hockey "$hockey" \
      --out "$out/$optimizer-$first" --first-seed "$first" --seeds 10 --episodes 300 \
      --target-start fixed --tail 50
  done
done
# docs/fixed-start-learning-curve.png
"$env_dir/bin/python" scripts/plot_curves.py docs/fixed-start-learning-curve.png \
  --title "hockey, fixed start, 300 episodes, seeds 0-9: mean ± sd over seeds" \
  --reference "the demonstration, no learning=2.0" \
  "real-robot preset (task space, CSA, 10 per update, distance bonus 2/m)=$out/preset-0/time-indexed" \
  "the same without the distance bonus (the previous preset)=$out/without-bonus-0/time-indexed" \
  "time-indexed, paper preset (50 per update)=$out/paper-0/time-indexed" \
  "time-indexed, paper, 10 per update=$out/paper-short-batches-0/time-indexed" \
  "episodic, paper preset=$out/paper-0/episodic" \
  "CMA-ES (pycma)=$out/cma-es-0/cma-es" "NGOpt (nevergrad)=$out/ngopt-0/ngopt"
for dir in "$out"/*-0 "$out"/*-10; do
  echo "## $(basename "$dir")"
  python3 scripts/targets.py "$dir" --setting fixed
done | tee "$out/targets.md"
