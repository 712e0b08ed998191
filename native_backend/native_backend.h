#pragma once
// The native backend: the soft-sphere DEM with a Verlet list over the cell list (the reference).
#include "native_backend/cell_list.h"
#include "native_backend/verlet_list.h"
#include "native_backend/soft_sphere_backend.h"
