// lightwell: a radiosity-first architectural lighting solver.
#include "commands.h"

#include "lightwell/progress.h"
#include "lightwell/viewer.h"

#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <exception>
#include <map>

int main(int argc, char **argv) {
  CLI::App app{"lightwell: a radiosity-first architectural lighting solver.\n"
               "Scenes are JSON files (docs/scene-format.md) or bare model files: OBJ with its MTL, Honeybee HBJSON, glTF, FBX, COLLADA, 3DS, STL, DXF."};
  app.require_subcommand(1);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "No progress lines")->trigger_on_parse();
  app.set_version_flag("--version", std::string("lightwell " LIGHTWELL_VERSION " (Embree ") + lw::ray_engine_version() + ", " +
                                        lw::image_library_versions() + ")");
  std::map<const CLI::App *, lw::app::Action> actions;
  auto reg = [&](lw::app::Action a) { actions[app.get_subcommands({}).back()] = std::move(a); };
  reg(lw::app::add_mesh_command(app));
  reg(lw::app::add_solve_command(app));
  reg(lw::app::add_daylight_command(app));
  reg(lw::app::add_batch_command(app));
  reg(lw::app::add_view_command(app));
  reg(lw::app::add_plot_command(app));
  reg(lw::app::add_render_command(app));
  int threads = 0;
  app.add_option("--threads", threads, "Worker threads (default: all cores); results do not depend on it")
      ->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    return app.exit(e);
  }
  lw::Progress::set_enabled(!quiet);
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  for (const CLI::App *sub : app.get_subcommands()) {
    try {
      return actions.at(sub)();
    } catch (const lw::InputError &e) {
      std::fprintf(stderr, "lightwell: error: %s\n", e.what());
      return 2;
    } catch (const std::exception &e) {
      std::fprintf(stderr, "lightwell: error: %s\n", e.what());
      return 1;
    }
  }
  return 1;
}
