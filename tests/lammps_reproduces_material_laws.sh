#!/usr/bin/env bash
# LAMMPS (Debian's lmp: pair_style granular, fix wall/gran/region granular) reproduces the laws
# beyond the paper's, each scene one `run`, to 1e-9:
#  - the head-on impact of unequal discs with Hertz and Tsuji's damping (LAMMPS' `hertz ...
#    damping tsuji`, its input e' chosen so that Tsuji's polynomial gives our exact alpha(e)),
#    and with DMT's adhesion (`dmt E e' nu w`);
#  - a disc sliding into rolling on a floor, in v_x and the spin every 0.2 time units, for the
#    linear law with the tangential spring (`linear_history`), and for Hertz with Mindlin's
#    tangential spring and rolling resistance (`mindlin`, `rolling sds`).
# Without lmp it skips (exit 77); CI sets SILO_REQUIRE_LAMMPS=1, and there it fails instead.
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
source "$(dirname "$0")/lammps_tsuji.sh"
export PYTHONPATH=$(cd "$(dirname "$0")" && pwd)  # lammps_thermo.py
if ! command -v lmp > /dev/null; then
  [[ ${SILO_REQUIRE_LAMMPS:-0} == 1 ]] && fail "no lmp, and SILO_REQUIRE_LAMMPS=1 (CI) requires it"
  echo "SKIP: no lmp (apt-get install lammps)"
  exit 77
fi
cd "$tmp" || exit 1

# 1. Head-on impacts of unequal discs (d = 1 and 0.6), relative speed 1, e = 0.8: Hertz, and DMT
# with a pull-off 4 pi w R_e (LAMMPS' dmt takes E and nu: E = 1.5 k_n (1 - nu^2) gives our k_n).
# pair_impact NAME CONTACT_JSON LAMMPS_NORMAL_WORDS
pair_impact() {
  local name=$1 contact=$2 words=$3
  cat > "$name.json" << J
{"gravity": 0, "time": {"dt": 2e-6, "duration": 0.03}, "contact": $contact,
 "scene": {"grains": [{"x": -0.5005, "y": 0, "vx": 0.5, "diameter": 1, "id": 1},
                      {"x": 0.3005, "y": 0, "vx": -0.5, "diameter": 0.6, "id": 2}]}}
J
  "$silo" run "$name.json" --out "$name" --quiet || fail "the native $name pair"
  cat > "in.$name" << L
units lj
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
region box block -5 5 -5 5 -0.5 0.5
create_box 2 box
create_atoms 1 single -0.5005 0 0
create_atoms 2 single 0.3005 0 0
set atom 1 diameter 1 density/disc 1 vx 0.5
set atom 2 diameter 0.6 density/disc 1 vx -0.5
comm_modify vel yes
pair_style granular
pair_coeff * * $words tangential linear_nohistory 1 0 damping tsuji
fix move all nve/sphere disc
fix flat all enforce2d
timestep 2e-6
variable v1 equal vx[1]
variable v2 equal vx[2]
thermo_style custom step v_v1 v_v2
thermo_modify format float %.15g
thermo 15000
run 15000
L
  lmp -in "in.$name" -log "$name.log" -screen none || fail "lmp: $(tail -3 "$name.log")"
  /usr/bin/python3 - "$name/final_state.csv" "$name.log" "$name" << 'PY' || fail "LAMMPS and native differ in the $name impact"
from lammps_thermo import thermo_rows
import csv, sys
native = {int(r["id"]): float(r["vx"]) for r in csv.DictReader(open(sys.argv[1]))}
last = thermo_rows(sys.argv[2], 3)[-1]
lmp = {1: float(last[1]), 2: float(last[2])}
print(f"{sys.argv[3]} + Tsuji rebound: native {native[1]:.12g} {native[2]:.12g}, LAMMPS {lmp[1]:.12g} {lmp[2]:.12g}")
rel = (native[2] - native[1]) / 1.0
assert abs(rel - 0.8) < 2e-3, ("restitution", rel)
for i in (1, 2):
    assert abs(native[i] - lmp[i]) < 1e-9, (i, native[i], lmp[i])
PY
}
input=$(tsuji_input 0.8 hertz) || fail "inverting Tsuji's polynomial"
pair_impact hertz '{"normal": "hertz", "restitution": 0.8, "friction": 0}' "hertz 1000000 $input"
pair_impact dmt '{"normal": "dmt", "surface_energy": 0.01, "restitution": 0.8, "friction": 0}' "dmt 1365000 $input 0.3 0.01"
# The pull does no net work over a contact that opens where it closed, but it acts: the rebound moves.
/usr/bin/python3 -c "
import csv, sys
v = [{r['id']: float(r['vx']) for r in csv.DictReader(open(f))} for f in sys.argv[1:]]
assert abs(v[0]['1'] - v[1]['1']) > 1e-6, v" hertz/final_state.csv dmt/final_state.csv || fail "DMT's pull changed nothing"

