// The scene's up axis; absurd sizes refused before meshing with the estimate and its memory
// (the estimate against the patches the bundled scenes really make); messy geometry:
// coplanar overlapping faces (the later wins), duplicate faces, faces back to back, zero-area
// faces.
#include "lightwell/meshing.h"
#include "lightwell/scene.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

namespace {

using lw::Vec3;
using lwtest::TempDir;
namespace fs = std::filesystem;

const char *kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl grey\nf 1 2 3 4\n";

TEST(UpAxis, ZUpSetsTheDefaultsOfLightsAndViews) {
  TempDir dir;
  dir.write("sq.obj", kSquare);
  dir.write("grey.mtl", "newmtl grey\nKd 0.5\n");
  const std::string lights = R"("lights": [{"position_m": [0, 0, 2], "flux_lm": 100, "distribution": "lambertian"}],
      "views": [{"eye_m": [5, 0, 1], "look_at_m": [0, 0, 1]}])";
  const auto z = lw::load_scene(dir.write("z.json", R"({"up": "z", "geometry": [{"file": "sq.obj", "material": "m"}],
      "materials": {"m": {}}, )" + lights + "}"));
  EXPECT_EQ(z.up, Vec3::UnitZ());
  EXPECT_EQ(z.lights.at(0).axis, Vec3(0, 0, -1));
  EXPECT_EQ(z.views.at(0).up, Vec3::UnitZ());
  const auto y = lw::load_scene(dir.write("y.json", R"({"geometry": [{"file": "sq.obj", "material": "m"}],
      "materials": {"m": {}}, "lights": [{"position_m": [0, 2, 0], "flux_lm": 100, "distribution": "lambertian"}],
      "views": [{"eye_m": [5, 1, 0], "look_at_m": [0, 1, 0]}]})"));
  EXPECT_EQ(y.up, Vec3::UnitY());
  EXPECT_EQ(y.lights.at(0).axis, Vec3(0, -1, 0));
  EXPECT_EQ(y.views.at(0).up, Vec3::UnitY());
  try {
    lw::load_scene(dir.write("x.json", R"({"up": "x", "geometry": [{"file": "sq.obj", "material": "m"}], "materials": {"m": {}}})"));
    ADD_FAILURE() << "no error for up x";
  } catch (const lw::InputError &e) {
    EXPECT_EQ(e.where(), "/up");
  }
}

// The estimate is within a factor of 2 of the real count on the bundled scenes.
TEST(PatchEstimate, WithinAFactorOfTwo) {
  for (const auto &path : {lwtest::cornell_scene(), lwtest::office_scene(),
                           lwtest::data_dir() / "single-family-home" / "scene.json"}) {
    lw::Scene s = lw::load_scene(path);
    if (path.string().find("single-family") != std::string::npos) s.meshing.max_edge_m = 1.0;
    const double est = lw::estimate_patches(s);
    const double n = double(lw::mesh_scene(s).size());
    EXPECT_GT(est, 0.5 * n) << path << ": estimate " << est << ", real " << n;
    EXPECT_LT(est, 2.0 * n) << path << ": estimate " << est << ", real " << n;
  }
}

void expect_refused_fast(const lw::Scene &s, const std::string &what) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    lw::mesh_scene(s);
    ADD_FAILURE() << what << ": no error";
  } catch (const lw::InputError &e) {
    EXPECT_EQ(e.where(), "/meshing/max_patches") << e.what();
    EXPECT_NE(e.reason().find("patches"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("GiB"), std::string::npos) << e.what();
  }
  // Refusing costs one pass over the faces, not the meshing it avoids (generous for CI).
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0) << what;
}

