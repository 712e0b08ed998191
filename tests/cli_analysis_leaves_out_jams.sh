#!/usr/bin/env bash
# silo analyze on a sweep where some members jam: the jammed members are named and left out of
# the profiles and fits, a configuration whose every member jammed is left out and said to be,
# and a member is named by its configuration without mixing the two up.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$tmp"
echo '{"name": "jam", "silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 200}, "filling": {"max_settle_time": 3},
       "time": {"transient": 1, "duration": 2, "jam_after": 1}, "ensemble": {"members": 4}, "sampling": {"field_top": 0}}' > base.json
echo '{"name": "jam", "base": "base.json", "outlet_widths": [1.5, 2.2, 2.6, 5], "e": [0]}' > jam.sweep.json
"$silo" sweep jam.sweep.json --out sw --threads 2 --quiet || fail "sweep"
out=$("$silo" analyze sw 2>&1) || fail "analyze: $out"
/usr/bin/python3 - sw << 'PY' || fail "the analysis does not account for the jams"
import glob, json, os, sys
d = sys.argv[1]
fits = json.load(open(f"{d}/fits.json"))
want_members, want_configs = [], []
for s in sorted(glob.glob(f"{d}/D*_e0/summary.json")):
    name = os.path.basename(os.path.dirname(s))
    per = json.load(open(s))["per_member"]
    jammed = [m["member"] for m in per if m["jammed"]]
    if len(jammed) == len(per):
        want_configs.append(name)
    else:
        want_members += [f"configuration {name}, member {k}" for k in jammed]
assert want_configs, "no configuration jammed whole: the test needs one"
assert sorted(fits["jammed_members_left_out"]) == sorted(want_members), (fits["jammed_members_left_out"], want_members)
assert sorted(fits["missing"]) == sorted(f"{c} (every member jammed)" for c in want_configs), fits["missing"]
assert fits["configurations"] == 4 - len(want_configs), fits["configurations"]
for f in fits["stationarity"]["not_stationary"]:
    assert f.startswith("configuration "), f
PY
grep -q "every member jammed" sw/report.md || fail "report.md does not say which configuration jammed"
exit 0
