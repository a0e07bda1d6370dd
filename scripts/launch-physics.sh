#!/usr/bin/env bash
# The simulator's strike physics beside MuJoCo's: the control puck's launch along straight lines
# through omega, the same stick motion in both engines (examples/launch_slices.rs,
# scripts/mujoco_launch.py). Makes (once) a Python environment with MuJoCo under
# target/mujoco-env (needs the network the first time; no DDS, so no namespace is needed).
# Usage: scripts/launch-physics.sh [SLICES] [OUT]   (default 10 slices into runs/launch-slices)
set -euo pipefail
cd "$(dirname "$0")/.."
slices="${1:-10}"
out="${2:-runs/launch-slices}"
env_dir=target/mujoco-env
stamp="$env_dir/.requirements"
requirements="mujoco==4.2.0 numpy==2.4.6 matplotlib==3.11.2"
if [ ! -x "$env_dir/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$requirements" ]; then
  python3 -m venv "$env_dir"
  # shellcheck disable=SC2086
  "$env_dir/bin/pip" install --quiet $requirements
  echo "$requirements" >"$stamp"
fi
cargo run --release --example launch_slices -- "$slices" "$out"
"$env_dir/bin/python" scripts/mujoco_launch.py "$out"
echo "picture: $out/launch-slices.png"
