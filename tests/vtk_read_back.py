"""Reads a silo run's VTK snapshots back with VTK's own readers (Debian's python3-vtk9) and
checks them against the run: usage vtk_read_back.py RESULTS_DIR GRAINS DUMP_EVERY DT."""
import json
import os
import sys
import xml.etree.ElementTree as ET

import vtk

results, grains, every, dt = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
circles_expected = int(sys.argv[5]) if len(sys.argv) > 5 else 0  # disc walls (obstacles) drawn as circles
dump = os.path.join(results, "dump")


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def read(reader, path):
    r = reader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


for index, kind in (("grains.pvd", ".vtp"), ("fields.pvd", ".vti")):
    sets = ET.parse(os.path.join(dump, index)).getroot().find("Collection").findall("DataSet")
    if len(sets) < 3:
        fail(f"{index}: only {len(sets)} snapshots")
    for k, ds in enumerate(sets):
        t, f = float(ds.get("timestep")), ds.get("file")
        if abs(t - k * every * dt) > 1e-9:
            fail(f"{index}: snapshot {k} at t = {t}, expected {k * every * dt}")
        if not f.endswith(kind):
            fail(f"{index}: {f}")
        path = os.path.join(dump, f)
        if kind == ".vtp":
            o = read(vtk.vtkXMLPolyDataReader, path)
            if o.GetNumberOfPoints() != grains or o.GetNumberOfVerts() != grains:
                fail(f"{f}: {o.GetNumberOfPoints()} points, {grains} grains")
            pd = o.GetPointData()
            names = sorted(pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays()))
            if names != ["angular_velocity", "contacts", "id", "radius", "velocity"]:
                fail(f"{f}: arrays {names}")
            ids = sorted(int(pd.GetArray("id").GetValue(i)) for i in range(grains))
            if ids != list(range(grains)):
                fail(f"{f}: ids are not one per grain")
            lo, hi = pd.GetArray("radius").GetRange()
            if not (0.44 < lo <= hi < 0.56):
                fail(f"{f}: radii {lo} {hi}")
            if abs(o.GetFieldData().GetArray("TimeValue").GetValue(0) - t) > 1e-9:
                fail(f"{f}: TimeValue differs from the index")
            if k == len(sets) - 1 and pd.GetArray("contacts").GetRange()[1] < 2:
                fail(f"{f}: a settled pile without contacts")
        else:
            im = read(vtk.vtkXMLImageDataReader, path)
            phi = im.GetCellData().GetArray("solid_fraction")
            n = im.GetCellData().GetArray("grains")
            if phi is None or n is None or im.GetCellData().GetArray("velocity") is None:
                fail(f"{f}: missing field arrays")
            # The fields against the grains of the same snapshot: every centre inside the grid is
            # counted once, and the solid fractions sum to the grains' disc area.
            g = read(vtk.vtkXMLPolyDataReader, path.replace("fields_", "grains_").replace(".vti", ".vtp"))
            (x0, y0, _), (w, _, _) = im.GetOrigin(), im.GetSpacing()
            nx, ny = im.GetDimensions()[0] - 1, im.GetDimensions()[1] - 1
            inside = [i for i in range(grains)
                      if 0 <= (g.GetPoint(i)[0] - x0) / w < nx and 0 <= (g.GetPoint(i)[1] - y0) / w < ny]
            counted = sum(n.GetValue(i) for i in range(n.GetNumberOfTuples()))
            if counted != len(inside):
                fail(f"{f}: {counted} grains in the cells, {len(inside)} centres inside the grid")
            area = sum(3.141592653589793 * g.GetPointData().GetArray("radius").GetValue(i) ** 2 for i in inside)
            phi_area = sum(phi.GetValue(i) for i in range(phi.GetNumberOfTuples())) * w * w
            if abs(area - phi_area) > 1e-9 * max(1.0, area):
                fail(f"{f}: solid fraction integrates to {phi_area}, the grains' area is {area}")
walls = read(vtk.vtkXMLPolyDataReader, os.path.join(dump, "walls.vtp"))
kinds = [int(walls.GetCellData().GetArray("kind").GetValue(i)) for i in range(walls.GetNumberOfLines())]
if kinds.count(1) != 1 or kinds.count(0) < 3:
    fail(f"walls.vtp: kinds {kinds} (want walls and one outlet opening)")
circles = 0
for c in range(walls.GetNumberOfLines()):
    ids = walls.GetCell(c).GetPointIds()
    p = [walls.GetPoint(ids.GetId(k)) for k in range(ids.GetNumberOfIds())]
    if len(p) <= 2:
        continue
    circles += 1
    cx, cy = sum(q[0] for q in p[:-1]) / (len(p) - 1), sum(q[1] for q in p[:-1]) / (len(p) - 1)
    radii = [((q[0] - cx) ** 2 + (q[1] - cy) ** 2) ** 0.5 for q in p]
    if p[0] != p[-1] or max(radii) - min(radii) > 1e-9 * max(radii):
        fail(f"walls.vtp: line {c} is neither a segment nor a closed circle")
if circles != circles_expected:
    fail(f"walls.vtp: {circles} disc walls drawn as circles, expected {circles_expected}")
summary = json.load(open(os.path.join(results, "summary.json")))
if len(sets) != summary["steps"] // every + 1:
    fail(f"{len(sets)} snapshots for {summary['steps']} steps every {every}")
print("ok:", len(sets), "snapshots read back;", os.path.getsize(path), "bytes per field file")
