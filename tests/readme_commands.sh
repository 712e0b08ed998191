#!/usr/bin/env bash
# Every command in README.md's sh, python and gnuplot blocks is run, as written or as a cheap
# variant of itself (a smaller demo, --plan instead of hours of work), in a scratch copy of the
# tree's layout. A README command that no rule below covers fails the test, so a new command
# cannot land untested.
source "$(dirname "$0")/cli_preamble.sh" "$@" || exit 1
readme=$src/README.md
cd "$tmp" || exit 1
mkdir build && ln -s "$silo" build/silo
ln -s "$src/scenarios" scenarios && ln -s "$src/examples" examples
mkdir -p docs/reproduction && ln -s "$src/docs/reproduction/study" docs/reproduction/study
# The demo, small: the same scenario with fewer grains and a shorter window.
small=(--set grains.count=400 --set time.transient=0.5 --set time.duration=1 --set filling.max_settle_time=2
       --set ensemble.members=2 --threads 2)
block() {  # block LANG: the lines of README's ```LANG blocks, comments after "  #" dropped
  awk -v lang="$1" '$0 == "```" lang {f = 1; next} /^```/ {f = 0} f' "$readme" | sed -E 's/[[:space:]]+#[[:space:]].*$//'
}
run_ok() {  # run_ok ARGS...: the command must succeed
  out=$("$@" 2>&1) || fail "README command failed: $* -> $(tail -5 <<<"$out")"
}
# The README's JSON example is what `my.json` holds.
awk '$0 == "```json" {f = 1; next} /^```/ {f = 0} f' "$readme" > my.json
/usr/bin/python3 -c "import json; json.load(open('my.json'))" || fail "README's JSON example is not JSON"
# results/paper_quick: the README analyses a finished sweep; the shipped study is one.
mkdir -p results/paper_quick && cp "$src/docs/reproduction/study/sweep.json" results/paper_quick/
for d in "$src"/docs/reproduction/study/D*_*/; do
  [[ -s $d/profile.csv ]] && mkdir "results/paper_quick/$(basename "$d")" && cp -r "$d"/{profile.csv,summary.json,run.json,members} "results/paper_quick/$(basename "$d")/"
done

covered=0
while IFS= read -r cmd; do
  [[ -z $cmd ]] && continue
  read -ra a <<<"$cmd"
  case "$cmd" in
    ./setup.sh)  # installs, builds, then runs the demo: that last command, smaller
      grep -q '^  ./build/silo run scenarios/demo.json --out results/demo$' "$src/setup.sh" || fail "setup.sh no longer runs the demo as the README says"
      run_ok ./build/silo run scenarios/demo.json --out results/demo "${small[@]}" ;;
    "cmake -S . -B build && cmake --build build -j2 && ctest --test-dir build -j2 --output-on-failure")
      grep -qF -- "$cmd" "$src/.ci/run" || fail "the README's test command is not what CI runs" ;;
    "cmake --install build --prefix"*)  # tests/cli_install.sh installs and runs it; here: the prefix form parses
      [[ ${a[3]} == --prefix ]] || fail "$cmd" ;;
    "(cd build && cpack -G DEB)")
      grep -q "cpack -G DEB" "$src/packaging/test_deb.sh" || fail "packaging/test_deb.sh does not build the package the README names" ;;
    "./build/silo sweep "*--plan*) run_ok "${a[@]}" --speed 5e7 ;;
    "./build/silo sweep "*--slurm*)  # writes the job scripts; submits nothing
      args=(); for x in "${a[@]}"; do [[ $x == --submit ]] || args+=("$x"); done
      run_ok "${args[@]}" --speed 5e7
      [[ -s results/paper_full_s/slurm/submit.sh ]] || fail "--slurm wrote no submit.sh" ;;
    "./build/silo sweep "*)  # hours of work: its plan instead
      run_ok "${a[@]}" --plan --speed 5e7 ;;
    "./build/silo reduce "*)  # after the Slurm command above: nothing has run, so it lists what is missing (exit 5)
      "${a[@]}" > reduce.log 2>&1; rc=$?
      [[ $rc -eq 5 ]] && grep -q "missing" reduce.log || fail "$cmd: exit $rc: $(tail -3 reduce.log)" ;;
    "./build/silo run "*) run_ok "${a[@]}" "${small[@]}" ;;
    "./build/silo crosscheck "*)
      "${a[@]}" "${small[@]}" --out results/crosscheck > cc.log 2>&1; rc=$?
      [[ $rc -eq 0 || $rc -eq 4 || $rc -eq 6 ]] && grep -q "detectable" cc.log || fail "$cmd: exit $rc: $(tail -3 cc.log)" ;;
    "./build/silo "*) run_ok "${a[@]}" ;;
    "python3 examples/"*) run_ok /usr/bin/python3 "${a[@]:1}" ;;
    docs/make_reproduction_page.sh)  # rewrites the tree's own page: tests/reproduction_page_regenerates.sh runs it in a copy
      [[ -x $src/$cmd ]] || fail "$cmd is not an executable script" ;;
    *) fail "README command covered by no rule in $(basename "$0"): $cmd" ;;
  esac
  covered=$((covered + 1))
done < <(block sh)
(( covered >= 15 )) || fail "only $covered README commands found"

# The Python and gnuplot snippets, on the demo's results.
block python > snippet.py
PYTHONPATH="$(dirname "$(readlink -f "$silo")")/python" MPLBACKEND=Agg run_ok /usr/bin/python3 snippet.py  # silo_dem as built beside silo
{ echo "set terminal dumb"; block gnuplot; } > snippet.gp
run_ok gnuplot snippet.gp
grep -q "v_y" <<<"$out" || fail "the gnuplot snippet drew nothing: $out"
[[ -s results/demo/export/profiles.csv && -s results/demo_dump/movie.mp4 && -s results/paper_quick/figures/velocity_e0.png ]] ||
  fail "a README command's output is missing"
exit 0
