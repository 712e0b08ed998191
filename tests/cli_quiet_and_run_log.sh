#!/usr/bin/env bash
# --quiet prints nothing but errors, on every subcommand; every results folder keeps a run.log
# of what was printed, --quiet or not; commands that read a results folder refuse a folder of
# the wrong kind with exit 2; --resume refuses options that contradict the folder's run.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$tmp"
echo '{"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 200}, "filling": {"max_settle_time": 1},
       "time": {"transient": 0.5, "duration": 1}, "ensemble": {"members": 2}}' > small.json
echo '{"name": "tiny", "base": "small.json", "outlet_widths": [4, 5], "e": [0]}' > tiny.json

quiet() {  # quiet ARGS...: runs silo ARGS --quiet, which must succeed and print nothing
  out=$("$silo" "$@" --quiet 2>&1) || fail "'silo $* --quiet' failed: $out"
  [[ -z $out ]] || fail "'silo $* --quiet' printed: $out"
}
quiet run small.json --out run --dump 200 --threads 2
quiet validate small.json
# keys prints the list it is asked for and nothing else: it has no --quiet.
out=$("$silo" keys --quiet 2>&1); [[ $? -eq 2 ]] && grep -q "unknown option '--quiet'" <<<"$out" || fail "keys --quiet: $out"
quiet sweep tiny.json --out sweep --threads 2
quiet sweep tiny.json --out sweep --plan --speed 5e7
quiet task tiny.json --out sweep --index 0
quiet reduce tiny.json --out sweep
quiet analyze sweep
quiet plot run
quiet verify "$src/scenarios/verification/oblique_impact_wall.json" --step 30 --out verify
quiet crosscheck small.json --set ensemble.members=4 --out cc --threads 2
quiet bench small.json --steps 100 --repeats 1 --cache cache
quiet study accuracy small.json --plan
if command -v ffmpeg > /dev/null; then quiet movie run --height 64; fi
# A warning is silenced too, and still lands in run.log.
quiet run small.json --set sampling.profile_height=1000 --out nothing_sampled

# run.log: the invocation, then everything printed, even under --quiet.
for dir in run sweep verify cc nothing_sampled; do
  [[ -s $dir/run.log ]] || fail "$dir has no run.log"
  grep -q "^== .*silo .*--quiet" "$dir/run.log" || fail "$dir/run.log does not start with the command line: $(head -2 "$dir/run.log")"
done
grep -q "^summary: run/summary.json" run/run.log || fail "run/run.log lacks what run printed: $(cat run/run.log)"
grep -q "^\[silo\] done in" run/run.log || fail "run/run.log lacks the progress: $(cat run/run.log)"
grep -q "^figure: run/figures/profile" run/run.log || fail "plot's output is not in run/run.log"
grep -q "^silo: warning: .*lies above the fill" nothing_sampled/run.log || fail "the warning is not in run.log: $(cat nothing_sampled/run.log)"
grep -q "^== .* analyze sweep" sweep/run.log || fail "analyze did not log into the sweep's run.log"
# A second command appends; the first one's lines stay.
"$silo" run small.json --out run --threads 2 > /dev/null 2>&1 || fail "rerun into run"
[[ $(grep -c "^== .* run small.json" run/run.log) -eq 2 ]] || fail "run.log should hold both runs: $(grep "^== " run/run.log)"
grep -q "^== .* plot run" run/run.log || fail "the plot between them is gone from run.log"
# Errors are never silenced, and land in the log.
out=$("$silo" run --resume run --backend box2d --quiet 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "--resume with another backend exited $rc"
grep -qF "that run uses backend native, not --backend box2d" <<<"$out" || fail "--resume with another backend said: $out"

# Wrong folders for the commands that read results: exit 2, the reason named.
mkdir empty
expect_exit2 "no such folder" analyze missing
expect_exit2 "it has no sweep.json or summary.json" analyze empty
expect_exit2 "it has no sweep.json or summary.json" plot empty
expect_exit2 "it has no dump/grains.pvd" movie sweep
expect_exit2 "no such folder" movie missing
expect_exit2 "--out run2 names another" run --resume run --out run2
[[ ! -e empty/run.log ]] || fail "a refused command wrote a run.log"
exit 0
