# Sourced first by every tests/cli_*.sh: the silo binary ($1), the source tree ($2, where a test
# takes it), a scratch folder removed at exit, fail(), and expect_exit2().
set -u
silo=$1
src=${2:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# expect_exit2 WANT_TEXT ARGS...: silo ARGS must exit 2 (bad input) with a short message holding WANT_TEXT.
expect_exit2() {
  local want=$1; shift
  out=$("$silo" "$@" 2>&1); rc=$?
  [[ $rc -eq 2 ]] || fail "'$*' exited $rc, not 2: $out"
  grep -qF -- "$want" <<<"$out" || fail "'$*' said: $out (wanted: $want)"
  (( ${#out} < 400 )) || fail "'$*' said too much: $out"
}
