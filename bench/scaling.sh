#!/usr/bin/env bash
# Cost per particle-step from 1e3 to 1e6 grains, one core:   bench/scaling.sh [ROUNDS] (default 3)
# Sizes: a 1000-grain silo (W = 12, D = 4) flowing; the paper silo (13200 grains) flowing; and
# K = 9, 25, 81 copies of the paper silo's flowing state side by side in a K times wider silo
# (silo bench --tile): the middle copy flows through the outlet, the others rest on the closed
# base, with walls between the copies. Taller silos too: K = 9, 81 copies one above the other
# (silo bench --stack), each on a closed floor but the lowest, which flows. And both: 3 rows of 27
# copies (--tile 27 --stack 3), a silo 27 times wider and 3 times taller. Each size is timed
# once per round, the rounds interleaved so that a slow spell of the machine hits every size; the
# median over rounds of each size's median is printed with contacts per grain (the packing stays
# dense), the Verlet list's rebuilds, memory, and the share of steps taken two a sweep (silo bench
# --two-steps: automatic, from 262144 grains where no pair crosses a strip's edge). Pinned to core $PIN_CPU (default 0): unpinned
# timings on this machine vary by up to 1.5x.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
silo=${SILO:-$here/../build/silo}
paper=$here/../scenarios/paper/centric_D10.json
rounds=${1:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pin=(taskset -c "${PIN_CPU:-0}")
sizes=("small:--set grains.count=1000 --set silo.width=12 --set silo.outlet.width=4 --steps 1000"
       "paper:--steps 200" "tile9:--tile 9 --steps 100" "tile25:--tile 25 --steps 100" "tile81:--tile 81 --steps 100"
       "stack9:--stack 9 --steps 100" "stack81:--stack 81 --steps 100" "both81:--tile 27 --stack 3 --steps 100")
for ((r = 0; r < rounds; ++r)); do
  for entry in "${sizes[@]}"; do
    name=${entry%%:*} args=${entry#*:}
    # shellcheck disable=SC2086
    "${pin[@]}" "$silo" bench "$paper" $args --repeats 3 --json > "$tmp/${name}_$r.json"
  done
done
/usr/bin/python3 - "$tmp" "$rounds" << 'PY'
import json, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
print(f"{'grains':>9} {'particle-steps/s':>17} {'min':>9} {'max':>9} {'ns/particle-step':>17} {'of it neighbours':>17} {'contacts/grain':>15} {'rebuilds/100 steps':>19} {'bytes/grain':>12} {'peak RSS MiB':>13} {'two a sweep':>12}  state")
for name, what in [("small", "own flowing state"), ("paper", "flowing"), ("tile9", "9 copies, the middle one flowing"),
                   ("tile25", "25 copies, the middle one flowing"), ("tile81", "81 copies, the middle one flowing"),
                   ("stack9", "9 copies stacked, the lowest flowing"), ("stack81", "81 copies stacked, the lowest flowing"),
                   ("both81", "3 rows of 27 copies, the lowest middle one flowing")]:
    runs = [json.load(open(f"{tmp}/{name}_{r}.json")) for r in range(rounds)]
    speeds = [x["particle_steps_per_second"] for x in runs]
    allv = [v for x in runs for v in x["particle_steps_per_second_all"]]
    j = runs[-1]
    # The phase-clocked repetition of each round: nanoseconds per particle-step, all and in the neighbour search.
    total = statistics.median([sum(p["seconds_per_step"] for p in x["phases"].values()) / x["grains"] * 1e9 for x in runs])
    neigh = statistics.median([x["phases"]["neighbour_search"]["seconds_per_step"] / x["grains"] * 1e9 for x in runs])
    print(f"{j['grains']:>9} {statistics.median(speeds):>17.3g} {min(allv):>9.3g} {max(allv):>9.3g} {total:>17.1f} {neigh:>17.1f} {j['contacts_per_grain']:>15.2f}"
          f" {j['neighbour_rebuilds_per_100_steps']:>19.1f} {j['backend_bytes_per_grain']:>12.0f} {j['peak_rss_bytes'] / 2**20:>13.0f} {j['steps_taken_two_a_sweep'] / j['steps']:>12.0%}  {what}")
print(f"machine: {j['machine']['cpu']}, {j['machine']['hardware_threads']} hardware threads; {rounds} rounds x 3 repetitions")
PY
