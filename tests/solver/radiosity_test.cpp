// The radiosity solve against closed forms and CIE 171:2006 test cases
// (shared/reference/analytic.md), across every method.
#include "scene_builder.h"

#include "lightwell/radiosity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <tuple>

namespace lw {
namespace {

using test::box;
using test::material;
using test::quad;
using test::surface;
using test::tc53_room;
using test::settings;
using test::solve;
using test::Solved;

// ---------------------------------------------------------------------------------------
// Furnace: a closed box of uniform emission E and reflectance ρ has B = E / (1 − ρ) on
// every patch. Row-sum errors show at once: B ≈ E / (1 − ρ S).

class Furnace : public ::testing::TestWithParam<std::tuple<SolveMethod, double>> {};

TEST_P(Furnace, EveryPatchReachesEOverOneMinusRho) {
  const auto [method, rho] = GetParam();
  const double E = 100;  // lm/m²
  Scene s;
  const int m = material(s, "wall", Rgb::Constant(rho), Rgb::Constant(E));
  box(s, Vec3(0, 0, 0), Vec3(1.0, 0.8, 1.2), true, "", [&](const std::string &) { return m; });
  s.meshing.max_edge_m = 0.3;
  // Progressive shooting leaves unshot flux U: the error it leaves is U / emitted.
  Solved r = solve(s, settings(method, method == SolveMethod::Progressive ? 1e-4 : 1e-7));
  const double expected = E / (1 - rho);
  double worst = 0;
  for (std::size_t i = 0; i < r.mesh.size(); ++i)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(r.sol.radiosity[i][c] / expected - 1));
  EXPECT_LT(worst, 0.005) << method_name(method) << " rho " << rho << " on " << r.mesh.size() << " patches";
  EXPECT_LT(r.sol.energy.relative_error(), 0.005);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, Furnace,
                         ::testing::Combine(::testing::Values(SolveMethod::GaussSeidel, SolveMethod::Jacobi,
                                                              SolveMethod::Progressive, SolveMethod::Direct),
                                            ::testing::Values(0.5, 0.9, 0.95)),
                         [](const auto &info) {
                           std::string name = method_name(std::get<0>(info.param));
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name + "_rho" + std::to_string(int(std::round(100 * std::get<1>(info.param))));
                         });

// ---------------------------------------------------------------------------------------
// Gauss-Seidel against Eigen's LU on a Cornell Box of about 2,000 patches; progressive
// refinement to its own stated error.

Scene cornell_box(double max_edge_m) {
  Scene s = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
  s.meshing.max_edge_m = max_edge_m;
  return s;
}

TEST(Methods, GaussSeidelMatchesDirectLuOnCornellBox) {
  Scene s = cornell_box(0.065);
  PatchMesh mesh = mesh_scene(s);
  ASSERT_GT(mesh.size(), 1500u);
  ASSERT_LT(mesh.size(), 2600u);
  RayEngine rays(mesh);
  const auto gs = solve_radiosity(s, mesh, rays, settings(SolveMethod::GaussSeidel, 1e-8));
  const auto lu = solve_radiosity(s, mesh, rays, settings(SolveMethod::Direct));
  const auto pr = solve_radiosity(s, mesh, rays, settings(SolveMethod::Progressive, 1e-3));
  double worst_gs = 0, flux = 0, flux_diff_pr = 0;
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double ref = lu.radiosity[i][c];
      worst_gs = std::max(worst_gs, std::abs(gs.radiosity[i][c] - ref) / std::max(ref, 1e-3));
    }
    flux += mesh[i].area_m2 * luminance_y(lu.radiosity[i]);
    flux_diff_pr += mesh[i].area_m2 * std::abs(luminance_y(pr.radiosity[i] - lu.radiosity[i]));
  }
  EXPECT_LT(worst_gs, 1e-5) << mesh.size() << " patches";
  // Progressive stops with at most 0.1% of the emitted flux unshot; the radiosity flux it
  // misses is that unshot flux, inter-reflected: bounded by unshot / (1 − ρ_max) of emitted.
  EXPECT_LT(pr.unshot_fraction, 1e-3);
  EXPECT_LT(flux_diff_pr / lu.energy.emitted_lm, pr.unshot_fraction / (1 - 0.78) + 1e-4);
}

