#!/usr/bin/env bash
# Runs (or continues) the clogging study: the sweeps of scenarios/clogging/ (the flat-bottomed
# silo over D, then the obstacle at three heights), into docs/clogging/<sweep>/, then analyses
# each. Finished members are reused, so it runs in pieces: SIGTERM checkpoints the running member.
#   docs/clogging/run_study.sh [SILO] [THREADS] [SWEEP...]
set -uo pipefail
cd "$(dirname "$0")/../.."
silo=${1:-build/silo}
threads=${2:-1}
trap 'kill -TERM "$child" 2>/dev/null; wait "$child"; exit 143' TERM INT
sweeps=("${@:3}")
((${#sweeps[@]})) || sweeps=(flat obstacle)
for sweep in "${sweeps[@]}"; do
  "$silo" sweep "scenarios/clogging/$sweep.sweep.json" --out "docs/clogging/$sweep" --threads "$threads" --quiet &
  child=$!
  wait "$child" || exit $?
  "$silo" analyze "docs/clogging/$sweep" --quiet > /dev/null || exit $?
done
