#pragma once
// The native backend: the soft-sphere DEM with a Verlet list over the cell list (the reference).
#include "engine/soft_sphere_backend.h"
#include "native_backend/cell_list.h"
#include "native_backend/verlet_list.h"

namespace silo {

using NativeBackend = SoftSphereBackend<VerletList>;
extern template class SoftSphereBackend<VerletList>;

}  // namespace silo
