#!/usr/bin/env bash
# Runs (or continues) the sensitivity sub-study: the four sweeps of scenarios/paper/sensitivity/,
# one after the other, into docs/reproduction/sensitivity/<variant>/, each then reduced
# (docs/run_sweeps.sh).
#   docs/reproduction/run_sensitivity.sh [SILO] [THREADS] [VARIANT...]   # default build/silo 1, all four
names=("${@:3}")
((${#names[@]})) || names=(rough_base uniform_area gaussian poured)
exec "$(dirname "$0")/../run_sweeps.sh" scenarios/paper/sensitivity docs/reproduction/sensitivity reduce "${1:-build/silo}" "${2:-1}" "${names[@]}"
