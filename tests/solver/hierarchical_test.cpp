// The hierarchical method against the closed forms, the CIE 171:2006 cases and the dense
// solve on the bundled scenes (docs/hierarchical.md).
#include "scene_builder.h"
#include "test_support.h"

#include "lightwell/radiosity.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <array>
#include <map>
#include <set>

namespace lw {
namespace {

using test::box;
using test::material;
using test::quad;
using test::settings;
using test::solve;
using test::Solved;
using test::surface;

SolveSettings hierarchical(double tol = 1e-6) { return settings(SolveMethod::Hierarchical, tol); }

// ---- closed forms and CIE 171 ----------------------------------------------------------

class HierarchicalFurnace : public ::testing::TestWithParam<double> {};

// A closed box of even emission E and reflectance ρ: B = E / (1 − ρ) on every leaf.
TEST_P(HierarchicalFurnace, EveryLeafReachesEOverOneMinusRho) {
  const double rho = GetParam(), E = 100;
  Scene s;
  const int m = material(s, "wall", Rgb::Constant(rho), Rgb::Constant(E));
  box(s, Vec3(0, 0, 0), Vec3(1.0, 0.8, 1.2), true, "", [&](const std::string &) { return m; });
  s.meshing.max_edge_m = 0.1;
  const Solved r = solve(s, hierarchical(1e-7));
  ASSERT_EQ(r.sol.method, SolveMethod::Hierarchical);
  EXPECT_GT(r.sol.hierarchy_stats.kernel_links, 1000u) << "clusters carry light here";
  // Each leaf's B is E + ρ row B̄: its error is ρ times its links' row-sum error (their
  // quadrature's, about ±1 % at τ = 0.03), the mean ρ/(1 − ρ) times their mean row error.
  const PatchMesh &leaves = r.sol.patches(r.mesh);
  double worst = 0, mean = 0, area = 0;
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    const double err = r.sol.radiosity[i][1] / (E / (1 - rho)) - 1;
    worst = std::max(worst, std::abs(err));
    mean += leaves[i].area_m2 * err;
    area += leaves[i].area_m2;
  }
  EXPECT_LT(std::abs(mean / area), 0.005) << "rho " << rho;
  EXPECT_LT(worst, 0.02) << "rho " << rho;
  EXPECT_LT(r.sol.energy.relative_error(), 0.001);
  std::printf("furnace rho %.2f: mean %+.3f %%, worst %.3f %%, balance %.4f %%\n", rho, 100 * mean / area, 100 * worst,
              100 * r.sol.energy.relative_error());
}

INSTANTIATE_TEST_SUITE_P(Reflectances, HierarchicalFurnace, ::testing::Values(0.5, 0.9, 0.95),
                         [](const auto &info) { return "rho" + std::to_string(int(std::round(100 * info.param))); });

// TC 5.8: a 4 m cube with an isotropic 10,000 lm source: mean indirect ρΦ / (S (1 − ρ)).
TEST(HierarchicalCie171, Tc58MeanIndirectIlluminance) {
  for (double rho : {0.5, 0.95}) {
    Scene s;
    const int m = material(s, "wall", Rgb::Constant(rho));
    box(s, Vec3(0, 0, 0), Vec3(4, 4, 4), true, "", [&](const std::string &) { return m; });
    PointLight l;
    l.position_m = Vec3(2, 2, 2);
    l.intensity_cd = 10000 / (4 * M_PI);
    s.lights.push_back(l);
    s.meshing.max_edge_m = 0.25;
    const Solved r = solve(s, hierarchical(1e-8));
    const PatchMesh &leaves = r.sol.patches(r.mesh);
    double indirect = 0, area = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      indirect += leaves[i].area_m2 * luminance_y(r.sol.irradiance_lx[i] - r.sol.direct_points_lx[i]);
      area += leaves[i].area_m2;
    }
    const double expected = rho * 10000 / (96 * (1 - rho));
    EXPECT_NEAR(indirect / area, expected, 0.01 * expected) << "rho " << rho;
    EXPECT_LT(r.sol.energy.relative_error(), 0.001);
  }
}

