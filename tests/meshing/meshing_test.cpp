// Meshing: area conservation, the edge-length bound, patches that never cross a surface or
// material boundary, the Cornell Box against its published dimensions, degenerate input,
// and the `lightwell mesh` command.
#include "lightwell/meshing.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

namespace {

using lw::Vec3;
using lwtest::TempDir;

constexpr double kAreaTol = 1e-9;  // relative

// 1 + a little: edges are compared with the target in floating point.
constexpr double kEdgeSlack = 1 + 1e-9;

lw::Scene load_with_edge(const lwtest::fs::path &scene, double max_edge_m) {
  lw::Scene s = lw::load_scene(scene);
  s.meshing.max_edge_m = max_edge_m;
  return s;
}

void expect_area_conserved(const lw::Scene &scene, const lw::PatchMesh &mesh) {
  EXPECT_NEAR(mesh.total_area_m2(), scene.input_area_m2, kAreaTol * scene.input_area_m2);
  // Surface by surface too: no area moves from one surface to another.
  const auto in = lwtest::input_area_by_surface(scene), out = lwtest::area_by_surface(scene, mesh);
  ASSERT_EQ(in.size(), out.size());
  for (const auto &[name, a] : in) EXPECT_NEAR(out.at(name), a, kAreaTol * a) << name;
}

// The edge-length target of a patch, by the documented precedence: surface, material, scene.
double target_of(const lw::Scene &s, const lw::Patch &p) {
  if (s.surfaces[p.surface].max_edge_m) return *s.surfaces[p.surface].max_edge_m;
  if (s.materials[p.material].max_edge_m) return *s.materials[p.material].max_edge_m;
  return s.meshing.max_edge_m;
}

void expect_edges_within_targets(const lw::Scene &s, const lw::PatchMesh &mesh) {
  std::size_t over = 0;
  for (const auto &p : mesh.patches())
    if (lwtest::longest_edge(p) > target_of(s, p) * kEdgeSlack) ++over;
  EXPECT_EQ(over, 0u) << "patches with an edge longer than their target";
}

// ---- Area conservation ---------------------------------------------------------------

TEST(AreaConservation, CornellBox) {
  const lw::Scene s = lw::load_scene(lwtest::cornell_scene());
  lw::MeshingStats st;
  const lw::PatchMesh mesh = lw::mesh_scene(s, &st);
  expect_area_conserved(s, mesh);
  lwtest::expect_mesh_invariants(mesh);
  EXPECT_EQ(st.patches, mesh.size());
  EXPECT_EQ(st.surfaces, 8u);
  EXPECT_EQ(st.regions, std::size_t(mesh.region_count()));
  EXPECT_EQ(st.vertices, mesh.mesh().n_vertices());
  EXPECT_NEAR(st.patch_area_m2, st.input_area_m2, kAreaTol * st.input_area_m2);
  EXPECT_GT(st.min_patch_area_m2, 0);
  EXPECT_LE(st.min_patch_area_m2, st.max_patch_area_m2);
}

TEST(AreaConservation, Office) {
  const lw::Scene s = lw::load_scene(lwtest::office_scene());
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  expect_area_conserved(s, mesh);
  lwtest::expect_mesh_invariants(mesh);
  // 6 × 4 floor and ceiling (the luminaires fill the ceiling's holes), walls less the
  // window opening, the door in its wall, the desk and its legs.
  const double want = 24 + 24 + (2 * 18 + 2 * 12 - 2.4 * 1.5) + (2 * 1.28 + 2 * 0.048 + 2 * 0.024) + 16 * 0.036;
  EXPECT_NEAR(mesh.total_area_m2(), want, kAreaTol * want);
}

TEST(AreaConservation, NonConvexLShapedPolygon) {
  TempDir dir;
  // One OBJ face: a 2 × 2 m square less its 1 × 1 m top-right quarter (3 m²).
  dir.write("l.obj", "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nusemtl grey\nf 1 2 3 4 5 6\n");
  lw::Scene s = lw::load_scene(dir.write("scene.json", R"({ "geometry": [ { "file": "l.obj" } ],
      "materials": { "grey": {} }, "meshing": { "max_edge_m": 0.2 } })"));
  EXPECT_NEAR(s.input_area_m2, 3.0, 1e-12);
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  EXPECT_GT(mesh.size(), 50u);
  EXPECT_NEAR(mesh.total_area_m2(), 3.0, kAreaTol * 3);
  for (const auto &p : mesh.patches()) {
    EXPECT_FALSE(p.centroid_m.x() > 1 && p.centroid_m.y() > 1) << "patch in the cut-away quarter";
    for (const auto &v : p.v) {
      EXPECT_GE(v.x(), -1e-12);
      EXPECT_LE(v.x(), 2 + 1e-12);
      EXPECT_GE(v.y(), -1e-12);
      EXPECT_LE(v.y(), 2 + 1e-12);
      EXPECT_EQ(v.z(), 0);
    }
    EXPECT_NEAR(p.normal.z(), 1.0, 1e-12);
  }
  lwtest::expect_mesh_invariants(mesh);
}

TEST(AreaConservation, PolygonWithAHole) {
  TempDir dir;
  // One OBJ face with a hole: a 4 × 4 m square, a bridge from its corner to a 2 × 2 m hole,
  // the hole clockwise, and back along the bridge (a "keyhole" polygon): 16 - 4 = 12 m².
  dir.write("hole.obj",
            "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nv 1 1 0\nv 1 3 0\nv 3 3 0\nv 3 1 0\n"
            "usemtl grey\nf 1 2 3 4 1 5 6 7 8 5\n");
  for (double edge : {10.0, 0.25}) {  // the input triangles as they are, and refined
    lw::Scene s = lw::load_scene(dir.write("scene.json", R"({ "geometry": [ { "file": "hole.obj" } ],
        "materials": { "grey": {} } })"));
    s.meshing.max_edge_m = edge;
    EXPECT_NEAR(s.input_area_m2, 12.0, 1e-12);
    const lw::PatchMesh mesh = lw::mesh_scene(s);
    EXPECT_NEAR(mesh.total_area_m2(), 12.0, kAreaTol * 12) << "max edge " << edge;
    for (const auto &p : mesh.patches()) {
      const Vec3 &c = p.centroid_m;
      EXPECT_FALSE(c.x() > 1 && c.x() < 3 && c.y() > 1 && c.y() < 3) << "patch in the hole at " << c.transpose();
      EXPECT_NEAR(p.normal.z(), 1.0, 1e-12);
    }
    lwtest::expect_mesh_invariants(mesh);
  }
}

TEST(AreaConservation, RotatedAndScaledModel) {
  TempDir dir;
  // A unit cube, faces out, scaled to 2 × 3 × 4 m, rotated and moved: 2(6 + 12 + 8) = 52 m².
  dir.write("cube.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nusemtl grey\n"
            "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 2 3 7 6\nf 1 5 8 4\n");
  const auto scene = dir.write("scene.json", R"({ "geometry": [ { "file": "cube.obj", "scale": [2, 3, 4],
      "rotate_deg": [30, 45, 60], "translate_m": [10, -5, 2.5] } ],
      "materials": { "grey": {} }, "meshing": { "max_edge_m": 0.3 } })");
  const lw::Scene s = lw::load_scene(scene);
  EXPECT_NEAR(s.input_area_m2, 52.0, 1e-12 * 52);
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  EXPECT_NEAR(mesh.total_area_m2(), 52.0, kAreaTol * 52);
  EXPECT_EQ(mesh.region_count(), 6);
  expect_edges_within_targets(s, mesh);
  lwtest::expect_mesh_invariants(mesh);
  // Faces still point out of the cube after the transform.
  Vec3 centre(0, 0, 0);
  for (const auto &t : s.triangles)
    for (const auto &p : t.p) centre += p;
  centre /= double(3 * s.triangles.size());
  for (const auto &p : mesh.patches()) EXPECT_GT(p.normal.dot(p.centroid_m - centre), 0);
}

