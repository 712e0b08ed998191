#!/usr/bin/env bash
# silo crosscheck --backends native,lammps on a small silo: LAMMPS runs the same scenario from its
# decks (the native filling, settling, the outlet, reinsertion, one `run` per deck) and its dumps
# go through the same sampling. From independent seeds the member-level test agrees (exit 0)
# with a stated detectable difference; with friction 0 on the LAMMPS side it disagrees (exit 4),
# so the agreement is not for want of power. The decks stay beside the results, and a rerun
# reuses the finished LAMMPS members. Without lmp it skips (exit 77), saying so; CI sets
# SILO_REQUIRE_LAMMPS=1, and there it fails instead.
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
if ! command -v lmp > /dev/null; then
  [[ ${SILO_REQUIRE_LAMMPS:-0} == 1 ]] && fail "no lmp, and SILO_REQUIRE_LAMMPS=1 (CI) requires it"
  echo "SKIP: no lmp (apt-get install lammps python3-lammps)"
  exit 77
fi
echo '{"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200}, "filling": {"max_settle_time": 1},
       "time": {"transient": 1, "duration": 4}, "ensemble": {"members": 8}}' > "$tmp/small.json"
out=$("$silo" crosscheck "$tmp/small.json" --backends native,lammps --out "$tmp/same" --threads 2 2>&1); rc=$?
[[ $rc -eq 0 ]] || fail "native vs lammps: exit $rc: $out"
/usr/bin/python3 - "$tmp/same" << 'PY' || fail "the report"
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/crosscheck.json"))
assert r["verdict"] == "agree", r["verdict"]
assert r["runs"][1]["lammps"]["version"].startswith("LAMMPS ("), r["runs"][1]
assert r["member_test"]["relabellings"] == 12870, r["member_test"]
mdd = r["minimum_detectable_difference"]
assert 0 < mdd["Q"] < 0.3 and 0 < mdd["vy"] < 0.3, mdd
lammps = json.load(open(d + "/lammps/summary.json"))
assert lammps["backend"] == "lammps", lammps["backend"]
native_seed = json.load(open(d + "/native/summary.json"))["seeds"]["ensemble_seed"]
assert lammps["seeds"]["ensemble_seed"] == native_seed + 1, "independent seeds"
# LAMMPS' grains flowed: discharged and reinserted in every member, as natively.
for m in lammps["per_member"]:
    assert m["discharged"] > 10 and m["grains_reinserted"] > 0, m
print(f"native vs lammps: p = {r['member_test']['p_value']:.3g}, Q {r['comparison']['discharge_rate_relative_difference']:+.3f}, detectable Q {mdd['Q']:.3f}")
PY
for f in grains.data settle.in flow.in reinsert.py settle.log flow.log counts.txt; do
  [[ -s "$tmp/same/lammps/lammps_runs/member_0007/$f" ]] || fail "no $f beside the LAMMPS results"
done
grep -q "^run " "$tmp/same/lammps/lammps_runs/member_0000/flow.in" && [[ $(grep -c "^run " "$tmp/same/lammps/lammps_runs/member_0000/flow.in") -eq 1 ]] ||
  fail "flow.in must hold exactly one run command"
# A rerun into the folder reuses every finished member: LAMMPS is not started again.
rm "$tmp/same/lammps/lammps_runs/member_0000/flow.log"
"$silo" crosscheck "$tmp/small.json" --backends native,lammps --out "$tmp/same" --threads 2 > /dev/null 2>&1 || fail "rerun"
[[ ! -e "$tmp/same/lammps/lammps_runs/member_0000/flow.log" ]] || fail "the rerun ran LAMMPS again"
# Friction 0 in LAMMPS against 0.4 natively: the comparison sees it.
out=$("$silo" crosscheck "$tmp/small.json" --backends native,lammps --second-set contact.friction=0 --second-set walls.friction=0 \
      --out "$tmp/frictionless" --threads 2 2>&1); rc=$?
[[ $rc -eq 4 ]] || fail "friction 0.4 against 0 should disagree (exit 4), got $rc: $out"
# What the decks cannot express is refused before anything runs.
out=$("$silo" crosscheck "$tmp/small.json" --backends native,lammps --set effects.reinsertion=false --out "$tmp/no" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q "effects.reinsertion" <<<"$out" || fail "reinsertion off: exit $rc: $out"
[[ ! -e "$tmp/no/native" ]] || fail "the native side ran before the refusal"
echo ok
