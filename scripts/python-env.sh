#!/usr/bin/env bash
# Creates (once) the Python environment of the interoperability tests: independent ROS 2 peers
# installed from PyPI, pinned: the Cyclone DDS binding (the DDS behind rmw_cyclonedds_cpp) and
# rosbags (reads rosbag2/MCAP, serialises CDR). Prints the interpreter's path. Needs the network
# (run it outside the test namespace); later runs reuse target/pyenv.
set -euo pipefail
cd "$(dirname "$0")/.."
env_dir=target/pyenv
stamp="$env_dir/.requirements"
requirements="cyclonedds==11.0.1 rosbags==0.11.9 mcap==1.6.0 mcap-ros2-support==0.5.5"
if [ ! -x "$env_dir/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$requirements" ]; then
  python3 -m venv "$env_dir" >&2
  # shellcheck disable=SC2086
  "$env_dir/bin/pip" install --quiet $requirements >&2
  echo "$requirements" >"$stamp"
fi
echo "$PWD/$env_dir/bin/python"