// TC 5.3: a 1 m² Lambertian source of 1000 cd/m² in a black room: the floor's illuminance.
TEST(HierarchicalCie171, Tc53AreaSource) {
  Scene s = test::tc53_room();
  s.meshing.max_edge_m = 0.25;
  const Solved r = solve(s, hierarchical());
  Grid g;
  g.name = "centre_line";
  for (double z : {0.25, 0.75, 1.25, 1.75}) g.points.push_back({Vec3(2, 0, z), Vec3::UnitY()});
  const FormFactors ff(r.mesh, *r.rays);
  const GridResult res = grid_illuminance(r.scene, g, r.mesh, *r.rays, ff, r.sol);
  const double exact[4] = {61.42, 79.26, 95.67, 105.78};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(res.points[k].total_lx(), exact[k], 0.01 * exact[k]) << k;
}

// TC 5.4: an isotropic 10,000 lm source in a closed black room: the leaves receive it all.
TEST(HierarchicalCie171, Tc54FluxConservation) {
  Scene s;
  const int black = material(s, "black", Rgb::Zero());
  box(s, Vec3(0, 0, 0), Vec3(4, 3, 4), true, "", [&](const std::string &) { return black; });
  PointLight l;
  l.position_m = Vec3(1.3, 2.1, 2.6);
  l.intensity_cd = 10000 / (4 * M_PI);
  s.lights.push_back(l);
  s.meshing.max_edge_m = 0.25;
  const Solved r = solve(s, hierarchical());
  const PatchMesh &leaves = r.sol.patches(r.mesh);
  double received = 0;
  for (std::size_t i = 0; i < leaves.size(); ++i) received += leaves[i].area_m2 * luminance_y(r.sol.irradiance_lx[i]);
  EXPECT_NEAR(received, 10000, 0.005 * 10000);
}

// ---- against the dense solve -------------------------------------------------------------

struct Comparison {
  double worst_point = 0, worst_eavg = 0, balance = 0;
  std::size_t points = 0;
};

// The scene solved both ways at the same patches: its grids, point by point and by Eavg.
Comparison compare_with_dense(const Scene &scene) {
  const PatchMesh mesh = mesh_scene(scene);
  const RayEngine rays(mesh);
  SolveSettings hs = hierarchical(1e-6), gs = settings(SolveMethod::GaussSeidel, 1e-6);
  hs.form_factors.seed = gs.form_factors.seed = scene.solver.seed;
  const RadiositySolution a = solve_radiosity(scene, mesh, rays, hs);
  const RadiositySolution b = solve_radiosity(scene, mesh, rays, gs);
  EXPECT_EQ(a.method, SolveMethod::Hierarchical);
  const FormFactors ff(mesh, rays);
  Comparison c;
  c.balance = a.energy.relative_error();
  for (const Grid &g : scene.grids) {
    const GridResult ga = grid_illuminance(scene, g, mesh, rays, ff, a);
    const GridResult gb = grid_illuminance(scene, g, mesh, rays, ff, b);
    c.worst_eavg = std::max(c.worst_eavg, std::abs(ga.e_avg_lx / gb.e_avg_lx - 1));
    for (std::size_t k = 0; k < ga.points.size(); ++k, ++c.points)
      c.worst_point = std::max(c.worst_point, std::abs(ga.points[k].total_lx() / gb.points[k].total_lx() - 1));
  }
  return c;
}

void expect_matches_dense(const Scene &scene, std::size_t min_points) {
  const Comparison c = compare_with_dense(scene);
  EXPECT_GE(c.points, min_points);
  EXPECT_LT(c.worst_point, 0.02) << scene.name << ": grid illuminance, worst point";
  EXPECT_LT(c.worst_eavg, 0.01) << scene.name << ": Eavg, worst grid";
  EXPECT_LT(c.balance, 0.001) << scene.name << ": energy balance";
}

