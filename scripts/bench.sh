#!/usr/bin/env bash
# The benchmarks of the node set over DDS (issue 5), in release, inside a loopback-only network
# namespace (the project's network rule):
#   1. a `hockey train` of EPISODES (default 1500) episodes over DDS against the same run in
#      process on this machine: wall times and their ratio, with the simulator's default streams
#      and with params/sparse_streams.yaml;
#   2. latency from publishing PrimitiveParameters to receiving the JointTrajectory on the arm
#      topic (median, p99) over 2000 messages;
#   3. one bare DDS hop between two processes (ping-pong of a small message), the floor under
#      every message of the node set.
# The library benchmarks (HiREPS update, DMP, strike, tracker, camera) are `cargo bench -p ...`.
# Run on an idle machine: figures under load are noise.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes="${EPISODES:-1500}"
cargo build --release --bin hockey
cargo build --release -p ros_common --example hop_latency
cargo test --release -p dmp_executor --test dds_node --no-run
out="$(mktemp -d)"
exec unshare --net sh -c '
  set -e
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  episodes="$1"; out="$2"
  seconds() { python3 -c "import sys,time; t=time.monotonic(); import subprocess; subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL); print(f\"{time.monotonic()-t:.2f}\")" "$@"; }
  local_s=$(seconds target/release/hockey train --in-process --episodes "$episodes" --out "$out/in-process")
  dds_s=$(seconds target/release/hockey train --episodes "$episodes" --out "$out/dds")
  sparse_s=$(seconds target/release/hockey train --episodes "$episodes" --node-params params/sparse_streams.yaml --out "$out/dds-sparse")
  for run in dds dds-sparse; do
    cmp -s "$out/in-process/episodes.csv" "$out/$run/episodes.csv" || { echo "$run: episodes.csv DIFFERS from the in-process run"; exit 1; }
  done
  python3 -c "import sys; l,d,s=map(float,sys.argv[1:4]); print(f\"hockey train, {sys.argv[4]} episodes: in process {l:.2f} s; over DDS {d:.2f} s, ratio {d/l:.2f}; with params/sparse_streams.yaml {s:.2f} s, ratio {s/l:.2f} (target <= 1.25); episodes.csv identical\")" "$local_s" "$dds_s" "$sparse_s" "$episodes"
  HOCKEY_LATENCY_ROUNDS=2000 cargo test --release --offline -q -p dmp_executor --test dds_node -- --include-ignored --nocapture 2>&1 | grep "PrimitiveParameters -> JointTrajectory"
  target/release/examples/hop_latency echo & echo_pid=$!
  trap "kill $echo_pid 2>/dev/null" EXIT
  target/release/examples/hop_latency ping 2000
' sh "$episodes" "$out"
