#!/usr/bin/env bash
# Two threads against one in the paper silo, the issue's target (1.7x):   bench/two_threads.sh [RUNS] [SCENARIO]
# Runs `silo bench --threads 2 --repeats 7` RUNS times (default 14). Each run alternates one-thread
# and two-thread repetitions and reports the median of their ratios; this prints every run's
# median, the median of those medians (the figure to judge by), the ratio of each run's fastest
# repetitions (what the code can do when neither core loses time to the host), and the threads'
# balance. The machine drifts in spells: a single run says little.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
silo=${SILO:-$here/../build/silo}
runs=${1:-14}
scenario=${2:-$here/../scenarios/paper/centric_D10.json}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for ((r = 0; r < runs; ++r)); do
  OMP_PROC_BIND=true "$silo" bench "$scenario" --threads 2 --repeats 7 --json > "$tmp/run_$r.json"
done
/usr/bin/python3 - "$tmp" "$runs" << 'PY'
import json, statistics, sys
runs = [json.load(open(f"{sys.argv[1]}/run_{r}.json")) for r in range(int(sys.argv[2]))]
medians = [r["speedup_over_one_thread"] for r in runs]
fastest = [r["speedup_of_fastest_repetitions"] for r in runs]
two = [r["particle_steps_per_second"] for r in runs]
one = [statistics.median(r["one_thread_particle_steps_per_second_all"]) for r in runs]
balance = [max(t) / statistics.mean(t) for t in (r["thread_pair_ms_per_step"] for r in runs) if t]
print("runs' medians:", " ".join(f"{m:.2f}" for m in medians))
print(f"median of the medians: {statistics.median(medians):.3f}x (min {min(medians):.2f}, max {max(medians):.2f}; {len(runs)} runs)")
print(f"fastest repetitions' ratio: {min(fastest):.2f}x to {max(fastest):.2f}x")
print(f"two threads: {min(two):.3g} to {max(two):.3g} particle-steps/s; one thread: {min(one):.3g} to {max(one):.3g}")
if balance:
    print(f"slowest thread's pairs against the mean: {min(balance):.3f}x to {max(balance):.3f}x")
print(f"machine: {runs[0]['machine']['cpu']}, {runs[0]['machine']['hardware_threads']} hardware threads; version {runs[0]['git']}")
PY
