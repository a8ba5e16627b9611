// Private: a scene's "lights": point sources, and photometric luminaires read from their
// IES or EULUMDAT files, aimed, rescaled, maintained and laid out in arrays.
#pragma once

#include "json_reader.h"

#include <filesystem>
#include <map>
#include <memory>
#include <vector>

namespace lw::detail {

// Files already read, so that the luminaires of one file share their photometry.
using PhotometryCache = std::map<std::filesystem::path, std::shared_ptr<const Photometry>>;

// Appends the light(s) of entry `n` (index `index` in "lights"; an array entry gives
// several) to `out`. Photometry files are relative to `scene_dir`.
// The default axis is the scene's down, -scene_up; tilt is measured from it.
void read_light(const JsonNode &n, int index, const std::filesystem::path &scene_dir, PhotometryCache &cache,
                const Vec3 &scene_up, std::vector<PointLight> &out);

// Warnings for lights that lie on a face (within 0.1 mm): the share of their flux aimed
// into it (behind the face) passes through it and lights nothing. One per light, and only
// where that share is over 0.1 % (a downlight on its ceiling, aimed away, is fine).
std::vector<std::string> lights_on_surfaces(const Scene &scene);

}  // namespace lw::detail
