# Sourced by the scripts that run silo crosscheck --backends native,lammps (after
# cli_preamble.sh): skips without lmp (77) unless SILO_REQUIRE_LAMMPS=1 (CI), and crosscheck(),
# which runs one comparison of "$tmp/NAME.json" and prints its verdict.
if ! command -v lmp > /dev/null; then
  [[ ${SILO_REQUIRE_LAMMPS:-0} == 1 ]] && fail "no lmp, and SILO_REQUIRE_LAMMPS=1 (CI) requires it"
  echo "SKIP: no lmp (apt-get install lammps python3-lammps)"
  exit 77
fi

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