TEST(HierarchicalVsDense, Office) {
  Scene s = load_scene(lwtest::office_scene());
  s.meshing.max_edge_m = 0.3;
  expect_matches_dense(s, 40);
}

// The single-family home's Honeybee model against the dense solve is in
// HoneybeeSolve.NoLeakBetweenRoomsWithoutAnOpening (real_models_test.cpp), which solves it
// both ways anyway.

TEST(HierarchicalVsDense, GeneratedFloor) {
  lwtest::TempDir dir;
  const std::string cmd = "python3 " + (lwtest::data_dir() / "buildings" / "make_building.py").string() + " " +
                          lwtest::quoted(dir.path()) + " --offices 2 --max-edge 0.7 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  expect_matches_dense(load_scene(dir / "scene.json"), 100);
}

// Two rooms joined by a door, one lit by a ceiling panel, the other only through the door:
// the dim room's surfaces, against the dense solve.
TEST(HierarchicalVsDense, RoomLitThroughADoor) {
  Scene s;
  const int wall = material(s, "wall", Rgb::Constant(0.5));
  const int panel = material(s, "panel", Rgb::Zero(), Rgb::Constant(2000));
  const double H = 3, T = 0.15;
  for (int room = 0; room < 2; ++room) {
    const double x0 = room * (4 + T), x1 = x0 + 4, door_x = room == 0 ? x1 : x0;
    const std::string p = room == 0 ? "a_" : "b_";
    const Vec3 c((x0 + x1) / 2, H / 2, 2);
    auto face = [&](const std::string &name, Vec3 a, Vec3 b, Vec3 cc, Vec3 d) {
      quad(s, a, b, cc, d, c - (a + b + cc + d) / 4, surface(s, p + name), wall);
    };
    face("floor", {x0, 0, 0}, {x1, 0, 0}, {x1, 0, 4}, {x0, 0, 4});
    face("ceiling", {x0, H, 0}, {x1, H, 0}, {x1, H, 4}, {x0, H, 4});
    face("wall", {x0, 0, 0}, {x1, 0, 0}, {x1, H, 0}, {x0, H, 0});
    face("wall", {x0, 0, 4}, {x1, 0, 4}, {x1, H, 4}, {x0, H, 4});
    const double outer = room == 0 ? x0 : x1;
    face("wall", {outer, 0, 0}, {outer, 0, 4}, {outer, H, 4}, {outer, H, 0});
    // The wall with the door (z 1.5–2.5, up to 2.1 m), as four rectangles around it.
    face("door_wall", {door_x, 0, 0}, {door_x, 0, 1.5}, {door_x, H, 1.5}, {door_x, H, 0});
    face("door_wall", {door_x, 0, 2.5}, {door_x, 0, 4}, {door_x, H, 4}, {door_x, H, 2.5});
    face("door_wall", {door_x, 2.1, 1.5}, {door_x, 2.1, 2.5}, {door_x, H, 2.5}, {door_x, H, 1.5});
  }
  for (double z : {1.5, 2.5})
    quad(s, {4, 0, z}, {4 + T, 0, z}, {4 + T, 2.1, z}, {4, 2.1, z}, Vec3(0, 0, z < 2 ? 1 : -1), surface(s, "reveal"), wall);
  quad(s, {4, 2.1, 1.5}, {4 + T, 2.1, 1.5}, {4 + T, 2.1, 2.5}, {4, 2.1, 2.5}, -Vec3::UnitY(), surface(s, "reveal"), wall);
  quad(s, {1.7, H, 1.7}, {2.3, H, 1.7}, {2.3, H, 2.3}, {1.7, H, 2.3}, -Vec3::UnitY(), surface(s, "panel"), panel);
  s.meshing.max_edge_m = 0.35;
  Grid g;
  g.name = "dim_room";
  for (double x = 4.65; x < 8.1; x += 0.7)
    for (double z = 0.5; z < 3.6; z += 0.7) g.points.push_back({Vec3(x, 0.8, z), Vec3::UnitY()});
  s.grids.push_back(g);
  const PatchMesh mesh = mesh_scene(s);
  const RayEngine rays(mesh);
  const RadiositySolution a = solve_radiosity(s, mesh, rays, hierarchical());
  const RadiositySolution b = solve_radiosity(s, mesh, rays, settings(SolveMethod::GaussSeidel, 1e-6));
  // The dim room's mean radiosity, surface by surface.
  std::map<std::string, double> ha, hb;
  const PatchMesh &leaves = a.patches(mesh);
  for (std::size_t i = 0; i < leaves.size(); ++i) ha[s.surfaces[leaves[i].surface].name] += leaves[i].area_m2 * luminance_y(a.radiosity[i]);
  for (std::size_t i = 0; i < mesh.size(); ++i) hb[s.surfaces[mesh[i].surface].name] += mesh[i].area_m2 * luminance_y(b.radiosity[i]);
  for (const std::string name : {"b_floor", "b_ceiling", "b_wall", "b_door_wall"})
    EXPECT_NEAR(ha[name] / hb[name], 1.0, 0.03) << name << ", lit only through the door";
  const FormFactors ff(mesh, rays);
  const GridResult ga = grid_illuminance(s, g, mesh, rays, ff, a), gb = grid_illuminance(s, g, mesh, rays, ff, b);
  EXPECT_NEAR(ga.e_avg_lx / gb.e_avg_lx, 1.0, 0.01);
}

