#!/usr/bin/env bash
# Cost per particle-step against the number of grains: the paper silo's shape (W = 40
# sqrt(N / 13200), D = W / 4, the fill height growing alike), from 1e3 to 1e6 grains.
#   bench/scaling.sh [COUNTS...]          (default: 1000 10000 100000 1000000)
# Each size is prepared with 2 time units of settling and 1 of transient (the silo is dense and
# flowing; the cost per step depends on the contacts, not on full steadiness), cached under
# results/bench_cache/ so a rerun only times. Prints one row per size: speed (median of 3),
# time per particle-step, contacts per grain, memory per grain.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
silo=${SILO:-$here/../build/silo}
counts=("$@")
((${#counts[@]})) || counts=(1000 10000 100000 1000000)
printf '%10s %8s %8s %14s %14s %10s %12s %12s\n' grains W D "p-steps/s" "ns/p-step" contacts "bytes/grain" "RSS/grain"
for n in "${counts[@]}"; do
  read -r W D < <(/usr/bin/python3 -c "import math; W = round(40 * math.sqrt($n / 13200), 1); print(W, round(W / 4, 1))")
  steps=$((n >= 1000000 ? 200 : n >= 100000 ? 500 : 2000))
  "$silo" bench "$here/../scenarios/paper/centric_D10.json" --set grains.count="$n" --set silo.width="$W" \
    --set silo.outlet.width="$D" --set filling.max_settle_time=2 --set time.transient=1 \
    --steps "$steps" --repeats 3 --json > /tmp/silo_scaling_$n.json
  /usr/bin/python3 - "$n" "$W" "$D" /tmp/silo_scaling_$n.json << 'PY'
import json, sys
n, W, D, f = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
b = json.load(open(f))
v = b["particle_steps_per_second"]
print(f"{n:>10} {W:>8} {D:>8} {v:>14.3g} {1e9 / v:>14.1f} {b['contacts_per_grain']:>10.3f} "
      f"{b['backend_bytes_per_grain']:>12.0f} {b['peak_rss_bytes'] / b['grains']:>12.0f}")
PY
done
