# Sourced first by every tests/cli_*.sh: the silo binary ($1), the source tree ($2, where a test
# takes it), a scratch folder removed at exit, and fail().
set -u
silo=$1
src=${2:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
