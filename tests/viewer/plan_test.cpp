// Isolux plans (plan.h): the isolux values, and golden pictures of a plan and of the
// false-colour legend, compared with a tolerance (tests/viewer/golden, made by
// make_golden.sh). The office's plan against an independent interpolation of its grid, and
// its SVG as XML, are tests/python/test_plot.py.
#include "keep_outputs.h"
#include "lightwell/plan.h"
#include "lightwell/render.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <sstream>
#include <string>

namespace lw {
namespace {

namespace fs = std::filesystem;

const std::string kGolden = std::string(LIGHTWELL_SOURCE_DIR) + "/tests/viewer/golden/";

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("lw-plan-test-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    lwtest::keep_outputs(path);
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string &name) const { return (path / name).string(); }
};

TEST(PlanLevels, RoundValuesInsideTheRange) {
  EXPECT_EQ(plan_levels(143.7, 327.0), (std::vector<double>{150, 200, 250, 300}));  // the office
  EXPECT_EQ(plan_levels(0.21, 0.62), (std::vector<double>{0.3, 0.4, 0.5, 0.6}));
  EXPECT_EQ(plan_levels(480, 530), (std::vector<double>{490, 500, 510, 520}));
  const std::vector<double> wide = plan_levels(20, 2600);
  EXPECT_GE(wide.size(), 4u);
  EXPECT_LE(wide.size(), 10u);
  for (double v : wide) EXPECT_EQ(std::fmod(v, 250.0), 0.0) << v;
  EXPECT_TRUE(plan_levels(100, 100).empty());
  EXPECT_TRUE(plan_levels(200, 100).empty());
  EXPECT_TRUE(plan_levels(0, std::nan("")).empty());
}

// Mean absolute difference over all channels (0..1), and the share of pixels whose largest
// channel difference exceeds a quarter of full scale.
struct Difference {
  double mean = 1, outliers = 1;
};
Difference compare(const Image &a, const Image &b) {
  Difference d;
  if (a.width != b.width || a.height != b.height || a.channels < 3 || b.channels < 3) return d;
  double sum = 0;
  std::size_t bad = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      double worst = 0;
      for (int c = 0; c < 3; ++c) {
        const double e = std::abs(double(a.at(x, y, c)) - double(b.at(x, y, c)));
        sum += e;
        worst = std::max(worst, e);
      }
      bad += worst > 0.25;
    }
  d.mean = sum / (3.0 * a.width * a.height);
  d.outliers = double(bad) / (double(a.width) * a.height);
  return d;
}

// OpenImageIO reads 8-bit PNG as 0..1 floats.
void expect_like_golden(const std::string &made, const std::string &golden) {
  const Image a = read_image(made), b = read_image(golden);
  ASSERT_EQ(a.width, b.width) << golden;
  ASSERT_EQ(a.height, b.height) << golden;
  const Difference d = compare(a, b);
  std::printf("  %s: mean difference %.4f, %.3f %% of pixels off by more than 1/4\n",
              fs::path(golden).filename().c_str(), d.mean, 100 * d.outliers);
  EXPECT_LT(d.mean, 0.01) << golden << " (regenerate with tests/viewer/make_golden.sh after a deliberate change)";
  EXPECT_LT(d.outliers, 0.005) << golden;
}

