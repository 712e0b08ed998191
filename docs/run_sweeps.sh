#!/usr/bin/env bash
# Runs (or continues) a study made of sweeps: SWEEP_DIR/<name>.sweep.json into OUT_DIR/<name>/,
# one after the other, each then reduced or analysed. Finished members are reused, so a study
# runs in pieces across sessions: SIGTERM checkpoints the running member and stops. A second
# runner on another core can take the names in another order (a finished member is skipped).
#   docs/run_sweeps.sh SWEEP_DIR OUT_DIR reduce|analyze SILO THREADS NAME...
# The studies' own scripts (docs/*/run_*.sh) call it with their folders and default names.
set -uo pipefail
cd "$(dirname "$0")/.."
sweep_dir=$1 out_dir=$2 finish=$3 silo=$4 threads=$5
shift 5
trap 'kill -TERM "$child" 2>/dev/null; wait "$child"; exit 143' TERM INT
for name in "$@"; do
  "$silo" sweep "$sweep_dir/$name.sweep.json" --out "$out_dir/$name" --threads "$threads" --quiet &
  child=$!
  wait "$child" || exit $?
  case $finish in
    reduce) "$silo" reduce "$sweep_dir/$name.sweep.json" --out "$out_dir/$name" --quiet || exit $? ;;
    analyze) "$silo" analyze "$out_dir/$name" --quiet > /dev/null || exit $? ;;
  esac
done