// ---- The edge-length bound -----------------------------------------------------------

TEST(EdgeLength, GlobalTarget) {
  for (double edge : {0.05, 0.1, 0.2}) {
    const lw::Scene s = load_with_edge(lwtest::cornell_scene(), edge);
    lw::MeshingStats st;
    const lw::PatchMesh mesh = lw::mesh_scene(s, &st);
    expect_edges_within_targets(s, mesh);
    EXPECT_LE(st.max_edge_m, edge * kEdgeSlack);
    EXPECT_LE(mesh.max_edge_m(), edge * kEdgeSlack);
    EXPECT_GT(mesh.max_edge_m(), 0.6 * edge);  // the target is used, not something much finer
    expect_area_conserved(s, mesh);
  }
  const lw::Scene office = lw::load_scene(lwtest::office_scene());
  const lw::PatchMesh mesh = lw::mesh_scene(office);
  EXPECT_LE(mesh.max_edge_m(), 0.25 * kEdgeSlack);
  expect_edges_within_targets(office, mesh);
}

TEST(EdgeLength, PerMaterialAndPerSurfaceOverrides) {
  TempDir dir;
  const std::string obj = (lwtest::data_dir() / "cornell-box" / "cornell_box.obj").string();
  // Precedence: a surface's target, else its material's, else the scene's.
  const auto scene = dir.write("scene.json", R"({ "geometry": [ { "file": ")" + obj + R"(", "scale": 0.001 } ],
      "materials": { "white": { "max_edge_m": 0.04 } },
      "meshing": { "max_edge_m": 0.06, "per_material": { "red": 0.02 },
                   "per_surface": { "tall_block": 0.03, "light": 0.015 } } })");
  const lw::Scene s = lw::load_scene(scene);
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  expect_edges_within_targets(s, mesh);
  expect_area_conserved(s, mesh);
  lwtest::expect_mesh_invariants(mesh);
  std::map<std::string, double> longest;
  for (const auto &p : mesh.patches()) {
    double &l = longest[s.surfaces[p.surface].name];
    l = std::max(l, lwtest::longest_edge(p));
  }
  const std::map<std::string, double> target = {
      {"red_wall", 0.02},   {"tall_block", 0.03}, {"light", 0.015}, {"floor", 0.04},
      {"back_wall", 0.04},  {"ceiling", 0.04},    {"short_block", 0.04}, {"green_wall", 0.06}};
  for (const auto &[name, t] : target) {
    EXPECT_LE(longest.at(name), t * kEdgeSlack) << name;
    EXPECT_GT(longest.at(name), 0.6 * t) << name << ": finer than its target asks";
  }
}

