#!/usr/bin/env python3
"""The scaled outlet profiles of a sweep (or of one run), from `silo export DIR`.

    silo export results/paper_quick
    python3 examples/plot_scaled_profiles.py results/paper_quick/export/profiles.csv [out.png]

Left: the scaled velocity vbar = -v_y / sqrt(g D) against xhat = 2 (x - e) / D; right: the
scaled solid fraction phi / phi0. One colour per configuration; only the bins the paper's fits
use are drawn. Needs Debian's python3-numpy and python3-matplotlib.
"""
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt
except ImportError as missing:
    package = {"numpy": "python3-numpy"}.get(missing.name, "python3-matplotlib")
    sys.exit(f"{sys.argv[0]}: this example needs {missing.name or 'matplotlib'}, which {sys.executable} cannot import; "
             f"on Debian: apt-get install {package} (and run it with /usr/bin/python3)")


def main(csv_path, png_path):
    p = np.genfromtxt(csv_path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    configurations = list(dict.fromkeys(p["configuration"]))  # in file order
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name in configurations:
        rows = p[p["configuration"] == name]
        v = rows[rows["in_velocity_fit"] == 1]
        f = rows[rows["in_solid_fraction_fit"] == 1]
        line = left.errorbar(v["xhat"], v["vbar"], v["vbar_stderr"], fmt="o-", ms=3, label=name)
        right.errorbar(f["xhat"], f["phibar"], f["phibar_stderr"], fmt="o-", ms=3, color=line[0].get_color())
    left.set(xlabel=r"$\hat{x} = 2(x - e)/D$", ylabel=r"$\overline{v}_y = -v_y/\sqrt{gD}$")
    right.set(xlabel=r"$\hat{x}$", ylabel=r"$\phi/\phi_0$")
    for ax in (left, right):
        ax.grid(alpha=0.3)
    left.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    print(f"{png_path}: {len(configurations)} configuration(s)")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else "scaled_profiles.png")
