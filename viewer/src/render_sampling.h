// Deterministic sampling for the final pass: every random number is a pure function of
// (pixel, sample, ray-tree branch, purpose), never of the thread that asks, so an image is
// the same for any thread count or tile size. The functions are the solver's
// (lightwell/sampling.h).
#pragma once

#include "lightwell/sampling.h"

namespace lw {
namespace render_detail = detail;
}  // namespace lw
