#!/usr/bin/env bash
# The command line turns bad input into a message naming the key, and a non-zero exit.
set -u
silo=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

expect_error() {  # expect_error WANT_TEXT ARGS...
  local want=$1; shift
  out=$("$silo" "$@" 2>&1); rc=$?
  [[ $rc -ne 0 ]] || fail "'$*' exited 0"
  grep -qF -- "$want" <<<"$out" || fail "'$*' said: $out (wanted: $want)"
}

echo '{"silo": {"outlet": {"widht": 10}}}' > "$tmp/typo.json"
expect_error "did you mean 'silo.outlet.width'" validate "$tmp/typo.json"
expect_error "did you mean 'silo.outlet.width'" run "$tmp/typo.json" --out "$tmp/out"
[[ ! -e "$tmp/out" ]] || fail "a refused run wrote results"
printf '{\n "grains": {"count": 10,}\n}\n' > "$tmp/bad.json"
expect_error "bad.json:2:" validate "$tmp/bad.json"
expect_error "cannot open" validate "$tmp/missing.json"
echo '{}' > "$tmp/ok.json"
expect_error "'time.dt'" validate "$tmp/ok.json" --set time.dt=0.1
expect_error "unknown backend" run "$tmp/ok.json" --backend nonsense --out "$tmp/out"
"$silo" validate "$tmp/ok.json" > /dev/null || fail "a valid scenario was refused"
echo "ok"
