#!/usr/bin/env bash
# The project's test command (the README's and CI's): build everything and the Python peers of
# the interoperability tests with the network reachable, then run every test offline inside a
# private network namespace that has only loopback, so DDS discovery multicast cannot leave the
# machine (the project's network rule).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --workspace --all-targets
HOCKEY_PYTHON="$(scripts/python-env.sh)"
export HOCKEY_PYTHON
# The real ROS 2 user environment of tests/ros2_cli.rs (rclpy, Fast DDS, ros2, ros2 launch) and
# hockey_msgs built with colcon, both cached under target/ (remade when their inputs change).
scripts/ros2-env.sh >/dev/null
# Tests that open a DDS participant (or need the Python peers) are #[ignore]d so that a plain
# `cargo test` never multicasts; here, inside the namespace, they run too.
exec unshare --net sh -c '
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  exec cargo test --workspace --offline -- --include-ignored
'
