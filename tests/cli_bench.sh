#!/usr/bin/env bash
# silo bench: a median speed, a phase split that accounts for the step, contacts and memory per
# grain; --threads reports the speed-up over one thread; the flowing state is prepared once, cached, and loaded the second time; --write-state
# writes every grain; --tile and --stack time wider and taller silos, and both at once; --two-steps on and off count
# the same contacts; bad input is refused with the reason.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$tmp"
echo '{"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 300}, "filling": {"max_settle_time": 10},
       "time": {"transient": 1}}' > small.json
"$silo" bench small.json --steps 300 --repeats 3 --json --cache cache > first.json 2> first.log || fail "bench: $(cat first.log)"
"$silo" bench small.json --steps 300 --repeats 3 --json --cache cache --write-state state.csv > second.json || fail "second bench"
/usr/bin/python3 - first.json second.json << 'PY' || fail "bench report"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["flowing_state"]["loaded"] is False and a["flowing_state"]["seconds"] > 0, a["flowing_state"]
assert b["flowing_state"]["loaded"] is True, "the cached state was prepared again"
for r in (a, b):
    v = r["particle_steps_per_second"]
    assert r["particle_steps_per_second_min"] <= v <= r["particle_steps_per_second_max"], "median outside min..max"
    assert len(r["particle_steps_per_second_all"]) == 3
    share = sum(p["fraction"] for p in r["phases"].values())
    assert 0.9 < share <= 1.0001, f"the phases account for {share} of the step"
    assert r["contacts_per_grain"] > 0.5, r["contacts_per_grain"]  # a dense, flowing packing
    assert 50 < r["backend_bytes_per_grain"] < 1000, r["backend_bytes_per_grain"]
    # a Verlet list is rebuilt now and then in a flowing silo, not at every step (reordering the
    # grains renames it: in these 300 steps it may need no rebuild at all)
    assert 0 <= r["neighbour_rebuilds_per_100_steps"] < 50, r["neighbour_rebuilds_per_100_steps"]
    assert r["grains"] == 300 and r["scenario"]["grains"]["count"] == 300
