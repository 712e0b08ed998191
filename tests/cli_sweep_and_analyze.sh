#!/usr/bin/env bash
# A tiny sweep end to end: silo sweep (outlet widths x e and x s, members settled once and
# shared), silo analyze (fits.json, report.md), silo plot (the figures); groups of grids and
# another backend (box2d) through the same pipeline. A configuration run
# from the shared settled silo equals the same configuration run alone, bit for bit; a rerun
# after deleting one member's result recomputes only that member; bad sweep files are refused.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$tmp"
echo '{"silo": {"width": 24, "outlet": {"width": 5}}, "grains": {"count": 300}, "filling": {"max_settle_time": 2},
       "time": {"transient": 0.5, "duration": 2}, "ensemble": {"members": 2}}' > small.json
echo '{"name": "tiny", "base": "small.json", "outlet_widths": [4, 5, 6], "e": [0, 2], "s": [0, 1, 2, 3, 12]}' > tiny.json

"$silo" sweep tiny.json --out out --threads 2 --quiet > sweep.log 2>&1 || fail "sweep: $(tail -3 sweep.log)"
[[ $(ls -d out/D*_* | wc -l) -eq 21 ]] || fail "expected 21 configuration folders: $(ls out)"
[[ -s out/D5_s1/profile.csv && -s out/D4_e0/summary.json && -s out/sweep.json ]] || fail "results missing"
[[ $(ls out/settled | wc -l) -eq 2 ]] || fail "expected one settled silo per member: $(ls out/settled)"
grep -q '"settled_shared": true' out/D6_s3/summary.json || fail "later configurations do not start from the shared settled silo"
# Finished, --plan has nothing left to cost; without its settled silos nothing needs settling again.
mv out/settled settled.keep
"$silo" sweep tiny.json --out out --plan --speed 5e7 > plan.log 2>&1 || fail "--plan: $(tail -3 plan.log)"
grep -q "^cost left: at most 0 particle-steps = 0 core-hours" plan.log && grep -q "44 done or not needed" plan.log &&
  grep -q "not needed (every member it settles for is done)" plan.log || fail "--plan of a finished sweep: $(tail -4 plan.log)"
mv settled.keep out/settled

# The shared settled silo changes nothing: D5_s2 alone gives the same profile, bit for bit.
/usr/bin/python3 -c "import json; print(json.load(open('out/D5_s2/run.json'))['scenario_text'])" > alone.json
"$silo" run alone.json --out alone --threads 2 --quiet > /dev/null 2>&1 || fail "the configuration alone did not run"
cmp -s alone/profile.csv out/D5_s2/profile.csv || fail "sharing the settled silo changed the result"

# Rerun after deleting one member's result: only that member is computed again.
rm out/D5_e0/members/member_0001.json
"$silo" sweep tiny.json --out out --threads 2 > rerun.log 2>&1 || fail "rerun: $(tail -3 rerun.log)"
grep -q '^tasks: 1 run, 43 already done$' rerun.log || fail "the rerun should compute 1 task of 44: $(grep tasks: rerun.log)"
cmp -s alone/profile.csv out/D5_s2/profile.csv || fail "the rerun changed another configuration's profile"

"$silo" analyze out > analyze.log 2>&1 || fail "analyze: $(tail -3 analyze.log)"
for p in alpha1 alpha2 nu eta beta gamma xi_s0 C_s0 beverloo_C; do
  grep -q "\"$p\"" out/fits.json || fail "fits.json lacks $p"
done
grep -q '| alpha1 | Eq. (7) | 1.88 |' out/report.md || fail "report lacks the parameter table"
grep -q '| s=0 |' out/report.md || fail "report lacks the collapse table"

"$silo" plot out > plot.log 2>&1 || fail "plot: $(tail -3 plot.log)"
for f in velocity_e0 velocity_s parameters_of_s solid_fraction snapshot; do
  [[ -s out/figures/$f.png && -s out/figures/$f.svg && -s out/figures/$f.gp ]] || fail "figure $f missing"
done

# One run's folder (no sweep): its profile, its field and its grains.
"$silo" plot alone > plot_run.log 2>&1 || fail "plot of one run: $(tail -3 plot_run.log)"
for f in profile field snapshot; do
  [[ -s alone/figures/$f.png ]] || fail "one run's figure $f missing: $(cat plot_run.log)"
done
grep -q "skipped velocity_e13" plot.log || fail "plot does not say what it skipped"

