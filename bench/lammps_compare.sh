#!/usr/bin/env bash
# silo-dem against LAMMPS on the same flowing silo, same machine, same invocation:
#   bench/lammps_compare.sh [SCENARIO] [STEPS] [REPEATS]     (default: the paper silo, 2000, 5)
# silo bench times STEPS steps of steady discharge (median of REPEATS); LAMMPS (Debian's lmp,
# pair_style granular) starts from the very same grains (bench/lammps_silo.py, which states
# every difference between the two models) and runs STEPS steps REPEATS times, alternating
# with silo-dem so a slow spell of the machine hits both. Both are pinned to one core (taskset,
# core $PIN_CPU, default 0): unpinned, a process that migrates between cores loses its caches and
# runs up to 1.5x slower at random on this machine. Prints both speeds and the ratio.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
silo=${SILO:-$here/../build/silo}
scenario=${1:-$here/../scenarios/paper/centric_D10.json}
steps=${2:-2000}
repeats=${3:-5}
pin=(taskset -c "${PIN_CPU:-0}")
command -v lmp > /dev/null || { echo "lammps_compare: needs LAMMPS (apt-get install lammps)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$silo" bench "$scenario" --steps "$steps" --repeats 1 --json --write-state "$tmp/state.csv" > "$tmp/prepare.json"
/usr/bin/python3 "$here/lammps_silo.py" "$tmp/prepare.json" "$tmp/state.csv" "$tmp" "$steps"

silo_speeds=() lammps_speeds=()
for ((k = 0; k < repeats; ++k)); do
  "${pin[@]}" "$silo" bench "$scenario" --steps "$steps" --repeats 1 --json > "$tmp/silo_$k.json"
  silo_speeds+=("$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['particle_steps_per_second'])" "$tmp/silo_$k.json")")
  "${pin[@]}" lmp -in "$tmp/in.silo" -log "$tmp/lammps_$k.log" -screen none
  # "Loop time of T on 1 procs for S steps with N atoms"
  lammps_speeds+=("$(awk '/^Loop time of/ {print $12 * $9 / $4}' "$tmp/lammps_$k.log")")
done

/usr/bin/python3 - "$tmp" "$steps" "${silo_speeds[*]}" "${lammps_speeds[*]}" << 'PY'
import json, statistics, sys, re
tmp, steps = sys.argv[1], int(sys.argv[2])
s = [float(x) for x in sys.argv[3].split()]
l = [float(x) for x in sys.argv[4].split()]
b = json.load(open(f"{tmp}/silo_0.json"))
log = open(f"{tmp}/lammps_0.log").read()
print(f"silo {b['scenario']['name']}: {b['grains']} grains, {steps} steps of steady discharge, {len(s)} repetitions each")
print(f"machine: {b['machine']['cpu']}, {b['machine']['hardware_threads']} hardware threads")
print(f"{'code':<22}{'median':>12}{'min':>12}{'max':>12}   particle-steps/s, one core")
print(f"{'silo-dem ' + b['git']:<22}{statistics.median(s):>12.3g}{min(s):>12.3g}{max(s):>12.3g}")
ver = re.search(r"LAMMPS \(([^)]*)\)", log)
print(f"{'LAMMPS ' + (ver.group(1) if ver else ''):<22}{statistics.median(l):>12.3g}{min(l):>12.3g}{max(l):>12.3g}")
print(f"ratio silo-dem / LAMMPS (medians): {statistics.median(s) / statistics.median(l):.2f}")
m = re.search(r"MPI task timing breakdown:.*?\n(Section.*?)\n\n", log, re.S)
if m:
    print("LAMMPS time by section (first repetition):")
    print("\n".join("  " + x for x in m.group(1).splitlines()))
print(f"contacts per grain (silo-dem): {b['contacts_per_grain']:.3f}")
PY
