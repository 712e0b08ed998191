#!/usr/bin/env bash
# LAMMPS (Debian's lmp, pair_style granular and fix wall/gran/region) with the law as the
# crosscheck's decks write it (src/verify/lammps_deck.h) reproduces two native verification
# scenes, one `run` each: the head-on impact of unequal discs
# (scenarios/verification/normal_impact_pair.json: Hooke spring, Tsuji's damping form with the
# input that makes it Eq. (4) for the pair's effective mass) to 1e-9 in the rebound velocities,
# and a disc sliding into rolling on a floor block (sliding_to_rolling.json: the Coulomb-capped
# tangential dashpot) to 1e-9 in v_x and the spin every 0.2 time units; a filled silo to the
# last bit up to its first contacts; and the one difference, the pair torque's arm, bounded. Without lmp it skips (exit 77), saying so; CI sets
# SILO_REQUIRE_LAMMPS=1, and there it fails instead.
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
source "$(dirname "$0")/lammps_tsuji.sh"
export PYTHONPATH=$(cd "$(dirname "$0")" && pwd)  # lammps_thermo.py
if ! command -v lmp > /dev/null; then
  [[ ${SILO_REQUIRE_LAMMPS:-0} == 1 ]] && fail "no lmp, and SILO_REQUIRE_LAMMPS=1 (CI) requires it"
  echo "SKIP: no lmp (apt-get install lammps)"
  exit 77
fi
cd "$tmp" || exit 1
restitution() { /usr/bin/python3 -c 'import json, sys; t = open(sys.argv[1]).read(); print(json.loads(t[t.index("{"):])["contact"]["restitution"])' "$1"; }
scene=$src/scenarios/verification/normal_impact_pair.json
"$silo" run "$scene" --out native --quiet || fail "the native run"
"$silo" validate "$scene" > resolved.txt || fail "validate"
input=$(tsuji_input "$(restitution resolved.txt)") || fail "inverting Tsuji's polynomial"
/usr/bin/python3 - "$scene" resolved.txt "$input" > in.pair << 'PY' || fail "writing the deck"
import json, math, sys
scene = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
r = json.loads(text[text.index("{"):])
k = r["contact"]["stiffness"]
rho, dt, T = r["grains"]["density"], r["time"]["dt"], r["time"]["duration"]
g = scene["scene"]["grains"]
m = [rho * math.pi * (x["diameter"] / 2) ** 2 for x in g]
meff = m[0] * m[1] / (m[0] + m[1])
lo = float(sys.argv[3])
assert meff != m[0] / 2, "unequal discs"
print(f"""units lj
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
region box block -5 5 -5 5 -0.5 0.5
create_box 2 box
create_atoms 1 single {g[0]['x']:.17g} {g[0]['y']:.17g} 0
create_atoms 2 single {g[1]['x']:.17g} {g[1]['y']:.17g} 0
set atom 1 diameter {g[0]['diameter']} density/disc {rho} vx {g[0]['vx']}
set atom 2 diameter {g[1]['diameter']} density/disc {rho} vx {g[1]['vx']}
comm_modify vel yes
pair_style granular
pair_coeff * * hooke {k} {lo:.17g} tangential linear_nohistory {r['contact']['tangential_damping_ratio']} {r['contact']['friction']} damping tsuji
fix move all nve/sphere disc
fix flat all enforce2d
timestep {dt}
variable v1 equal vx[1]
variable v2 equal vx[2]
thermo_style custom step v_v1 v_v2
thermo_modify format float %.15g
thermo {round(T / dt)}
run {round(T / dt)}
""")
PY
lmp -in in.pair -log lammps.log -screen none || fail "lmp: $(tail -3 lammps.log)"
/usr/bin/python3 - native/final_state.csv lammps.log << 'PY' || fail "LAMMPS and native differ"
from lammps_thermo import thermo_rows
import csv, sys
native = {int(r["id"]): float(r["vx"]) for r in csv.DictReader(open(sys.argv[1]))}
last = thermo_rows(sys.argv[2], 3)[-1]
lmp = {1: float(last[1]), 2: float(last[2])}
print(f"rebound velocities: native {native[1]:.12g} {native[2]:.12g}, LAMMPS {lmp[1]:.12g} {lmp[2]:.12g}")
assert native[1] != 0.5 and native[2] != -0.5, "no collision"
for i in (1, 2):
    assert abs(native[i] - lmp[i]) < 1e-9, (i, native[i], lmp[i])
PY

