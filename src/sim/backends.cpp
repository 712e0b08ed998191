#include "src/sim/backends.h"

#include "box2d_backend/box2d_backend.h"
#include "box2d_backend/box2d_rigid_backend.h"
#include "native_backend/native_backend.h"

namespace silo {

const std::vector<std::string>& backend_names() {
  static const std::vector<std::string> names = {"native", "box2d", "box2d_rigid"};
  return names;
}

Solver solver_of(const std::string& backend) { return backend == "box2d_rigid" ? Solver::Rigid : Solver::SoftContact; }

std::unique_ptr<Backend> make_backend(const std::string& name, GrainState initial, const BackendConfig& config,
                                      const std::vector<WallSegment>& walls, SceneEvents* events) {
  if (name == "native") return std::make_unique<NativeBackend>(std::move(initial), config, walls, events);
  if (name == "box2d") return std::make_unique<Box2DBackend>(std::move(initial), config, walls, events);
  if (name == "box2d_rigid") return std::make_unique<Box2DRigidBackend>(std::move(initial), config, walls, events);
  std::string list;
  for (const auto& n : backend_names()) list += (list.empty() ? "" : ", ") + n;
  throw ScenarioError("--backend " + name + ": unknown backend; available: " + list);
}

}  // namespace silo
