#!/usr/bin/env python3
"""Two sections of docs/REPRODUCTION.md, from committed data (docs/make_reproduction_page.sh):

  page_sections.py lammps SILO        LAMMPS at s = 1: docs/reproduction/lammps_s1/
  page_sections.py sensitivity SILO   the sensitivity budget: docs/reproduction/sensitivity/

Both run from the project root; SILO is the silo binary (it analyses, it simulates nothing).
"""
import csv
import glob
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

STUDY = "docs/reproduction/study"
LAMMPS = "docs/reproduction/lammps_s1"
SENSITIVITY = "docs/reproduction/sensitivity"
VARIANTS = [  # (folder, what it changes), in the order run_sensitivity.sh runs them
    ("rough_base", "a rough base: fixed discs of diameter d on y = 0"),
    ("uniform_area", "diameters uniform in area"),
    ("gaussian", "diameters Gaussian, sd 0.05 d, truncated at +-0.1 d"),
    ("poured", "a poured filling"),
]
# The parameters that do not agree, and where each lives in fits.json.
PARAMETERS = [
    ("nu", ("parameters", "nu")),
    ("alpha2", ("parameters", "alpha2")),
    ("A", ("parameters", "A")),
    ("C(0)", ("parameters", "C_s0")),
    ("C(1)", ("fits", "per_s", "s=1", "eq12", "parameters", "C")),
    ("xi(1)", ("fits", "per_s", "s=1", "eq12", "parameters", "xi")),
]
PUBLISHED = {"nu": (0.49, 0.005), "alpha2": (0.98, 0.005), "A": (0.17, 0.005), "C(0)": (-0.0425, 0.00005),
             "C(1)": (0.025 - 0.0005, None), "xi(1)": (0.17 - 0.053, None)}  # Eqs. (13), (14) at s = 1


def digits(v, n=2):
    return "-" if v is None or not math.isfinite(v) else f"{v:.{n}g}"


def with_error(v, e):
    if v is None or not math.isfinite(v):
        return "-"
    if e is None or not math.isfinite(e) or e <= 0:
        return f"{v:.2g}, undetermined"
    d = max(0, 1 - math.floor(math.log10(e)))
    return f"{v:.{d}f} +- {e:.{d}f}"


