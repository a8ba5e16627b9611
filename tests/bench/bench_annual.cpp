// Annual daylight (issue 17): a year of the bundled PVGIS weather by daylight coefficients,
// against one direct daylight solve of the same scene, in wall time and peak memory; and the
// coefficients against direct solves with each hour's own Perez sky and sun, at 5 points of
// the first grid, for hours of three days (clear 28 May, overcast 23 April, mixed 20 March).
//
// Each measurement runs in a child process of its own (fork; wait4 gives its peak resident
// set), so that one does not inherit the other's memory.
//
//   bench_annual [--compare-only] [SCENE [MAX_EDGE_M [HOURS...]]]
// default: data/office/scene.json at its own max_edge_m, hours 8 10 12 14 16 (EPW hours, each
// the one ending then; 0 compares none), 5 points of each grid. --compare-only skips the timing of the year and of
// one direct solve.
#include "lightwell/annual.h"
#include "lightwell/daylight.h"
#include "lightwell/meshing.h"
#include "lightwell/progress.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using namespace lw;
using Clock = std::chrono::steady_clock;

const std::string kEpw = std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw";

struct Prepared {
  Scene scene;
  PatchMesh mesh;
  std::unique_ptr<RayEngine> rays;
};

Prepared prepare(const std::string &path, double max_edge_m) {
  Prepared p;
  p.scene = load_scene(path);
  if (max_edge_m > 0) p.scene.meshing.max_edge_m = max_edge_m;
  switch_off_electric_light(p.scene);
  p.mesh = mesh_scene(p.scene);
  p.rays = std::make_unique<RayEngine>(p.mesh, p.scene.materials);
  return p;
}

SolveSettings settings() {
  SolveSettings st;
  st.method = SolveMethod::Hierarchical;
  return st;
}

// Runs f in a child process; its wall time (s) and peak resident memory (MiB).
template <class F>
std::pair<double, double> in_child(F f) {
  std::fflush(stdout);
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    f();
    std::fflush(stdout);
    std::_Exit(0);
  }
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_annual: the child failed\n");
    std::exit(1);
  }
  return {std::chrono::duration<double>(Clock::now() - t0).count(), double(ru.ru_maxrss) / 1024};
}

}  // namespace

int main(int argc, char **argv) {
  const bool compare_only = argc > 1 && std::string(argv[1]) == "--compare-only";
  if (compare_only) --argc, ++argv;
  const std::string scene_path = argc > 1 ? argv[1] : std::string(LIGHTWELL_DATA_DIR) + "/office/scene.json";
  const double max_edge_m = argc > 2 ? std::atof(argv[2]) : 0;
  std::vector<int> hours;
  for (int i = 3; i < argc; ++i)
    if (std::atoi(argv[i]) > 0) hours.push_back(std::atoi(argv[i]));
  if (argc <= 3) hours = {8, 10, 12, 14, 16};
  const Weather w = read_epw(kEpw);
  Progress::set_enabled(false);
  {
    const Prepared p = prepare(scene_path, max_edge_m);
    std::printf("bench_annual: %s, %zu patches (max edge %.3g m), %zu grid points; weather %s, %zu hours\n",
                p.scene.name.c_str(), p.mesh.size(), p.scene.meshing.max_edge_m, p.scene.grids.at(0).points.size(),
                kEpw.c_str(), w.hours.size());
  }

  if (!compare_only) {
    // One direct daylight solve (the CIE overcast sky) with its grids.
    const auto direct = in_child([&] {
      Prepared p = prepare(scene_path, max_edge_m);
      Sky sky;
      p.scene.sky = sky;
      const RadiositySolution sol = solve_radiosity(p.scene, p.mesh, *p.rays, settings());
      const FormFactors ff(p.mesh, *p.rays);
      for (const Grid &g : p.scene.grids) grid_illuminance(p.scene, g, p.mesh, *p.rays, ff, sol);
      std::printf("  direct solve: %zu leaves, %zu links\n", sol.hierarchy_stats.leaves, sol.hierarchy_stats.links);
    });
    // The year.
    const auto annual = in_child([&] {
      const Prepared p = prepare(scene_path, max_edge_m);
      const AnnualResult a = annual_daylight(p.scene, p.mesh, *p.rays, w, settings());
      std::printf("  annual: %zu sky + %zu sun right-hand sides, %zu fine sky patches, %zu leaves, %.1f MiB of coefficients\n",
                  a.stats.sky_patches, a.stats.sun_patches, a.stats.direct_patches, a.reference.hierarchy_stats.leaves,
                  a.stats.coefficient_bytes / double(1 << 20));
      for (const auto &s : a.stats.stages) std::printf("    %-28s %8.2f s\n", s.stage.c_str(), s.seconds);
      for (const AnnualGrid &g : a.grids)
        std::printf("    grid %-20s sDA %.1f %%, ASE %.1f %%, mean DA %.1f %%\n", g.name.c_str(), 100 * g.sda, 100 * g.ase,
                    100 * g.mean_da);
    });
    std::printf("one direct solve: %8.2f s wall, %7.0f MiB peak\n", direct.first, direct.second);
    std::printf("the year (8760 h): %8.2f s wall, %7.0f MiB peak  (%.1f direct solves' time)\n", annual.first,
                annual.second, annual.first / direct.first);
  }

  if (hours.empty()) return 0;
  // The coefficients against direct solves.
  in_child([&] {
    Prepared p = prepare(scene_path, max_edge_m);
    const std::vector<std::array<int, 2>> days = {{5, 28}, {4, 23}, {3, 20}};
    const AnnualResult a = annual_daylight(p.scene, p.mesh, *p.rays, w, settings());
    double worst = 0, sum = 0;
    int count = 0;
    std::printf("coefficients against direct solves, %s, 5 points of each grid:\n", p.scene.name.c_str());
    for (std::size_t i = 0; i < w.hours.size(); ++i) {
      const WeatherHour &h = w.hours[i];
      bool chosen = false;
      for (const auto &d : days) chosen |= h.month == d[0] && h.day == d[1];
      if (!chosen || std::find(hours.begin(), hours.end(), h.hour) == hours.end()) continue;
      Scene s = p.scene;
      s.sky = weather_sky(w, h);
      if (!(s.sky->diffuse_horizontal_lx > 0)) continue;
      const RadiositySolution sol = solve_radiosity(s, p.mesh, *p.rays, settings());
      const FormFactors ff(p.mesh, *p.rays);
      for (std::size_t gi = 0; gi < a.grids.size(); ++gi) {
        const AnnualGrid &g = a.grids[gi];
        const std::size_t n = g.positions_m.size();
        const GridResult d = grid_illuminance(s, s.grids[gi], p.mesh, *p.rays, ff, sol);
        std::printf("  %02d-%02d hour %2d (sun %5.1f°, ε %5.2f) %-16s:", h.month, h.day, h.hour,
                    s.sky->sun->altitude_deg, s.sky->perez_epsilon, g.name.c_str());
        for (std::size_t k : {std::size_t(0), n / 4, n / 2, (3 * n) / 4, n - 1}) {
          const double want = d.points[k].total_lx(), got = g.hourly_lx[k * g.hours + i];
          const double rel = got / want - 1;
          worst = std::max(worst, std::abs(rel));
          sum += std::abs(rel);
          ++count;
          std::printf(" %8.0f lx %+6.2f %%", want, 100 * rel);
        }
        std::printf("\n");
      }
    }
    std::printf("  worst %.2f %%, mean |error| %.2f %% over %d values\n", 100 * worst, 100 * sum / std::max(1, count),
                count);
  });
  return 0;
}
