#!/usr/bin/env bash
# The cross-check harness: native and box2d agree on a small silo (exit 0), and the harness
# reports disagreement (exit 4) when the physics differs: friction 0 for the second run; against
# Box2D's rigid solver it reports the distance without a verdict (exit 0).
source "$(dirname "$0")/cli_preamble.sh" "$@"
echo '{"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200}, "filling": {"max_settle_time": 1},
       "time": {"transient": 0.5, "duration": 2}, "ensemble": {"members": 4}}' > "$tmp/small.json"
out=$("$silo" crosscheck "$tmp/small.json" --out "$tmp/same" --threads 2 2>/dev/null); rc=$?
[[ $rc -eq 0 ]] || fail "native vs box2d: exit $rc: $out"
grep -q '"agree": true' "$tmp/same/crosscheck.json" || fail "report does not say agree"
[[ -s "$tmp/same/native/profile.csv" && -s "$tmp/same/box2d/profile.csv" ]] || fail "per-backend results missing"
grep -q '"particle_steps_per_second"' "$tmp/same/crosscheck.json" || fail "no speeds in the report"
# Independent seeds by default, a member-level test and the detectable differences in the report.
/usr/bin/python3 - "$tmp/same" << 'PY' || fail "the report lacks the member-level statistics"
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/crosscheck.json"))
seeds = [json.load(open(f"{d}/{b}/summary.json"))["seeds"]["ensemble_seed"] for b in ("native", "box2d")]
assert seeds[0] != seeds[1], seeds
t = r["member_test"]
assert t["relabellings"] == 70 and t["exhaustive"] and 0 < t["p_value"] <= 1, t
mdd = r["minimum_detectable_difference"]
assert all(mdd[k] > 0 for k in ("Q", "vy", "phi")), mdd
assert r["verdict"] == "agree", r["verdict"]
PY
# Paired: the same seeds; 4 pairs can never reject at 5%, and the harness says so (exit 6).
out=$("$silo" crosscheck "$tmp/small.json" --paired --out "$tmp/paired" --threads 2 2>/dev/null); rc=$?
[[ $rc -eq 6 ]] && grep -q "TOO WEAK TO TELL" <<<"$out" && grep -q "smallest p-value 0.125" <<<"$out" || fail "paired, 4 members: exit $rc: $out"
# An effect below what the comparison can detect: too weak, not "agree".
# (--detect asks another question of the same runs: into the same folder, they are reused.)
out=$("$silo" crosscheck "$tmp/small.json" --detect Q=2% --out "$tmp/same" --threads 2 2>/dev/null); rc=$?
[[ $rc -eq 6 ]] && grep -q "cannot detect Q 2% (detectable: " <<<"$out" || fail "--detect Q=2%: exit $rc: $out"
/usr/bin/python3 -c "import json, sys; d = json.load(open(sys.argv[1]))['inputs']['detect']; assert d == {'Q': 0.02}, d" \
  "$tmp/same/crosscheck.json" || fail "crosscheck.json's inputs do not record --detect Q=2% as 0.02"
# The same effect as a fraction is the same question; a bare number above 1 is refused, not read as a fraction.
out=$("$silo" crosscheck "$tmp/small.json" --detect Q=0.02 --out "$tmp/same" --threads 2 2>/dev/null); rc=$?
[[ $rc -eq 6 ]] && grep -q "cannot detect Q 2% (detectable: " <<<"$out" || fail "--detect Q=0.02: exit $rc: $out"
out=$("$silo" crosscheck "$tmp/small.json" --detect Q=5 --out "$tmp/same" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q "write Q=5% for 5%, or Q=0.05" <<<"$out" || fail "--detect Q=5: exit $rc: $out"
# Interrupted, a crosscheck checkpoints its running members and says so (exit 130); each side is
# a run folder that silo run --resume continues, and the same crosscheck then reuses them.
echo '{"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200}, "filling": {"max_settle_time": 1},
       "time": {"transient": 0.5, "duration": 60}, "ensemble": {"members": 2}}' > "$tmp/long.json"
out=$(timeout --preserve-status -s INT 2 "$silo" crosscheck "$tmp/long.json" --out "$tmp/int" --threads 2 2>&1); rc=$?
[[ $rc -eq 130 ]] && grep -q "interrupted: .* the running ones checkpointed" <<<"$out" || fail "an interrupted crosscheck: exit $rc: $out"
ls "$tmp"/int/*/checkpoints/member_*.ckpt > /dev/null 2>&1 || fail "the interrupted crosscheck left no checkpoint"
side=$(dirname "$(dirname "$(ls "$tmp"/int/*/checkpoints/member_*.ckpt | head -1)")")
"$silo" run --resume "$side" --quiet --threads 2 || fail "silo run --resume $side"
[[ -s $side/profile.csv ]] || fail "the resumed side wrote no profile"
out=$("$silo" crosscheck "$tmp/long.json" --out "$tmp/int" --threads 2 2>&1); rc=$?
[[ $rc -eq 6 ]] || fail "the continued crosscheck: exit $rc: $out"
# More small scenes through the harness: an outlet against the right wall (s = 0), and
# monodisperse frictionless grains with elastic walls.
for variant in "silo.outlet.gap_to_right_wall=0" "grains.polydispersity=0 contact.friction=0 walls.restitution=1"; do
  sets=(); for kv in $variant; do sets+=(--set "$kv"); done
  name=$(echo "$variant" | tr -c 'a-z0-9' _)
  out=$("$silo" crosscheck "$tmp/small.json" "${sets[@]}" --out "$tmp/$name" --threads 2 2>/dev/null); rc=$?
  [[ $rc -eq 0 ]] || fail "native vs box2d ($variant): exit $rc: $out"
done
out=$("$silo" crosscheck "$tmp/small.json" --backends native --second-set contact.friction=0 --out "$tmp/diff" --threads 2 2>/dev/null); rc=$?
[[ $rc -eq 4 ]] || fail "friction 0.4 vs 0 should disagree (exit 4), got $rc: $out"
grep -q '"agree": false' "$tmp/diff/crosscheck.json" || fail "report does not say disagree"
# Box2D's rigid solver is another model: the harness reports its distance and gives no verdict.
out=$("$silo" crosscheck "$tmp/small.json" --backends native,box2d_rigid --second-set time.dt=0.005 --out "$tmp/rigid" --threads 2 2>/dev/null); rc=$?
[[ $rc -eq 0 ]] || fail "native vs box2d_rigid: exit $rc: $out"
grep -q '"mode": "distance' "$tmp/rigid/crosscheck.json" || fail "rigid report is not a distance"
grep -q '"agree"' "$tmp/rigid/crosscheck.json" && fail "rigid report gives a verdict"
grep -q '"discharge_rate_relative_difference"' "$tmp/rigid/crosscheck.json" || fail "no distance in the rigid report"
echo ok
