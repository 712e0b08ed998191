#!/usr/bin/env bash
# docs/CLOGGING.md is what docs/clogging/make_page.py makes of the committed clogging study
# (docs/clogging/): regenerated, it is the same.
# Usage: clogging_page_regenerates.sh SILO SOURCE_DIR
set -uo pipefail
silo=$1
cd "$2" || exit 1
diff <(/usr/bin/python3 docs/clogging/make_page.py "$silo") docs/CLOGGING.md ||
  { echo "FAIL: docs/CLOGGING.md is stale: run docs/clogging/make_page.py build/silo > docs/CLOGGING.md"; exit 1; }
echo ok
