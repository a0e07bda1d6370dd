#!/usr/bin/env bash
# Creates (once) the real ROS 2 user environment of tests/ros2_cli.rs: rclpy, rmw_fastrtps_cpp,
# the `ros2` command line and `ros2 launch` (../shared/ros2cli/install.sh, into target/ros2env),
# and hockey_msgs built from msgs/ with colcon against it (build-interface.sh, into
# target/ros2ws). Both are cached: the venv is remade when install.sh changes, the package when
# anything in msgs/ that colcon reads (package.xml, CMakeLists.txt, msg/, srv/) or the venv
# changes. Needs the network the first time (run it outside the test namespace). Prints two
# lines: the venv directory and the workspace's setup.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
ros2cli=${HOCKEY_ROS2CLI:-../shared/ros2cli}
[ -x "$ros2cli/install.sh" ] || { echo "no $ros2cli/install.sh (the ROS 2 command line, see README)" >&2; exit 1; }
venv=$PWD/target/ros2env
ws=$PWD/target/ros2ws

venv_stamp=$(sha256sum "$ros2cli/install.sh" | cut -d' ' -f1)
if [ ! -x "$venv/bin/ros2" ] || [ "$(cat "$venv/.stamp" 2>/dev/null)" != "$venv_stamp" ]; then
  rm -rf "$venv"
  start=$SECONDS
  "$ros2cli/install.sh" "$venv" >&2
  echo "$venv_stamp" >"$venv/.stamp"
  echo "ros2-env: venv made in $((SECONDS - start)) s" >&2
fi

msgs_stamp=$( (cat "$venv/.stamp"; cd msgs && find package.xml CMakeLists.txt msg srv -type f | sort | xargs sha256sum) | sha256sum | cut -d' ' -f1)
if [ ! -f "$ws/install/setup.sh" ] || [ "$(cat "$ws/.stamp" 2>/dev/null)" != "$msgs_stamp" ]; then
  rm -rf "$ws"
  start=$SECONDS
  # colcon only needs package.xml, CMakeLists.txt and the interface files, not the Rust crate.
  pkg=$(mktemp -d)
  trap 'rm -rf "$pkg"' EXIT
  cp -r msgs/package.xml msgs/CMakeLists.txt msgs/msg msgs/srv "$pkg/"
  nice -n 10 "$ros2cli/build-interface.sh" "$venv" "$pkg" "$ws" >&2
  echo "$msgs_stamp" >"$ws/.stamp"
  echo "ros2-env: hockey_msgs built in $((SECONDS - start)) s" >&2
fi
echo "$venv"
echo "$ws/install/setup.sh"