TEST(PatchEstimate, AbsurdSizesFailFast) {
  lw::Scene s = lw::load_scene(lwtest::cornell_scene());
  s.meshing.max_edge_m = 0.0005;  // about 18 M patches
  expect_refused_fast(s, "max_edge 0.5 mm");

  // One vertex 1,500 km away: its faces would be continents of patches.
  TempDir dir;
  dir.write("grey.mtl", "newmtl grey\nKd 0.5\n");
  auto far = [&](const std::string &z_m) {
    return dir.write("far.obj", std::string("mtllib grey.mtl\n") + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 " + z_m + "\n" +
                                    "usemtl grey\nf 1 2 3\nf 1 3 4\n");
  };
  expect_refused_fast(lw::load_scene(far("1500000")), "a far vertex");
  // 4,295 km away, the scene is wider than single-precision ray tests resolve: refused on loading.
  try {
    lw::load_scene(far("4295000"));
    ADD_FAILURE() << "a scene 4,295 km across was loaded";
  } catch (const lw::InputError &e) {
    EXPECT_NE(e.reason().find("the scene is 4295 km across"), std::string::npos) << e.what();
  }

  // The limit is the scene's: raised, the 0.5 mm scene would be meshed (not run here).
  s.meshing.max_patches = 1'000'000'000;
  EXPECT_GT(lw::estimate_patches(s), 1e7);
  EXPECT_LT(lw::estimate_patches(s), 1e9);
}

// A 4 × 3 m wall in z = 0 facing +z and a 1 × 1 m window drawn on it, in that order or the other.
TEST(MessyGeometry, CoplanarOverlapsTheLaterFaceWins) {
  TempDir dir;
  dir.write("m.mtl", "newmtl wall\nKd 0.5\nnewmtl glass\nKd 0.1\n");
  const std::string wall = "g wall\nusemtl wall\nf 1 2 3 4\n", window = "g window\nusemtl glass\nf 5 6 7 8\n";
  const std::string v = "mtllib m.mtl\nv 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nv 1.5 1 0\nv 2.5 1 0\nv 2.5 2 0\nv 1.5 2 0\n";
  const auto later_window = lwtest::input_area_by_surface(lw::load_scene(dir.write("a.obj", v + wall + window)));
  EXPECT_NEAR(later_window.at("wall"), 11, 1e-9);
  EXPECT_NEAR(later_window.at("window"), 1, 1e-9);
  const lw::Scene s = lw::load_scene(dir.write("b.obj", v + window + wall));
  const auto later_wall = lwtest::input_area_by_surface(s);
  EXPECT_NEAR(later_wall.at("wall"), 12, 1e-9);
  EXPECT_EQ(later_wall.count("window"), 0u);  // wholly under the later wall
  EXPECT_NEAR(s.input_area_m2, 12, 1e-9);
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings.back().find("later face wins"), std::string::npos);
}

TEST(MessyGeometry, DuplicateFacesCountOnceAndBackToBackFacesStay) {
  TempDir dir;
  dir.write("m.mtl", "newmtl grey\nKd 0.5\n");
  const std::string v = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl grey\n";
  // Drawn twice (once from another corner), then once back to back, then a zero-area face.
  const lw::Scene s =
      lw::load_scene(dir.write("d.obj", v + "g a\nf 1 2 3 4\ng b\nf 2 3 4 1\ng c\nf 4 3 2 1\ng z\nf 1 2 2\n"));
  const auto a = lwtest::input_area_by_surface(s);
  EXPECT_EQ(a.count("a"), 0u);  // the later copy wins
  EXPECT_NEAR(a.at("b"), 1, 1e-12);
  EXPECT_NEAR(a.at("c"), 1, 1e-12);  // the other side
  EXPECT_NEAR(s.input_area_m2, 2, 1e-12);
  EXPECT_EQ(s.dropped_degenerate, 1u);
}

