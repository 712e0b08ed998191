#pragma once
// The initial filling: grains placed on a loose triangular lattice above the base (spacing
// filling.lattice_spacing x the largest diameter: no overlap for the default 1.02), or, poured,
// at random places without overlap in a column at solid fraction kPouredSolidFraction; diameters
// from grains.size_distribution within d(1 +- p), small random velocities. Settling (outlet
// closed) is the run's job; different seeds give different fillings (the paper's data sets).
#include "src/core/grain_state.h"
#include "src/core/random.h"
#include "src/sim/scenario.h"
#include "src/core/silo_geometry.h"

namespace silo {

// Top of the initial lattice of `count` sites of spacing `a` between walls `width` apart.
double lattice_fill_top(double width, int count, double a);

// A poured filling's column: loose enough that random placement finds room quickly (random
// sequential addition of discs jams near 0.55), dense enough to fall no further than the lattice does.
inline constexpr double kPouredSolidFraction = 0.45;

// Top of the initial filling, lattice or poured (the fastest fall starts there).
double initial_fill_top(const Scenario& s);

GrainState fill_silo(const Scenario& s, const SiloGeometry& g, Rng& rng);

}  // namespace silo
