#!/usr/bin/env python3
"""The same flowing silo for LAMMPS: a data file and an input script from silo bench's state.

    lammps_silo.py BENCH.json STATE.csv OUTDIR STEPS

BENCH.json is `silo bench --json` (its "scenario" is the resolved scenario), STATE.csv the
flowing state it wrote with --write-state. Writes OUTDIR/silo.data and OUTDIR/in.silo.

The model, term by term against silo-dem's (contact/linear_spring_dashpot.h):
  normal      pair_style granular hooke k_n eta_n, damping velocity: F_n = k_n delta - eta_n v_n,
              paper Eq. (1). Eq. (4) makes eta_n grow as sqrt(m_eff); Debian's LAMMPS (2022) has
              no restitution-derived damping model, so the grains are sorted by diameter into
              20 atom types (masses within a type agree to +-1%) and each type pair gets Eq. (4)
              for its mean effective mass
  tangential  linear_nohistory x_gamma_t mu: F_t = -min(mu F_n0, x_gamma_t eta_n |v_t|), Eq. (3);
              LAMMPS caps with F_n0, the elastic normal force, silo-dem with |F_n| including the
              dashpot
  discs       atom_style sphere in 2d, masses rho pi r^2 (set density/disc), inertia m r^2 / 2
              (fix nve/sphere disc), velocity-Verlet as in silo-dem
  walls       fix wall/gran (side walls, flat) and fix wall/gran/region (the base on either side
              of the outlet: two blocks 0.05 d thick, unbounded in z, whose corners are the
              outlet's corners; silo-dem's base is a segment of no thickness), with the wall
              stiffness, restitution and friction; damping mass_velocity, eta = c m_i, with c set
              so that it is Eq. (4) at the mean mass (silo-dem: sqrt(m_i); the grain masses
              differ by +-21%, and 2% of the grains touch a wall)
  neighbours  Verlet list, bin, skin 0.2 d, rebuilt when a grain moved half the skin (silo-dem:
              a cell list rebuilt every step, no skin)
  not in the LAMMPS run: reinsertion (grains that leave fall on; over a timed run of a few
              thousand steps ~1% of the grains leave), sampling, the stability checks
"""
import csv
import json
import math
import sys


def main():
    bench_json, state_csv, out, steps = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    b = json.load(open(bench_json))
    sc = b["scenario"]
    W = sc["silo"]["width"]
    D = sc["silo"]["outlet"]["width"]
    e = sc["silo"]["outlet"]["center"]
    c, w = sc["contact"], sc["walls"]
    dt, g = sc["time"]["dt"], sc["gravity"]
    grains = list(csv.DictReader(open(state_csv)))
    ys = [float(r["y"]) for r in grains]
    rmax = max(float(r["radius"]) for r in grains)
    ylo, yhi = min(-60.0, min(ys) - 5), max(ys) + 20
    ntypes = 20
    diam = [2 * float(r["radius"]) for r in grains]
    dlo, dhi = min(diam), max(diam)
    type_of = [min(ntypes - 1, int((x - dlo) / (dhi - dlo + 1e-12) * ntypes)) for x in diam]
    mass = [float(r["mass"]) for r in grains]
    mean_mass = []
    for t in range(ntypes):
        ms = [m for m, k in zip(mass, type_of) if k == t]
        mean_mass.append(sum(ms) / len(ms) if ms else None)
    with open(f"{out}/silo.data", "w") as f:
        f.write("silo-dem flowing state (silo bench --write-state)\n\n")
        f.write(f"{len(grains)} atoms\n{ntypes} atom types\n")
        f.write(f"{-W / 2 - 2} {W / 2 + 2} xlo xhi\n{ylo} {yhi} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n")
        for k, r in enumerate(grains, 1):
            f.write(f"{k} {type_of[k - 1] + 1} {diam[k - 1]:.17g} 1.0 {r['x']} {r['y']} 0.0\n")
        f.write("\nVelocities\n\n")
        for k, r in enumerate(grains, 1):
            f.write(f"{k} {r['vx']} {r['vy']} 0.0 0.0 0.0 {r['omega']}\n")
    density = float(grains[0]["mass"]) / (math.pi * float(grains[0]["radius"]) ** 2)

    def eq4(k, m_eff, e):  # paper Eq. (4), as contact/linear_spring_dashpot.h
        l = math.log(e)
        return 2 * math.sqrt(k * m_eff * l * l / (math.pi ** 2 + l * l))

    pair_lines = []
    present = [t for t in range(ntypes) if mean_mass[t] is not None]
    for i in present:
        for j in present:
            if j < i:
                continue
            mi, mj = mean_mass[i], mean_mass[j]
            eta = eq4(c["stiffness"], mi * mj / (mi + mj), c["restitution"])
            pair_lines.append(f"pair_coeff {i + 1} {j + 1} hooke {c['stiffness']} {eta:.10g} tangential linear_nohistory "
                              f"{c['tangential_damping_ratio']} {c['friction']} damping velocity")
    m_mean = sum(mass) / len(mass)
    wall_c = eq4(w["stiffness"], m_mean, w["restitution"]) / m_mean
    wall_law = (f"hooke {w['stiffness']} {wall_c:.10g} tangential linear_nohistory {c['tangential_damping_ratio']} "
                f"{w['friction']} damping mass_velocity")
    pairs = "\n".join(pair_lines)
    left, right = e - D / 2, e + D / 2
    script = f"""# The silo of {bench_json}, from its flowing state; written by bench/lammps_silo.py
units lj
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
comm_modify vel yes
read_data {out}/silo.data
set group all density/disc {density}
thermo_modify lost ignore
neighbor 0.2 bin
neigh_modify delay 0 every 1 check yes
pair_style granular
{pairs}
region baseL block {-W / 2 - 2} {left} -0.05 0 INF INF side out units box
region baseR block {right} {W / 2 + 2} -0.05 0 INF INF side out units box
fix sides all wall/gran granular {wall_law} xplane {-W / 2} {W / 2}
fix baseL all wall/gran/region granular {wall_law} region baseL
fix baseR all wall/gran/region granular {wall_law} region baseR
fix grav all gravity {g} vector 0 -1 0
fix move all nve/sphere disc
fix flat all enforce2d
timestep {dt}
thermo {steps}
run {steps}
"""
    open(f"{out}/in.silo", "w").write(script)
    assert rmax < 1, "grain radii are in units of d"


if __name__ == "__main__":
    main()