# Sliding into rolling on a floor: fix wall/gran with the wall's law, gravity, the spin.
scene=$src/scenarios/verification/sliding_to_rolling.json
"$silo" run "$scene" --out sliding --trajectory "$tmp/sliding.csv" --every 2000 --quiet || fail "the native sliding run"
"$silo" validate "$scene" > resolved_sliding.txt || fail "validate"
/usr/bin/python3 - "$scene" resolved_sliding.txt > in.sliding << 'PY' || fail "writing the sliding deck"
import json, math, sys
g = json.load(open(sys.argv[1]))["scene"]["grains"][0]
text = open(sys.argv[2]).read()
r = json.loads(text[text.index("{"):])
w, rho, dt, T = r["walls"], r["grains"]["density"], r["time"]["dt"], r["time"]["duration"]
d = g.get("diameter", r["grains"]["diameter"])
m = rho * math.pi * (d / 2) ** 2
l = math.log(w["restitution"])
eta = 2 * math.sqrt(w["stiffness"] * m * l * l / (math.pi ** 2 + l * l))  # Eq. (4), a wall: m_eff = m
print(f"""units lj
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
region box block -10 60 -5 5 -0.5 0.5
create_box 1 box
create_atoms 1 single {g['x']:.17g} {g['y']:.17g} 0
set atom 1 diameter {d} density/disc {rho} vx {g['vx']}
comm_modify vel yes
pair_style granular
pair_coeff * * hooke {r['contact']['stiffness']} 1 tangential linear_nohistory 1 0.4 damping velocity
region floor block -10 60 -0.05 0 INF INF side out units box
fix floor all wall/gran/region granular hooke {w['stiffness']} {eta:.17g} tangential linear_nohistory {w['tangential_damping_ratio']} {w['friction']} damping velocity region floor
fix grav all gravity {r['gravity']} vector 0 -1 0
fix move all nve/sphere disc
fix flat all enforce2d
timestep {dt}
compute spin all property/atom omegaz
variable vx equal vx[1]
variable om equal c_spin[1]
thermo_style custom step v_vx v_om
thermo_modify format float %.15g
thermo 2000
run {round(T / dt)}
""")
PY
lmp -in in.sliding -log sliding.log -screen none || fail "lmp: $(tail -3 sliding.log)"
/usr/bin/python3 - sliding.csv sliding.log << 'PY' || fail "LAMMPS and native differ sliding into rolling"
from lammps_thermo import thermo_rows
import csv, sys
native = [(float(r["vx"]), float(r["omega"])) for r in csv.DictReader(open(sys.argv[1]))]
lmp = [(row[1], row[2]) for row in thermo_rows(sys.argv[2], 3)]
assert len(lmp) == len(native) >= 10, (len(lmp), len(native))
worst = max(max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(native, lmp))
print(f"sliding into rolling: largest |native - LAMMPS| in v_x and spin over {len(lmp)} records: {worst:.2g}")
assert abs(native[-1][0] - 2 / 3) < 1e-9, native[-1]  # it rolls at 2/3 v_0
assert worst < 1e-9, worst
PY

# A filled silo, as silo crosscheck --backends native,lammps writes its decks: with the same
# seeds (--paired) both start from the same filling. Up to the first contacts (0.22 time
# units: 2000 steps under the lid, the opening, 200 more) the trajectories are the same bits:
# the decks carry the filling, the masses, gravity and the integrator exactly.
echo '{"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200}, "filling": {"max_settle_time": 0.2},
       "time": {"transient": 0.01, "duration": 0.01}, "ensemble": {"members": 2}}' > silo.json
"$silo" crosscheck silo.json --backends native,lammps --paired --out silo --threads 1 --quiet
[[ $? -eq 6 ]] || fail "crosscheck of two members: not 'too weak' (exit 6)"
run=silo/lammps/lammps_runs/member_0000
sed 's/^print "silo-flowed.*/write_dump all custom final.txt id x y vx vy modify sort id format float %.17g/' $run/flow.in > $run/final.in
(cd $run && lmp -in final.in -log final.log -screen none) || fail "lmp: $(tail -3 $run/final.log)"
/usr/bin/python3 - silo/native/snapshot.csv $run/final.txt << 'PY' || fail "LAMMPS and native trajectories differ in the silo"
import csv, math, sys
native = {int(r["id"]) + 1: (float(r["x"]), float(r["y"]), float(r["vx"]), float(r["vy"])) for r in csv.DictReader(open(sys.argv[1]))}
lines = open(sys.argv[2]).read().splitlines()
start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
lmp = {int(f[0]): tuple(map(float, f[1:5])) for f in (l.split() for l in lines[start:])}
assert len(lmp) == len(native) == 200, (len(lmp), len(native))
moved = max(math.hypot(n[2], n[3]) for n in native.values())
worst = max(max(abs(a - b) for a, b in zip(native[k], lmp[k])) for k in native)
print(f"silo, 2200 steps from the same filling, before any contact: largest |native - LAMMPS| in x, y, v_x, v_y: {worst:.2g} (fastest grain {moved:.2g})")
assert moved > 0.05, "the grains hardly moved"
assert worst < 1e-10, worst
PY