# Bad sweep files: a clear error naming the field, exit 2.
echo '{"base": "small.json", "outlet_widths": [4], "e": [0], "eccentricity": [1]}' > bad1.json
echo '{"base": "small.json", "outlet_widths": [4], "e": [11]}' > bad2.json
echo '{"base": "nothere.json", "outlet_widths": [4], "s": [0]}' > bad3.json
for f in bad1 bad2 bad3; do
  out=$("$silo" sweep $f.json --out o_$f 2>&1); rc=$?
  [[ $rc -eq 2 ]] || fail "$f: exit $rc, expected 2: $out"
done
"$silo" sweep bad1.json --out o 2>&1 | grep -q "unknown key 'eccentricity'" || fail "bad1 message"
"$silo" sweep bad2.json --out o 2>&1 | grep -q "configuration D4_e11" || fail "bad2 message does not name the configuration"
# Bad task, reduce and slurm options: the option and the reason, exit 2.
out=$("$silo" task tiny.json --out out --index 44 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"--index 44: sweep tiny has 44 tasks, 0 to 43"* ]] || fail "task index out of range: rc $rc: $out"
out=$("$silo" reduce tiny.json --out nothing_ran_here 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"no sweep.json there"* ]] || fail "reduce of an empty folder: rc $rc: $out"
out=$("$silo" reduce groups_not_written.json --out out 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"cannot open sweep file"* ]] || fail "reduce of a missing sweep file: rc $rc: $out"
out=$("$silo" sweep tiny.json --out out --submit 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"--submit goes with --slurm"* ]] || fail "--submit alone: rc $rc: $out"
out=$("$silo" sweep tiny.json --out out --slurm --speed 1e7 --max-running 0 2>&1); rc=$?
[[ $rc -eq 2 && $out == *"--max-running must be >= 1"* ]] || fail "--max-running 0: rc $rc: $out"
"$silo" reduce tiny.json --out out > reduce.log || fail "reduce of the finished sweep: $(cat reduce.log)"
cmp -s alone/profile.csv out/D5_s2/profile.csv || fail "reduce changed a profile"
# Groups (duplicates run once) and another backend: the same pipeline on box2d.
echo '{"name": "g", "base": "small.json", "backend": "box2d", "set": ["ensemble.members=1"],
       "groups": [{"outlet_widths": [5, 6], "e": [0]}, {"outlet_widths": [5], "e": [0], "s": [1]}]}' > groups.json
"$silo" sweep groups.json --out g --quiet > g.log 2>&1 || fail "groups sweep: $(tail -3 g.log)"
[[ $(ls -d g/D*_* | wc -l) -eq 3 ]] || fail "groups: expected D5_e0, D6_e0, D5_s1: $(ls g)"
grep -q '"backend": "box2d"' g/D5_s1/summary.json || fail "the sweep's backend did not reach its runs"
"$silo" analyze g > /dev/null 2>&1 || fail "analyze of the box2d sweep"
grep -q '"alpha1"' g/fits.json || fail "box2d sweep: no Eq. (7) fit"
# Hopper angles as labelled groups: analyze fits Eqs. (7) and (11) per angle, the paper's
# families from the flat base alone.
echo '{"silo": {"width": 24, "outlet": {"width": 5}}, "grains": {"count": 400}, "filling": {"max_settle_time": 2},
       "time": {"transient": 0.5, "duration": 2}, "ensemble": {"members": 1}}' > hopper_base.json
echo '{"name": "h", "base": "hopper_base.json", "groups": [{"outlet_widths": [5, 6], "e": [0]},
       {"outlet_widths": [5, 6], "e": [0], "set": ["silo.hopper.angle=60"], "label": "hopper60"}]}' > hoppers.json
"$silo" sweep hoppers.json --out h --threads 2 --quiet > h.log 2>&1 || fail "hopper sweep: $(tail -3 h.log)"
[[ -s h/D6_e0_hopper60/profile.csv && -s h/D6_e0/profile.csv ]] || fail "hopper sweep: folders $(ls h)"
"$silo" analyze h > /dev/null 2>&1 || fail "analyze of the hopper sweep"
/usr/bin/python3 -c "import json, sys; f = json.load(open('h/fits.json'))
angles = [r['angle'] for r in f['hopper']]
sys.exit(0 if angles == [90, 60] and f['configurations'] == 2 and all('eq7' in r and 'eq11' in r for r in f['hopper']) else 1)" ||
  fail "fits.json's hopper family: $(head -c 300 h/fits.json)"
grep -q "^| 60 | 5, 6 |" h/report.md || fail "report.md lacks the hopper table"
echo ok
