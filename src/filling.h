#pragma once
// The initial filling: grains placed without overlap on a loose triangular lattice above the
// base, diameters uniform in d(1 +- p), small random velocities. Settling (outlet closed) is
// the run's job; different seeds give different fillings (the paper's independent data sets).
#include "src/grain_state.h"
#include "src/random.h"
#include "src/scenario.h"
#include "src/silo_geometry.h"

namespace silo {

GrainState fill_silo(const Scenario& s, const SiloGeometry& g, Rng& rng);

}  // namespace silo
