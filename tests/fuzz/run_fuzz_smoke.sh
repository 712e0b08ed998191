#!/usr/bin/env bash
# Builds the scenario-loader fuzzer with clang (libFuzzer, ASan, UBSan) and runs it for a short
# while over the corpus in tests/fuzz/corpus (hand-written edge cases, inputs that once broke the
# loader, and a coverage-minimised set from longer runs) and the shipped scenarios. Exit 77 (ctest: skipped) when clang or libFuzzer
# is missing. Usage: run_fuzz_smoke.sh SOURCE_DIR BUILD_DIR [SECONDS]
set -euo pipefail
src=$1 build=$2 seconds=${3:-20}
clang=$(command -v clang++ || true)
if [[ -z "$clang" ]]; then echo "SKIP: clang++ not found (apt-get install clang libclang-rt-14-dev)"; exit 77; fi
out="$build/fuzz"
mkdir -p "$out"
bin="$out/fuzz_scenario"
# Every scenario_*.cpp: the loader is split over them, and a new part must not be left out.
sources=("$src/tests/fuzz/fuzz_scenario.cpp" "$src"/src/sim/scenario*.cpp "$src/src/sim/filling.cpp" "$src/src/core/time_step.cpp" "$src/src/core/silo_geometry.cpp")
if [[ ! -x "$bin" || -n "$(find "${sources[@]}" "$src/src" "$src/contact" -newer "$bin" -name '*.[ch]*' 2>/dev/null | head -1)" ]]; then
  if ! "$clang" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
      -I"$src" -I"$build/generated" "${sources[@]}" -o "$bin" 2> "$out/build.log"; then
    if grep -q "libclang_rt.fuzzer\|cannot find.*fuzzer" "$out/build.log"; then
      echo "SKIP: libFuzzer runtime missing (apt-get install libclang-rt-14-dev)"; exit 77
    fi
    cat "$out/build.log"; exit 1
  fi
fi
work="$out/corpus"   # new inputs go here, not into the repository's corpus
rm -rf "$work" && mkdir -p "$work"
# A crash, leak, timeout or sanitizer report exits non-zero and leaves the input in $out/.
"$bin" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -dict="$src/tests/fuzz/scenario.dict" \
  -artifact_prefix="$out/" -print_final_stats=1 "$work" "$src/tests/fuzz/corpus" "$src/scenarios" "$src/scenarios/paper" "$src/scenarios/hard" \
  > "$out/fuzz.log" 2>&1 ||
  { tail -40 "$out/fuzz.log"; echo "FAIL: the fuzzer found an input that breaks the loader (saved under $out/)"; exit 1; }
grep -E "^stat::(number_of_executed_units|average_exec_per_sec|new_units_added)" "$out/fuzz.log"
echo "ok: no crash, hang or sanitizer report"
