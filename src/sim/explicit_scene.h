#pragma once
// An explicit scene: grains placed by hand between walls (scene.* keys), advanced for
// time.duration with the same contact law, integrator and stability checks as the silo, and
// optionally recorded to a trajectory. No filling, settling, outlet, reinsertion or sampling.
#include <string>

#include <nlohmann/json.hpp>

#include "src/core/grain_state.h"
#include "src/sim/scenario.h"

namespace silo {

struct TrajectoryOptions {
  std::string path;  // "" : no trajectory
  long every = 1;    // steps between records
};

struct SceneResult {
  long steps = 0;
  double wall_seconds = 0;
  double energy_initial = 0, energy_final = 0;  // kinetic + rotational + gravitational + elastic
  GrainState final_state;
};

SceneResult run_explicit_scene(const Scenario& s, const std::string& backend, const TrajectoryOptions& trajectory);

// The scene's grains as a GrainState (ids as given) and its walls as segments.
GrainState scene_grains(const Scenario& s);

nlohmann::json scene_summary(const Scenario& s, const std::string& backend, const SceneResult& r,
                             const TrajectoryOptions& trajectory);

}  // namespace silo
