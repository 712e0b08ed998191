#!/usr/bin/env bash
# The command line turns bad input into a message naming the key, and a non-zero exit.
source "$(dirname "$0")/cli_preamble.sh" "$@"

expect_error() {  # expect_error WANT_TEXT ARGS...
  local want=$1; shift
  out=$("$silo" "$@" 2>&1); rc=$?
  [[ $rc -ne 0 ]] || fail "'$*' exited 0"
  grep -qF -- "$want" <<<"$out" || fail "'$*' said: $out (wanted: $want)"
}

echo '{"silo": {"outlet": {"widht": 10}}}' > "$tmp/typo.json"
expect_error "did you mean 'silo.outlet.width'" validate "$tmp/typo.json"
expect_error "did you mean 'silo.outlet.width'" run "$tmp/typo.json" --out "$tmp/out"
[[ ! -e "$tmp/out" ]] || fail "a refused run wrote results"
printf '{\n "grains": {"count": 10,}\n}\n' > "$tmp/bad.json"
expect_error "bad.json:2:" validate "$tmp/bad.json"
expect_error "cannot open" validate "$tmp/missing.json"
echo '{}' > "$tmp/ok.json"
expect_error "'time.dt'" validate "$tmp/ok.json" --set time.dt=0.1
expect_error "unknown backend" run "$tmp/ok.json" --backend nonsense --out "$tmp/out"
expect_error "unknown key 'grains.cont'" validate "$tmp/ok.json" --set grains.cont=5
expect_error "both given" validate "$tmp/ok.json" --set silo.outlet.center=1 --set silo.outlet.gap_to_right_wall=2
expect_error "must be in (0, 1]" validate "$tmp/ok.json" --set contact.restitution=1.5
expect_error "must be >= 0" validate "$tmp/ok.json" --set contact.friction=-1
expect_error "wider than the silo" validate "$tmp/ok.json" --set silo.outlet.width=50
expect_error "outside the base" validate "$tmp/ok.json" --set silo.outlet.center=20
expect_error "must be a number" validate "$tmp/ok.json" --set grains.diameter='"big"'
# An output folder that cannot be made is refused before any work, exit 2.
touch "$tmp/a_file"
out=$("$silo" run "$tmp/ok.json" --out "$tmp/a_file/results" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "unwritable --out exited $rc: $out"
grep -qF -- "--out: output folder" <<<"$out" || fail "unwritable --out said: $out"
expect_error "no run.json there" run --resume "$tmp"
"$silo" validate "$tmp/ok.json" > /dev/null || fail "a valid scenario was refused"

"$silo" validate "$tmp/ok.json" --set ensemble.members=1 | grep -q "; 1 member: up to" || fail "validate: not '1 member'"
# crosscheck refuses a backend compared with itself, and a folder holding another comparison.
# A run that could produce no result is refused before it starts (exit 2, naming the key), and
# the analysis of a summary without a discharge rate says which file, not a library's error.
expect_exit2 "key 'time.duration' = 0 is shorter than one snapshot" run "$tmp/ok.json" --set time.duration=0 --out "$tmp/zero"
[[ ! -e "$tmp/zero" ]] || fail "a refused run wrote results"
mkdir -p "$tmp/noresult"
echo '{"scenario": {"silo": {"width": 40}}, "discharge_rate": {"value": null}}' > "$tmp/noresult/summary.json"
echo 'x,xhat,vy,vy_stderr,phi,phi_stderr,samples' > "$tmp/noresult/profile.csv"
for cmd in analyze export plot; do
  out=$("$silo" $cmd "$tmp/noresult" 2>&1); rc=$?
  [[ $rc -ne 0 ]] && grep -q "noresult/summary.json: a value silo analyze needs is missing" <<<"$out" && ! grep -q "json.exception" <<<"$out" ||
    fail "$cmd of a summary without a result: exit $rc: $out"
done
# Two runs into one folder: the second is refused while the first writes, naming it.
echo '{"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 200}, "time": {"transient": 1, "duration": 200},
       "ensemble": {"members": 1}}' > "$tmp/long.json"
"$silo" run "$tmp/long.json" --out "$tmp/busy" --threads 1 --quiet & first=$!
for _ in $(seq 50); do [[ -s $tmp/busy/.lock ]] && break; sleep 0.1; done
out=$("$silo" run "$tmp/long.json" --out "$tmp/busy" --threads 1 2>&1); rc=$?
kill -TERM $first; wait $first
[[ $rc -eq 2 ]] && grep -q "is being written by silo run (pid $first)" <<<"$out" || fail "a second run into a busy folder: exit $rc: $out"
# Usage errors name the nearest real subcommand or option; help and messages read as text.
expect_exit2 "unknown subcommand 'runn' (did you mean 'run'?)" runn "$tmp/ok.json"
expect_exit2 "unknown option '--thread' (did you mean '--threads'?)" run "$tmp/ok.json" --thread 1
out=$("$silo" movie "$tmp" --fps 0 2>&1); [[ $? -eq 2 ]] && grep -q "must be a number > 0, got 0" <<<"$out" &&
  ! grep -qE "[0-9]{30}" <<<"$out" || fail "movie --fps 0: $out"
