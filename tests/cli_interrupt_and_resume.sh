#!/usr/bin/env bash
# Nothing is lost from the command line: SIGINT and SIGTERM checkpoint and exit (130, 143),
# `silo run --resume DIR` then ends with the profile an uninterrupted run writes, byte for byte;
# a folder holding another run's results is refused and left untouched.
source "$(dirname "$0")/cli_preamble.sh" "$@"

echo '{"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 300},
       "filling": {"max_settle_time": 1}, "time": {"transient": 2, "duration": 3},
       "ensemble": {"members": 2}}' > "$tmp/small.json"

"$silo" run "$tmp/small.json" --out "$tmp/straight" --threads 2 --quiet > /dev/null || fail "uninterrupted run failed"

interrupt_and_resume() {  # SIGNAL EXPECTED_RC
  local dir="$tmp/run_$1"
  "$silo" run "$tmp/small.json" --out "$dir" --threads 2 --checkpoint-steps 1000 > /dev/null 2> "$tmp/err" &
  local pid=$!
  for _ in $(seq 1 200); do [[ -n "$(ls "$dir/checkpoints" 2>/dev/null)" ]] && break; sleep 0.05; done
  kill "-$1" "$pid"
  wait "$pid"; local rc=$?
  [[ $rc -eq $2 ]] || fail "SIGNAL $1: exit $rc, wanted $2: $(cat "$tmp/err")"
  grep -q "continue with: silo run --resume" "$tmp/err" || fail "SIGNAL $1: no resume hint: $(cat "$tmp/err")"
  [[ ! -e "$dir/profile.csv" ]] || fail "SIGNAL $1: an interrupted run wrote a final profile"
  "$silo" run --resume "$dir" --threads 2 --quiet > /dev/null || fail "resume after $1 failed"
  cmp -s "$tmp/straight/profile.csv" "$dir/profile.csv" || fail "resumed profile differs after $1"
  grep -q '"members_resumed_from_checkpoint": [12]' "$dir/summary.json" || fail "after $1 nothing was resumed"
}
interrupt_and_resume INT 130
interrupt_and_resume TERM 143

# Another run into a folder that holds results: refused, nothing touched.
before=$(md5sum "$tmp/straight"/*.csv "$tmp/straight"/*.json)
out=$("$silo" run "$tmp/small.json" --set contact.friction=0.3 --out "$tmp/straight" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "a different run into a used folder exited $rc: $out"
grep -qF "holds the results of a different run" <<<"$out" || fail "unexpected message: $out"
[[ "$before" == "$(md5sum "$tmp/straight"/*.csv "$tmp/straight"/*.json)" ]] || fail "the used folder was modified"

# The same run again into its folder reuses every member and rewrites the same profile.
"$silo" run "$tmp/small.json" --out "$tmp/straight" --quiet > /dev/null || fail "rerun failed"
grep -q '"members_reused": 2' "$tmp/straight/summary.json" || fail "rerun recomputed finished members"
echo "ok"
