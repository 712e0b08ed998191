#!/usr/bin/env bash
# silo crosscheck --backends native,lammps on a small hopper (walls at 30 degrees from the
# vertical: LAMMPS' tilted prisms) and on a small flat silo with a fixed disc above the outlet
# (a cylinder region): the member-level test agrees (exit 0). With the LAMMPS hopper at 60
# degrees it disagrees (exit 4): the test sees the geometry. Skips without lmp (77) unless
# SILO_REQUIRE_LAMMPS=1 (CI).
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
if ! command -v lmp > /dev/null; then
  [[ ${SILO_REQUIRE_LAMMPS:-0} == 1 ]] && fail "no lmp, and SILO_REQUIRE_LAMMPS=1 (CI) requires it"
  echo "SKIP: no lmp (apt-get install lammps python3-lammps)"
  exit 77
fi
small='"grains": {"count": 200}, "filling": {"max_settle_time": 1}, "time": {"transient": 1, "duration": 4},
       "ensemble": {"members": 8}'
echo "{$small, \"silo\": {\"width\": 12, \"outlet\": {\"width\": 5}, \"hopper\": {\"angle\": 30}}}" > "$tmp/hopper.json"
echo "{$small, \"silo\": {\"width\": 12, \"outlet\": {\"width\": 5}, \"obstacles\": [{\"x\": 0.5, \"y\": 4, \"diameter\": 2}]}}" \
  > "$tmp/obstacle.json"

# crosscheck NAME OUT EXPECTED_EXIT [--second-set ...]: the report's verdict and p, one line.
crosscheck() {
  local name=$1 out=$2 expected=$3; shift 3
  local text rc
  text=$("$silo" crosscheck "$tmp/$name.json" --backends native,lammps --out "$tmp/$out" --threads 2 "$@" 2>&1); rc=$?
  [[ $rc -eq $expected ]] || fail "$name $*: exit $rc, expected $expected: $text"
  /usr/bin/python3 -c "import json, sys; r = json.load(open(sys.argv[1])); t = r['member_test']
print(f\"{sys.argv[2]}: {r['verdict']}, p = {t['p_value']:.3g}, Q {r['comparison']['discharge_rate_relative_difference']:+.3f}\")" \
    "$tmp/$out/crosscheck.json" "$out" || fail "$out: the report"
}

crosscheck hopper hopper 0
grep -q "^region hopper_left prism .* side out" "$tmp/hopper/lammps/lammps_runs/member_0000/flow.in" || fail "no hopper prism in flow.in"
mkdir -p "$tmp/hopper60" && cp -r "$tmp/hopper/native" "$tmp/hopper60/"
crosscheck hopper hopper60 4 --second-set silo.hopper.angle=60

crosscheck obstacle obstacle 0
grep -q "^region obstacle_0 cylinder z 0.5 4 1 " "$tmp/obstacle/lammps/lammps_runs/member_0000/flow.in" || fail "no obstacle cylinder"
echo ok
