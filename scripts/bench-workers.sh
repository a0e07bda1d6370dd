#!/usr/bin/env bash
# In-process workers (issue 21): a `hockey train --in-process` of EPISODES (default 1500)
# episodes with --workers 1, 2 and 3, each REPEATS (default 3) times, in release: the median wall
# time of each, the ratios to one worker (target for 2 workers on 2 cores: <= 0.55), and a check
# that every run wrote the same episodes.csv and updates.csv. No DDS: no namespace needed.
# Run on an idle machine: figures under load are noise.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes="${EPISODES:-1500}"
repeats="${REPEATS:-3}"
cargo build --release --bin hockey
out="$(mktemp -d)"
python3 - "$episodes" "$repeats" "$out" <<'PY'
import filecmp, os, statistics, subprocess, sys, time
episodes, repeats, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
medians = {}
for workers in (1, 2, 3):
    times = []
    for r in range(repeats):
        run = os.path.join(out, f"w{workers}-{r}")
        start = time.monotonic()
        subprocess.run(["target/release/hockey", "train", "--in-process", "--episodes", episodes,
                        "--workers", str(workers), "--out", run],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.monotonic() - start)
        for f in ("episodes.csv", "updates.csv"):
            if not filecmp.cmp(os.path.join(out, "w1-0", f), os.path.join(run, f), shallow=False):
                sys.exit(f"{workers} workers, run {r}: {f} DIFFERS from one worker's")
    medians[workers] = statistics.median(times)
    print(f"{workers} worker(s): median {medians[workers]:.2f} s over {repeats} runs "
          f"({', '.join(f'{t:.2f}' for t in times)})")
for workers in (2, 3):
    print(f"{workers} workers / 1 worker: {medians[workers] / medians[1]:.2f}"
          + (" (target <= 0.55)" if workers == 2 else ""))
print(f"{episodes} episodes; episodes.csv and updates.csv identical for 1, 2 and 3 workers; "
      f"{os.cpu_count()} cores")
PY
