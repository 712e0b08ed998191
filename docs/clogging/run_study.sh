#!/usr/bin/env bash
# Runs (or continues) the clogging study: the sweeps of scenarios/clogging/ (the flat-bottomed
# silo over D, then the obstacle at three heights), into docs/clogging/<sweep>/, each then
# analysed (docs/run_sweeps.sh).
#   docs/clogging/run_study.sh [SILO] [THREADS] [SWEEP...]   # default build/silo 1 flat obstacle
names=("${@:3}")
((${#names[@]})) || names=(flat obstacle)
exec "$(dirname "$0")/../run_sweeps.sh" scenarios/clogging docs/clogging analyze "${1:-build/silo}" "${2:-1}" "${names[@]}"