// ---------------------------------------------------------------------------------------
// CIE 171:2006 TC 5.8: a 4 m cube with an isotropic 10,000 lm source at its centre. The
// mean indirect illuminance over the faces is ρΦ / (S_T (1 − ρ)).

class Tc58 : public ::testing::TestWithParam<double> {};

TEST_P(Tc58, MeanIndirectIlluminance) {
  const double rho = GetParam(), phi = 10000, st_m2 = 96;
  Scene s;
  const int m = material(s, "wall", Rgb::Constant(rho));
  box(s, Vec3(0, 0, 0), Vec3(4, 4, 4), true, "", [&](const std::string &) { return m; });
  PointLight l;
  l.position_m = Vec3(2, 2, 2);
  l.intensity_cd = phi / (4 * M_PI);
  s.lights.push_back(l);
  s.meshing.max_edge_m = 0.6;
  Solved r = solve(s, settings(SolveMethod::GaussSeidel, 1e-9));
  double direct = 0, indirect = 0, area = 0;
  for (std::size_t i = 0; i < r.mesh.size(); ++i) {
    const double a = r.mesh[i].area_m2;
    direct += a * luminance_y(r.sol.direct_points_lx[i]);
    indirect += a * luminance_y(r.sol.irradiance_lx[i] - r.sol.direct_points_lx[i]);
    area += a;
  }
  EXPECT_NEAR(area, st_m2, 1e-9 * st_m2);
  EXPECT_NEAR(direct / area, phi / st_m2, 0.005 * phi / st_m2);
  const double expected = rho * phi / (st_m2 * (1 - rho));
  EXPECT_NEAR(indirect / area, expected, 0.01 * expected) << "rho " << rho;
}

INSTANTIATE_TEST_SUITE_P(Reflectances, Tc58, ::testing::Values(0.5, 0.8, 0.9, 0.95), [](const auto &info) {
  return "rho" + std::to_string(int(std::round(100 * info.param)));
});

// ---------------------------------------------------------------------------------------
// CIE 171 TC 5.2: a Lambertian point source, I(θ) = 1000 cd cos θ, 3 m above a 4 × 4 m plane.

TEST(Cie171, Tc52PointSource) {
  Scene s;
  const int black = material(s, "black", Rgb::Zero());
  quad(s, {-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}, Vec3::UnitY(), surface(s, "plane"), black);
  PointLight l;
  l.position_m = Vec3(0, 3, 0);
  l.intensity_cd = 1000;
  l.distribution = LightDistribution::Lambertian;
  l.axis = -Vec3::UnitY();
  s.lights.push_back(l);
  Grid g;
  g.name = "plane";
  const double offsets[4][2] = {{0, 0}, {0.5, 0}, {0.5, 0.5}, {1.5, 1.5}};
  const double expected[4] = {111.11, 105.19, 99.73, 49.38};
  for (auto &o : offsets) g.points.push_back({Vec3(o[0], 0, o[1]), Vec3::UnitY()});
  s.grids.push_back(g);
  s.meshing.max_edge_m = 0.5;
  Solved r = solve(s, settings(SolveMethod::GaussSeidel));
  FormFactors ff(r.mesh, *r.rays);
  const GridResult res = grid_illuminance(r.scene, g, r.mesh, *r.rays, ff, r.sol);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(res.points[k].total_lx(), expected[k], 0.01 * expected[k]) << k;
  // The plane receives the flux the source sends into the solid angle it subtends.
  double received = 0;
  for (std::size_t i = 0; i < r.mesh.size(); ++i) received += r.mesh[i].area_m2 * luminance_y(r.sol.direct_points_lx[i]);
  EXPECT_LT(received, l.flux_lm());
}

// CIE 171 TC 5.3: a 1 × 1 m Lambertian source of 1000 cd/m² in the ceiling of a black
// 4 × 4 × 3 m room. Floor illuminance along the centre line.

