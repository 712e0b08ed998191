#!/usr/bin/env bash
# The eccentric study's data shipped in docs/reproduction/study re-analyses in a fresh clone:
# `silo analyze` on a copy of it gives the committed fits.json (every parameter and fit), and
# `silo plot` draws the figures from it, without running the study.
source "$(dirname "$0")/cli_preamble.sh" "$@"
study=$src/docs/reproduction/study
[[ -s $study/sweep.json && -s $study/fits.json ]] || fail "no shipped study in $study"
copy=$tmp/study
mkdir -p "$copy"
cp "$study/sweep.json" "$study/fits.json" "$copy/"
configs=0
for d in "$study"/D*_*/; do
  name=$(basename "$d")
  [[ -s $d/profile.csv ]] || continue
  mkdir "$copy/$name"
  cp -r "$d"/{profile.csv,summary.json,run.json,members} "$copy/$name/"
  [[ -s $d/field.csv ]] && cp "$d/field.csv" "$copy/$name/"
  configs=$((configs + 1))
done
(( configs >= 6 )) || fail "the shipped study has $configs finished configurations"
"$silo" analyze "$copy" --compare --quiet || fail "analyze of the shipped study"
/usr/bin/python3 - "$study/fits.json" "$copy/fits.json" << 'PY' || fail "the re-analysis differs from the committed fits.json"
import json, math, sys
old, new = (json.load(open(f)) for f in sys.argv[1:3])
assert old["configurations"] == new["configurations"], (old["configurations"], new["configurations"])
def same(a, b, where):
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a: same(a[k], b[k], where + "." + k)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)): same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert a == b or abs(a - b) <= 1e-9 * max(abs(a), abs(b)) or (math.isnan(a) and math.isnan(b)), (where, a, b)
    else:
        assert a == b, (where, a, b)
for key in ("parameters", "fits", "collapse", "missing"):
    same(old[key], new[key], key)
PY
"$silo" plot "$copy" > "$tmp/plot.log" 2>&1 || fail "plot: $(tail -3 "$tmp/plot.log")"
for f in velocity_e0 velocity_s solid_fraction parameters_of_s; do
  [[ -s $copy/figures/$f.png ]] || fail "plot drew no $f.png: $(cat "$tmp/plot.log")"
done
# alpha, mu, C and xi against s: each panel's y range is the data's (a fitted curve that runs off
# cannot hide the points), and each carries the published curve beside ours.
/usr/bin/python3 - "$copy/figures/parameters_of_s.gp" "$copy/figures/parameters_of_s.csv" << 'PY' || fail "parameters_of_s.gp"
import csv, math, re, sys
gp = open(sys.argv[1]).read()
ranges = [(float(a), float(b)) for a, b in re.findall(r"set yrange \[([^:]+):([^\]]+)\]", gp)]
assert len(ranges) == 4, ranges
rows = list(csv.DictReader(open(sys.argv[2])))
for (lo, hi), p in zip(ranges, ("alpha", "mu", "C", "xi")):
    for r in rows:
        v, e = float(r[p]), float(r[p + "_err"])
        if math.isfinite(v):
            assert lo < v - (e if math.isfinite(e) else 0) and v + (e if math.isfinite(e) else 0) < hi, (p, r["s"], lo, hi)
    assert hi - lo < 3 * max(float(r[p]) for r in rows if math.isfinite(float(r[p]))) - 3 * min(float(r[p]) for r in rows if math.isfinite(float(r[p]))) + 1e-9, (p, lo, hi)
assert gp.count("title 'published'") == 4, gp
PY
exit 0
