#!/usr/bin/env python3
"""Beverloo's law from Python: the discharge rate over outlet widths D, fitted to
W = C (D - k)^(3/2) (2D, in grains per unit time), each width a silo_dem.run.

    python3 examples/beverloo_sweep.py [OUT_DIR] [--quick]

Writes OUT_DIR/beverloo.png and prints C and k. --quick: a small silo and short runs (seconds,
for the tests; its numbers are not the paper's). Needs python3-numpy and python3-matplotlib.
"""
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import silo_dem


def main(out, quick):
    if quick:
        base = {"silo": {"width": 16}, "grains": {"count": 400}, "filling": {"max_settle_time": 1},
                "time": {"transient": 2, "duration": 4}, "ensemble": {"members": 2}}
        widths = [5, 6, 7, 8]
    else:
        base = {"grains": {"count": 2000}, "filling": {"max_settle_time": 15},
                "time": {"transient": 10, "duration": 25}, "ensemble": {"members": 2}}
        widths = [6, 8, 10, 12, 14]
    rates, errors = [], []
    for D in widths:
        s = silo_dem.Scenario.from_dict(base, name=f"beverloo_D{D}").set("silo.outlet.width", D)
        r = silo_dem.run(s, out=os.path.join(out, f"D{D}"))
        q = r.summary["discharge_rate"]
        rates.append(q["value"])
        errors.append(q["stderr"] or 0.0)
        print(f"D = {D:g}: W = {q['value']:.2f} +- {errors[-1]:.2f}")
    D, W = np.array(widths, float), np.array(rates)
    # W^(2/3) = C^(2/3) (D - k): a straight line in D.
    slope, intercept = np.polyfit(D, W ** (2 / 3), 1)
    C, k = slope ** 1.5, -intercept / slope
    print(f"Beverloo fit: C = {C:.3f}, k = {k:.3f}")
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.errorbar(D, W, yerr=errors, fmt="o", label="silo_dem.run")
    d = np.linspace(max(k, D.min() - 1), D.max() + 1, 100)
    ax.plot(d, C * np.clip(d - k, 0, None) ** 1.5, label=f"C (D - k)$^{{3/2}}$, C = {C:.2f}, k = {k:.2f}")
    ax.set_xlabel("outlet width D (d)")
    ax.set_ylabel("discharge rate W (grains per $\\sqrt{d/g}$)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "beverloo.png"), dpi=120)
    return C, k


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--quick"]
    main(args[0] if args else "results/beverloo", "--quick" in sys.argv[1:])
