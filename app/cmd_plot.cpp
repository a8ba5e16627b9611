// lightwell plot OUTDIR: isolux plans of a solved scene's grids (plan.h, docs/plans.md).
#include "commands.h"

#include "lightwell/plan.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace lw::app {

namespace {

struct PlotCliOptions {
  std::string outdir, grid, out;
  int width = 1400;
  std::vector<double> levels;
};

}  // namespace

Action add_plot_command(CLI::App &app) {
  auto o = std::make_shared<PlotCliOptions>();
  CLI::App *cmd = app.add_subcommand(
      "plot", "Draw isolux plans of a solved scene's grids: false colour, labelled isolux lines, the room's "
              "outline, the luminaires and a title block, as PNG or SVG");
  cmd->add_option("outdir", o->outdir, "Output folder of `lightwell solve` (holds solution.lwb and grids/)")->required();
  cmd->add_option("--grid", o->grid, "The grid to plot (default: every grid)");
  cmd->add_option("-o,--output", o->out,
                  "plan.png or plan.svg for one grid; a folder, or nothing, for OUTDIR/grids/NAME.plan.png and .svg");
  cmd->add_option("--width", o->width, "Picture width in pixels (default 1400)")->check(CLI::Range(400, 8000));
  cmd->add_option("--levels", o->levels, "Isolux values in lx (default: round values over the grid's range)")
      ->check(CLI::PositiveNumber);
  return [o] {
    PlanSettings s;
    s.width_px = o->width;
    s.levels_lx = o->levels;
    for (const std::string &f : plot_solved(o->outdir, o->grid, o->out, s)) std::printf("wrote      %s\n", f.c_str());
    return 0;
  };
}

}  // namespace lw::app