// ---- what the method guarantees of itself --------------------------------------------------

// The same numbers with 1 and 2 threads, bit for bit: links, leaves, radiosities and grids.
TEST(Hierarchical, BitIdenticalWithOneAndTwoThreads) {
  Scene s = load_scene(lwtest::cornell_scene());
  s.meshing.max_edge_m = 0.08;
  PointLight l;  // a point source too, for its shadow boundaries and culling
  l.position_m = Vec3(0.3, 0.45, 0.25);
  l.intensity_cd = 0.05;
  s.lights.push_back(l);
  Grid g;
  g.name = "g";
  for (double x = 0.05; x < 0.55; x += 0.1) g.points.push_back({Vec3(x, 0.2, 0.3), Vec3::UnitY()});
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    Solved r = solve(s, hierarchical());
    const FormFactors ff(r.mesh, *r.rays);
    return std::make_pair(std::move(r), grid_illuminance(r.scene, g, r.mesh, *r.rays, ff, r.sol));
  };
  const auto one = run(1), two = run(2);
  const RadiositySolution &a = one.first.sol, &b = two.first.sol;
  ASSERT_EQ(a.radiosity.size(), b.radiosity.size());
  EXPECT_EQ(a.hierarchy_stats.links, b.hierarchy_stats.links);
  EXPECT_EQ(a.iterations, b.iterations);
  for (std::size_t i = 0; i < a.radiosity.size(); ++i) {
    ASSERT_TRUE((a.radiosity[i] == b.radiosity[i]).all()) << "leaf " << i;
    ASSERT_TRUE((a.irradiance_lx[i] == b.irradiance_lx[i]).all()) << "leaf " << i;
  }
  for (std::size_t i = 0; i < a.vertex_radiosity.size(); ++i) ASSERT_TRUE((a.vertex_radiosity[i] == b.vertex_radiosity[i]).all());
  for (std::size_t k = 0; k < one.second.points.size(); ++k)
    EXPECT_EQ(one.second.points[k].total_lx(), two.second.points[k].total_lx());
}

