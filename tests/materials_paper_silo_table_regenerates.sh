#!/usr/bin/env bash
# docs/materials/PAPER_SILO.md is what docs/materials/paper_silo_table.py makes of the committed
# data (docs/materials/paper_silo/ and the shipped study): regenerated, it is the same.
# Usage: materials_paper_silo_table_regenerates.sh SILO SOURCE_DIR
set -uo pipefail
silo=$1
cd "$2" || exit 1
diff <(/usr/bin/python3 docs/materials/paper_silo_table.py "$silo") docs/materials/PAPER_SILO.md ||
  { echo "FAIL: docs/materials/PAPER_SILO.md is stale: run docs/materials/paper_silo_table.py build/silo > docs/materials/PAPER_SILO.md"; exit 1; }
echo ok
