// The Box2D backend: the soft-sphere step instantiated with Box2D's broadphase.
#include "box2d_backend/box2d_backend.h"

#include "engine/soft_sphere_backend_impl.h"

namespace silo {

template class SoftSphereBackend<Box2DPairs>;

}  // namespace silo
