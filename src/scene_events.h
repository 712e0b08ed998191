#pragma once
// What the silo scene does to grains between integrator steps, shared by every backend:
//  - reinsertion: a grain below y = -h_e re-enters on top at a random x with the same velocity
//    (paper Sec. II), just above the highest grain of its column, so it overlaps nothing;
//  - discharge counting: net number of grains crossing y = 0 downwards over the outlet;
//  - loss detection: a grain whose centre crosses a side wall, or the base outside the outlet,
//    went through a wall: a numerical failure, counted in grains_lost (must stay 0).
// The backend calls after_drift() once per step, after positions are updated and before forces.
#include <cstdint>

#include "src/grain_state.h"
#include "src/random.h"
#include "src/silo_geometry.h"

namespace silo {

class SceneEvents {
 public:
  SceneEvents(const SiloGeometry& g, double reinsert_below, double dt, std::uint64_t seed)
      : geom_(g), reinsert_below_(reinsert_below), dt_(dt), rng_(seed) {}

  void after_drift(GrainState& s);

  long reinserted = 0;
  long lost = 0;
  long discharged = 0;  // net downward crossings of y = 0 over the outlet

 private:
  void reinsert(GrainState& s, std::size_t i);

  SiloGeometry geom_;
  double reinsert_below_;
  double dt_;
  Rng rng_;
};

}  // namespace silo