PY
[[ $(wc -l < state.csv) -eq 301 ]] || fail "--write-state: expected 300 grains and a header"
"$silo" bench small.json --steps 100 --repeats 1 --cache cache | grep -q "^particle-steps/s per copy: median" || fail "text report"
# --threads 2: one-thread repetitions alternate with the two-thread ones, and the ratio is reported.
"$silo" bench small.json --steps 100 --repeats 2 --threads 2 --json --cache cache > threads.json || fail "--threads 2"
/usr/bin/python3 -c "
import json; r = json.load(open('threads.json'))
assert r['threads'] == 2 and len(r['speedup_over_one_thread_all']) == 2, r
assert r['speedup_over_one_thread'] > 0, r" || fail "--threads 2: no speed-up reported"
# Each thread's time on its pairs a step: none for 300 grains (too few for a team), one entry per
# thread for 1500 (5 copies side by side).
"$silo" bench small.json --steps 50 --repeats 1 --tile 5 --threads 2 --json --cache cache > balance.json || fail "--tile 5 --threads 2"
/usr/bin/python3 -c "
import json; a, b = json.load(open('threads.json')), json.load(open('balance.json'))
assert a['thread_pair_ms_per_step'] == [], a['thread_pair_ms_per_step']
t = b['thread_pair_ms_per_step']
assert len(t) == 2 and min(t) > 0 and max(t) / min(t) < 3, t" || fail "--threads 2: no thread balance reported"
# --tile 3 and --stack 3: three copies side by side (a 3x wider silo) or one above the other (as
# wide), each but the flowing one on a closed base or floor: the same grains, the same packings.
"$silo" bench small.json --steps 100 --repeats 1 --tile 3 --json --cache cache > tile.json || fail "--tile 3"
"$silo" bench small.json --steps 100 --repeats 1 --stack 3 --json --cache cache > stack.json || fail "--stack 3"
/usr/bin/python3 - tile.json stack.json << 'PY' || fail "--tile / --stack report"
import json, sys
t, s = (json.load(open(f)) for f in sys.argv[1:3])
assert t["tile"] == 3 and s["stack"] == 3, (t["tile"], s["stack"])
assert 600 < t["grains"] <= 900 and s["grains"] == t["grains"], (t["grains"], s["grains"])
assert t["scenario"]["silo"]["width"] == 36 and s["scenario"]["silo"]["width"] == 12
assert s["scenario"]["grains"]["count"] == s["grains"]
# The resting copies keep their bottom layer on the closed base or floor: the packing stays dense
# (1.48 contacts per grain in the one flowing silo; 1.05 when the bottom layers were left out and
# the copies hung above their supports), and a floor holds a stacked copy as the base holds a
# tiled one (floors moved out of the silo: 1.08 against 1.56).
assert t["contacts_per_grain"] > 1.3, t["contacts_per_grain"]
assert abs(s["contacts_per_grain"] / t["contacts_per_grain"] - 1) < 0.1, (s["contacts_per_grain"], t["contacts_per_grain"])
assert abs(s["wall_contacts_per_grain"] / t["wall_contacts_per_grain"] - 1) < 0.1, (s["wall_contacts_per_grain"], t["wall_contacts_per_grain"])
PY
# Both: three rows of three copies, a 3x wider and 3x taller silo, the floors across its width.
"$silo" bench small.json --steps 100 --repeats 1 --tile 3 --stack 3 --json --cache cache > both.json || fail "--tile 3 --stack 3"
/usr/bin/python3 - tile.json both.json << 'PY' || fail "--tile with --stack report"
import json, sys
t, b = (json.load(open(f)) for f in sys.argv[1:3])
assert b["tile"] == 3 and b["stack"] == 3 and b["scenario"]["silo"]["width"] == 36
assert 2.9 * t["grains"] < b["grains"] < 3 * t["grains"], (b["grains"], t["grains"])  # the upper rows' middle copies rest too
assert abs(b["contacts_per_grain"] / t["contacts_per_grain"] - 1) < 0.1, (b["contacts_per_grain"], t["contacts_per_grain"])
PY
# --two-steps on/off: the sweeps take two steps or one, the counts the same (the same bits); auto
# leaves a 300-grain silo at one step a sweep.
for m in on off auto; do
  "$silo" bench small.json --steps 100 --repeats 1 --two-steps $m --json --cache cache > two_$m.json || fail "--two-steps $m"
done
/usr/bin/python3 - two_on.json two_off.json two_auto.json << 'PY' || fail "--two-steps report"
import json, sys
on, off, auto = (json.load(open(f)) for f in sys.argv[1:4])
assert on["two_steps"] == "on" and on["steps_taken_two_a_sweep"] > 50, on["steps_taken_two_a_sweep"]
assert off["steps_taken_two_a_sweep"] == 0 and auto["steps_taken_two_a_sweep"] == 0, (off["steps_taken_two_a_sweep"], auto["steps_taken_two_a_sweep"])
for k in ("contacts_per_grain", "wall_contacts_per_grain", "neighbour_rebuilds_per_100_steps"):
    assert on[k] == off[k], (k, on[k], off[k])
PY
out=$("$silo" bench small.json --two-steps twice 2>&1); rc=$?
[[ $rc -ne 0 && $out == *"--two-steps"* ]] || fail "--two-steps twice: rc $rc: $out"
out=$("$silo" bench small.json --backend nonsense 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"unknown backend"* ]] || fail "unknown backend: rc $rc: $out"
echo '{"scene": {"grains": [{"x": 0, "y": 1}]}, "time": {"duration": 0.01}}' > scene.json
out=$("$silo" bench scene.json 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"explicit scene"* ]] || fail "explicit scene: rc $rc: $out"
echo ok
