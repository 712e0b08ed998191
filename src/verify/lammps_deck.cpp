#include "src/verify/lammps_deck.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "contact/restitution_damping.h"
#include "src/core/number_text.h"
#include "src/sim/filling.h"
#include "src/sim/outlet_profile.h"

namespace silo {

namespace {


constexpr double kWallThickness = 0.05;  // the base's blocks; the native base has none
constexpr long kSettleCheckEvery = 1000;  // MemberRun's chunk

// "hooke|hertz k c tangential ... [rolling sds ...] damping tsuji" for a law: pair granular's
// words for each of contact/material_law.h's sub-models. e_n = 1 has no dashpot at all.
std::string law(const ContactParams& p, const std::string& section) {
  const std::string normal = p.normal == NormalModel::linear ? "hooke " : "hertz ";
  std::string tangential = " tangential ";
  switch (p.tangential) {
    case TangentialModel::dashpot: tangential += "linear_nohistory "; break;
    case TangentialModel::spring: tangential += "linear_history " + exact_text(p.tangential_stiffness) + " "; break;
    case TangentialModel::mindlin: tangential += "mindlin " + exact_text(p.tangential_stiffness) + " "; break;
  }
  tangential += exact_text(p.tangential_damping_ratio) + " " + exact_text(p.friction);
  if (p.rolling == RollingModel::sds)
    tangential += " rolling sds " + exact_text(p.rolling_stiffness) + " " + exact_text(p.rolling_damping) + " " + exact_text(p.rolling_friction);
  if (p.restitution == 1) return normal + exact_text(p.stiffness) + " 0" + tangential + " damping velocity";
  return normal + exact_text(p.stiffness) + " " + exact_text(tsuji_input_for(p.restitution, section + ".restitution", p.normal)) + tangential +
         " damping tsuji";
}

std::string header(const Scenario& s, int member, const char* what) {
  return "# silo-dem, scenario " + s.name + ", member " + std::to_string(member) + ": " + what +
         "\n# written by silo crosscheck --backends ...,lammps; run with lmp -in FILE\n"
         "units lj\ndimension 2\nboundary f f p\natom_style sphere\ncomm_modify vel yes\n";
}

// Pair law, walls, gravity and the integrator, after the atoms are read.
std::string model(const Scenario& s, bool outlet_closed) {
  const SiloGeometry g = silo_geometry(s);
  const double half = g.width / 2, top = 1e6, t = kWallThickness;
  auto block = [&](const std::string& name, double x0, double x1, double y0, double y1) {
    return "region " + name + " block " + exact_text(x0) + " " + exact_text(x1) + " " + exact_text(y0) + " " + exact_text(y1) + " INF INF side out units box\n";
  };
  std::string d = "set group all density/disc " + exact_text(s.grains.density) + "\n";
  // Verlet lists: the skin is rebuilt once a grain moved half of it.
  d += "neighbor 0.2 bin\nneigh_modify delay 0 every 1 check yes\n";
  d += "pair_style granular\npair_coeff * * " + law(s.contact, "contact") + "\n";
  std::vector<std::string> walls = {"left_wall", "right_wall"};
  d += block("left_wall", -half - 1, -half, 0, top) + block("right_wall", half, half + 1, 0, top);
  if (g.has_hopper()) {
    // Each hopper wall, the inclined face of a parallelogram (a prism tilted in x) standing on
    // y = 0 beside the outlet: its corner is the outlet's, its top meets the side wall.
    auto prism = [&](const std::string& name, double x0, double x1, double height, double tilt) {
      return "region " + name + " prism " + exact_text(x0) + " " + exact_text(x1) + " 0 " + exact_text(height) +
             " -10 10 " + exact_text(tilt) + " 0 0 side out units box\n";
    };
    const double hl = g.hopper_top_left(), hr = g.hopper_top_right();
    if (hl > 0) d += prism("hopper_left", -half - 1, g.outlet_left, hl, -half - g.outlet_left), walls.push_back("hopper_left");
    if (hr > 0) d += prism("hopper_right", g.outlet_right, half + 1, hr, half - g.outlet_right), walls.push_back("hopper_right");
  }
  if (outlet_closed) {
    d += block("lid", -half - 1, half + 1, -t, 0);
    walls.push_back("lid");
  } else if (!g.has_hopper()) {
    if (g.outlet_left > -half) d += block("base_left", -half - 1, g.outlet_left, -t, 0), walls.push_back("base_left");
    if (g.outlet_right < half) d += block("base_right", g.outlet_right, half + 1, -t, 0), walls.push_back("base_right");
  }
  for (std::size_t k = 0; k < g.obstacles.size(); ++k) {  // fixed discs: cylinders along z
    const auto& o = g.obstacles[k];
    const std::string name = "obstacle_" + std::to_string(k);
    d += "region " + name + " cylinder z " + exact_text(o.a.x) + " " + exact_text(o.a.y) + " " + exact_text(o.radius) +
         " -10 10 side out units box\n";
    walls.push_back(name);
  }
  const std::string wall_law = law(s.walls, "walls");
  for (const auto& w : walls) d += "fix " + w + " all wall/gran/region granular " + wall_law + " region " + w + "\n";
  // Spins off: positions and velocities only (the spins stay 0, as native's).
  d += "fix gravity all gravity " + exact_text(s.gravity) + " vector 0 -1 0\nfix move all " +
       (s.effects.rotation ? "nve/sphere disc" : "nve") + "\nfix flat all enforce2d\n";
  d += "timestep " + exact_text(s.time.dt) + "\n";
  return d;
}

long steps_of(double time, double dt) { return std::llround(time / dt); }

}  // namespace

int events_every(const Scenario& s) {
  for (const int k : {10, 5, 2})
    if (s.time.sample_every % k == 0) return k;
  return 1;
}

namespace {

}  // namespace

double tsuji_polynomial(double c) {
  return 1.2728 - 4.2783 * c + 11.087 * c * c - 22.348 * c * c * c + 27.467 * std::pow(c, 4) - 18.022 * std::pow(c, 5) +
         4.8218 * std::pow(c, 6);
}

double tsuji_input_for(double restitution, const std::string& key, NormalModel normal) {
  // The damping factor alpha of contact/restitution_damping.h, which LAMMPS' c = P(e') is.
  const double target = normal == NormalModel::linear ? linear_damping_factor(restitution) : hertz_damping_factor(restitution);
  // P falls monotonically from P(0) = 1.2728 to P(1) = 0.0003: bisection.
  double lo = 0, hi = 1;
  if (!(target <= tsuji_polynomial(lo) && target >= tsuji_polynomial(hi)))
    throw ScenarioError(key + " = " + exact_text(restitution) + ": the LAMMPS deck gives Eq. (4)'s damping through Tsuji's form, "
                        "which reaches damping factors from 0.0003 to 1.2728 (linear: restitutions from 0.075 to 0.9995; and 1, no damping)");
  for (int k = 0; k < 200 && hi - lo > 0; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (tsuji_polynomial(mid) > target ? lo : hi) = mid;
  }
  return std::fabs(tsuji_polynomial(lo) - target) < std::fabs(tsuji_polynomial(hi) - target) ? lo : hi;
}

void check_lammps_scenario(const Scenario& s) {
  auto refuse = [](const std::string& key, const std::string& why) {
    throw ScenarioError(key + ": " + why + " (the LAMMPS deck has no such thing)");
  };
  if (s.scene.given) refuse("scene", "an explicit scene");
  if (!s.effects.walls) refuse("effects.walls", "off");
  if (!s.effects.outlet) refuse("effects.outlet", "off");
  if (!s.effects.reinsertion) refuse("effects.reinsertion", "off: grains removed instead of reinserted");
  if (!s.effects.sampling) refuse("effects.sampling", "off");
  if (s.silo.base_grain_diameter > 0) refuse("silo.base.grain_diameter", "a rough base of fixed discs");
  for (std::size_t k = 0; k < s.silo.obstacles.size(); ++k)
    if (!s.silo.obstacles[k].is_disc())
      refuse("silo.obstacles[" + std::to_string(k) + "]", "a plate (a capsule: no region of LAMMPS' 2021 set has its round ends; discs are cylinders)");
  if (s.several_species()) refuse("grains.species", "several species (the decks have one atom type)");
  if (s.filling.lattice_spacing < 1) refuse("filling.lattice_spacing", "below 1: an overlapping filling relaxed at a capped speed");
  const long transient = steps_of(s.time.transient, s.time.dt);
  if (transient % s.time.sample_every != 0)
    refuse("time.transient", "not a whole number of sampling intervals (time.sample_every steps)");
  for (const auto& [p, section] : {std::pair{&s.contact, "contact"}, std::pair{&s.walls, "walls"}}) {
    if (p->normal == NormalModel::dmt)
      refuse(std::string(section) + ".normal", "dmt: pair granular's dmt takes a Young's modulus and applies its own mixing, not mapped");
    if (p->restitution < 1) tsuji_input_for(p->restitution, std::string(section) + ".restitution", p->normal);
  }
}

DumpBand dump_band(const Scenario& s) {
  const OutletProfile p(s, silo_geometry(s));
  DumpBand b{INFINITY, -INFINITY};
  for (const auto& bin : p.bins()) b.y_lo = std::min(b.y_lo, bin.y_lo), b.y_hi = std::max(b.y_hi, bin.y_hi);
  return b;
}

LammpsDecks lammps_decks(const Scenario& s, int member, const GrainState& filled, std::uint64_t seed) {
  check_lammps_scenario(s);
  const SiloGeometry g = silo_geometry(s);
  const double half = g.width / 2, dt = s.time.dt;
  const double d_max = s.grains.diameter * (1 + s.grains.polydispersity);
  double y_top = 0;
  for (std::size_t i = 0; i < filled.size(); ++i) y_top = std::max(y_top, filled.y[i]);
  LammpsDecks out;

  std::string& data = out.data;
  data = "silo-dem filling: scenario " + s.name + ", member " + std::to_string(member) + ", seed " + std::to_string(seed) + "\n\n";
  data += std::to_string(filled.size()) + " atoms\n1 atom types\n";
  // The box holds the reinsertion depth below and room for the pile to rise above.
  data += exact_text(-half - 2) + " " + exact_text(half + 2) + " xlo xhi\n" + exact_text(-s.reinsertion.below - 2 * d_max) + " " +
          exact_text(y_top + 20 * d_max + 20) + " ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < filled.size(); ++i)
    data += std::to_string(i + 1) + " 1 " + exact_text(2 * filled.radius[i]) + " " + exact_text(s.grains.density) + " " + exact_text(filled.x[i]) +
            " " + exact_text(filled.y[i]) + " 0\n";
  data += "\nVelocities\n\n";
  for (std::size_t i = 0; i < filled.size(); ++i)
    data += std::to_string(i + 1) + " " + exact_text(filled.vx[i]) + " " + exact_text(filled.vy[i]) + " 0 0 0 " + exact_text(filled.omega[i]) + "\n";

  const long settle_max = steps_of(s.filling.max_settle_time, dt);
  out.settle = header(s, member, "filling and settling, outlet closed") + "read_data grains.data\n" + model(s, true) +
               // The mean kinetic energy per grain, spin included (disc inertia m r^2 / 2).
               "compute disc all property/atom radius omegaz\n"
               "variable translation atom 0.5*mass*(vx*vx+vy*vy)\n"
               "variable rotation atom 0.25*mass*c_disc[1]*c_disc[1]*c_disc[2]*c_disc[2]\n"
               "compute energy all reduce sum v_translation v_rotation\n"
               "variable kinetic_per_grain equal (c_energy[1]+c_energy[2])/count(all)\n"
               "fix settled all halt " + std::to_string(kSettleCheckEvery) + " v_kinetic_per_grain < " +
               exact_text(s.filling.settled_kinetic_energy) + " error continue\n"
               "thermo_style custom step v_kinetic_per_grain\nthermo " + std::to_string(kSettleCheckEvery) + "\n"
               "run " + std::to_string(settle_max) + "\n"
               "print \"silo-settled $(step) $(v_kinetic_per_grain:%.17g)\"\n"
               "write_data settled.data\n";

  const long transient = steps_of(s.time.transient, dt);
  const long snapshots = std::max(0L, steps_of(s.time.duration, dt * s.time.sample_every));
  const DumpBand band = dump_band(s);
  out.flow = header(s, member, "outlet open: transient, then sampling") + "read_data settled.data\nreset_timestep 0\n" +
             model(s, false) +
             "python step file reinsert.py\n"
             "fix events all python/invoke " + std::to_string(events_every(s)) + " end_of_step step\n"
             // The grains the outlet profile can count, every sampling interval.
             "dump band all custom " + std::to_string(s.time.sample_every) + " flow.dump id x y vx vy radius\n"
             "dump_modify band thresh y >= " + exact_text(band.y_lo) + " thresh y <= " + exact_text(band.y_hi) +
             " sort id format float %.17g\n"
             "thermo 10000\n"
             "run " + std::to_string(transient + snapshots * s.time.sample_every) + "\n"
             "print \"silo-flowed $(step)\"\n";

  char py[4096];
  std::snprintf(py, sizeof py, R"(# silo-dem's scene events for LAMMPS (fix python/invoke, every few steps), as src/core/scene_events.h:
# a grain below y = -h_e re-enters at a random x just above the highest grain of its column, with
# its velocity; the net count of grains through y = 0 is written every sampling interval of
# the sampling window to counts.txt (step, discharged, reinserted).
import numpy as np
from lammps import lammps

WIDTH, BELOW = %s, %s
TRANSIENT, SAMPLE_EVERY = %ld, %d
rng = np.random.default_rng(%llu)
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
    if t >= TRANSIENT and (t - TRANSIENT) %% SAMPLE_EVERY == 0:
        counts.write(f"{t} {discharged} {reinserted}\n")
        counts.flush()
)",
                exact_text(g.width).c_str(), exact_text(s.reinsertion.below).c_str(), transient, s.time.sample_every,
                static_cast<unsigned long long>(seed));
  out.python = py;
  return out;
}

}  // namespace silo