for sub in analyze verify keys bench movie; do
  help=$("$silo" $sub --help)
  ! grep -qE -- "->|\{false\}|\{true\}|OR \{" <<<"$help" || fail "silo $sub --help shows CLI11's internals: $(grep -E -- '->|OR \{|\{false' <<<"$help")"
done
"$silo" verify --help | grep -q -- "--backend.*box2d" || fail "verify --help does not say which backends"
echo '{"contact": {"stiffness": null}}' > "$tmp/null.json"
out=$("$silo" validate "$tmp/null.json" 2>&1); grep -q "got null$" <<<"$out" || fail "a null value: $out"
expect_exit2 "key 'ensemble.seed' must be >= 0, got -1" validate "$tmp/ok.json" --set ensemble.seed=-1
echo '{"name": "s", "base": "ok.json", "set": ["silo.outlet.width=3"], "outlet_widths": [9], "e": [0]}' > "$tmp/grid.sweep.json"
expect_exit2 "'set' has silo.outlet.width=3, but the sweep's grid sets silo.outlet.width" sweep "$tmp/grid.sweep.json" --plan
echo '{"name": "s", "base": "ok.json", "groups": [{"outlet_widths": [9], "e": ["x"]}]}' > "$tmp/words.sweep.json"
out=$("$silo" sweep "$tmp/words.sweep.json" --plan 2>&1); grep -q "words.sweep.json: groups\[0\]: key 'e' must hold numbers" <<<"$out" &&
  ! grep -q ": : " <<<"$out" || fail "a sweep's bad number: $out"
