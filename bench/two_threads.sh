#!/usr/bin/env bash
# Two threads against one in the paper silo, the issue's target (1.7x):   bench/two_threads.sh [RUNS] [SCENARIO]
# Runs `silo bench --threads 2 --repeats 7` RUNS times (default 14). Each run alternates one-thread
# and two-thread repetitions and reports the median of their ratios; this prints every run's
# median, the median of those medians (the figure to judge by), the ratio of each run's fastest
# repetitions (what the code can do when neither core loses time to the host), and the threads'
# balance. The machine drifts in spells: a single run says little.
# SILO_B=<another silo binary> compares two builds: their runs alternate (A, B, A, B, ...), so a
# spell hits both, and the median of the pairs' differences is printed too.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
silo=${SILO:-$here/../build/silo}
other=${SILO_B:-}
runs=${1:-14}
scenario=${2:-$here/../scenarios/paper/centric_D10.json}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for ((r = 0; r < runs; ++r)); do
  OMP_PROC_BIND=true "$silo" bench "$scenario" --threads 2 --repeats 7 --json > "$tmp/a_$r.json"
  if [[ -n $other ]]; then OMP_PROC_BIND=true "$other" bench "$scenario" --threads 2 --repeats 7 --json > "$tmp/b_$r.json"; fi
done
/usr/bin/python3 - "$tmp" "$runs" "$silo" "$other" << 'PY'
import json, statistics, sys
folder, runs = sys.argv[1], int(sys.argv[2])
def report(label, rs):
    medians = [r["speedup_over_one_thread"] for r in rs]
    fastest = [r["speedup_of_fastest_repetitions"] for r in rs]
    two = [r["particle_steps_per_second"] for r in rs]
    one = [statistics.median(r["one_thread_particle_steps_per_second_all"]) for r in rs]
    balance = [max(t) / statistics.mean(t) for t in (r.get("thread_pair_ms_per_step", []) for r in rs) if t]
    print(f"{label} (version {rs[0]['git']})")
    print("  runs' medians:", " ".join(f"{m:.2f}" for m in medians))
    print(f"  median of the medians: {statistics.median(medians):.3f}x (min {min(medians):.2f}, max {max(medians):.2f}; {len(rs)} runs)")
    print(f"  fastest repetitions' ratio: {min(fastest):.2f}x to {max(fastest):.2f}x")
    print(f"  two threads: {min(two):.3g} to {max(two):.3g} particle-steps/s; one thread: {min(one):.3g} to {max(one):.3g}")
    if balance:
        print(f"  slowest thread's pairs against the mean: {min(balance):.3f}x to {max(balance):.3f}x")
    return medians
a = report(sys.argv[3], [json.load(open(f"{folder}/a_{r}.json")) for r in range(runs)])
if sys.argv[4]:
    b = report(sys.argv[4], [json.load(open(f"{folder}/b_{r}.json")) for r in range(runs)])
    diff = [x - y for x, y in zip(a, b)]
    wins = sum(d > 0 for d in diff)
    print(f"first minus second, pair by pair: median {statistics.median(diff):+.3f} (the first ahead in {wins} of {runs})")
print(f"machine: {json.load(open(f'{folder}/a_0.json'))['machine']['cpu']}")
PY
