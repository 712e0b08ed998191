#!/usr/bin/env python3
"""An explicit scene built from numpy arrays and stepped from Python: a row of discs thrown
onto an inclined plane; their trajectories are recorded every 200 steps and drawn.

    python3 examples/stepped_scene.py [OUT.png]

Needs python3-numpy and python3-matplotlib.
"""
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import silo_dem


def main(png):
    n = 5
    x = np.linspace(-4, 0, n)
    y = np.full(n, 6.0)
    plane = (-8, 4, 8, -4)  # a plane sloping down to the right, 26.6 degrees
    s = silo_dem.scene(x=x, y=y, diameter=np.full(n, 1.0), vx=np.full(n, 1.0), walls=[plane], duration=4, dt=1e-4,
                       contact={"friction": 0.5})
    sim = silo_dem.Simulation(s)
    xs, ys = [], []
    while True:
        order = np.argsort(sim.id)  # the views follow the engine's order; id names each grain
        xs.append(np.asarray(sim.x)[order]), ys.append(np.asarray(sim.y)[order])
        if sim.time >= 4 - 1e-9:
            break
        sim.advance(200)
    xs, ys = np.array(xs), np.array(ys)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([plane[0], plane[2]], [plane[1], plane[3]], "k-", lw=2)
    for i in range(n):
        ax.plot(xs[:, i], ys[:, i], ".-", ms=2, label=f"grain {i}")
    ax.set_aspect("equal"), ax.set_xlabel("x (d)"), ax.set_ylabel("y (d)"), ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"{sim.steps} steps; the grains end at x = {np.round(xs[-1], 2)}")
    return xs, ys


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "stepped_scene.png")
