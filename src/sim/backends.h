#pragma once
// The backends by name: the one place that knows them all (the layers below see only Backend).
#include <memory>
#include <string>
#include <vector>

#include "src/core/backend.h"
#include "src/sim/scenario.h"

namespace silo {

// Which time-step rule a backend's scenario is checked against (src/core/rigid_solver.h).
Solver solver_of(const std::string& backend);

// "native" (the reference soft-sphere DEM), "box2d" (the same with Box2D's broadphase) or
// "box2d_rigid" (Box2D's own rigid-body solver). Throws ScenarioError naming the choices otherwise.
std::unique_ptr<Backend> make_backend(const std::string& name, GrainState initial, const BackendConfig& config,
                                      const std::vector<WallSegment>& walls, SceneEvents* events);

const std::vector<std::string>& backend_names();

}  // namespace silo
