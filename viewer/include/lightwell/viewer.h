// lightwell — viewer: radiosities to pictures (final ray-traced pass, interactive viewer).
#pragma once

#include "lightwell/solver.h"

namespace lw {

// The OpenImageIO and VTK versions the viewer was built against.
std::string image_library_versions();

}  // namespace lw
