#!/usr/bin/env bash
# cmake --install puts silo in bin/, the Python module in lib/python3/dist-packages/ and the
# scenarios, docs and examples under share/silo-dem/;
# the installed silo, run from any folder, finds the installed scenarios by their names.
source "$(dirname "$0")/cli_preamble.sh" "$@"
build=$3
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" 2>&1 || fail "cmake --install: $(tail -3 "$tmp/install.log")"
share=$tmp/prefix/share/silo-dem
for f in bin/silo share/silo-dem/scenarios/demo.json share/silo-dem/scenarios/paper/study.sweep.json \
         share/silo-dem/docs/USER_GUIDE.md share/silo-dem/examples/plot_scaled_profiles.py \
         share/silo-dem/README.md share/silo-dem/LICENSE share/silo-dem/CITATION.cff; do
  [[ -e $tmp/prefix/$f ]] || fail "not installed: $f"
done
installed=$tmp/prefix/bin/silo
mkdir "$tmp/elsewhere" && cd "$tmp/elsewhere"
"$installed" --version | grep -q "^[0-9]\+\.[0-9]\+\.[0-9]\+ (" || fail "--version: $("$installed" --version)"
out=$("$installed" validate demo.json 2>&1) || fail "the installed silo does not find demo.json: $out"
grep -q "using the installed $share/scenarios/demo.json" <<<"$out" || fail "it did not say which file it used: $out"
"$installed" validate scenarios/paper/centric_D10.json > /dev/null 2>&1 || fail "scenarios/paper/centric_D10.json not found"
"$installed" sweep scenarios/paper/quick.sweep.json --plan --speed 5e7 > plan.log 2>&1 || fail "sweep --plan: $(tail -3 plan.log)"
grep -q "of $share/scenarios/paper/centric_D10.json" plan.log || fail "the sweep's base is not the installed one: $(head -2 plan.log)"
"$installed" run demo.json --set grains.count=200 --set silo.width=12 --set silo.outlet.width=4 --set time.transient=0.5 \
  --set time.duration=0.5 --set ensemble.members=1 --set filling.max_settle_time=1 --out tiny --quiet || fail "a tiny run"
[[ -s tiny/profile.csv && -s tiny/run.log ]] || fail "the tiny run wrote no profile"
grep -q "\"scenario_file\": \"$share/scenarios/demo.json\"" tiny/run.json || fail "run.json does not name the installed file"
# The Python module under the prefix, and the installed scenarios found by name from it.
PYTHONPATH=$tmp/prefix/lib/python3/dist-packages /usr/bin/python3 -c "
import silo_dem, os
assert silo_dem.__file__.startswith('$tmp/prefix/lib/python3/dist-packages/silo_dem/'), silo_dem.__file__
s = silo_dem.Scenario.load('demo.json')
assert s.origin == '$share/scenarios/demo.json', s.origin
assert len(silo_dem.load('tiny').profile['vy']) > 0
" || fail "the installed silo_dem does not import, find demo.json or read a run"
# A file here wins over the installed one; a file found nowhere is named in the error.
echo '{"grains": {"count": 321}}' > demo.json
"$installed" validate demo.json | grep -q "grains: 321" || fail "the local demo.json lost to the installed one"
out=$("$installed" validate nowhere.json 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q "nowhere.json: cannot open scenario file" <<<"$out" || fail "a missing file: $rc $out"
exit 0