# The one known difference: LAMMPS' pair granular turns the tangential force into torques
# with the arm R_i - delta/2 (the middle of the overlap), the paper's law with R_i. Two spinning
# discs colliding off-centre (pair_with_spin.json, mu = 0.4): the spins' changes differ, by
# less than the relative arm difference delta_max / 2R at the deepest overlap.
scene=$src/scenarios/verification/pair_with_spin.json
"$silo" run "$scene" --out spin --quiet || fail "the native spinning pair"
"$silo" validate "$scene" > resolved_spin.txt || fail "validate"
input=$(tsuji_input "$(restitution resolved_spin.txt)") || fail "inverting Tsuji's polynomial"
/usr/bin/python3 - "$scene" resolved_spin.txt "$input" > in.spin << 'PY' || fail "writing the spinning-pair deck"
import json, math, sys
g = json.load(open(sys.argv[1]))["scene"]["grains"]
text = open(sys.argv[2]).read()
r = json.loads(text[text.index("{"):])
c, dt, T = r["contact"], r["time"]["dt"], r["time"]["duration"]
lo = float(sys.argv[3])
atoms = "".join(f"create_atoms {k + 1} single {a['x']:.17g} {a['y']:.17g} 0\n" for k, a in enumerate(g))
sets = "".join(f"set atom {k + 1} diameter {a['diameter']} density/disc {r['grains']['density']} vx {a.get('vx', 0)} vy {a.get('vy', 0)} omega 0 0 {a.get('omega', 0)}\n" for k, a in enumerate(g))
print(f"""units lj
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
region box block -5 5 -5 5 -0.5 0.5
create_box 2 box
{atoms}{sets}comm_modify vel yes
pair_style granular
pair_coeff * * hooke {c['stiffness']} {lo:.17g} tangential linear_nohistory {c['tangential_damping_ratio']} {c['friction']} damping tsuji
fix move all nve/sphere disc
fix flat all enforce2d
timestep {dt}
compute spin all property/atom omegaz
variable w1 equal c_spin[1]
variable w2 equal c_spin[2]
thermo_style custom step v_w1 v_w2
thermo_modify format float %.15g
thermo {round(T / dt)}
run {round(T / dt)}
""")
PY
lmp -in in.spin -log spin.log -screen none || fail "lmp: $(tail -3 spin.log)"
/usr/bin/python3 - "$scene" spin/final_state.csv spin.log << 'PY' || fail "the spinning pair: LAMMPS and native differ beyond the torque arm"
from lammps_thermo import thermo_rows
import csv, json, math, sys
g = json.load(open(sys.argv[1]))["scene"]["grains"]
native = {int(r["id"]): float(r["omega"]) for r in csv.DictReader(open(sys.argv[2]))}
last = thermo_rows(sys.argv[3], 3)[-1]
lmp = {1: float(last[1]), 2: float(last[2])}
# The deepest overlap of an impact at the normal speed v_n: v_n sqrt(m_e / k) (undamped bound).
m = [math.pi * (a["diameter"] / 2) ** 2 for a in g]
m_e = m[0] * m[1] / (m[0] + m[1])
delta = 1.0 * math.sqrt(m_e / 1e6)
for k, a in enumerate(g, 1):
    change_native, change_lmp = native[k] - a["omega"], lmp[k] - a["omega"]
    relative = abs(change_native - change_lmp) / abs(change_native)
    bound = delta / a["diameter"]  # delta / 2R
    print(f"disc {k}: spin change native {change_native:.9f}, LAMMPS {change_lmp:.9f}: {relative:.2g} apart (arm bound {bound:.2g})")
    assert abs(change_native) > 0.01, "no tangential impulse"
    assert 1e-9 < relative < bound, (relative, bound)
PY
exit 0
