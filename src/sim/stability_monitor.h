#pragma once
// Run-time checks that the integration is still trustworthy. Called between chunks of steps;
// a failure throws InstabilityError naming the step, the grain and the cause. The monitor keeps
// a copy of the state at the last check that passed, so the run can save it for inspection.
//
// The checks:
//  - every position, velocity and spin is finite;
//  - no overlap deeper than kMaxOverlapFraction of the smallest radius (the backend reports the
//    deepest since the last check, so a spike between checks is caught);
//  - no grain crossed a wall (SceneEvents saw its centre pass through one);
//  - the mechanical energy (kinetic + gravitational + elastic) did not grow by more than the
//    energy that reinsertion put in plus a tolerance (0.05 m g d per grain + 5% of the kinetic
//    energy at the last check): contacts only dissipate, but a contact that begins inside a step
//    changes the energy by O(dt) of its own (docs/USER_GUIDE.md, 'Time step'), and the elastic part is taken
//    at the last force evaluation, half a step from the velocities. An instability grows
//    exponentially and passes the tolerance within a few checks.
#include <stdexcept>
#include <string>

#include "src/core/backend.h"
#include "src/core/grain_state.h"
#include "src/core/scene_events.h"
#include "src/core/time_step.h"

namespace silo {

inline constexpr double kEnergyGrowthPerGrain = 0.05; // x m_mean g d per grain, tolerance between checks
inline constexpr double kEnergyGrowthOfKinetic = 0.05; // + this fraction of the kinetic energy

class InstabilityError : public std::runtime_error {
 public:
  InstabilityError(long at_step, const std::string& what) : std::runtime_error(what), step(at_step) {}
  long step;
};

class StabilityMonitor {
 public:
  // `smallest_radius` sets the overlap limit; `gravity` the energy check.
  StabilityMonitor(double smallest_radius, double gravity);

  // Checks the backend's state after `step` steps; on success remembers it as the last good one.
  // `events` (null in an explicit scene) reports grains through walls and reinsertion energy.
  void check(Backend& backend, const SceneEvents* events, long step);

  // Overlap and energy checks off (relaxing an overlapping filling); the rest stays on.
  void set_relaxing(bool relaxing) { relaxing_ = relaxing; }

  // The deepest overlap reported at the last check.
  double last_deepest_overlap() const { return last_deepest_; }
  const GrainState& last_good_state() const { return last_good_; }
  long last_good_step() const { return last_good_step_; }

 private:
  double max_overlap_;
  double gravity_;
  bool relaxing_ = false, was_relaxing_ = false;
  bool have_reference_ = false;
  double energy_ = 0, energy_added_ = 0, kinetic_ = 0;
  long lost_seen_ = 0;
  double last_deepest_ = 0;
  GrainState last_good_;
  long last_good_step_ = -1;
};

// The grains as CSV (id, x, y, vx, vy, omega, radius, mass), full precision (17 digits: doubles
// round-trip exactly): for a diagnostic, and silo bench's cached flowing states.
std::string grains_csv(const GrainState& s);
// The grains of such a file (silo bench's cache, --write-state); throws naming the file and line.
GrainState read_grains_csv(const std::string& path);

}  // namespace silo