TEST(Cie171, Tc53AreaSource) {
  Scene s = tc53_room();
  Grid g;
  g.name = "centre_line";
  for (double z : {0.25, 0.75, 1.25, 1.75, 2.25, 2.75, 3.25, 3.75}) g.points.push_back({Vec3(2, 0, z), Vec3::UnitY()});
  s.meshing.max_edge_m = 0.5;
  Solved r = solve(s, settings(SolveMethod::GaussSeidel));
  FormFactors ff(r.mesh, *r.rays);
  const GridResult res = grid_illuminance(r.scene, g, r.mesh, *r.rays, ff, r.sol);
  const double exact[8] = {61.42, 79.26, 95.67, 105.78, 105.78, 95.67, 79.26, 61.42};
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(res.points[k].total_lx(), exact[k], 0.01 * exact[k]) << "z " << g.points[k].position_m.z();
    EXPECT_NEAR(res.points[k].indirect_lx, 0, 1e-9);  // black room
  }
}

// CIE 171 TC 5.4: an isotropic 10,000 lm source in a closed black 4 × 4 × 3 m room: the
// surfaces receive all of it.
TEST(Cie171, Tc54FluxConservation) {
  Scene s;
  const int black = material(s, "black", Rgb::Zero());
  box(s, Vec3(0, 0, 0), Vec3(4, 3, 4), true, "", [&](const std::string &) { return black; });
  PointLight l;
  l.position_m = Vec3(1.3, 2.1, 2.6);  // off centre, on purpose
  l.intensity_cd = 10000 / (4 * M_PI);
  s.lights.push_back(l);
  s.meshing.max_edge_m = 0.5;
  Solved r = solve(s, settings(SolveMethod::GaussSeidel));
  double received = 0;
  for (std::size_t i = 0; i < r.mesh.size(); ++i) received += r.mesh[i].area_m2 * luminance_y(r.sol.irradiance_lx[i]);
  EXPECT_NEAR(received, 10000, 0.005 * 10000);
  EXPECT_LT(r.sol.energy.relative_error(), 0.005);
}

// ---------------------------------------------------------------------------------------
// Energy balance: absorbed plus escaped equals emitted on the bundled scenes.

void expect_energy_balance(const std::string &scene_file, double max_edge_m) {
  Scene s = load_scene(scene_file);
  s.meshing.max_edge_m = max_edge_m;
  for (SolveMethod m : {SolveMethod::GaussSeidel, SolveMethod::Progressive}) {
    Solved r = solve(s, settings(m, m == SolveMethod::Progressive ? 1e-3 : 1e-7));
    const EnergyBalance &e = r.sol.energy;
    EXPECT_GT(e.emitted_lm, 0);
    EXPECT_GT(e.escaped_lm, 0) << "the scene has an opening";
    EXPECT_LT(e.relative_error(), 0.005) << scene_file << " " << method_name(m) << ": emitted " << e.emitted_lm
                                         << " absorbed " << e.absorbed_lm << " escaped " << e.escaped_lm;
  }
}

TEST(EnergyBalance, CornellBox) { expect_energy_balance(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json", 0.08); }

TEST(EnergyBalance, Office) {
  const std::string f = std::string(LIGHTWELL_DATA_DIR) + "/office/scene.json";
  ASSERT_TRUE(std::filesystem::exists(f)) << f;
  expect_energy_balance(f, 0.4);
}

// ---------------------------------------------------------------------------------------
// Vertex radiosities.

// A regular grid of 2 × n × n triangles on [0, 1]², one region.
PatchMesh grid_mesh(int n, int surface_id = 0, double x0 = 0) {
  std::vector<InputTriangle> tris;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec3 a(x0 + double(i) / n, double(j) / n, 0), b(x0 + double(i + 1) / n, double(j) / n, 0),
          c(x0 + double(i + 1) / n, double(j + 1) / n, 0), d(x0 + double(i) / n, double(j + 1) / n, 0);
      tris.push_back({{a, b, c}, surface_id, 0});
      tris.push_back({{a, c, d}, surface_id, 0});
    }
  return PatchMesh::from_triangles(tris, std::vector<int>(tris.size(), 0));
}

TEST(VertexRadiosity, ConstantFieldExactEverywhere) {
  PatchMesh m = grid_mesh(6);
  std::vector<Rgb> v(m.size(), Rgb(3.5, 2, 0.25));
  const auto out = vertex_values(m, v);
  ASSERT_EQ(out.size(), m.mesh().n_vertices());
  for (const auto &c : out)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], v[0][k], 1e-12);
}

