#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install the missing packages, build (Release),
# and run the default scenario scenarios/demo.json (about a minute on 2 cores).
#   ./setup.sh            everything
#   ./setup.sh --no-demo  install and build only
set -euo pipefail
cd "$(dirname "$0")"

packages=(build-essential cmake git libbox2d-dev libeigen3-dev libcli11-dev doctest-dev nlohmann-json3-dev libboost-dev
          clang libclang-rt-14-dev  # clang: the fuzz smoke test (libFuzzer)
          gnuplot-nox               # figures (silo verify)
          python3-vtk9 ffmpeg       # the VTK read-back test and silo movie
          python3-numpy python3-matplotlib  # examples/
          pybind11-dev python3-dev python3-pytest  # the Python module silo_dem and its tests
          lammps python3-lammps     # the external reference (silo crosscheck --backends native,lammps; tests/lammps_*.sh)
          slurm-wlm munge           # the cluster test: a single-node Slurm (tests/slurm/)
          man-db)                   # man silo, in the .deb's test (packaging/test_deb.sh)
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[setup] installing: ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "[setup] run as root (or install sudo) to install: ${missing[*]}" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"

if [[ ${1:-} != --no-demo ]]; then
  echo "[setup] running scenarios/demo.json"
  ./build/silo run scenarios/demo.json --out results/demo
  echo "[setup] the outlet profile is in results/demo/profile.csv, the run's provenance in results/demo/summary.json"
fi