// Welding moves corners within weld_m onto the first of them, and only those; a Honeybee model
// welds at its own tolerance.
TEST(MessyGeometry, WeldingMovesOnlyCornersWithinTheTolerance) {
  TempDir dir;
  dir.write("m.mtl", "newmtl grey\nKd 0.5\n");
  // A floor, and a wall whose foot is 2 mm above it at one end and 8 mm at the other.
  dir.write("w.obj", "mtllib m.mtl\nusemtl grey\nv 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\n"
                     "v 0 0 0.002\nv 4 0 0.008\nv 4 0 2.5\nv 0 0 2.5\ng floor\nf 1 2 3 4\ng wall\nf 5 6 7 8\n");
  const auto p = dir.write("s.json", R"({"geometry": [{"file": "w.obj"}], "meshing": {"weld_m": 0.005}})");
  const lw::Scene s = lw::load_scene(p);
  bool welded = false, kept = false;
  for (const auto &t : s.triangles)
    for (const auto &c : t.p) {
      welded |= c == Vec3(0, 0, 0) && s.surfaces[t.surface].name == "wall";
      kept |= c == Vec3(4, 0, 0.008);
      EXPECT_NE(c, Vec3(0, 0, 0.002));
    }
  EXPECT_TRUE(welded);
  EXPECT_TRUE(kept);
  // The house declares "tolerance": 0.01 (m), and welds at it.
  EXPECT_DOUBLE_EQ(lw::load_scene(fs::path(LIGHTWELL_SOURCE_DIR) / "tests/models/single_family_home.hbjson").meshing.weld_m, 0.01);
}

// A T-junction: a 2 × 1 m floor drawn as one 2 × 0.5 m face and two 1 × 0.5 m faces beside
// it, so that the corner (1, 0.5) of the small faces lies on the big face's edge. The patches
// tile the floor conformingly: one region, no patch edge on its own inside the floor (the
// T-vertex is in both sides' patches), so vertex radiosities have no seam there.
TEST(MessyGeometry, TJunctionsMeshConformingly) {
  TempDir dir;
  dir.write("m.mtl", "newmtl grey\nKd 0.5\n");
  const auto p = dir.write("t.obj", "mtllib m.mtl\nusemtl grey\ng floor\n"
                                    "v 0 0 0\nv 2 0 0\nv 2 0.5 0\nv 0 0.5 0\nv 1 0.5 0\nv 1 1 0\nv 0 1 0\nv 2 1 0\n"
                                    "f 1 2 3 4\nf 4 5 6 7\nf 5 3 8 6\n");
  lw::Scene s = lw::load_scene(p);
  s.meshing.max_edge_m = 0.3;
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  EXPECT_NEAR(mesh.total_area_m2(), 2.0, 1e-9);
  EXPECT_EQ(mesh.region_count(), 1);
  double boundary_m = 0;
  const auto &m = mesh.mesh();
  for (auto e : m.edges())
    if (m.is_boundary(e)) boundary_m += m.calc_edge_length(e);
  EXPECT_NEAR(boundary_m, 6.0, 1e-9);  // the floor's perimeter, nothing inside
}

// A non-planar quad (one corner 0.2 m out of the plane of the others) is ear-clipped in its
// best-fit plane into two triangles on its own corners: area √1.04 = 1.0198 m² over one
// diagonal, 0.5 + √1.08 / 2 = 1.0196 m² over the other.
TEST(MessyGeometry, NonPlanarPolygonsKeepTheirCorners) {
  TempDir dir;
  dir.write("m.mtl", "newmtl grey\nKd 0.5\n");
  const lw::Scene s = lw::load_scene(
      dir.write("q.obj", "mtllib m.mtl\nusemtl grey\nv 0 0 0\nv 1 0 0\nv 1 1 0.2\nv 0 1 0\nf 1 2 3 4\n"));
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.dropped_degenerate, 0u);
  const double a = s.input_area_m2;
  EXPECT_TRUE(std::abs(a - std::sqrt(1.04)) < 1e-9 || std::abs(a - (0.5 + std::sqrt(1.08) / 2)) < 1e-9) << a;
  const std::vector<Vec3> corners = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.2}, {0, 1, 0}};
  for (const auto &t : s.triangles)
    for (const auto &c : t.p) EXPECT_NE(std::find(corners.begin(), corners.end(), c), corners.end());
}

}  // namespace
