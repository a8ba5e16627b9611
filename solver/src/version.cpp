#include "lightwell/solver.h"

#include <embree3/rtcore_config.h>

namespace lw {

const char *ray_engine_version() { return RTC_VERSION_STRING; }

}  // namespace lw