! "$silo" study accuracy "$src/scenarios/accuracy_small.json" --plan | grep -qE "[0-9]\.[0-9]{12,}" || fail "study --plan prints 17 digits"
# ... a comparison of one member a side (it needs the members' scatter), naming the count it needs,
# and an explicit scene, without naming a key the user never wrote.
expect_exit2 "needs at least 2 a side" crosscheck "$tmp/ok.json" --set ensemble.members=1 --out "$tmp/cc1"
echo '{"scene": {"grains": [{"x": 0, "y": 1}], "box": {"left": -2, "right": 2, "bottom": 0, "top": 4}}}' > "$tmp/scene.json"
out=$("$silo" crosscheck "$tmp/scene.json" --out "$tmp/cc_scene" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q "not explicit scenes" <<<"$out" && ! grep -q "ensemble.seed" <<<"$out" || fail "crosscheck of a scene: exit $rc: $out"
expect_exit2 "compares native with itself" crosscheck "$tmp/ok.json" --backends native,native --out "$tmp/cc"
expect_exit2 "compares box2d with itself" crosscheck "$tmp/ok.json" --backends box2d --out "$tmp/cc"
mkdir -p "$tmp/cc_other" && echo '{"inputs": {"backends": ["native", "box2d"], "set": ["grains.count=300"]}}' > "$tmp/cc_other/crosscheck.json"
cp "$tmp/cc_other/crosscheck.json" "$tmp/cc_before.json"
expect_exit2 "holds another cross-check" crosscheck "$tmp/ok.json" --out "$tmp/cc_other"
cmp -s "$tmp/cc_other/crosscheck.json" "$tmp/cc_before.json" || fail "the refused crosscheck touched the earlier report"
# The same key twice in --set is refused, as a duplicate key in a file is.
expect_error "key 'grains.count' is set twice" validate "$tmp/ok.json" --set grains.count=10 --set grains.count=20
# --set of s replaces a file's e (and e a file's s, H a file's N): e = (W - D)/2 - s.
echo '{"silo": {"outlet": {"width": 10, "center": 0}}, "grains": {"count": 500}}' > "$tmp/e.json"
out=$("$silo" validate "$tmp/e.json" --set silo.outlet.gap_to_right_wall=0 2>&1) || fail "--set s over a file's e: $out"
grep -q "e = 15, s = 0" <<<"$out" || fail "--set s did not replace the file's e: $out"
out=$("$silo" validate "$tmp/e.json" --set silo.fill_height=20 2>&1) || fail "--set H over a file's N: $out"
grep -q "fill height ~ 20.0" <<<"$out" || fail "--set H did not replace the file's N: $out"
# Usage errors exit 2 with a short message naming the option: CLI11's own and the range checks.
expect_exit2 "unknown option '--bogus'; silo run --help lists them" run "$tmp/ok.json" --bogus
expect_exit2 "--threads: must be a whole number in [1, 4096], got 0" run "$tmp/ok.json" --threads 0
expect_exit2 "--threads: must be a whole number in [1, 4096], got -2" sweep "$tmp/ok.json" --threads -2
expect_exit2 "--dump: must be in [1" run "$tmp/ok.json" --dump 0
expect_exit2 "--every requires --trajectory" run "$tmp/ok.json" --every 5
expect_exit2 "--checkpoint-steps: must be in [0" run "$tmp/ok.json" --checkpoint-steps -1
# Every time key has an upper bound; a run that samples nothing says so.
expect_exit2 "at most 1e+13 steps are allowed" run "$tmp/ok.json" --set time.duration=1e300 --out "$tmp/never"
[[ ! -e "$tmp/never" ]] || fail "a refused run wrote its folder"
expect_exit2 "the run would sample nothing" validate "$tmp/ok.json" --set time.duration=0
# A scenario that is a directory, a FIFO or unreadable is refused with the reason, without hanging.
expect_exit2 "(it is a directory)" validate "$tmp"
mkfifo "$tmp/fifo.json"
out=$(timeout 10 "$silo" validate "$tmp/fifo.json" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "a FIFO as the scenario exited $rc (124: it hung): $out"
grep -qF "not a regular file" <<<"$out" || fail "a FIFO as the scenario said: $out"
expect_exit2 "(Not a directory)" validate "$tmp/a_file/x.json"
expect_exit2 "(it is a directory)" sweep "$tmp" --plan
# A filling cut short by filling.max_settle_time warns, on stderr and in summary.json.
echo '{"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 200}, "filling": {"max_settle_time": 0.3},
       "time": {"transient": 0.5, "duration": 1.5}, "ensemble": {"members": 1}}' > "$tmp/unsettled.json"
out=$("$silo" run "$tmp/unsettled.json" --out "$tmp/unsettled" 2>&1) || fail "the unsettled run failed: $out"
grep -q "warning: member 0: filling.max_settle_time = 0.3 was reached before the grains settled" <<<"$out" ||
  fail "no warning on stderr for a filling that did not settle: $out"
grep -q "was reached before the grains settled" "$tmp/unsettled/summary.json" || fail "no warning in summary.json"
# Printed output: "1 member", a rate rounded to its error, and no stale speed for a reused run.
out=$("$silo" run "$tmp/unsettled.json" --out "$tmp/unsettled_talk" --threads 1 2>&1) || fail "run: $out"
grep -q "1 member on 1 thread," <<<"$out" || fail "no '1 member on 1 thread': $out"
grep -Eq "discharge rate -?[0-9]+(\.[0-9]+)? \+- [0-9]+(\.[0-9]+)? grains/time" <<<"$out" || fail "the rate is not rounded to its error: $out"
grep -Eq "discharge rate [0-9.]{9,}" <<<"$out" && fail "the rate carries more digits than its error: $out"
out=$("$silo" run "$tmp/unsettled.json" --out "$tmp/unsettled_talk" --threads 1 2>&1) || fail "rerun: $out"
grep -q "every member reused" <<<"$out" || fail "a reused run does not say so: $out"
grep -q "particle-steps/s" <<<"$out" && fail "a reused run prints a stale speed: $out"
"$silo" analyze "$tmp/unsettled_talk" > "$tmp/analyze.log" 2>&1 || fail "analyze of one run: $(cat "$tmp/analyze.log")"
grep -q "^1 configuration; " "$tmp/analyze.log" || fail "the report does not say '1 configuration': $(head -3 "$tmp/analyze.log")"
# Explicit scenes: two grains at one point, or overlapping deeper than the run allows, are refused
# naming both.
echo '{"gravity": 0, "time": {"duration": 0.01}, "scene": {"grains": [{"x": 0, "y": 0, "id": 4}, {"x": 3, "y": 0, "id": 7}, {"x": 0, "y": 0, "id": 9}]}}' > "$tmp/same.json"
expect_exit2 "scene.grains[0] (id 4) and scene.grains[2] (id 9) are at the same point" validate "$tmp/same.json"
echo '{"gravity": 0, "time": {"duration": 0.01}, "scene": {"grains": [{"x": 0, "y": 0}, {"x": 0.5, "y": 0}]}}' > "$tmp/deep.json"
expect_exit2 "scene.grains[0] (id 0) and scene.grains[1] (id 1) overlap by 0.5" validate "$tmp/deep.json"
# Species: a bad entry is refused naming the field; a good mixture is summarised, species by species.
echo '{"grains": {"count": 100, "species": [{"name": "a", "fraction": 0.6}, {"name": "b", "fraction": 0.3}]}}' > "$tmp/mix.json"
expect_exit2 "fractions add up to 0.9" validate "$tmp/mix.json"
out=$("$silo" validate "$tmp/mix.json" --set 'grains.species=[{"name": "a", "fraction": 0.6}, {"name": "b", "fraction": 0.4, "friction": 0.1}]' 2>&1) ||
  fail "a good mixture: $out"
grep -qF "species: a 60 (d 1 +- 0.1, rho 1, e_n 0.9, mu 0.4), b 40 (d 1 +- 0.1, rho 1, e_n 0.9, mu 0.1)" <<<"$out" || fail "species line: $out"
# -V is --version.
[[ $("$silo" -V) == $("$silo" --version) && -n $("$silo" -V) ]] || fail "-V does not print the version"
echo "ok"
