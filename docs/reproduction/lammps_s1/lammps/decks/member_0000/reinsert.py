# silo-dem's scene events for LAMMPS (fix python/invoke, every few steps), as src/core/scene_events.h:
# a grain below y = -h_e re-enters at a random x just above the highest grain of its column, with
# its velocity; the net count of grains through y = 0 is written every sampling interval of
# the sampling window to counts.txt (step, discharged, reinserted).
import numpy as np
from lammps import lammps

WIDTH, BELOW = 40, 6
TRANSIENT, SAMPLE_EVERY = 200000, 100
rng = np.random.default_rng(1825907084063272085)
lmp = None
previous_y = None
discharged = reinserted = 0
counts = open("counts.txt", "w")


def step(ptr):
    global lmp, previous_y, discharged, reinserted
    if lmp is None:
        lmp = lammps(ptr=ptr)  # once: making the handle costs far more than a step
    n = lmp.extract_global("nlocal")
    x = lmp.numpy.extract_atom("x", nelem=n, dim=3)
    r = lmp.numpy.extract_atom("radius", nelem=n)
    ids = lmp.numpy.extract_atom("id", nelem=n)
    y = x[:, 1]
    if previous_y is None:
        previous_y = np.full(int(ids.max()) + 1, np.nan)
        previous_y[ids] = y
    before = previous_y[ids]
    discharged += int(np.sum((before >= 0) & (y < 0))) - int(np.sum((before < 0) & (y >= 0)))
    for i in np.flatnonzero(y < -BELOW)[np.argsort(ids[y < -BELOW])]:
        xr = rng.uniform(-WIDTH / 2 + r[i], WIDTH / 2 - r[i])
        column = np.abs(x[:, 0] - xr) < r[i] + r
        column[i] = False
        top = max(0.0, float(np.max(x[column, 1] + r[column]))) if column.any() else 0.0
        x[i, 0], x[i, 1] = xr, top + r[i] + 1e-3 * r[i]
        reinserted += 1
    previous_y[ids] = y
    t = lmp.extract_global("ntimestep")
    if t >= TRANSIENT and (t - TRANSIENT) % SAMPLE_EVERY == 0:
        counts.write(f"{t} {discharged} {reinserted}\n")
        counts.flush()
