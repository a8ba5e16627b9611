// lightwell view OUTDIR: walk through a baked solution (VTK), or write a screenshot of it.
#include "commands.h"

#include "lightwell/view.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace lw::app {

namespace {

struct ViewCliOptions {
  std::string outdir, screenshot, view, false_colour;
  std::vector<int> size;
  std::vector<double> range;
  double exposure = 0;
  bool exposure_set = false, edges = false, grids = false;
};

int run_view(const ViewCliOptions &c) {
  ViewOptions o;
  o.outdir = c.outdir;
  o.screenshot = c.screenshot;
  o.view = c.view;
  o.false_colour = c.false_colour == "lux"  ? FalseColour::Illuminance
                   : c.false_colour == "cd" ? FalseColour::Luminance
                                            : FalseColour::Off;
  if (c.size.size() == 2) {
    o.width = c.size[0];
    o.height = c.size[1];
  }
  if (c.range.size() == 2) o.range = std::array<double, 2>{c.range[0], c.range[1]};
  if (c.exposure_set) o.exposure_ev = c.exposure;
  o.edges = c.edges;
  o.grids = c.grids;
  run_viewer(o);
  if (!o.screenshot.empty()) std::printf("wrote      %s\n", o.screenshot.c_str());
  return 0;
}

}  // namespace

Action add_view_command(CLI::App &app) {
  auto o = std::make_shared<ViewCliOptions>();
  CLI::App *cmd = app.add_subcommand(
      "view", "Walk through a solved scene (OUTDIR of `lightwell solve`), or write a screenshot of it");
  cmd->add_option("outdir", o->outdir, "Output folder of `lightwell solve` (holds solution.lwb)")->required();
  cmd->add_option("--screenshot", o->screenshot, "Write a PNG offscreen instead of opening a window");
  cmd->add_option("--view", o->view, "Start at this named view of the scene (default: its first)");
  cmd->add_option("--false-color", o->false_colour, "False colour: lux (illuminance) or cd (luminance, cd/m²)")
      ->check(CLI::IsMember({"lux", "cd"}));
  cmd->add_option("--range", o->range, "False-colour range LO HI (lx or cd/m²; default 0 to the brightest "
                                       "non-emitting surface)")
      ->expected(2);
  cmd->add_option("--size", o->size, "Image size W H in pixels (default: the view's, else 1024 768)")
      ->expected(2)
      ->check(CLI::Range(16, 16384));
  cmd->add_option_function<double>(
         "--exposure",
         [o](const double &ev) {
           o->exposure = ev;
           o->exposure_set = true;
         },
         "Exposure in stops: 1 cd/m² × 2^EV is white (default: automatic, from the log-average luminance)")
      ->check(CLI::Range(-64.0, 64.0));
  cmd->add_flag("--edges", o->edges, "Draw the patch edges");
  cmd->add_flag("--grids", o->grids, "Draw the measurement grids (OUTDIR/grids/*.csv) as points coloured by lx");
  cmd->parse_complete_callback([o] {
    if (o->range.size() == 2 && !(o->range[1] > o->range[0]))
      throw CLI::ValidationError("--range", "HI must be greater than LO");
  });
  return [o] { return run_view(*o); };
}

}  // namespace lw::app
