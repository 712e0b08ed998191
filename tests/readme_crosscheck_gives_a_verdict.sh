#!/usr/bin/env bash
# The README's cross-check example, run as written: it gives a verdict (native and box2d agree)
# and can see the effect it names (--detect), not "too weak to tell".
source "$(dirname "$0")/cli_preamble.sh" "$@"
cmd=$(grep -o '^\./build/silo crosscheck [^#]*' "$src/README.md" | head -1 | sed 's/ *$//')
[[ -n $cmd ]] || fail "the README has no crosscheck example"
read -ra a <<<"${cmd#./build/silo }"
cd "$src"
out=$("$silo" "${a[@]}" --out "$tmp/cc" --threads 2 2>&1); rc=$?
[[ $rc -eq 0 ]] && grep -q ": AGREE" <<<"$out" || fail "the README's crosscheck ($cmd): exit $rc: $(tail -4 <<<"$out")"
/usr/bin/python3 -c "
import json, sys; c = json.load(open(sys.argv[1])); q = c['minimum_detectable_difference']['Q']
assert c['verdict'] == 'agree' and q < c['inputs']['detect']['Q'], (c['verdict'], q)" "$tmp/cc/crosscheck.json" ||
  fail "the README's crosscheck cannot see the effect it names"
exit 0
