#!/usr/bin/env bash
# The benchmarks of the node set over DDS (issue 5), in release, inside a loopback-only network
# namespace (the project's network rule):
#   1. a `hockey train` of EPISODES (default 1500) episodes over DDS against the same run in
#      process on this machine: wall times and their ratio;
#   2. latency from publishing PrimitiveParameters to receiving the JointTrajectory on the arm
#      topic (median, p99) over 2000 messages.
# The library benchmarks (HiREPS update, DMP, strike, tracker, camera) are `cargo bench -p ...`.
# Run on an idle machine: figures under load are noise.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes="${EPISODES:-1500}"
cargo build --release --bin hockey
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
  cmp -s "$out/in-process/episodes.csv" "$out/dds/episodes.csv" && same=identical || same=DIFFERENT
  python3 -c "import sys; l,d=float(sys.argv[1]),float(sys.argv[2]); print(f\"hockey train, {sys.argv[3]} episodes: in process {l:.2f} s, over DDS {d:.2f} s, ratio {d/l:.2f} (target <= 1.25); episodes.csv {sys.argv[4]}\")" "$local_s" "$dds_s" "$episodes" "$same"
  HOCKEY_LATENCY_ROUNDS=2000 cargo test --release --offline -q -p dmp_executor --test dds_node -- --include-ignored --nocapture 2>&1 | grep "PrimitiveParameters -> JointTrajectory"
' sh "$episodes" "$out"