def read_profile(path):
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def lammps():
    cc = os.path.join(LAMMPS, "crosscheck.json")
    if not os.path.exists(cc):
        print("Not finished yet. The comparison runs with\n\n```sh\n./build/silo crosscheck scenarios/paper/s01_D10.json "
              "--backends native,lammps --set ensemble.members=2 time.transient=20 time.duration=40 --threads 1 "
              "--out docs/reproduction/lammps_s1\n```\n\nand this section is drawn from what it writes.")
        return
    c = json.load(open(cc))
    nat, lmp = read_profile(os.path.join(LAMMPS, "native/profile.csv")), read_profile(os.path.join(LAMMPS, "lammps/profile.csv"))
    sm = json.load(open(os.path.join(LAMMPS, "native/summary.json")))["scenario"]
    D, e = sm["silo"]["outlet"]["width"], sm["silo"]["outlet"]["center"]
    print(f"The paper's silo at D = {D:g}, s = 1 (13200 discs, its law and time step), run by both codes from "
          f"independent fillings: `silo crosscheck --backends native,lammps`, {sm['ensemble']['members']} members a side, "
          f"{sm['time']['transient']:g} time units of transient and {sm['time']['duration']:g} of sampling "
          f"(`docs/reproduction/lammps_s1/`: each side's profile, summary and members, LAMMPS's decks and logs). The errors "
          f"are each side's block errors (profile.csv's primary columns). About 1.2 CPU-hours, LAMMPS's side most of it:\n")
    print("```sh\n./build/silo crosscheck scenarios/paper/s01_D10.json --backends native,lammps --set ensemble.members=2 "
          "time.transient=20 time.duration=40 --threads 1 --out results/lammps_s1\n```\n")
    verdict = c.get("verdict", "-")
    mt = c.get("member_test", {})
    print(f"Verdict of the member test: **{verdict}**" + (f" (p = {digits(mt.get('p_value'), 2)})" if isinstance(mt, dict) and
                                                      mt.get("p_value") is not None else "") + ".\n")
    print("| x | xhat | v_y native | v_y LAMMPS | z | phi native | phi LAMMPS | z |\n|---|---|---|---|---|---|---|---|")
    z2v = z2p = 0.0
    n = 0
    for a, b in zip(nat, lmp):
        if abs(a["xhat"]) > 1 + 1e-9:
            continue
        zv = (a["vy"] - b["vy"]) / math.hypot(a["vy_stderr"], b["vy_stderr"])
        zp = (a["phi"] - b["phi"]) / math.hypot(a["phi_stderr"], b["phi_stderr"])
        z2v, z2p, n = z2v + zv * zv, z2p + zp * zp, n + 1
        print(f"| {a['x']:g} | {a['xhat']:.2f} | {with_error(a['vy'], a['vy_stderr'])} | {with_error(b['vy'], b['vy_stderr'])} | "
              f"{zv:.1f} | {with_error(a['phi'], a['phi_stderr'])} | {with_error(b['phi'], b['phi_stderr'])} | {zp:.1f} |")
    print(f"\nOver the {n} bins of the outlet, chi2/dof of the differences: {z2v / n:.2f} for v_y, {z2p / n:.2f} for phi "
          f"(bins taken as independent).\n")
    print("The solid fraction's asymmetry, phi(+xbar) - phi(-xbar), the bins next to the corners first (a positive C(1), as "
          "published, makes it negative):\n")
    def asym(rows):
        by_x = {round(r["x"] - e, 6): r for r in rows}
        out = []
        for x, r in sorted(by_x.items(), reverse=True):
            if x <= 0 or 2 * x / D >= 1 - 1e-9 or -x not in by_x:
                continue
            q = by_x[-x]
            out.append((2 * x / D, r["phi"] - q["phi"], math.hypot(r["phi_stderr"], q["phi_stderr"])))
        return out
    # What the published Eq. (12) gives at s = 1 for the same bins: phi0 (1 - x^2)^xi exp(-C x).
    xi1, C1 = PUBLISHED["xi(1)"][0], PUBLISHED["C(1)"][0]
    phi0 = next(r["phi"] for r in nat if abs(r["xhat"]) < 1e-9)
    print("| xbar | native | LAMMPS | the published Eq. (12) |\n|---|---|---|---|")
    for (xb, da, ea), (_, db, eb) in zip(asym(nat), asym(lmp)):
        pub = phi0 * (1 - xb * xb) ** xi1 * (math.exp(-C1 * xb) - math.exp(C1 * xb))
        print(f"| {xb:.2f} | {with_error(da, ea)} | {with_error(db, eb)} | {pub:.3f} |")
    print(f"\n(The published column: xi = {xi1:.3g} and C = {C1:.3g} from Eqs. (13) and (14) at s = 1, with the native "
          f"phi0 = {phi0:.3f}.)\n")
    # Eq. (12) fitted to each side alone: ln(phi / phi0) = xi ln(1 - x^2) - C x, linear in (xi, C).
    def eq12(rows):
        c0 = next(r["phi"] for r in rows if abs(r["xhat"]) < 1e-9)
        S = [[0.0, 0.0], [0.0, 0.0]]
        b = [0.0, 0.0]
        for r in rows:
            x = r["xhat"]
            if abs(x) >= 1 - 1e-9 or abs(x) < 1e-9 or r["phi"] <= 0:
                continue
            w = (r["phi"] / r["phi_stderr"]) ** 2
            f = (math.log(1 - x * x), -x)
            y = math.log(r["phi"] / c0)
            for i in range(2):
                b[i] += w * f[i] * y
                for j in range(2):
                    S[i][j] += w * f[i] * f[j]
        det = S[0][0] * S[1][1] - S[0][1] * S[1][0]
        inv = [[S[1][1] / det, -S[0][1] / det], [-S[1][0] / det, S[0][0] / det]]
        xi = inv[0][0] * b[0] + inv[0][1] * b[1]
        C = inv[1][0] * b[0] + inv[1][1] * b[1]
        return xi, math.sqrt(inv[0][0]), C, math.sqrt(inv[1][1])
    (xn, xne, cn, cne), (xl, xle, cl, cle) = eq12(nat), eq12(lmp)
    print(f"Eq. (12) fitted to each side's profile alone (ln(phi/phi0) linear in xi and C over 0 < |xbar| < 1, phi0 the "
          f"centre bin taken as exact): native C(1) = {with_error(cn, cne)}, xi(1) = {with_error(xn, xne)}; LAMMPS C(1) = "
          f"{with_error(cl, cle)}, xi(1) = {with_error(xl, xle)}; their difference in C {digits((cn - cl) / math.hypot(cne, cle))} "
          f"and in xi {digits((xn - xl) / math.hypot(xne, xle))} combined errors. The published values: C(1) = {C1:.3g}, "
          f"xi(1) = {xi1:.3g}. The discharge rates differ by {100 * (c['runs'][1]['discharge_rate'] / c['runs'][0]['discharge_rate'] - 1):+.1f}% "
          f"(each side's error from its 2 members, one degree of freedom: the rate's z of "
          f"{digits(c['comparison'].get('discharge_rate_z', math.nan)) if isinstance(c.get('comparison'), dict) else '-'} says little).")


