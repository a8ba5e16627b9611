// The solve job shared by `solve` and `batch`: a scene to OUTDIR with every output file.
#pragma once

#include "lightwell/radiosity.h"

#include <string>
#include <vector>

namespace lw::app {

struct SolveJobResult {
  RadiositySolution solution;
  std::vector<GridResult> grids;
  std::size_t patches = 0;
  std::string report;  // report.json's text
};

// Scene-file solver settings onto solve settings.
void apply_scene_solver_settings(const Scene &scene, SolveSettings &st);

// Meshes and solves `scene`, and writes OUTDIR/solution.vtp, solution.lwb, grids/NAME.csv
// and .vtp, and report.json (last, so that its presence marks a complete result).
SolveJobResult run_solve_job(const Scene &scene, const SolveSettings &st, const std::string &outdir);

// Whether the job writes daylight factors: a sky without sunlight, and no electric light (no
// point sources, no emissive materials).
bool daylight_factors_apply(const Scene &scene);

}  // namespace lw::app
