#pragma once
// The Box2D backend: the soft-sphere step of native_backend/ with Box2D's broadphase as the pair
// finder (box2d_pairs.h explains the precision choices). Same contact law, integrator, walls,
// checks and outputs as the native backend; only the pair search, and so the order of the force
// sums, differs.
#include "box2d_backend/box2d_pairs.h"
#include "engine/soft_sphere_backend.h"

namespace silo {

using Box2DBackend = SoftSphereBackend<Box2DPairs>;
extern template class SoftSphereBackend<Box2DPairs>;

}  // namespace silo