def analyze(silo, folder):
    subprocess.run([silo, "analyze", folder, "--quiet"], check=True, stdout=subprocess.DEVNULL)
    return json.load(open(os.path.join(folder, "fits.json")))


def value_of(fits, path):
    node = fits
    for k in path:
        if not isinstance(node, dict) or k not in node:
            return None, None
        node = node[k]
    v, e = node.get("value"), node.get("error")
    return (v if v is not None else math.nan), (e if e is not None else math.nan)


def baseline_on(silo, names):
    """The shipped study analysed on the named configurations alone."""
    tmp = tempfile.mkdtemp()
    try:
        record = json.load(open(os.path.join(STUDY, "sweep.json")))
        record["configurations"] = [c for c in record["configurations"] if c["folder"] in names]
        os.makedirs(os.path.join(tmp, "b"))
        json.dump(record, open(os.path.join(tmp, "b", "sweep.json"), "w"))
        for n in names:
            os.symlink(os.path.abspath(os.path.join(STUDY, n)), os.path.join(tmp, "b", n))
        return analyze(silo, os.path.join(tmp, "b"))
    finally:
        shutil.rmtree(tmp)


def sensitivity(silo):
    rows = []
    for folder, what in VARIANTS:
        out = os.path.join(SENSITIVITY, folder)
        sweep = os.path.join(out, "sweep.json")
        if not os.path.exists(sweep):
            rows.append((what, 0, 24, [], None, None))
            continue
        configs = json.load(open(sweep))["configurations"]
        done = sum(len(glob.glob(os.path.join(out, c["folder"], "members", "member_*.json"))) for c in configs)
        reduced = [c["folder"] for c in configs if os.path.exists(os.path.join(out, c["folder"], "profile.csv"))]
        fits = base = None
        if reduced:
            tmp = tempfile.mkdtemp()
            try:
                shutil.copytree(out, os.path.join(tmp, "v"), ignore=shutil.ignore_patterns("settled", "checkpoints"))
                fits = analyze(silo, os.path.join(tmp, "v"))
            finally:
                shutil.rmtree(tmp)
            base = baseline_on(silo, set(reduced))
        rows.append((what, done, 2 * len(configs), reduced, fits, base))
    if all(r[1] == 0 for r in rows):
        print("Not run yet: `docs/reproduction/run_sensitivity.sh` runs the four sweeps of `scenarios/paper/sensitivity/`.")
        return
    print("The paper states the law, the sizes and the protocol, not the shape of the size distribution, the base's "
          "roughness or how the silo was filled. Each reading is a scenario key (`grains.size_distribution`, "
          "`silo.base.grain_diameter`, `filling.method`; docs/SCENARIO_KEYS.md) and a sweep of "
          "`scenarios/paper/sensitivity/`: the study's silo and sampling with that one key changed, on e = 0 and s = 0, 1, 2 "
          "at D = 10, 12 and 14 (the configurations that set the parameters that do not agree; every other width, so that "
          "the four fit 10 core-hours). `docs/reproduction/run_sensitivity.sh` runs them. Each cell: the variant's value, "
          "and in brackets its shift from the shipped study analysed on the same configurations, in their combined "
          "errors sqrt(sigma_variant^2 + sigma_study^2). Every variant is reported, whatever it gives.\n")
    print("| variant | members | configurations |" + "".join(f" {p} |" for p, _ in PARAMETERS))
    print("|---" * (3 + len(PARAMETERS)) + "|")
    for what, done, planned, reduced, fits, base in rows:
        line = f"| {what} | {done} of {planned} | {len(reduced)} |"
        for p, path in PARAMETERS:
            v, e = value_of(fits, path) if fits else (None, None)
            b, be = value_of(base, path) if base else (None, None)
            if v is None or not math.isfinite(v):
                line += " - |"
                continue
            cell = with_error(v, e)
            if b is not None and all(map(math.isfinite, (e, b, be))):
                shift = (v - b) / math.hypot(e, be)
                cell += f" ({'+' if shift >= 0 else ''}{digits(shift)})"
            line += f" {cell} |"
        print(line)
    print("\nThe published values, for the same columns: " + ", ".join(
        f"{p} {PUBLISHED[p][0]:.3g}" for p, _ in PARAMETERS) + " (C(1) and xi(1) from Eqs. 13 and 14 at s = 1).")
    # The page's verdict rule: within 3 of our errors of the published value's rounding interval.
    def agreeing(fits):
        names = []
        for p, path in PARAMETERS:
            v, e = value_of(fits, path)
            half = PUBLISHED[p][1] or 0
            if v is not None and all(map(math.isfinite, (v, e))) and max(0.0, abs(v - PUBLISHED[p][0]) - half) <= 3 * e:
                names.append(p)
        return names
    base = next((r[5] for r in rows if r[5] is not None), None)
    if base is not None:
        study = agreeing(base)
        print(f"\nWithin 3 of our errors of the published value's rounding interval (the page's rule), of the "
              f"{len(PARAMETERS)} parameters:\n")
        print(f"- the study on the same configurations: {len(study)} ({', '.join(study) or 'none'})")
        complete = []
        for what, done, planned, _, fits, _ in rows:
            if fits is None:
                continue
            a = agreeing(fits)
            print(f"- {what}: {len(a)} ({', '.join(a) or 'none'})")
            if len(a) == len(PARAMETERS) and done == planned:
                complete.append(what)
        print("\n" + (f"Every parameter within error with: {'; '.join(complete)}." if complete else
                      "No variant brings every parameter within error.") +
              " Each variant is reported; none is adopted for the study.")
    unfinished = [what for what, done, planned, *_ in rows if done < planned]
    if unfinished:
        print("\nStill running (the sweeps continue from their finished members, across sessions): " + "; ".join(unfinished) +
              ". A partial variant is compared with the study on the configurations it has finished; a parameter "
              "that needs configurations it lacks shows -.")


if __name__ == "__main__":
    {"lammps": lambda: lammps(), "sensitivity": lambda: sensitivity(sys.argv[2])}[sys.argv[1]]()
