#!/usr/bin/env bash
# Explicit scenes from the command line: every verification scenario runs and writes its
# summary and final state; --trajectory writes both files; `silo verify` writes the rebound
# table (and its figure when gnuplot is there); misuse is refused with exit 2.
source "$(dirname "$0")/cli_preamble.sh" "$@"

for f in "$src"/scenarios/verification/*.json; do
  name=$(basename "$f" .json)
  "$silo" run "$f" --out "$tmp/$name" --quiet > /dev/null || fail "$name did not run"
  [[ -s "$tmp/$name/summary.json" && -s "$tmp/$name/final_state.csv" ]] || fail "$name wrote no results"
  grep -q '"kind": "explicit scene"' "$tmp/$name/summary.json" || fail "$name: summary does not say what it is"
done

f="$src/scenarios/verification/normal_impact_wall.json"
"$silo" run "$f" --out "$tmp/traj" --trajectory "$tmp/traj/t.csv" --every 5 --quiet > /dev/null || fail "trajectory run failed"
[[ $(head -1 "$tmp/traj/t.csv") == "time,id,x,y,vx,vy,omega,contacts" ]] || fail "trajectory header"
[[ $(head -1 "$tmp/traj/t.csv.contacts") == "time,id,partner,wall,overlap,normal_force,tangential_force,nx,ny" ]] || fail "contacts header"
[[ $(wc -l < "$tmp/traj/t.csv") -eq $((1 + 1 + 1200 / 5)) ]] || fail "trajectory rows: $(wc -l < "$tmp/traj/t.csv")"
[[ ! -e "$tmp/traj/t.csv.tmp" ]] || fail "a temporary trajectory file was left"

out=$("$silo" run "$src/scenarios/demo.json" --trajectory "$tmp/x.csv" --out "$tmp/demo" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -qF -- "--trajectory records explicit scenes" <<<"$out" || fail "silo run with --trajectory: $rc $out"
[[ ! -e "$tmp/demo" ]] || fail "a refused run made its folder"

"$silo" verify "$src/scenarios/verification/oblique_impact_wall.json" --out "$tmp/verify" --step 10 > "$tmp/verify.log" || fail "verify failed: $(cat "$tmp/verify.log")"
[[ $(wc -l < "$tmp/verify/oblique_impact.csv") -eq $((1 + 10)) ]] || fail "verify table rows"
if command -v gnuplot > /dev/null; then [[ -s "$tmp/verify/oblique_impact.png" ]] || fail "no figure"; fi
out=$("$silo" verify "$src/scenarios/demo.json" --out "$tmp/v2" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -qF "needs an explicit scene" <<<"$out" || fail "verify of a silo: $rc $out"
echo ok
