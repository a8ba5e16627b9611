// lightwell — isolux plans: a measurement grid seen from its normal, as lighting designers
// hand them to clients (docs/plans.md). A false-colour field of the illuminance in bands
// between round values, the isolux contours at those values with their numbers, the room's
// outline where its surfaces cut the grid's plane, the luminaires, a legend and a title
// block (scene, grid, E_avg, E_min, E_max, U0, maintenance factor).
//
// Units: illuminance in lx, lengths in m; the picture's in px.
#pragma once

#include "lightwell/radiosity.h"

#include <string>
#include <vector>

namespace lw {

struct PlanSettings {
  int width_px = 1400;            // the picture's width; its height follows the plan's aspect
  std::vector<double> levels_lx;  // the isolux values; empty: plan_levels(E_min, E_max)
};

// Round isolux values strictly inside (lo_lx, hi_lx): the multiples of the largest step of
// 1, 2, 2.5 or 5 × 10^k that gives four or more of them (and at most ten). Empty when the
// range is empty or not finite.
std::vector<double> plan_levels(double lo_lx, double hi_lx);

// Draws grid `grid` of the baked solution `baked` to `path`: .svg (vector, text as text,
// the plan's frame in data- attributes) or .png (rendered offscreen by VTK through X: a
// display, or else a private Xvfb). The grid needs three points or more, not all on one
// line. Writes atomically; throws InputError for such a grid or an unknown extension, and
// std::runtime_error when the PNG cannot be rendered.
void write_plan(const BakedSolution &baked, const GridResult &grid, const std::string &path,
                const PlanSettings &settings = {});

// A grid as `lightwell solve` wrote it to a CSV file (grids/NAME.csv), with its E_avg,
// E_min and E_max. Throws InputError naming the file and line of a malformed row.
GridResult read_grid_result(const std::string &csv_path);

// `lightwell plot OUTDIR`: the plan of each grid of a solved folder (or of the one named),
// to `out` (one grid; its extension picks the format) or, when `out` is a folder or empty,
// to OUTDIR/grids/NAME.plan.png and .svg. Returns the files written. Throws InputError.
std::vector<std::string> plot_solved(const std::string &outdir, const std::string &grid_name, const std::string &out,
                                     const PlanSettings &settings = {});

}  // namespace lw
