#!/usr/bin/env bash
# silo export: one tidy profiles.csv for a sweep (and for one run) whose scaled columns are the
# paper's scalings of profile.csv, a .vti per field that VTK reads back with field.csv's values,
# and examples/plot_scaled_profiles.py draws it.
source "$(dirname "$0")/cli_preamble.sh" "$@"
cd "$tmp"
echo '{"silo": {"width": 14, "outlet": {"width": 4}}, "grains": {"count": 250}, "filling": {"max_settle_time": 1},
       "time": {"transient": 0.5, "duration": 1}, "ensemble": {"members": 2}, "sampling": {"field_top": 3}}' > small.json
echo '{"name": "tiny", "base": "small.json", "outlet_widths": [4, 5], "e": [0], "s": [0]}' > tiny.json
"$silo" sweep tiny.json --out sweep --threads 2 --quiet || fail "sweep"
out=$("$silo" export sweep 2>&1) || fail "export: $out"
grep -q "^profiles: sweep/export/profiles.csv (4 configurations, " <<<"$out" || fail "export said: $out"
[[ $(ls sweep/export/field_*.vti | wc -l) -eq 4 ]] || fail "expected a .vti per configuration: $(ls sweep/export)"

/usr/bin/python3 - sweep << 'PY' || fail "profiles.csv does not match the configurations' profile.csv"
import csv, json, math, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/export/profiles.csv")))
want = ["configuration", "family", "D", "e", "s", "x", "xhat", "vy", "vy_stderr", "vbar", "vbar_stderr", "phi",
        "phi_stderr", "phi0", "phibar", "phibar_stderr", "samples", "in_velocity_fit", "in_solid_fraction_fit"]
assert list(rows[0].keys()) == want, list(rows[0].keys())
sweep = json.load(open(f"{d}/sweep.json"))
for c in sweep["configurations"]:
    mine = [r for r in rows if r["configuration"] == c["folder"]]
    prof = list(csv.DictReader(open(f"{d}/{c['folder']}/profile.csv")))
    assert len(mine) == len(prof) > 0, (c["folder"], len(mine), len(prof))
    D = float(mine[0]["D"])
    assert D == c["outlet_width"] and mine[0]["family"] == c["by"], mine[0]
    for r, p in zip(mine, prof):
        x, vy = float(p["x"]), float(p["vy"])
        assert abs(float(r["x"]) - x) < 1e-9 and abs(float(r["xhat"]) - float(p["xhat"])) < 1e-9, (r, p)
        if math.isfinite(vy):
            assert abs(float(r["vbar"]) + vy / math.sqrt(D)) < 1e-9 * max(1, abs(vy)), (r, p)
            assert abs(float(r["phibar"]) * float(r["phi0"]) - float(p["phi"])) < 1e-8, (r, p)
        inside = abs(float(p["xhat"])) <= 1 + 1e-9
        near_wall = c["by"] == "s" and c["value"] == 0 and x >= 14 / 2 - 1 - 1e-9
        assert r["in_velocity_fit"] == str(int(inside and not near_wall and float(p["samples"]) > 0)), (c, r)
        # The error bars are profile.csv's own (its primary, block-based columns).
        for k in ("vy_stderr", "phi_stderr"):
            a, b = float(r[k]), float(p[k])
            assert (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-8 * max(1e-12, abs(b)), (c["folder"], k, a, b)
    # phi0: the solid fraction at the outlet centre, between the two central bins for an odd D.
    phi = {round(float(p["xhat"]), 9): float(p["phi"]) for p in prof}
    phi0 = float(mine[0]["phi0"])
    if 0.0 in phi:
        assert abs(phi0 - phi[0.0]) < 1e-9, (phi0, phi[0.0])
    else:
        h = 1 / D
        assert abs(phi0 - (phi[round(-h, 9)] + phi[round(h, 9)]) / 2) < 1e-9, c
PY

/usr/bin/python3 - sweep/D5_s0/field.csv sweep/export/field_D5_s0.vti << 'PY' || fail "the .vti does not hold field.csv"
import csv, sys, vtk
from vtk.util.numpy_support import vtk_to_numpy
rows = list(csv.DictReader(open(sys.argv[1])))
r = vtk.vtkXMLImageDataReader(); r.SetFileName(sys.argv[2]); r.Update()
img = r.GetOutput()
nx = sum(1 for q in rows if q["y"] == rows[0]["y"])
assert img.GetDimensions() == (nx + 1, len(rows) // nx + 1, 1), img.GetDimensions()
assert img.GetSpacing()[0] == 1.0 and abs(img.GetOrigin()[0] + 7) < 1e-12, (img.GetSpacing(), img.GetOrigin())
cells = img.GetCellData()
phi, vel = vtk_to_numpy(cells.GetArray("solid_fraction")), vtk_to_numpy(cells.GetArray("velocity"))
for k in (0, len(rows) // 2, len(rows) - 1):
    assert abs(phi[k] - float(rows[k]["phi"])) < 1e-12 and abs(vel[k][1] - float(rows[k]["vy"])) < 1e-12, k
PY

# One run's folder exports the same way.
"$silo" run small.json --out one --threads 2 --quiet || fail "run"
"$silo" export one --quiet || fail "export of one run"
[[ $(grep -c "^one," one/export/profiles.csv) -eq $(($(wc -l < one/profile.csv) - 1)) && -s one/export/field_one.vti ]] ||
  fail "one run's export: $(ls one/export)"

# The example in examples/ draws the exported table.
out=$(/usr/bin/python3 "$src/examples/plot_scaled_profiles.py" sweep/export/profiles.csv scaled.png 2>&1) || fail "example: $out"
[[ -s scaled.png ]] && grep -q "4 configuration" <<<"$out" || fail "the example drew nothing: $out"
# Where python3 cannot import matplotlib, the example names the package to install.
mkdir -p nomatplotlib/matplotlib && echo 'raise ImportError("no matplotlib here", name="matplotlib")' > nomatplotlib/matplotlib/__init__.py
out=$(PYTHONPATH=nomatplotlib /usr/bin/python3 "$src/examples/plot_scaled_profiles.py" sweep/export/profiles.csv x.png 2>&1); rc=$?
[[ $rc -ne 0 ]] && grep -q "apt-get install python3-matplotlib" <<<"$out" && ! grep -q Traceback <<<"$out" ||
  fail "the example without matplotlib: exit $rc: $out"
# plot draws and names what it drew; its own analysis prints no report. The report compares with
# the paper only with a caveat here: this silo is 14 wide, not the paper's 40.
out=$("$silo" plot sweep 2>&1) || fail "plot: $out"
grep -qv -e "^figure: " -e "^skipped " -e "^fits: " -e "^report: " <<<"$out" && fail "plot printed more than what it drew: $out"
grep -q "^figure: " <<<"$out" || fail "plot named no figure: $out"
grep -q "Not the paper's silo" sweep/report.md || fail "report.md has no caveat for a silo 14 wide"
exit 0
