#!/usr/bin/env bash
# silo crosscheck --backends native,lammps on a small silo for two laws beyond the paper's: Hertz
# with Mindlin's tangential spring and rolling resistance (sds), and the linear law with the
# Cundall-Strack spring. LAMMPS runs them from pair granular's words (hertz, mindlin, rolling sds;
# hooke, linear_history) and the member-level test agrees (exit 0); with the rolling friction
# 0.3 instead of 0.05, or the spring 1e3 instead of 2/7 k_n, on the LAMMPS side it disagrees
# (exit 4). The changed runs reuse the native members. Skips without lmp (77) unless
# SILO_REQUIRE_LAMMPS=1 (CI).
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
source "$(dirname "$0")/lammps_crosscheck_preamble.sh"
small='"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 200}, "filling": {"max_settle_time": 1},
       "time": {"transient": 1, "duration": 4}, "ensemble": {"members": 8}'
echo "{$small, \"contact\": {\"normal\": \"hertz\", \"tangential\": \"mindlin\", \"tangential_stiffness\": 8e5,
       \"rolling\": \"sds\", \"rolling_stiffness\": 1e3, \"rolling_damping\": 0.5, \"rolling_friction\": 0.05}}" > "$tmp/hertz_mindlin_rolling.json"
echo "{$small, \"contact\": {\"tangential\": \"spring\"}}" > "$tmp/spring.json"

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
