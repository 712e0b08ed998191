#!/usr/bin/env bash
# Runs (or continues) the paper-silo comparison of docs/MATERIALS.md: the sweeps of
# scenarios/materials/paper_silo/ into docs/materials/paper_silo/<variant>/, each then reduced
# (docs/run_sweeps.sh).
#   docs/materials/run_paper_silo.sh [SILO] [THREADS] [VARIANT...]   # default build/silo 1 spring hertz
names=("${@:3}")
((${#names[@]})) || names=(spring hertz)
exec "$(dirname "$0")/../run_sweeps.sh" scenarios/materials/paper_silo docs/materials/paper_silo reduce "${1:-build/silo}" "${2:-1}" "${names[@]}"
