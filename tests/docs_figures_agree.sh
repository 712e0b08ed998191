#!/usr/bin/env bash
# The figures the docs state about the program agree with the program and with each other: the
# slow tests' count is not written down (ctest -L slow says it), the quick tier's cost is the
# measured one wherever it is stated, its widths are the file's, the demo's time is the one its
# scenario states, and the dump's file types are the ones it writes.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$src"
! grep -qE "[0-9]+ slow (ones|tests)" README.md docs/*.md || fail "a count of slow tests is written down: $(grep -nE '[0-9]+ slow (ones|tests)' README.md docs/*.md)"
# The quick tier: one cost, the measured one in docs/QUICK_TIER.md's record.
measured=$(sed -n 's/^\*\*Cost.\*\* \([0-9.]*\) CPU-hours.*/\1/p' docs/QUICK_TIER.md)
[[ -n $measured ]] || fail "docs/QUICK_TIER.md records no measured cost"
rounded=$(printf '%.1f' "$measured")
for f in README.md docs/QUICK_TIER.md scenarios/paper/quick.sweep.json; do
  grep -q "$rounded CPU-hours" "$f" || fail "$f does not state the quick tier's measured $rounded CPU-hours"
done
! grep -qE "about (3 CPU|an hour)" README.md docs/QUICK_TIER.md scenarios/paper/quick.sweep.json || fail "an old quick-tier cost is still stated"
# Its outlet widths for the s runs, as the file has them and the user guide says.
widths=$(/usr/bin/python3 -c "
import json; g = [x for x in json.load(open('scenarios/paper/quick.sweep.json'))['groups'] if 's' in x][0]
print(', '.join(str(int(w)) for w in g['outlet_widths']))")
grep -q "D = $widths x s = " docs/USER_GUIDE.md || fail "docs/USER_GUIDE.md's quick tier does not say D = $widths for the s runs"
# The demo's time: the scenario's own statement, in the README and setup.sh.
grep -q "About a minute on 2 cores" scenarios/demo.json || fail "scenarios/demo.json does not state its time"
grep -q "runs scenarios/demo.json (about a minute on 2 cores)" README.md || fail "README states another time for the demo"
grep -q "scenarios/demo.json (about a minute on 2 cores)" setup.sh || fail "setup.sh states another time for the demo"
# The dump's file types: those src/sim/vtk_output.cpp writes.
for ext in $(grep -o '"\.vt[a-z]"' src/sim/vtk_output.cpp | tr -d '"' | sort -u); do
  grep -q "$ext" docs/RESULTS.md || fail "docs/RESULTS.md does not name the dump's $ext files"
done
! grep -q "\.vtu" docs/RESULTS.md || fail "docs/RESULTS.md names .vtu files, which the dump does not write"
exit 0
