#!/usr/bin/env bash
# A sweep on a real Slurm: a single-node Slurm (slurmctld, slurmd, munge on localhost, started by
# tests/slurm/start_slurm.sh) runs a tiny sweep submitted by silo sweep --slurm --submit as job
# arrays; one flow task is cancelled midway (it checkpoints on SIGTERM) and requeued by hand (it
# continues from its checkpoint); the dependent reduce job writes the per-configuration results,
# and they equal those of the same sweep run locally, bit for bit but for the timings.
# Exit 77 (ctest: skipped) only when Slurm cannot start here, with the reason; with
# SILO_REQUIRE_SLURM=1 (CI) that is a failure.
source "$(dirname "$0")/cli_preamble.sh" "$@"
state=$tmp/slurm
fail() {
  echo "FAIL: $*"
  for f in "$tmp"/cluster/slurm/logs/*.log; do [[ -f $f ]] && { echo "--- $f"; tail -5 "$f"; }; done
  exit 1
}
if ! conf=$("$src/tests/slurm/start_slurm.sh" "$state" 2> "$tmp/why"); then
  reason=$(cat "$tmp/why")
  rm -rf "$tmp"
  # CI sets SILO_REQUIRE_SLURM=1: there the test must run, not skip.
  [[ ${SILO_REQUIRE_SLURM:-0} == 1 ]] && { echo "FAIL: Slurm cannot start: $reason"; exit 1; }
  echo "SKIP: Slurm cannot start here: $reason"
  exit 77
fi
export SLURM_CONF=$conf
trap '"$src/tests/slurm/stop_slurm.sh" "$state"; rm -rf "$tmp"' EXIT
cd "$tmp"
echo '{"silo": {"width": 24, "outlet": {"width": 5}}, "grains": {"count": 300}, "filling": {"max_settle_time": 2},
       "time": {"transient": 0.5, "duration": 120}, "ensemble": {"members": 2}}' > small.json
echo '{"name": "tiny", "base": "small.json", "outlet_widths": [4, 5], "e": [0]}' > tiny.json

# The plan: 2 settle tasks, then 4 flow tasks, with the cost.
"$silo" sweep tiny.json --plan --speed 1e7 > plan.log || fail "plan"
grep -q '^tasks: 6 (2 settle, 4 flow), 0 done' plan.log || fail "plan: $(tail -2 plan.log)"
grep -q '^     2  D4_e0 member 0' plan.log || fail "plan does not list task 2 as D4_e0 member 0"

# Submit (the time limits come from a calibration on this machine).
"$silo" sweep tiny.json --out cluster --slurm --submit --max-running 2 > submit.log 2>&1 || fail "submit: $(cat submit.log)"
grep -q '#SBATCH --array=2-5%2' cluster/slurm/flow.sbatch || fail "flow array: $(grep array cluster/slurm/flow.sbatch)"
grep -q '#SBATCH --time=' cluster/slurm/flow.sbatch || fail "no time limit"
flow=$(awk '$1 == "flow" {print $2}' cluster/slurm/jobs.txt)
reduce=$(awk '$1 == "reduce" {print $2}' cluster/slurm/jobs.txt)
[[ -n $flow && -n $reduce ]] || fail "job ids missing: $(cat cluster/slurm/jobs.txt)"
state_of() { scontrol show job "$1" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }

# Cancel task 2 (D4_e0 member 0) midway: it must leave a checkpoint. A flow task runs 120 time
# units (about 7 s here) so that 2 s is midway: at 40 it finished in under 2 s once the force
# loop was 1.5x faster, and the cancel came too late.
for _ in $(seq 600); do [[ $(state_of "${flow}_2") == RUNNING ]] && break; sleep 0.1; done
[[ $(state_of "${flow}_2") == RUNNING ]] || fail "task 2 never ran (state $(state_of "${flow}_2"))"
sleep 2
scancel "${flow}_2"
for _ in $(seq 300); do [[ $(state_of "${flow}_2") == CANCELLED ]] && break; sleep 0.1; done
[[ $(state_of "${flow}_2") == CANCELLED ]] || fail "task 2 not cancelled (state $(state_of "${flow}_2"))"
[[ -s cluster/D4_e0/checkpoints/member_0000.ckpt ]] || fail "the cancelled task left no checkpoint"
[[ ! -e cluster/D4_e0/members/member_0000.json ]] || fail "the cancelled task finished anyway (cancelled too late)"

# Requeue it (now: Slurm would otherwise hold a requeued job back two minutes).
scontrol requeue "${flow}_2" || fail "requeue refused"
scontrol update JobId="${flow}_2" StartTime=now > /dev/null 2>&1
for _ in $(seq 1800); do [[ $(state_of "$reduce") == COMPLETED || $(state_of "$reduce") == FAILED ]] && break; sleep 0.1; done
[[ $(state_of "$reduce") == COMPLETED ]] || fail "reduce job: $(state_of "$reduce") $(cat cluster/slurm/logs/reduce.log 2> /dev/null)"
grep -q 'continued from its checkpoint' cluster/slurm/logs/flow_2.log || fail "the requeued task did not continue from its checkpoint"
grep -q 'reduce: complete' cluster/slurm/logs/reduce.log || fail "reduce: $(cat cluster/slurm/logs/reduce.log)"
[[ -s cluster/fits.json ]] || fail "the reduce job did not run silo analyze"

# The same sweep locally: the same results.
"$silo" sweep tiny.json --out local --threads 2 --quiet > local.log 2>&1 || fail "local sweep: $(tail -3 local.log)"
"$silo" analyze local > /dev/null 2>&1 || fail "local analyze"
for c in D4_e0 D5_e0; do
  cmp -s local/$c/profile.csv cluster/$c/profile.csv || fail "$c: profile.csv differs from the local run"
  cmp -s local/$c/field.csv cluster/$c/field.csv || fail "$c: field.csv differs from the local run"
done
/usr/bin/python3 - local cluster << 'PY' || fail "summaries or fits differ"
import json, sys
timing = {"wall_seconds", "particle_steps_per_second", "machine_threads", "source"}  # and where the folder is
def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if k not in timing}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j
a, b = sys.argv[1], sys.argv[2]
for f in ["D4_e0/summary.json", "D5_e0/summary.json", "fits.json"]:
    x, y = strip(json.load(open(f"{a}/{f}"))), strip(json.load(open(f"{b}/{f}")))
    if x != y:
        print("differs:", f, [k for k in x if x.get(k) != y.get(k)])
        sys.exit(1)
PY
"$silo" reduce tiny.json --out cluster > reduce_again.log || fail "reduce again"
rm cluster/D5_e0/members/member_0001.json
"$silo" reduce tiny.json --out cluster > partial.log; rc=$?
[[ $rc -eq 5 ]] || fail "reduce with a member missing: rc $rc, expected 5"
grep -q 'D5_e0        1/2 members, missing: 1' partial.log || fail "reduce does not name the missing member: $(cat partial.log)"
grep -q '"members_missing": \[' cluster/D5_e0/summary.json || fail "summary does not list the missing member"
echo "slurm sweep: cancelled task requeued and continued; cluster results equal the local ones"
