#!/usr/bin/env bash
# silo study accuracy: the plan names every run and where the stability rule stops the time
# step; a run writes the points (reference first), their differences from the reference and the
# averaging-effort table, with what produced them; bad input is refused with the reason.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$tmp"
echo '{"silo": {"width": 10, "outlet": {"width": 4}}, "grains": {"count": 200}, "filling": {"max_settle_time": 2},
       "time": {"transient": 0.5, "duration": 1}, "ensemble": {"members": 2}}' > tiny.json
"$silo" study accuracy tiny.json --plan > plan.txt || fail "--plan"
grep -q "^reference .*time.dt=2.5" plan.txt || fail "no reference at dt / 4: $(cat plan.txt)"
grep -q "^time step .*dt x 4" plan.txt || fail "no dt x 4: $(cat plan.txt)"
grep -q "^stiffness .*contact.stiffness=100000" plan.txt || fail "no k_n = 1e5: $(cat plan.txt)"
grep -q "^backend .*box2d_rigid" plan.txt || fail "no rigid backend: $(cat plan.txt)"
grep -q "^refused: dt x 8: .*stability bound" plan.txt || fail "the stability bound is not named: $(cat plan.txt)"

"$silo" study accuracy tiny.json --only time --out out --threads 2 > table.md 2> err.log || fail "study: $(cat err.log)"
/usr/bin/python3 - out/accuracy.json << 'PY' || fail "accuracy.json"
import json, math, sys
j = json.load(open(sys.argv[1]))
assert j["program"] == "silo-dem" and j["git"] and j["scenario"]["grains"]["count"] == 200
p = j["points"]
assert [x["label"] for x in p] == ["reference: dt / 4", "reference check: dt / 8", "dt x 0.5", "dt x 1", "dt x 2", "dt x 4"], [x["label"] for x in p]
assert p[0]["dt"] == 2.5e-05 and p[1]["dt"] == 1.25e-05 and p[3]["dt"] == 1e-4
assert p[0]["profile_vy_rms_difference"] == 0, "the reference differs from itself"
for x in p:
    assert x["cpu_seconds"] > 0 and x["particle_steps"] > 0 and x["members"] == 2, x
    assert x["discharge_rate"] > 0, x
# cost falls with the step: 16x the steps of dt x 4 in the reference
assert p[0]["particle_steps"] > 10 * p[5]["particle_steps"], (p[0]["particle_steps"], p[5]["particle_steps"])
for x in p[1:]:
    assert x["profile_vy_rms_difference_in_stderr"] is not None and x["profile_vy_rms_difference"] > 0, x
e = j["averaging_effort"]
assert {x["members"] for x in e} == {1, 2} and all(x["cpu_seconds"] > 0 for x in e), e
one = [x for x in e if x["members"] == 1 and x["sampled_fraction"] == 1][0]
both = [x for x in e if x["members"] == 2 and x["sampled_fraction"] == 1][0]
assert both["particle_steps"] == 2 * one["particle_steps"], (one, both)
PY
[[ $(wc -l < out/accuracy.csv) -eq $((1 + 6 + $(/usr/bin/python3 -c "import json; print(len(json.load(open('out/accuracy.json'))['averaging_effort']))"))) ]] || fail "accuracy.csv: one row per point"
grep -q "^| variant | CPU s" table.md && grep -q "^| dt x 4 |" out/accuracy.md || fail "markdown table"
grep -q "^Resolved (|difference| >= 3 combined standard errors):" out/accuracy.md || fail "no list of what is resolved"
grep -q "^The reference at half its step (dt / 8) differs by at most" out/accuracy.md || fail "no convergence check of the reference"
# The figure's data: three difference blocks, the averaging effort, and members x window on each
# error panel (blocks 4-6), which the script plots.
[[ $(/usr/bin/python3 -c "import sys; print(len(open(sys.argv[1]).read().strip().split(chr(10) * 3)))" out/accuracy_plot.dat) -eq 7 ]] ||
  fail "accuracy_plot.dat: not 7 blocks"
grep -q "index 6 using 1:2 with linespoints" out/accuracy_plot.gp || fail "members x window not on the error panels"

echo '{"scene": {"grains": [{"x": 0, "y": 1}]}, "time": {"duration": 0.01}}' > scene.json
out=$("$silo" study accuracy scene.json 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"explicit scene"* ]] || fail "explicit scene: rc $rc: $out"
out=$("$silo" study accuracy tiny.json --only nonsense 2>&1); rc=$?
[[ $rc -ne 0 && $out == *"nonsense"* ]] || fail "--only nonsense: rc $rc: $out"
out=$("$silo" study accuracy tiny.json --set time.dt=0.01 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"time.dt"* ]] || fail "unstable dt: rc $rc: $out"

# study convergence: the deterministic metrics for the scenario's law, each at every resolution.
"$silo" study convergence tiny.json --out conv --quiet || fail "study convergence"
/usr/bin/python3 - conv/convergence.json << 'PY' || fail "convergence.json"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["study"] == "convergence" and j["contact"]["stiffness"] > 0
metrics = {}
for p in j["points"]:
    metrics.setdefault(p["metric"], []).append(p)
assert set(metrics) == {"restitution", "energy drift", "trajectory error", "step error", "divergence time"}, set(metrics)
assert all(len(metrics[m]) == 6 for m in ("restitution", "energy drift", "trajectory error", "step error"))
assert all(p["steps"] > 0 and p["error"] >= 0 for p in j["points"])
PY
grep -q "^| metric | steps per contact" conv/convergence.md || fail "convergence.md"
echo ok
