#pragma once
// The initial filling: grains placed on a loose triangular lattice above the base (spacing
// filling.lattice_spacing x the largest diameter: no overlap for the default 1.02), diameters uniform in d(1 +- p), small random velocities. Settling (outlet closed) is
// the run's job; different seeds give different fillings (the paper's independent data sets).
#include "src/core/grain_state.h"
#include "src/core/random.h"
#include "src/sim/scenario.h"
#include "src/core/silo_geometry.h"

namespace silo {

// Top of the initial lattice of `count` sites of spacing `a` between walls `width` apart.
double lattice_fill_top(double width, int count, double a);

GrainState fill_silo(const Scenario& s, const SiloGeometry& g, Rng& rng);

}  // namespace silo
