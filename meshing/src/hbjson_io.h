// Private: reading Honeybee models (HBJSON, Ladybug Tools' honeybee-schema) into a scene.
#pragma once

#include "geometry_io.h"

namespace lw {

// Appends the model's rooms, faces, apertures (cut out of their faces), doors and shades,
// its Radiance modifiers as materials, and its sensor grids and views, in metres and the
// model's own z-up frame, then `req.transform`. Throws InputError naming the JSON path.
void load_hbjson(const GeometryRequest &req, Scene &scene, LoadContext &ctx);

}  // namespace lw
