#!/usr/bin/env bash
# In-process workers (issue 21): a `hockey train --in-process` of EPISODES (default 1500)
# episodes with --workers 1, 2 and 3, REPEATS (default 5) rounds of the three in turn (so a
# machine whose speed drifts slows all three alike), in release: the median wall time of each,
# the median of the per-round ratios to one worker (target for 2 workers on 2 cores: <= 0.55),
# CPU over wall time, and a check that every run wrote the same episodes.csv and updates.csv.
# No DDS: no namespace needed. Run on an idle machine: figures under load are noise.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes="${EPISODES:-1500}"
repeats="${REPEATS:-5}"
cargo build --release --bin hockey
out="$(mktemp -d)"
python3 - "$episodes" "$repeats" "$out" <<'PY'
import filecmp, os, resource, statistics, subprocess, sys, time
episodes, repeats, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
walls = {w: [] for w in (1, 2, 3)}
cpus = {w: [] for w in (1, 2, 3)}
for r in range(repeats):
    for workers in (1, 2, 3):
        run = os.path.join(out, f"w{workers}-{r}")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.monotonic()
        subprocess.run(["target/release/hockey", "train", "--in-process", "--episodes", episodes,
                        "--workers", str(workers), "--out", run],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.monotonic() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        walls[workers].append(wall)
        cpus[workers].append((after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime) / wall)
        for f in ("episodes.csv", "updates.csv"):
            if not filecmp.cmp(os.path.join(out, "w1-0", f), os.path.join(run, f), shallow=False):
                sys.exit(f"{workers} workers, round {r}: {f} DIFFERS from one worker's")
for workers in (1, 2, 3):
    print(f"{workers} worker(s): median {statistics.median(walls[workers]):.2f} s wall "
          f"({', '.join(f'{t:.2f}' for t in walls[workers])}), "
          f"median {statistics.median(cpus[workers]):.2f} cores busy")
for workers in (2, 3):
    ratios = [m / one for m, one in zip(walls[workers], walls[1])]
    print(f"{workers} workers / 1 worker: median {statistics.median(ratios):.2f} over {repeats} rounds "
          f"({', '.join(f'{q:.2f}' for q in ratios)})" + (" (target <= 0.55)" if workers == 2 else ""))
print(f"{episodes} episodes; episodes.csv and updates.csv identical for 1, 2 and 3 workers; "
      f"{os.cpu_count()} cores")
PY
