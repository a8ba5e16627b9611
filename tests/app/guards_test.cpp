// Numerical guards and resource limits, end to end (docs/hardening.md): inputs at the edge
// of what makes sense either solve to finite figures or fail with a clear error, and a scene
// too big for the machine's memory fails before it starts. Every output these solves write
// is also scanned for NaN and Inf by the suite's outputs.finite.
#include "cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using lwtest::CliRun;
using lwtest::CliTempDir;
using lwtest::lightwell;
using lwtest::read_text;

// A closed 4 × 3 × 4 m room (floor, ceiling, walls: their own materials), faces inward,
// and `extra` OBJ lines after it (vertex numbers go on from 25).
std::string room_obj(const std::string &extra = "") {
  return "usemtl floor\nv 0 0 0\nv 0 0 4\nv 4 0 4\nv 4 0 0\nf 1 2 3 4\n"
         "usemtl ceiling\nv 0 3 0\nv 4 3 0\nv 4 3 4\nv 0 3 4\nf 5 6 7 8\n"
         "usemtl wall\nv 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nf 9 10 11 12\n"
         "v 0 0 4\nv 0 3 4\nv 4 3 4\nv 4 0 4\nf 13 14 15 16\n"
         "v 0 0 0\nv 0 3 0\nv 0 3 4\nv 0 0 4\nf 17 18 19 20\n"
         "v 4 0 0\nv 4 0 4\nv 4 3 4\nv 4 3 0\nf 21 22 23 24\n" +
         extra;
}

json room_scene(double rho_floor, double rho_wall, double rho_ceiling) {
  return {{"geometry", {{{"file", "room.obj"}}}},
          {"materials",
           {{"floor", {{"diffuse", rho_floor}}}, {"wall", {{"diffuse", rho_wall}}}, {"ceiling", {{"diffuse", rho_ceiling}}}}},
          {"meshing", {{"max_edge_m", 1.0}}},
          {"lights", {{{"name", "lamp"}, {"position_m", {2, 2.5, 2}}, {"flux_lm", 1000}}}},
          {"grids",
           {{{"name", "wp"}, {"origin_m", {0.25, 0.8, 0.25}}, {"u_m", {3.5, 0, 0}}, {"v_m", {0, 0, 3.5}},
             {"counts", {4, 4}}, {"normal", {0, 1, 0}}}}}};
}

struct Solved {
  CliRun run;
  json report;
};

// Writes the room (with `extra` OBJ lines) and `scene`, solves it, and reads its report.
Solved solve(const CliTempDir &tmp, const json &scene, const std::string &extra = "",
             const std::string &options = "") {
  std::ofstream(tmp.path() / "room.obj") << room_obj(extra);
  std::ofstream(tmp.path() / "scene.json") << scene.dump(1);
  Solved s;
  s.run = lightwell("solve " + (tmp.path() / "scene.json").string() + " -o " + (tmp.path() / "out").string() +
                        " " + options,
                    tmp.path() / "log");
  if (fs::exists(tmp.path() / "out" / "report.json")) s.report = json::parse(read_text(tmp.path() / "out" / "report.json"));
  return s;
}

// Each grid point's E_lx (the 7th column of grids/NAME.csv).
std::vector<double> grid_lx(const fs::path &csv) {
  std::istringstream in(read_text(csv));
  std::vector<double> e;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c;
    for (int k = 0; k < 7 && std::getline(ss, c, ','); ++k) {
    }
    e.push_back(std::stod(c));
  }
  return e;
}

void expect_finite_figures(const json &report) {
  for (const char *k : {"emitted", "absorbed", "escaped"}) EXPECT_TRUE(std::isfinite(report["energy_lm"][k].get<double>())) << k;
  for (const auto &g : report["grids"])
    for (const char *k : {"E_avg_lx", "E_min_lx", "E_max_lx", "U0"}) EXPECT_TRUE(std::isfinite(g[k].get<double>())) << k;
}

// Sets an environment variable for one test's children, and removes it again.
struct ScopedEnv {
  explicit ScopedEnv(const char *name, const char *value) : name_(name) { setenv(name, value, 1); }
  ~ScopedEnv() { unsetenv(name_); }
  const char *name_;
};

}  // namespace

// Reflectance exactly 0 everywhere: the grid sees the lamp alone, E = I / d² under it.
TEST(NumericalGuards, BlackRoom) {
  CliTempDir tmp;
  json scene = room_scene(0, 0, 0);
  scene["grids"][0]["counts"] = {1, 1};  // one point, at the grid's centre: (2, 0.8, 2), under the lamp
  const Solved s = solve(tmp, scene);
  ASSERT_EQ(s.run.status, 0) << s.run.output;
  expect_finite_figures(s.report);
  EXPECT_NEAR(s.report["energy_lm"]["absorbed"].get<double>(), 1000, 1e-6);
  const std::vector<double> e = grid_lx(tmp.path() / "out" / "grids" / "wp.csv");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0], 1000 / (4 * M_PI) / (1.7 * 1.7), 1e-6 * e[0]);  // 27.54 lx, 1.7 m below the lamp
}

