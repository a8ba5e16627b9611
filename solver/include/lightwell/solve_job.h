// lightwell — a scene solved end to end, and the files of a solution: what `lightwell solve`
// does, shared by the command line, its batches and the Python package, so that each gives
// the same numbers and writes the same files (docs/cli.md, `lightwell solve`).
#pragma once

#include "lightwell/daylight.h"
#include "lightwell/radiosity.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace lw {

// Options over a scene file's "solver" settings, as `lightwell solve` takes them (and the
// Python package's solve()); an unset one keeps the scene's.
struct SolveOverrides {
  std::optional<std::string> method;  // auto, hierarchical, gauss-seidel, jacobi, progressive, direct
  std::optional<double> tolerance;    // to the method's own: progressive's unshot fraction, else the residual
  std::optional<int> rays_per_pair;
  std::optional<std::uint64_t> seed;
  std::optional<double> memory_budget_gib;  // GiB
  std::optional<double> link_tolerance;     // hierarchical τ
  bool ambient = false;                     // progressive: the ambient term
};

// The scene file's "solver" settings (method, tolerances, rays, seed, budget, hierarchy) with
// `overrides` over them. Throws std::invalid_argument for an unknown method or a value out of
// the command line's ranges.
SolveSettings solve_settings_of(const Scene &scene, const SolveOverrides &overrides = {});

// Whether a solve reports daylight factors: a sky without sunlight, and no electric light (no
// point sources, no emissive materials).
bool daylight_factors_apply(const Scene &scene);

// A solved scene: the scene as solved, its patches, the solution and its grids.
struct SolvedScene {
  Scene scene;
  SolveSettings settings;
  MeshingStats meshing;
  // The input mesh. Shared, so that moving a SolvedScene keeps the address the hierarchical
  // solution's leaves refer to.
  std::shared_ptr<const PatchMesh> mesh;
  RadiositySolution solution;  // its stages: meshing to grids, in s
  std::vector<GridResult> grids;  // in the scene's order
  double seconds = 0;  // wall time of the solve (s)

  // The patches of the per-patch arrays: the hierarchical solve's leaves, or else the mesh.
  const PatchMesh &patches() const { return solution.patches(*mesh); }
};

// Meshes, solves and measures every grid; writes nothing. Warnings go into
// solution.warnings and meshing.warnings. Throws InputError or std::runtime_error.
SolvedScene solve_scene(const Scene &scene, const SolveSettings &settings);

// Writes OUTDIR/solution.vtp, solution.lwb, grids/NAME.csv and .vtp, daylight_factors.csv
// (where they apply), timings.json, and report.json last, so that its presence marks a
// complete result (begin_outputs first withdraws an old one). Every file is written atomically.
void write_solution(const SolvedScene &s, const std::string &outdir);

// report.json's text (2-space indented, with a final newline): the mesh, the solver, the
// energy balance, the grids' statistics and the lights.
std::string solution_report_json(const SolvedScene &s);

// A grid's points as grids/NAME.csv writes them: x,y,z,nx,ny,nz,E_lx,E_direct_lx,E_indirect_lx
// (and DF_percent with daylight factors).
std::string grid_csv(const GridResult &g, const DaylightFactorSummary *df = nullptr);

// A solution to render, as `lightwell render` reads one: a solved folder (its solution.lwb) or
// a .lwb file, with the form-factor settings the solve sampled with, from report.json beside
// it (else the defaults, which are the solver's too), so that final gather subtracts the
// solve's own direct light.
struct SolvedFiles {
  std::string lwb;  // the baked file read
  BakedSolution baked;
  FormFactorSettings form_factors;
};
// Throws InputError: a folder without solution.lwb, a bad baked file.
SolvedFiles read_solved(const std::string &folder_or_lwb);

// `lightwell solve`: begin_outputs(outdir), solve_scene, write_solution. A run killed halfway
// leaves no report.json in OUTDIR.
SolvedScene solve_to(const Scene &scene, const SolveSettings &settings, const std::string &outdir);

}  // namespace lw
