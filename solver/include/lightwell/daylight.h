// lightwell — daylight at points: the sky, the ground beyond the scene and the sun, seen
// through openings and thin glazing (docs/daylight.md).
//
// Units: illuminance in lx (photometric Y; daylight is white, so each RGB channel carries
// the same value).
#pragma once

#include "lightwell/form_factors.h"
#include "lightwell/radiosity.h"
#include "lightwell/sky.h"

#include <vector>

namespace lw {

// How finely the hemisphere is integrated (docs/daylight.md, "The sky at a point").
struct SkySampling {
  int base_cells = 64;  // base × base cells of the square that maps onto the hemisphere
  int max_depth = 6;    // cells whose samples disagree split into 4, this many times at most
};

// Illuminance at p (unit normal n, ε offset along it) straight from the sky and, below the
// horizon, from the ground beyond the scene: ∫ L(ω) max(0, n·ω) V(p, ω) dω, where V passes
// thin glazing at its angular transmittance. Adaptive over the hemisphere about n;
// deterministic. `rays`, if given, counts the rays cast.
double sky_illuminance_lx(const SkyDistribution &sky, const RayEngine &engine, const Vec3 &p, const Vec3 &n,
                          const SkySampling &sampling = {}, std::uint64_t *rays = nullptr);

// Daylight coefficients at p: coef[k] = ∫_patch k max(0, n·ω) V(p, ω) dω (lx per cd/m² of
// patch k's luminance; patch 0 the ground), by the same cubature, so that Σ_k coef[k] L_k is
// sky_illuminance_lx for a sky of luminance L_k on each patch. `frame`: the scene's up and
// north (its luminances are not used). With `moments`, also their first moments about each
// patch's centre, 2 per patch: ∫ (sin α − sin α_c) … dω and ∫ (φ − φ_c) … dω (φ in radians;
// 0 for the ground and the zenith cap), for a luminance linear over each patch (PatchMeans).
void sky_coefficients(const SkyDistribution &frame, const SkyPatches &patches, const RayEngine &engine, const Vec3 &p,
                      const Vec3 &n, std::vector<double> &coef, const SkySampling &sampling = {},
                      std::uint64_t *rays = nullptr, std::vector<double> *moments = nullptr);

// The sun's direct illuminance at p (unit normal n): E_n max(0, n·s) V(p, s); 0 when the sun
// is down or the sky has none.
double sun_illuminance_lx(const SkyDistribution &sky, const RayEngine &engine, const Vec3 &p, const Vec3 &n);

// Daylight factors of a grid, DF = E_inside / E_outside (%), E_outside the sky's unobstructed
// horizontal illuminance (no sun: the daylight factor is defined under an overcast sky).
struct DaylightFactorSummary {
  std::vector<double> df_percent;  // per point
  double mean_percent = 0, median_percent = 0, min_percent = 0, max_percent = 0;
  double threshold_percent = 2;
  // The share of the grid at or above the threshold: by area for a rectangle's cells
  // (area_above_m2 of area_m2), else by point count (area_m2 = 0).
  double fraction_above = 0, area_above_m2 = 0, area_m2 = 0;
};
DaylightFactorSummary daylight_factors(const GridResult &grid, double outside_lx, double threshold_percent = 2);

}  // namespace lw
