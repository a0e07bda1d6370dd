#!/bin/sh
# Runs ros_common's DDS tests (the #[ignore]d ones) inside a private network namespace that has
# only loopback, with multicast routed to it, so that DDS discovery never leaves this machine.
# Needs root (for `unshare -n`). Builds first, outside the namespace, where cargo can still fetch
# crates; inside it runs offline. Extra arguments go to the test harness (e.g. a test name).
set -eu
cd "$(dirname "$0")/../../../.."
cargo test -p ros_common --no-run
exec unshare -n sh -c '
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  exec cargo test -p ros_common --offline -- --ignored "$@"
' sh "$@"