TEST(VertexRadiosity, LinearFieldExactAtInteriorAndBoundary) {
  PatchMesh m = grid_mesh(8);
  auto field = [](const Vec3 &p) { return 2 + 3 * p.x() - 1.5 * p.y(); };
  std::vector<Rgb> v;
  for (const auto &p : m.patches()) v.push_back(Rgb::Constant(field(p.centroid_m)));
  const auto out = vertex_values(m, v);
  int interior = 0;
  for (auto vh : m.mesh().vertices()) {
    const auto &p = m.mesh().point(vh);
    const double expected = std::max(0.0, field(Vec3(p[0], p[1], p[2])));
    if (!m.mesh().is_boundary(vh)) {
      ++interior;
      EXPECT_NEAR(out[vh.idx()][0], expected, 1e-5) << "interior vertex " << vh.idx();
    } else {
      // The mean-preserving fit reproduces a linear field at the boundary too (within its
      // tie-breaking gradient penalty's pull, 1e-6 of the field).
      EXPECT_NEAR(out[vh.idx()][0], expected, 1e-5) << "boundary vertex " << vh.idx();
    }
  }
  EXPECT_EQ(interior, 7 * 7);
}

TEST(VertexRadiosity, BoundaryValuesAreClampedAtZero) {
  PatchMesh m = grid_mesh(4);
  std::vector<Rgb> v;
  for (const auto &p : m.patches()) v.push_back(Rgb::Constant(std::max(0.0, 1 - 4 * p.centroid_m.x())));
  const auto out = vertex_values(m, v);
  for (const auto &c : out) EXPECT_GE(c.minCoeff(), 0.0);
}

TEST(VertexRadiosity, NeverBlendsAcrossSurfaces) {
  // Two surfaces side by side sharing an edge position: 0 on one, 10 on the other.
  std::vector<InputTriangle> tris;
  std::vector<int> region;
  for (int s = 0; s < 2; ++s) {
    const double x0 = s;
    for (int k = 0; k < 2; ++k) {
      Vec3 a(x0, 0, 0), b(x0 + 1, 0, 0), c(x0 + 1, 1, 0), d(x0, 1, 0);
      tris.push_back(k == 0 ? InputTriangle{{a, b, c}, s, s} : InputTriangle{{a, c, d}, s, s});
      region.push_back(s);
    }
  }
  PatchMesh m = PatchMesh::from_triangles(tris, region);
  std::vector<Rgb> v;
  for (const auto &p : m.patches()) v.push_back(Rgb::Constant(p.surface == 0 ? 0.0 : 10.0));
  const auto out = vertex_values(m, v);
  for (auto f : m.mesh().faces())
    for (auto vh : m.mesh().fv_range(f))
      EXPECT_NEAR(out[vh.idx()][0], m[f.idx()].surface == 0 ? 0.0 : 10.0, 1e-9);
}

// ---------------------------------------------------------------------------------------
// Determinism: the same numbers whatever the thread count is checked in form_factor_test;
// here, the baked file round-trips exactly.

TEST(Baked, RoundTrip) {
  Scene s = cornell_box(0.2);
  Solved r = solve(s, settings(SolveMethod::GaussSeidel));
  const auto dir = std::filesystem::temp_directory_path() / "lightwell_baked_test";
  std::filesystem::create_directories(dir);
  const std::string f = (dir / "solution.lwb").string();
  const BakedSolution b = bake(r.scene, r.mesh, r.sol);
  write_baked(f, b);
  const BakedSolution c = read_baked(f);
  ASSERT_EQ(c.faces.size(), b.faces.size());
  ASSERT_EQ(c.vertices_m.size(), b.vertices_m.size());
  for (std::size_t i = 0; i < b.faces.size(); ++i) {
    EXPECT_EQ(c.faces[i], b.faces[i]);
    EXPECT_TRUE((c.face_radiosity[i] == b.face_radiosity[i]).all());
  }
  EXPECT_EQ(c.views.size(), 1u);
  EXPECT_EQ(c.materials[3].name, b.materials[3].name);
  // A truncated file is an error, not a crash.
  std::filesystem::resize_file(f, std::filesystem::file_size(f) / 2);
  EXPECT_THROW(read_baked(f), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lw
