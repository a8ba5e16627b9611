// lightwell — annual, climate-based daylight: daylight coefficients through one hierarchy and
// many right-hand sides, a year of Perez skies from a weather file, hourly illuminance at every
// grid point, and the metrics of IES LM-83 (docs/daylight.md, "Annual daylight").
//
// Units: illuminance in lx, luminance in cd/m², time in hours.
#pragma once

#include "lightwell/radiosity.h"
#include "lightwell/weather.h"

#include <cstdint>
#include <string>
#include <vector>

namespace lw {

struct AnnualSettings {
  // Reinhart MF:m of the sky's right-hand sides (the light that reaches the grids through the
  // surfaces: m = 1, Tregenza's 145 patches and the ground) and of the grid points' own view of
  // the sky (their direct sky component: m = 6, 5186 patches of about 2°).
  int sky_subdivisions = 2;
  int direct_subdivisions = 6;
  // The sun's right-hand sides: one per Reinhart MF:m patch that the year's sun passes through
  // (m = 4, patches of about 3°); each hour's sun takes its patch's. Its direct light at the
  // grid points is exact, by a shadow ray at each hour's own position.
  int sun_subdivisions = 4;
  double ground_reflectance = 0.2;
  double north_deg = 0;  // true north, counter-clockwise from the scene's north (as Sky::north_deg)
  // LM-83's analysis period: 08:00 to 18:00 local standard time, every day of the year.
  int first_hour = 9, last_hour = 18;  // EPW hours (ending at): 9 is 08:00–09:00
  double da_threshold_lx = 300;         // daylight autonomy, sDA
  double sda_time_fraction = 0.5;       // sDA: points that reach it for half the hours
  double ase_threshold_lx = 1000;       // direct sunlight, ASE
  double ase_hours = 250;               // ASE: points that get more for more hours than this
  double tolerance = 1e-4;              // of each right-hand side's solve
  // LM-83's operable blinds, one group per grid (the windows that light its space): closed for
  // an hour when more than blind_trigger_share of the grid's points get more than
  // ase_threshold_lx of direct sunlight. Closed, they act as a neutral screen over the
  // windows: every point's daylight for that hour times blind_transmittance (a screen passes
  // sky, ground and sun alike, its openness included; the daylight of a room whose daylight
  // all enters through its windows is linear in their transmittance). DA, cDA and sDA count
  // the blinds; ASE, as LM-83 states it, does not. 1: no blinds.
  double blind_transmittance = 1;
  double blind_trigger_share = 0.02;
};

struct AnnualGrid {
  std::string name;
  std::vector<Vec3> positions_m, normals;
  double cell_area_m2 = 0;  // 0 for a list of points
  std::size_t hours = 0;    // the weather's hours
  // Illuminance at each point and hour (lx; point-major: [point × hours + hour]), and its
  // direct sunlight part (no sky, no reflections: what ASE counts).
  std::vector<float> hourly_lx, hourly_sun_lx;
  // Per point, over the analysis period's occupied hours: the share at or above
  // da_threshold_lx (daylight autonomy), the continuous DA (below it, E / threshold counts
  // in part), and the hours of direct sunlight above ase_threshold_lx.
  std::vector<double> da, cda;
  std::vector<int> sun_hours;
  // LM-83: the share of the grid (by area for a rectangle's cells, else by points) whose DA
  // reaches sda_time_fraction, and whose sun hours pass ase_hours.
  double sda = 0, ase = 0;
  double mean_da = 0;
  // Per hour, whether the grid's blinds are closed (with blinds: AnnualSettings), and the
  // occupied hours they are.
  std::vector<std::uint8_t> blinds_closed;
  std::size_t blinds_closed_hours = 0;
};

// The LM-83 metrics of a grid from its hourly illuminance and direct sunlight: the blinds'
// hours, DA, cDA, sun hours, sDA, ASE and the mean DA. `occupied`: per hour, whether it is in
// the analysis period.
void annual_metrics(AnnualGrid &grid, const std::vector<std::uint8_t> &occupied, const AnnualSettings &an);

struct AnnualStats {
  std::size_t patches = 0;  // of the mesh
  std::size_t sky_patches = 0, direct_patches = 0, sun_patches = 0;  // right-hand sides and bins
  std::size_t occupied_hours = 0, daylit_hours = 0;
  std::uint64_t rays = 0;
  double coefficient_bytes = 0;  // the grids' coefficients
  std::vector<StageTime> stages;
};

struct AnnualResult {
  Weather weather;  // the weather file read
  std::vector<AnnualGrid> grids;
  AnnualStats stats;
  RadiositySolution reference;  // the solve that refined the hierarchy (under an overcast sky)
};

// The year of `weather` at every grid of `scene`, daylight only (lights and emitters off):
// one hierarchy (refined for the CIE overcast sky), a right-hand side per sky patch and per
// sun patch, the grids' gathers recorded once and replayed on each. `settings.method` is
// ignored: the coefficients need the hierarchical method. Throws std::invalid_argument for a
// scene without grids.
AnnualResult annual_daylight(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays, const Weather &weather,
                             const SolveSettings &settings, const AnnualSettings &annual = {});

// Writes OUTDIR/annual/: each grid's hourly illuminance as <grid>.npy (float32, points ×
// hours, lx), <grid>_points.csv (DA, cDA, direct-sun hours per point), <grid>.vtp, a plan of
// its DA as <grid>_da.svg, and summary.csv; then OUTDIR/report.json. Each file atomically.
void write_annual(const AnnualResult &r, const Scene &scene, const AnnualSettings &an,
                  const std::string &outdir);

// The electric light off: no lights and no emission (daylight studies). Returns the number of
// lights and of emissive materials switched off.
std::pair<std::size_t, std::size_t> switch_off_electric_light(Scene &scene);

}  // namespace lw