TEST(EdgeLength, CliOverridesTheScene) {
  TempDir dir;
  const auto out = dir / "patches.vtp";
  const auto r = lwtest::run_lightwell("mesh " + lwtest::quoted(lwtest::cornell_scene()) + " --max-edge 0.1 -o " +
                                           lwtest::quoted(out),
                                       dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(longest edge ([0-9.e+-]+) m \(target ([0-9.e+-]+) m\))")))
      << r.out;
  EXPECT_LE(std::stod(m[1]), 0.1 * kEdgeSlack);
  EXPECT_EQ(std::stod(m[2]), 0.1);
}

// ---- Boundaries ----------------------------------------------------------------------

// A 1 × 1 m quad split into two materials down the middle (x = 0.5): every patch lies on
// one side, and the two sides share no vertex.
TEST(Boundaries, NoPatchCrossesAMaterialBoundary) {
  TempDir dir;
  dir.write("split.obj", "v 0 0 0\nv 0.5 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1 0\nv 0 1 0\n"
                         "g panel\nusemtl left\nf 1 2 5 6\nusemtl right\nf 2 3 4 5\n");
  lw::Scene s = lw::load_scene(dir.write("scene.json", R"({ "geometry": [ { "file": "split.obj" } ],
      "materials": { "left": { "diffuse": 0.2 }, "right": { "diffuse": 0.7 } },
      "meshing": { "max_edge_m": 0.07 } })"));
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  const int left = s.find_material("left"), right = s.find_material("right");
  std::size_t n[2] = {0, 0};
  for (const auto &p : mesh.patches()) {
    ASSERT_TRUE(p.material == left || p.material == right);
    ++n[p.material == left ? 0 : 1];
    for (const auto &v : p.v) {
      if (p.material == left) {
        EXPECT_LE(v.x(), 0.5 + 1e-12);
      } else {
        EXPECT_GE(v.x(), 0.5 - 1e-12);
      }
    }
  }
  EXPECT_GT(n[0], 20u);
  EXPECT_GT(n[1], 20u);
  EXPECT_EQ(mesh.region_count(), 2);
  lwtest::expect_mesh_invariants(mesh);
  double a[2] = {0, 0};
  for (const auto &p : mesh.patches()) a[p.material == left ? 0 : 1] += p.area_m2;
  EXPECT_NEAR(a[0], 0.5, 1e-12);
  EXPECT_NEAR(a[1], 0.5, 1e-12);
}

// The same across a diagonal that is a surface boundary (one material, two groups).
TEST(Boundaries, NoPatchCrossesADiagonalSurfaceBoundary) {
  TempDir dir;
  dir.write("diag.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                        "g lower\nusemtl paint\nf 1 2 3\ng upper\nusemtl paint\nf 1 3 4\n");
  const lw::Scene s = lw::load_scene(dir.write("scene.json", R"({ "geometry": [ { "file": "diag.obj" } ],
      "materials": { "paint": { "diffuse": 0.5 } }, "meshing": { "max_edge_m": 0.05 } })"));
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  ASSERT_EQ(s.surfaces.size(), 2u);
  std::size_t n = 0;
  for (const auto &p : mesh.patches()) {
    const bool lower = s.surfaces[p.surface].name == "lower";
    n += lower;
    for (const auto &v : p.v) {
      if (lower) { // on or below the diagonal y = x
        EXPECT_LE(v.y(), v.x() + 1e-12);
      } else {
        EXPECT_GE(v.y(), v.x() - 1e-12);
      }
    }
  }
  EXPECT_GT(n, 20u);
  EXPECT_GT(mesh.size() - n, 20u);
  expect_area_conserved(s, mesh);
  lwtest::expect_mesh_invariants(mesh);
}

TEST(Boundaries, VerticesAreSharedOnlyWithinARegion) {
  for (const auto &scene : {lwtest::cornell_scene(), lwtest::office_scene()}) {
    const lw::Scene s = lw::load_scene(scene);
    const lw::PatchMesh mesh = lw::mesh_scene(s);
    lwtest::expect_mesh_invariants(mesh);
    // Each region is one surface, one material and one plane.
    std::map<int, std::pair<int, int>> owner;
    std::map<int, Vec3> normal;
    for (const auto &p : mesh.patches()) {
      auto [it, fresh] = owner.emplace(p.region, std::make_pair(p.surface, p.material));
      if (!fresh) {
        EXPECT_EQ(it->second, std::make_pair(p.surface, p.material));
      }
      auto [nt, nfresh] = normal.emplace(p.region, p.normal);
      if (!nfresh) {
        EXPECT_GT(nt->second.dot(p.normal), std::cos(M_PI / 180 * 2)) << scene;
      }
    }
  }
}

// ---- Orientation ---------------------------------------------------------------------

TEST(Orientation, PatchesFaceTheWayTheirSurfacesDo) {
  struct Want {
    lwtest::fs::path scene;
    std::map<std::string, Vec3> normal;
  };
  const Want cases[] = {
      {lwtest::cornell_scene(),
       {{"floor", {0, 1, 0}}, {"ceiling", {0, -1, 0}}, {"light", {0, -1, 0}}, {"back_wall", {0, 0, -1}},
        {"green_wall", {1, 0, 0}}, {"red_wall", {-1, 0, 0}}}},
      {lwtest::office_scene(),
       {{"floor", {0, 1, 0}}, {"ceiling", {0, -1, 0}}, {"luminaire_1", {0, -1, 0}}, {"luminaire_2", {0, -1, 0}},
        {"wall_south", {0, 0, 1}}, {"wall_north", {0, 0, -1}}, {"wall_east", {-1, 0, 0}},
        {"wall_west", {1, 0, 0}}, {"door", {1, 0, 0}}}},
  };
  for (const auto &c : cases) {
    const lw::Scene s = lw::load_scene(c.scene);
    const lw::PatchMesh mesh = lw::mesh_scene(s);
    std::map<std::string, std::size_t> seen;
    for (const auto &p : mesh.patches()) {
      const std::string &name = s.surfaces[p.surface].name;
      auto it = c.normal.find(name);
      if (it == c.normal.end()) continue;
      ++seen[name];
      EXPECT_GT(p.normal.dot(it->second), 0.999) << c.scene << ": " << name;
    }
    EXPECT_EQ(seen.size(), c.normal.size()) << c.scene;
  }
}

// ---- The Cornell Box against its published data --------------------------------------

double triangle_area(const Vec3 &a, const Vec3 &b, const Vec3 &c) { return 0.5 * (b - a).cross(c - a).norm(); }

// A published quadrilateral (mm) and its area (m²) split either way: they differ only for
// a quad that is not planar (the red wall), whose area depends on the diagonal.
struct Quad {
  Vec3 p[4];
  double area_m2(int diagonal) const {
    const double mm2 = diagonal == 0 ? triangle_area(p[0], p[1], p[2]) + triangle_area(p[0], p[2], p[3])
                                     : triangle_area(p[0], p[1], p[3]) + triangle_area(p[1], p[2], p[3]);
    return mm2 * 1e-6;
  }
};

// A block's faces: its top quad and the four vertical sides down to y = 0.
double block_area_m2(const double corners_xz[4][2], double top_y) {
  Quad top{{{corners_xz[0][0], top_y, corners_xz[0][1]},
            {corners_xz[1][0], top_y, corners_xz[1][1]},
            {corners_xz[2][0], top_y, corners_xz[2][1]},
            {corners_xz[3][0], top_y, corners_xz[3][1]}}};
  double a = top.area_m2(0);
  for (int i = 0; i < 4; ++i) {
    const double *u = corners_xz[i], *w = corners_xz[(i + 1) % 4];
    Quad side{{{u[0], 0, u[1]}, {w[0], 0, w[1]}, {w[0], top_y, w[1]}, {u[0], top_y, u[1]}}};
    a += side.area_m2(0);
  }
  return a;
}

TEST(CornellBox, SurfaceAreasMatchThePublishedDimensions) {
  // shared/reference/cornell-box.md, in mm.
  const Quad floor{{{552.8, 0, 0}, {0, 0, 0}, {0, 0, 559.2}, {549.6, 0, 559.2}}};
  const Quad ceiling{{{556.0, 548.8, 0}, {556.0, 548.8, 559.2}, {0, 548.8, 559.2}, {0, 548.8, 0}}};
  const Quad light{{{343.0, 548.8, 227.0}, {343.0, 548.8, 332.0}, {213.0, 548.8, 332.0}, {213.0, 548.8, 227.0}}};
  const Quad back{{{549.6, 0, 559.2}, {0, 0, 559.2}, {0, 548.8, 559.2}, {556.0, 548.8, 559.2}}};
  const Quad green{{{0, 0, 559.2}, {0, 0, 0}, {0, 548.8, 0}, {0, 548.8, 559.2}}};
  const Quad red{{{552.8, 0, 0}, {549.6, 0, 559.2}, {556.0, 548.8, 559.2}, {556.0, 548.8, 0}}};
  const double short_block[4][2] = {{130, 65}, {82, 225}, {240, 272}, {290, 114}};
  const double tall_block[4][2] = {{423, 247}, {265, 296}, {314, 456}, {472, 406}};

  EXPECT_NEAR(light.area_m2(0), 0.130 * 0.105, 1e-15);  // "130 mm × 105 mm"
  const std::map<std::string, double> want = {
      {"floor", floor.area_m2(0)},
      {"ceiling", ceiling.area_m2(0) - 0.130 * 0.105},  // less the light's opening
      {"light", light.area_m2(0)},
      {"back_wall", back.area_m2(0)},
      {"green_wall", green.area_m2(0)},
      {"short_block", block_area_m2(short_block, 165.0)},
      {"tall_block", block_area_m2(tall_block, 330.0)},
  };
  const lw::Scene s = lw::load_scene(lwtest::cornell_scene());
  const lw::PatchMesh mesh = lw::mesh_scene(s);
  const auto got = lwtest::area_by_surface(s, mesh);
  for (const auto &[name, a] : want) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_NEAR(got.at(name), a, kAreaTol * a) << name;
  }
  // The red wall is 3 mm out of plane: its area is one of its two triangulations'.
  const double r0 = red.area_m2(0), r1 = red.area_m2(1), r = got.at("red_wall");
  EXPECT_NE(r0, r1);
  EXPECT_TRUE(std::abs(r - r0) <= kAreaTol * r0 || std::abs(r - r1) <= kAreaTol * r1)
      << "red wall " << r << " m², published quad " << r0 << " or " << r1 << " m²";
  EXPECT_EQ(got.size(), want.size() + 1);
}

// ---- Degenerate input ----------------------------------------------------------------

TEST(DegenerateInput, FacesWithoutAreaAreDroppedAndCounted) {
  TempDir dir;
  dir.write("junk.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 0 0 0\n"
            "v 3 0 0\nv 4 0 0\nv 4 1 0\nv 5 0 0\nv 6 0 0\nv 7 0 0\nv 6 1 0\n"
            "usemtl grey\n"
            "f 1 2 3 4\n"      // kept: 1 m²
            "f 1 2 5\n"        // zero area: collinear corners
            "f 1 2 2\n"        // a repeated vertex: two corners
            "f 1 6 2\n"        // vertices 1 and 6 coincide
            "f 3 3 3 3\n"      // one point
            "f 7 8 9 9\n"      // a repeated corner in a quad: kept as its triangle, 0.5 m²
            "f 10 11 12 13\n");  // a collinear corner (6, 0): kept, 1 m²
  const auto scene = dir.write("scene.json", R"({ "geometry": [ { "file": "junk.obj" } ],
      "materials": { "grey": {} }, "meshing": { "max_edge_m": 0.3 } })");
  const lw::Scene s = lw::load_scene(scene);
  EXPECT_EQ(s.dropped_degenerate, 4u);
  EXPECT_NEAR(s.input_area_m2, 2.5, 1e-12);
  lw::MeshingStats st;
  const lw::PatchMesh mesh = lw::mesh_scene(s, &st);
  EXPECT_EQ(st.dropped_degenerate, 4u);
  EXPECT_NEAR(mesh.total_area_m2(), 2.5, kAreaTol * 2.5);
  lwtest::expect_mesh_invariants(mesh);

  const auto r = lwtest::run_lightwell("-q mesh " + lwtest::quoted(scene) + " -o " + lwtest::quoted(dir / "p.vtp"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("dropped      4 degenerate input faces"), std::string::npos) << r.out;
}

// A polygon meshed as a fan whose closing vertex is computed at angle 2π, 2.4e-16 m from the
// first: near-duplicate vertices must be snapped, or CGAL's refinement recurses on the
// vanishing angle between two boundary edges until it crashes.
TEST(DegenerateInput, NearDuplicateVerticesOfAFan) {
  lw::Scene s;
  s.materials.push_back(lw::Material{});
  s.materials[0].name = "grey";
  s.surfaces.push_back(lw::Surface{"disk", "test", {}});
  const int sides = 96;
  double area = 0;
  auto at = [&](int k) {
    const double a = 2 * M_PI * k / sides;
    return Vec3(std::cos(a), std::sin(a), 0);
  };
  for (int k = 0; k < sides; ++k) {
    s.triangles.push_back({{Vec3::Zero(), at(k), at(k + 1)}, 0, 0});
    area += 0.5 * at(k).cross(at(k + 1)).norm();
  }
  s.input_area_m2 = area;
  for (double edge : {0.3, 0.1}) {
    s.meshing.max_edge_m = edge;
    const lw::PatchMesh mesh = lw::mesh_scene(s);
    EXPECT_NEAR(mesh.total_area_m2(), area, 1e-9 * area) << edge;
    expect_edges_within_targets(s, mesh);
    lwtest::expect_mesh_invariants(mesh);
  }
}

// Two coplanar faces of one surface and material that overlap (a face drawn twice): loading
// keeps the later (overlaps.cpp), so the patches cover the input once, and the command says
// what it cut.
TEST(DegenerateInput, OverlappingFacesAreMeshedOnceWithAWarning) {
  TempDir dir;
  dir.write("twice.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl grey\nf 1 2 3 4\nf 1 2 3 4\n");
  const auto scene = dir.write("scene.json", R"({ "geometry": [ { "file": "twice.obj" } ],
      "materials": { "grey": {} }, "meshing": { "max_edge_m": 0.2 } })");
  const lw::Scene s = lw::load_scene(scene);
  EXPECT_NEAR(s.input_area_m2, 1.0, 1e-12);
  EXPECT_NEAR(lw::mesh_scene(s).total_area_m2(), 1.0, 1e-9);
  const auto r = lwtest::run_lightwell("-q mesh " + lwtest::quoted(scene) + " -o " + lwtest::quoted(dir / "p.vtp"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("lightwell: warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the later face wins"), std::string::npos) << r.err;
}

TEST(DegenerateInput, FromTrianglesSharesVerticesWithinARegionOnly) {
  std::vector<lw::InputTriangle> tris(3);
  tris[0] = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, 0, 0};
  tris[1] = {{{0, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0, 0};
  tris[2] = {{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, 0, 0};  // no area: dropped
  const lw::PatchMesh apart = lw::PatchMesh::from_triangles(tris);  // a region each
  EXPECT_EQ(apart.size(), 2u);
  EXPECT_EQ(apart.mesh().n_vertices(), 6u);  // no sharing, and no loose vertices of the dropped one
  EXPECT_EQ(apart.region_count(), 3);
  const lw::PatchMesh joined = lw::PatchMesh::from_triangles(tris, {7, 7, 7});
  EXPECT_EQ(joined.size(), 2u);
  EXPECT_EQ(joined.mesh().n_vertices(), 4u);
  EXPECT_NEAR(joined.total_area_m2(), 1.0, 1e-15);
  lwtest::expect_mesh_invariants(joined);
  std::size_t shared = 0;
  for (auto v : joined.mesh().vertices()) {
    int n = 0;
    for (auto f : joined.mesh().vf_range(v)) {
      (void)f;
      ++n;
    }
    if (n == 2) ++shared;
  }
  EXPECT_EQ(shared, 2u);  // the diagonal's ends
}

// ---- lightwell mesh ------------------------------------------------------------------

TEST(MeshCommand, WritesPatchesAndReports) {
  TempDir dir;
  const auto out = dir / "out" / "patches.vtp";
  lwtest::fs::create_directories(out.parent_path());
  const auto r = lwtest::run_lightwell("mesh " + lwtest::quoted(lwtest::cornell_scene()) + " -o " + lwtest::quoted(out), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const lw::PatchMesh mesh = lw::mesh_scene(lw::load_scene(lwtest::cornell_scene()));
  EXPECT_NE(r.out.find("scene        cornell-box"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("patches      " + std::to_string(mesh.size()) + " ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote        " + out.string()), std::string::npos) << r.out;
  ASSERT_TRUE(lwtest::fs::exists(out));
  const std::string vtp = lwtest::read_file(out);
  EXPECT_NE(vtp.find("<VTKFile type=\"PolyData\""), std::string::npos);
  EXPECT_NE(vtp.find("NumberOfPolys=\"" + std::to_string(mesh.size()) + "\""), std::string::npos);
  EXPECT_NE(vtp.find("NumberOfPoints=\"" + std::to_string(mesh.mesh().n_vertices()) + "\""), std::string::npos);
  for (const char *array : {"patch_id", "surface_id", "material_id", "region_id", "area_m2", "reflectance",
                            "emission_lm_m2"})
    EXPECT_NE(vtp.find("Name=\"" + std::string(array) + "\""), std::string::npos) << array;
  // Written atomically: nothing but the output is left beside it.
  EXPECT_EQ(std::distance(lwtest::fs::directory_iterator(out.parent_path()), lwtest::fs::directory_iterator{}), 1);
}

TEST(MeshCommand, MeshesTheOfficeAndABareObj) {
  TempDir dir;
  auto r = lwtest::run_lightwell("mesh " + lwtest::quoted(lwtest::office_scene()) + " -o " + lwtest::quoted(dir / "o.vtp"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("scene        office"), std::string::npos) << r.out;
  EXPECT_TRUE(lwtest::fs::exists(dir / "o.vtp"));
  r = lwtest::run_lightwell("mesh " + lwtest::quoted(lwtest::data_dir() / "cornell-box" / "cornell_box.obj") +
                                " --max-edge 50 -o " + lwtest::quoted(dir / "cb.vtp"),
                            dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("scene        cornell_box"), std::string::npos) << r.out;
  EXPECT_TRUE(lwtest::fs::exists(dir / "cb.vtp"));
}

TEST(AtomicWrite, WritesWholeFilesOnly) {
  TempDir dir;
  lw::write_file_atomic((dir / "a.txt").string(), "hello\n");
  EXPECT_EQ(lwtest::read_file(dir / "a.txt"), "hello\n");
  lw::write_file_atomic((dir / "a.txt").string(), "again\n");
  EXPECT_EQ(lwtest::read_file(dir / "a.txt"), "again\n");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"a.txt"});
  EXPECT_THROW(lw::write_file_atomic((dir / "no" / "such" / "dir.txt").string(), "x"), std::runtime_error);
}

}  // namespace
