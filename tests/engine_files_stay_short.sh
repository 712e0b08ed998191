#!/usr/bin/env bash
# The engine stays legible as it grows (docs/ARCHITECTURE.md): a file a stage, none in engine/
# longer than 600 lines. Usage: engine_files_stay_short.sh SOURCE_DIR
set -uo pipefail
cd "$1" || exit 1
status=0
for f in engine/*.h engine/*.cpp; do
  n=$(wc -l < "$f")
  if (( n > 600 )); then echo "FAIL: $f has $n lines (at most 600: split it by stage)"; status=1; fi
done
(( status == 0 )) && echo "ok: $(ls engine/*.h engine/*.cpp | wc -l) files, the longest $(wc -l engine/*.h engine/*.cpp | sort -n | tail -2 | head -1)"
exit $status
