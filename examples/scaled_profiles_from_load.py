#!/usr/bin/env python3
"""The paper's scaled outlet profiles from results folders, read with silo_dem.load: the velocity
vbar = -v_y / sqrt(g D) and the solid fraction against xhat = 2 (x - e) / D, one curve a run.

    python3 examples/scaled_profiles_from_load.py OUT.png FOLDER...

Each FOLDER is a run (silo run, silo_dem.run) or a sweep (each of its configurations is drawn).
Needs python3-numpy and python3-matplotlib.
"""
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import silo_dem


def runs(folder):
    r = silo_dem.load(folder)
    if isinstance(r, silo_dem.SweepResults):
        return [(name, c) for name, c in r]
    return [(folder, r)]


def main(png, folders):
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for folder in folders:
        for name, r in runs(folder):
            if r.profile is None:
                continue
            outlet = r.summary["scenario"]["silo"]["outlet"]
            D = outlet["width"]
            p = r.profile
            inside = np.abs(p["xhat"]) <= 1
            left.errorbar(p["xhat"][inside], -p["vy"][inside] / np.sqrt(D), yerr=p["vy_stderr"][inside] / np.sqrt(D),
                          fmt=".-", label=f"{name} (D = {D:g})")
            right.errorbar(p["xhat"][inside], p["phi"][inside], yerr=p["phi_stderr"][inside], fmt=".-")
    left.set_xlabel("$\\hat{x}$"), left.set_ylabel("$\\bar{v} = -v_y / \\sqrt{gD}$")
    right.set_xlabel("$\\hat{x}$"), right.set_ylabel("solid fraction $\\phi$")
    left.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