// An emitter whose only face has no area: the face is dropped, and a flux with nowhere to go
// is an error that names the material and says why.
TEST(NumericalGuards, ZeroAreaEmitter) {
  CliTempDir tmp;
  json scene = room_scene(0.3, 0.5, 0.8);
  scene["materials"]["panel"] = {{"diffuse", 0}, {"emission_flux_lm", 1000}};
  const Solved s = solve(tmp, scene, "usemtl panel\nv 1 2.9 1\nv 2 2.9 1\nv 3 2.9 1\nf 25 26 27\n");
  EXPECT_EQ(s.run.status, 2) << s.run.output;
  EXPECT_NE(s.run.output.find("/materials/panel/emission_flux_lm"), std::string::npos) << s.run.output;
  EXPECT_NE(s.run.output.find("1 degenerate face"), std::string::npos) << s.run.output;
  EXPECT_FALSE(fs::exists(tmp.path() / "out" / "report.json"));
}

// A patch of 10⁻¹² m² (a triangle 1 µm by 2 µm) on its own material: solved, finite.
TEST(NumericalGuards, TinyPatch) {
  CliTempDir tmp;
  json scene = room_scene(0.3, 0.5, 0.8);
  scene["materials"]["tiny"] = {{"diffuse", 0.5}};
  const Solved s = solve(tmp, scene, "usemtl tiny\nv 1 1 1\nv 1.000001 1 1\nv 1 1.000002 1\nf 25 26 27\n");
  ASSERT_EQ(s.run.status, 0) << s.run.output;
  expect_finite_figures(s.report);
  EXPECT_EQ(s.report["mesh"]["dropped_degenerate_faces"], 0);
  EXPECT_LT(s.report["energy_lm"]["balance_relative_error"].get<double>(), 1e-3);
}

// Grid points exactly on the floor: finite, and what points 1 mm above it get.
TEST(NumericalGuards, GridPointOnAFloor) {
  CliTempDir tmp;
  json scene = room_scene(0.3, 0.5, 0.8);
  scene["grids"][0]["origin_m"] = {0.25, 0.0, 0.25};
  scene["grids"].push_back(scene["grids"][0]);
  scene["grids"][1]["name"] = "above";
  scene["grids"][1]["origin_m"] = {0.25, 0.001, 0.25};
  const Solved s = solve(tmp, scene);
  ASSERT_EQ(s.run.status, 0) << s.run.output;
  expect_finite_figures(s.report);
  const std::vector<double> on = grid_lx(tmp.path() / "out" / "grids" / "wp.csv"),
                            above = grid_lx(tmp.path() / "out" / "grids" / "above.csv");
  ASSERT_EQ(on.size(), above.size());
  for (std::size_t i = 0; i < on.size(); ++i) {
    EXPECT_GT(on[i], 0) << i;
    EXPECT_NEAR(on[i], above[i], 0.01 * above[i]) << i;
  }
}

// A point light exactly on the ceiling: half its flux is aimed into the ceiling and passes
// through it; the solve says so, on the console and in report.json.
TEST(NumericalGuards, PointLightOnACeiling) {
  CliTempDir tmp;
  json scene = room_scene(0.3, 0.5, 0.8);
  scene["lights"][0]["position_m"] = {2, 3.0, 2};
  const Solved s = solve(tmp, scene);
  ASSERT_EQ(s.run.status, 0) << s.run.output;
  expect_finite_figures(s.report);
  EXPECT_NE(s.run.output.find("light \"lamp\" lies on surface"), std::string::npos) << s.run.output;
  EXPECT_NE(s.run.output.find("the 50.0 % of its flux aimed into that face"), std::string::npos) << s.run.output;
  ASSERT_TRUE(s.report.contains("warnings"));
  EXPECT_NE(s.report["warnings"].dump().find("lies on surface"), std::string::npos);
  EXPECT_NEAR(s.report["energy_lm"]["escaped"].get<double>(), 500, 5);
  // 1 cm below the ceiling it is in the room: no warning, nothing lost.
  scene["lights"][0]["position_m"] = {2, 2.99, 2};
  const Solved below = solve(tmp, scene);
  ASSERT_EQ(below.run.status, 0) << below.run.output;
  EXPECT_EQ(below.run.output.find("lies on surface"), std::string::npos) << below.run.output;
  EXPECT_LT(below.report["energy_lm"]["escaped"].get<double>(), 1);
}

// A scene whose patches would not fit the memory free on this machine fails at once, with
// the estimate, before meshing (LIGHTWELL_MEMORY_AVAILABLE_GIB stands for a small machine).
TEST(ResourceLimits, AScenePastTheMachinesMemoryFailsBeforeMeshing) {
  CliTempDir tmp;
  const ScopedEnv small("LIGHTWELL_MEMORY_AVAILABLE_GIB", "0.2");
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = lightwell("solve " + std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json --max-edge 0.004 -o " +
                                 (tmp.path() / "out").string(),
                             tmp.path() / "log");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/meshing/max_edge_m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GiB of memory free on this machine"), std::string::npos) << r.output;
  EXPECT_LT(s, 10) << "it should fail before meshing";
  EXPECT_FALSE(fs::exists(tmp.path() / "out" / "report.json"));
}

// A dense matrix that fits --memory-budget but not the machine is refused up front.
TEST(ResourceLimits, ADenseMatrixPastTheMachinesMemoryIsRefused) {
  CliTempDir tmp;
  const ScopedEnv small("LIGHTWELL_MEMORY_AVAILABLE_GIB", "0.25");
  const CliRun r = lightwell("solve " + std::string(LIGHTWELL_DATA_DIR) +
                                 "/cornell-box/scene.json --max-edge 0.015 --method gauss-seidel --memory-budget 8 -o " +
                                 (tmp.path() / "out").string(),
                             tmp.path() / "log");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("more than this machine can give it"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp.path() / "out" / "report.json"));
}
