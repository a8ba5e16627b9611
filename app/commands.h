// The lightwell executable's subcommands: each registers its options and returns its action.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace lw::app {

using Action = std::function<int()>;

Action add_mesh_command(CLI::App &app);
Action add_solve_command(CLI::App &app);
Action add_daylight_command(CLI::App &app);
Action add_batch_command(CLI::App &app);
Action add_view_command(CLI::App &app);
Action add_render_command(CLI::App &app);
Action add_plot_command(CLI::App &app);

}  // namespace lw::app
