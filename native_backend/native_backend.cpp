// The native backend: the soft-sphere step instantiated with the Verlet list.
#include "native_backend/native_backend.h"

#include "engine/soft_sphere_backend_impl.h"

namespace silo {

template class SoftSphereBackend<VerletList>;

}  // namespace silo
