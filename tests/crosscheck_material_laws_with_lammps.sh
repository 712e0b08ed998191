#!/usr/bin/env bash
# silo crosscheck --backends native,lammps on a small silo for two laws beyond the paper's: Hertz
# with Mindlin's tangential spring and rolling resistance (sds), and the linear law with the
# Cundall-Strack spring. LAMMPS runs them from pair granular's words (hertz, mindlin, rolling sds;
# hooke, linear_history) and the member-level test agrees (exit 0); with the rolling friction
# 0.3 instead of 0.05, or the spring 1e3 instead of 2/7 k_n, on the LAMMPS side it disagrees
# (exit 4). The changed runs reuse the native members. Skips without lmp (77) unless
# SILO_REQUIRE_LAMMPS=1 (CI).
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
if ! command -v lmp > /dev/null; then
  [[ ${SILO_REQUIRE_LAMMPS:-0} == 1 ]] && fail "no lmp, and SILO_REQUIRE_LAMMPS=1 (CI) requires it"
  echo "SKIP: no lmp (apt-get install lammps python3-lammps)"
  exit 77
fi
small='"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200}, "filling": {"max_settle_time": 1},
       "time": {"transient": 1, "duration": 4}, "ensemble": {"members": 8}'
echo "{$small, \"contact\": {\"normal\": \"hertz\", \"tangential\": \"mindlin\", \"tangential_stiffness\": 8e5,
       \"rolling\": \"sds\", \"rolling_stiffness\": 1e3, \"rolling_damping\": 0.5, \"rolling_friction\": 0.05}}" > "$tmp/hertz_mindlin_rolling.json"
echo "{$small, \"contact\": {\"tangential\": \"spring\"}}" > "$tmp/spring.json"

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

crosscheck hertz_mindlin_rolling hmr 0
grep -q "^pair_coeff \* \* hertz .* tangential mindlin 800000 .* rolling sds 1000 0.5 0.05[0-9]* damping tsuji" \
  "$tmp/hmr/lammps/lammps_runs/member_0000/flow.in" || fail "flow.in does not name hertz, mindlin and rolling sds"
grep -q "wall/gran/region granular hertz .* rolling sds" "$tmp/hmr/lammps/lammps_runs/member_0000/flow.in" || fail "the walls' law"
mkdir -p "$tmp/hmr_rolling" && cp -r "$tmp/hmr/native" "$tmp/hmr_rolling/"
crosscheck hertz_mindlin_rolling hmr_rolling 4 --second-set contact.rolling_friction=0.3

crosscheck spring spring 0
grep -q "^pair_coeff \* \* hooke .* tangential linear_history 285714.2857142856" "$tmp/spring/lammps/lammps_runs/member_0000/flow.in" ||
  fail "flow.in does not name linear_history with k_t = 2/7 k_n"
mkdir -p "$tmp/spring_soft" && cp -r "$tmp/spring/native" "$tmp/spring_soft/"
crosscheck spring spring_soft 4 --second-set contact.tangential_stiffness=1000

# What the decks cannot express is refused, naming the key.
out=$("$silo" crosscheck "$tmp/spring.json" --backends native,lammps --set contact.normal=dmt --set contact.surface_energy=1 --out "$tmp/no" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q "contact.normal" <<<"$out" || fail "dmt: exit $rc: $out"
echo ok