# 2. Sliding into rolling on a floor, gravity 1, for two laws: our keys, then LAMMPS' words.
slide() {  # NAME, our contact keys (JSON), restitution, normal, LAMMPS' law after the stiffness and damping input
  local name=$1 keys=$2 e=$3 normal=$4 law=$5
  cat > "$name.json" << J
{"time": {"dt": 1e-4, "duration": 2}, "contact": $keys,
 "scene": {"grains": [{"x": 0, "y": 0.4999992146, "vx": 1}], "walls": [{"from": [-5, 0], "to": [50, 0]}]}}
J
  "$silo" run "$name.json" --out "$name" --trajectory "$tmp/$name.csv" --every 2000 --quiet || fail "the native $name run"
  local input k
  input=$(tsuji_input "$e" "$normal") || fail "inverting Tsuji's polynomial"
  k=$(/usr/bin/python3 -c 'import json,sys; t=open(sys.argv[1]).read(); print(json.loads(t)["scenario"]["contact"]["stiffness"])' "$name/summary.json")
  cat > "in.$name" << L
units lj
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
region box block -10 60 -5 5 -0.5 0.5
create_box 1 box
create_atoms 1 single 0 0.4999992146 0
set atom 1 diameter 1 density/disc 1 vx 1
comm_modify vel yes
pair_style granular
pair_coeff * * $normal $k $input $law damping tsuji
region floor block -10 60 -0.05 0 INF INF side out units box
fix floor all wall/gran/region granular $normal $k $input $law damping tsuji region floor
fix grav all gravity 1 vector 0 -1 0
fix move all nve/sphere disc
fix flat all enforce2d
timestep 1e-4
compute spin all property/atom omegaz
variable vx equal vx[1]
variable om equal c_spin[1]
thermo_style custom step v_vx v_om
thermo_modify format float %.15g
thermo 2000
run 20000
L
  lmp -in "in.$name" -log "$name.log" -screen none || fail "lmp: $(tail -3 "$name.log")"
  /usr/bin/python3 - "$name.csv" "$name.log" "$name" << 'PY' || fail "LAMMPS and native differ sliding into rolling ($name)"
from lammps_thermo import thermo_rows
import csv, sys
native = [(float(r["vx"]), float(r["omega"])) for r in csv.DictReader(open(sys.argv[1]))]
lmp = [(row[1], row[2]) for row in thermo_rows(sys.argv[2], 3)]
assert len(lmp) == len(native) >= 10, (len(lmp), len(native))
worst = max(max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(native, lmp))
print(f"{sys.argv[3]}: sliding into rolling, largest |native - LAMMPS| in v_x and spin over {len(lmp)} records: {worst:.2g}; final v_x {native[-1][0]:.9f}")
assert abs(native[-1][0] - native[0][0]) > 0.1, "it did not slow down"
assert worst < 1e-9, worst
PY
}
slide spring '{"tangential": "spring", "tangential_stiffness": 2e5}' 0.9 hooke "tangential linear_history 2e5 1 0.4"
slide hertz_mindlin_rolling '{"normal": "hertz", "tangential": "mindlin", "tangential_stiffness": 8e5, "rolling": "sds", "rolling_stiffness": 1e3, "rolling_damping": 0.5, "rolling_friction": 0.05}' \
  0.9 hertz "tangential mindlin 8e5 1 0.4 rolling sds 1e3 0.5 0.05"
exit 0