int run(const std::string &args) {
  const std::string cmd = std::string(LIGHTWELL_BINARY) + " -q " + args + " > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

// The Cornell Box's floor grid (10 × 10 points) from the golden solve, as a plan.
TEST(PlanGolden, CornellFloorPlanMatchesItsGolden) {
  TempDir dir;
  fs::create_directories(dir.path / "out/grids");
  fs::copy_file(kGolden + "cornell-box.lwb", dir.path / "out/solution.lwb");
  fs::copy_file(kGolden + "cornell-box-floor.csv", dir.path / "out/grids/floor.csv");
  ASSERT_EQ(run("plot " + dir / "out" + " --grid floor --width 800 -o " + dir / "plan.png"), 0);
  expect_like_golden(dir / "plan.png", kGolden + "cornell-box-floor-plan.png");
  // A different picture must not pass: the same plan with other isolux values.
  ASSERT_EQ(run("plot " + dir / "out" + " --grid floor --width 800 --levels 0.25 0.35 -o " + dir / "other.png"), 0);
  const Difference other = compare(read_image(dir / "other.png"), read_image(kGolden + "cornell-box-floor-plan.png"));
  EXPECT_GT(other.mean, 0.01);
}

// The false-colour legend, with real text, at a width of 320 px.
TEST(PlanGolden, FalseColourLegendMatchesItsGolden) {
  TempDir dir;
  ASSERT_EQ(run("render " + kGolden + "cornell-box.lwb --size 320 320 --spp 1 --false-color lux -o " + dir / "fc.png"),
            0);
  const Image fc = read_image(dir / "fc.png");
  EXPECT_EQ(fc.width, 320);
  // The strip is about four text heights of 1/28 of the width: a sixth of the picture, not a third.
  EXPECT_GT(fc.height, 320 + 30);
  EXPECT_LT(fc.height, 320 + 320 / 6);
  expect_like_golden(dir / "fc.png", kGolden + "cornell-box-false-colour-lux.png");
}

// A two-storey stack: the grid at 0.8 m over the ground floor, a luminaire under its ceiling
// at 2.9 m, the first floor's slab at 3 m (its underside faces the grid) and a luminaire over
// it at 5.9 m. The plan shows the first luminaire only.
TEST(PlanLayout, LeavesOutTheLuminairesOfTheStoreysAbove) {
  BakedSolution b;
  b.scene_name = "two storeys";
  b.up = Vec3(0, 1, 0);
  b.vertices_m = {Vec3(0, 3, 0), Vec3(0, 3, 4), Vec3(4, 3, 4), Vec3(4, 3, 0)};  // the slab, facing down
  b.faces = {{0, 3, 2}, {0, 2, 1}};
  for (std::size_t f = 0; f < b.faces.size(); ++f) {
    const Vec3 &p0 = b.vertices_m[std::size_t(b.faces[f][0])], &p1 = b.vertices_m[std::size_t(b.faces[f][1])],
               &p2 = b.vertices_m[std::size_t(b.faces[f][2])];
    ASSERT_LT((p1 - p0).cross(p2 - p0).y(), 0) << "the slab's underside faces the grid";
  }
  b.face_emission.assign(2, Rgb::Zero());
  b.face_radiosity.assign(2, Rgb::Zero());
  b.face_irradiance_lx.assign(2, Rgb::Zero());
  b.face_material.assign(2, 0);
  b.face_surface.assign(2, 0);
  b.materials.resize(1);
  for (double y : {2.9, 5.9}) {
    PointLight l;
    l.name = "lamp at " + std::to_string(y);
    l.position_m = Vec3(2, y, 2);
    b.lights.push_back(l);
  }
  GridResult g;
  g.name = "ground";
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      PointIlluminance p;
      p.position_m = Vec3(0.5 + i, 0.8, 0.5 + j);
      p.normal = Vec3(0, 1, 0);
      p.direct_lx = 100 + 20 * i + 5 * j;
      g.points.push_back(p);
    }
  g.e_min_lx = 100;
  g.e_max_lx = 175;
  g.e_avg_lx = 137.5;
  TempDir dir;
  write_plan(b, g, dir / "plan.svg");
  std::ifstream in(dir.path / "plan.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t count = 0;
  for (std::size_t at = svg.find("class=\"luminaire\""); at != std::string::npos; at = svg.find("class=\"luminaire\"", at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << "the luminaire over the slab shows through it";
  // Without the slab, both.
  b.faces.clear();
  write_plan(b, g, dir / "open.svg");
  std::ifstream in2(dir.path / "open.svg");
  const std::string open((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  count = 0;
  for (std::size_t at = open.find("class=\"luminaire\""); at != std::string::npos; at = open.find("class=\"luminaire\"", at + 1))
    ++count;
  EXPECT_EQ(count, 2u);
}

// An irregular point list (random points on a 3 × 2 m plane) under a linear field
// E = 100 + 40 x lx: triangulated by Delaunay, its isolux lines must lie on the lines
// x = (E − 100) / 40, exactly up to the SVG's 0.01 px, since linear interpolation on any
// triangulation reproduces a linear field.
TEST(PlanLayout, IrregularGridsAreTriangulatedAndContouredExactlyOnALinearField) {
  BakedSolution b;
  b.scene_name = "irregular";
  GridResult g;
  g.name = "points";
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0, 3), uz(0, 2);
  g.e_min_lx = 1e9;
  g.e_max_lx = -1e9;
  double sum = 0;
  for (int i = 0; i < 150; ++i) {
    PointIlluminance p;
    p.position_m = Vec3(i == 0 ? 0 : i == 1 ? 3 : ux(rng), 0.8, uz(rng));
    p.normal = Vec3(0, 1, 0);
    p.direct_lx = 100 + 40 * p.position_m.x();
    g.points.push_back(p);
    g.e_min_lx = std::min(g.e_min_lx, p.direct_lx);
    g.e_max_lx = std::max(g.e_max_lx, p.direct_lx);
    sum += p.direct_lx;
  }
  g.e_avg_lx = sum / 150;
  TempDir dir;
  write_plan(b, g, dir / "plan.svg");
  std::ifstream in(dir.path / "plan.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto attr = [&](const std::string &name, std::size_t from) {
    const std::size_t at = svg.find(name + "=\"", from) + name.size() + 2;
    return svg.substr(at, svg.find('"', at) - at);
  };
  const std::size_t plan = svg.find("<g id=\"plan\"");
  ASSERT_NE(plan, std::string::npos);
  const double s = std::stod(attr("data-px-per-m", plan));
  const double ox = std::stod(attr("data-origin-px", plan));
  const double x0 = g.points.front().position_m.x();  // the frame's origin: the first point
  int lines = 0, vertices = 0;
  double worst_m = 0;
  std::set<double> levels;
  for (std::size_t at = svg.find("class=\"isolux\""); at != std::string::npos; at = svg.find("class=\"isolux\"", at + 1)) {
    const double level = std::stod(attr("data-lx", at));
    levels.insert(level);
    std::istringstream pts(attr("points", at));
    std::string pair;
    while (pts >> pair) {
      const double x_px = std::stod(pair.substr(0, pair.find(',')));
      const double x_m = x0 + (x_px - ox) / s;
      worst_m = std::max(worst_m, std::abs(x_m - (level - 100) / 40));
      ++vertices;
    }
    ++lines;
  }
  std::printf("  %d isolux lines, %d vertices: worst %.2g m off the exact line\n", lines, vertices, worst_m);
  EXPECT_EQ(levels, (std::set<double>{125, 150, 175, 200}));  // plan_levels(100, 220)
  EXPECT_GT(vertices, 20);
  EXPECT_LT(worst_m, 0.01 / s + 1e-9);
}

// `solve --plot` draws every grid's plan beside its CSV; `batch --plot` passes it on, and its
// inputs' hash holds it: the same batch without it solves again, with it skips.
TEST(PlanCli, SolveAndBatchWriteThePlansWithAFlag) {
  TempDir dir;
  const std::string scene = std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json";
  ASSERT_EQ(run("solve " + scene + " --max-edge 0.15 --plot -o " + dir / "solved"), 0);
  for (const char *f : {"solved/grids/floor.plan.png", "solved/grids/floor.plan.svg"})
    EXPECT_TRUE(fs::exists(dir.path / f)) << f;
  fs::create_directories(dir.path / "scenes/cornell");
  fs::copy_file(scene, dir.path / "scenes/cornell/scene.json");
  fs::copy(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box", dir.path / "scenes/cornell",
           fs::copy_options::skip_existing | fs::copy_options::recursive);
  auto status = [&] {
    std::ifstream in(dir.path / "batch/summary.json");
    return nlohmann::json::parse(in).at("scenes").at(0).at("status").get<std::string>();
  };
  const std::string batch = "batch " + dir / "scenes" + " -o " + dir / "batch" + " --plot";
  ASSERT_EQ(run(batch), 0);
  EXPECT_TRUE(fs::exists(dir.path / "batch/cornell/grids/floor.plan.svg"));
  EXPECT_TRUE(fs::exists(dir.path / "batch/cornell/grids/floor.plan.png"));
  ASSERT_EQ(run(batch), 0);
  EXPECT_EQ(status(), "skipped");
  ASSERT_EQ(run("batch " + dir / "scenes" + " -o " + dir / "batch"), 0);
  EXPECT_EQ(status(), "ok");
  EXPECT_FALSE(fs::exists(dir.path / "batch/cornell/grids/floor.plan.svg"));
}

}  // namespace
}  // namespace lw
