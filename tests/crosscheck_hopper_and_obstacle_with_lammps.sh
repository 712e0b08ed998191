#!/usr/bin/env bash
# silo crosscheck --backends native,lammps on a small hopper (walls at 30 degrees from the
# vertical: LAMMPS' tilted prisms) and on a small flat silo with a fixed disc above the outlet
# (a cylinder region): the member-level test agrees (exit 0). With the LAMMPS hopper at 60
# degrees it disagrees (exit 4): the test sees the geometry. Skips without lmp (77) unless
# SILO_REQUIRE_LAMMPS=1 (CI).
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
source "$(dirname "$0")/lammps_crosscheck_preamble.sh"
small='"grains": {"count": 200}, "filling": {"max_settle_time": 1}, "time": {"transient": 1, "duration": 4},
       "ensemble": {"members": 8}'
echo "{$small, \"silo\": {\"width\": 12, \"outlet\": {\"width\": 5}, \"hopper\": {\"angle\": 30}}}" > "$tmp/hopper.json"
echo "{$small, \"silo\": {\"width\": 12, \"outlet\": {\"width\": 5}, \"obstacles\": [{\"x\": 0.5, \"y\": 4, \"diameter\": 2}]}}" \
  > "$tmp/obstacle.json"

crosscheck hopper hopper 0
grep -q "^region hopper_left prism .* side out" "$tmp/hopper/lammps/lammps_runs/member_0000/flow.in" || fail "no hopper prism in flow.in"
mkdir -p "$tmp/hopper60" && cp -r "$tmp/hopper/native" "$tmp/hopper60/"
crosscheck hopper hopper60 4 --second-set silo.hopper.angle=60

crosscheck obstacle obstacle 0
grep -q "^region obstacle_0 cylinder z 0.5 4 1 " "$tmp/obstacle/lammps/lammps_runs/member_0000/flow.in" || fail "no obstacle cylinder"
echo ok
