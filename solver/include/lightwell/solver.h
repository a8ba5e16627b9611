// lightwell — solver: patches to radiosities (form factors, the radiosity system).
#pragma once

#include "lightwell/meshing.h"

namespace lw {

// The Embree version the solver was built against, e.g. "3.13.5".
const char *ray_engine_version();

}  // namespace lw