// Where elements split (shadow boundaries of a point source), the leaves are a conforming
// mesh: no vertex of a region lies on another face's edge (a T-vertex), the leaves tile the
// input, and vertex radiosities are one value per shared vertex.
TEST(Hierarchical, LeavesAreAConformingMeshWithoutTVertices) {
  Scene s;
  const int white = material(s, "white", Rgb::Constant(0.6));
  box(s, Vec3(0, 0, 0), Vec3(3, 2.5, 3), true, "", [&](const std::string &) { return white; });
  box(s, Vec3(1.1, 0, 1.1), Vec3(1.9, 0.7, 1.9), false, "block_", [&](const std::string &) { return white; });
  PointLight l;
  l.position_m = Vec3(1.2, 2.3, 1.4);
  l.intensity_cd = 100;
  s.lights.push_back(l);
  s.meshing.max_edge_m = 0.3;
  const Solved r = solve(s, hierarchical());
  ASSERT_TRUE(r.sol.leaves) << "the block's shadow splits elements";
  const PatchMesh &leaves = *r.sol.leaves;
  EXPECT_GT(leaves.size(), r.mesh.size());
  EXPECT_NEAR(leaves.total_area_m2(), r.mesh.total_area_m2(), 1e-9 * r.mesh.total_area_m2());
  lwtest::expect_mesh_invariants(leaves);
  // T-vertices: splits are at edge midpoints, so a T-vertex on edge (a, b) would sit at ½(a + b).
  std::map<int, std::set<std::array<double, 3>>> corners;
  for (const Patch &p : leaves.patches())
    for (const Vec3 &v : p.v) corners[p.region].insert({v.x(), v.y(), v.z()});
  std::size_t edges = 0;
  for (const Patch &p : leaves.patches())
    for (int k = 0; k < 3; ++k, ++edges) {
      const Vec3 m = 0.5 * (p.v[k] + p.v[(k + 1) % 3]);
      ASSERT_EQ(corners[p.region].count({m.x(), m.y(), m.z()}), 0u) << "a T-vertex on a leaf's edge";
    }
  EXPECT_GT(edges, 0u);
  EXPECT_EQ(r.sol.vertex_radiosity.size(), leaves.mesh().n_vertices());
  EXPECT_EQ(r.sol.radiosity.size(), leaves.size());
}

// The links' memory is bounded: past the budget, the tolerance is raised (and said so).
TEST(Hierarchical, MemoryBudgetBoundsTheLinks) {
  Scene s = load_scene(lwtest::cornell_scene());
  s.meshing.max_edge_m = 0.1;
  SolveSettings st = hierarchical();
  const double free_bytes = solve(s, st).sol.hierarchy_stats.link_bytes;
  ASSERT_GT(free_bytes, 0);
  const double gib = double(1ull << 30);
  st.memory_budget_gib = 0.5 * free_bytes / gib;
  const Solved r = solve(s, st);
  EXPECT_LE(r.sol.hierarchy_stats.link_bytes, st.memory_budget_gib * gib);
  EXPECT_GT(r.sol.hierarchy_stats.link_tolerance, st.hierarchical.link_tolerance);
  ASSERT_FALSE(r.sol.warnings.empty());
  EXPECT_NE(r.sol.warnings[0].find("memory budget"), std::string::npos) << r.sol.warnings[0];
  // A budget below the near field's links is an error that says so, not a long search.
  st.memory_budget_gib = 0.02 * free_bytes / gib;
  try {
    solve(s, st);
    ADD_FAILURE() << "a budget too small for any links solved";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("memory_budget_gib"), std::string::npos) << e.what();
  }
}

// `auto` solves hierarchically past kAutoHierarchicalPatches, densely below.
TEST(Hierarchical, AutoChoosesByPatchCount) {
  Scene s = load_scene(lwtest::cornell_scene());
  s.meshing.max_edge_m = 0.2;
  EXPECT_EQ(solve(s, settings(SolveMethod::Auto)).sol.method, SolveMethod::GaussSeidel);
  s.meshing.max_edge_m = 0.05;
  const Solved r = solve(s, settings(SolveMethod::Auto));
  ASSERT_GT(r.mesh.size(), kAutoHierarchicalPatches);
  EXPECT_EQ(r.sol.method, SolveMethod::Hierarchical);
}

}  // namespace
}  // namespace lw
