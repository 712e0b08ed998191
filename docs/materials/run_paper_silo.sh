#!/usr/bin/env bash
# Runs (or continues) the paper-silo comparison of docs/MATERIALS.md: the sweeps of
# scenarios/materials/paper_silo/ into docs/materials/paper_silo/<variant>/, then reduces each.
# Finished members are reused, so it runs in pieces: SIGTERM checkpoints the running member.
#   docs/materials/run_paper_silo.sh [SILO] [THREADS] [VARIANT...]   # default build/silo 1 spring hertz
set -uo pipefail
cd "$(dirname "$0")/../.."
silo=${1:-build/silo}
threads=${2:-1}
trap 'kill -TERM "$child" 2>/dev/null; wait "$child"; exit 143' TERM INT
variants=("${@:3}")
((${#variants[@]})) || variants=(spring hertz)
for variant in "${variants[@]}"; do
  sweep=scenarios/materials/paper_silo/$variant.sweep.json
  out=docs/materials/paper_silo/$variant
  "$silo" sweep "$sweep" --out "$out" --threads "$threads" --quiet &
  child=$!
  wait "$child" || exit $?
  "$silo" reduce "$sweep" --out "$out" --quiet || exit $?
done
