// Benchmark of the radiosity solve (issue: speed and scale). Prints patches, rays, time per
// stage and peak memory for
//   1. the Cornell Box at about 5,000 patches: form factors plus the Gauss-Seidel solve;
//   2. a generated building floor of about 50,000 patches (2 × 8 offices along a corridor,
//      doors and windows open): progressive refinement to 1 % unshot flux.
// Each case runs in its own child process, so that its peak memory is its own.
//
//   bench_solve [cornell] [building] [--building-scene FILE]
//
// Without a building scene it generates one with data/buildings/make_building.py.
#include "lightwell/progress.h"
#include "lightwell/radiosity.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

namespace {

using Clock = std::chrono::steady_clock;

double peak_mib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;
}

void report(const char *title, const lw::PatchMesh &mesh, const lw::RadiositySolution &sol, double mesh_s,
            double bvh_s, double total_s) {
  std::printf("%s\n", title);
  std::printf("  patches            %zu\n", mesh.size());
  std::printf("  method             %s, %d %s, residual %.3g\n", lw::method_name(sol.method), sol.iterations,
              sol.method == lw::SolveMethod::Progressive ? "shots" : "sweeps", sol.residual);
  std::printf("  rays               %llu\n", static_cast<unsigned long long>(sol.rays));
  std::printf("  stage meshing      %8.2f s\n", mesh_s);
  std::printf("  stage ray engine   %8.2f s\n", bvh_s);
  for (const auto &s : sol.stages) std::printf("  stage %-12s %8.2f s\n", s.stage.c_str(), s.seconds);
  std::printf("  total              %8.2f s\n", total_s);
  std::printf("  energy balance     %.4f %%\n", 100 * sol.energy.relative_error());
  std::printf("  peak memory        %.0f MiB\n", peak_mib());
  std::fflush(stdout);
}

void run_case(const std::string &scene_file, double max_edge_m, lw::SolveMethod method, double tol,
              const char *title) {
  lw::Progress::set_enabled(false);
  const auto t0 = Clock::now();
  lw::Scene scene = lw::load_scene(scene_file);
  if (max_edge_m > 0) scene.meshing.max_edge_m = max_edge_m;
  auto t = Clock::now();
  const lw::PatchMesh mesh = lw::mesh_scene(scene);
  const double mesh_s = std::chrono::duration<double>(Clock::now() - t).count();
  t = Clock::now();
  const lw::RayEngine rays(mesh);
  const double bvh_s = std::chrono::duration<double>(Clock::now() - t).count();
  lw::SolveSettings st;
  st.method = method;
  st.tolerance = 1e-5;
  st.progressive_tolerance = tol;
  const lw::RadiositySolution sol = lw::solve_radiosity(scene, mesh, rays, st);
  report(title, mesh, sol, mesh_s, bvh_s, std::chrono::duration<double>(Clock::now() - t0).count());
}

template <class Fn>
int in_child(Fn fn) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      fn();
      std::_Exit(0);
    } catch (const std::exception &e) {
      std::fprintf(stderr, "bench_solve: %s\n", e.what());
      std::_Exit(1);
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

int main(int argc, char **argv) {
  bool cornell = false, building = false;
  std::string building_scene;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "cornell") cornell = true;
    else if (s == "building") building = true;
    else if (s == "--building-scene" && a + 1 < argc) building_scene = argv[++a];
    else {
      std::fprintf(stderr, "usage: bench_solve [cornell] [building] [--building-scene FILE]\n");
      return 2;
    }
  }
  if (!cornell && !building) cornell = building = true;
  std::printf("bench_solve: %u hardware threads\n", std::thread::hardware_concurrency());
  int rc = 0;
  if (cornell)
    rc |= in_child([] {
      // 0.044 m gives about 5,000 patches.
      run_case(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json", 0.044, lw::SolveMethod::GaussSeidel,
               1e-3, "Cornell Box, ~5,000 patches: form factors + Gauss-Seidel");
    });
  if (building) {
    if (building_scene.empty()) {
      const auto dir = std::filesystem::temp_directory_path() / "lightwell_bench_building";
      const std::string cmd = "python3 " + std::string(LIGHTWELL_DATA_DIR) + "/buildings/make_building.py " +
                              dir.string() + " --offices 8 --max-edge 0.42";
      if (std::system(cmd.c_str()) != 0) {
        std::fprintf(stderr, "bench_solve: could not generate the building (%s)\n", cmd.c_str());
        return 1;
      }
      building_scene = (dir / "scene.json").string();
    }
    rc |= in_child([&] {
      run_case(building_scene, 0, lw::SolveMethod::Progressive, 0.01,
               "Building floor, ~50,000 patches: progressive refinement to 1% unshot flux");
    });
  }
  return rc;
}
