#!/usr/bin/env bash
# Runs (or continues) the sensitivity sub-study: the four sweeps of scenarios/paper/sensitivity/,
# one after the other, into docs/reproduction/sensitivity/<variant>/, then reduces each. Finished
# members are reused, so it runs in pieces: SIGTERM checkpoints the running member.
#   docs/reproduction/run_sensitivity.sh [SILO] [THREADS] [VARIANT...]
# SILO default build/silo, THREADS 1, the variants by default all four in the order below (a
# second runner on another core can take them in another order: a finished member is skipped).
set -uo pipefail
cd "$(dirname "$0")/../.."
silo=${1:-build/silo}
threads=${2:-1}
trap 'kill -TERM "$child" 2>/dev/null; wait "$child"; exit 143' TERM INT
variants=("${@:3}")
((${#variants[@]})) || variants=(rough_base uniform_area gaussian poured)
for variant in "${variants[@]}"; do
  sweep=scenarios/paper/sensitivity/$variant.sweep.json
  out=docs/reproduction/sensitivity/$variant
  "$silo" sweep "$sweep" --out "$out" --threads "$threads" --quiet &
  child=$!
  wait "$child" || exit $?
  "$silo" reduce "$sweep" --out "$out" --quiet || exit $?
done
