#pragma once
// The initial filling: grains placed without overlap on a loose triangular lattice above the
// base, diameters uniform in d(1 +- p), small random velocities. Settling (outlet closed) is
// the run's job; different seeds give different fillings (the paper's independent data sets).
#include <numbers>

#include "src/grain_state.h"
#include "src/random.h"
#include "src/scenario.h"
#include "src/silo_geometry.h"

namespace silo {

GrainState fill_silo(const Scenario& s, const SiloGeometry& g, Rng& rng);

// Disc mass and moment of inertia (2D: m = rho pi r^2, I = m r^2 / 2).
inline double disc_mass(double density, double radius) { return density * std::numbers::pi * radius * radius; }

}  // namespace silo
