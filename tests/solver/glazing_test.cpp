// Thin glazing in the solve: visibility rays pass panes weighted by clear glass's angular
// transmittance, and light through a pane matches closed forms and numerical integrals that
// the tests compute themselves: a point source seen through a pane (I cosθ/r² τ(θ) per grid
// point), and a luminous square over a pane over a floor (the floor's flux and the
// illuminance under the centre, by Gauss-Legendre quadrature), for the dense and the
// hierarchical solves.
#include "lightwell/form_factors.h"
#include "lightwell/meshing.h"
#include "lightwell/radiosity.h"

#include "analytic.h"
#include "scene_builder.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace {

using namespace lw;

constexpr double kTau = 0.7;  // the panes' normal transmittance

Material pane_material(const std::string &name, double tau, double ior = 1.0) {
  Material m;
  m.name = name;
  m.diffuse = Rgb::Zero();
  m.transmittance = Rgb::Constant(tau);
  m.ior = ior;
  return m;
}

// A horizontal square (y-up) of half-size h at height y, facing `facing`.
void square(Scene &s, double y, double h, const Vec3 &facing, int surf, int mat) {
  test::quad(s, {-h, y, -h}, {h, y, -h}, {h, y, h}, {-h, y, h}, facing, surf, mat);
}

TEST(Glazing, AngularLawOfClearGlass) {
  EXPECT_DOUBLE_EQ(clear_glass_angular_factor(1.0), 1.0);
  EXPECT_NEAR(clear_glass_angular_factor(std::cos(60 * M_PI / 180)), 0.8018 / 0.8788, 2e-4);
  EXPECT_NEAR(clear_glass_angular_factor(std::cos(80 * M_PI / 180)), 0.4233 / 0.8788, 2e-4);
  EXPECT_EQ(clear_glass_angular_factor(0.0), 0.0);
  EXPECT_EQ(clear_glass_angular_factor(-0.5), clear_glass_angular_factor(0.5));  // either side
  // Luminous: Y of the colour; any other material transmits nothing through the solve.
  Material tinted = pane_material("tinted", 0);
  tinted.transmittance = Rgb(0.2, 0.8, 0.4);
  EXPECT_NEAR(glazing_transmittance(tinted, 1.0), luminance_y(tinted.transmittance), 1e-12);
  EXPECT_EQ(glazing_transmittance(pane_material("thick", 0.9, 1.5), 1.0), 0.0);
}

TEST(Glazing, VisibilityRaysCarryThePanesTransmittance) {
  Scene s;
  s.materials = {pane_material("pane", kTau), pane_material("thick", 0.9, 1.5)};
  s.materials.push_back({});
  s.materials.back().name = "wall";
  const int surf = test::surface(s, "s");
  const Vec3 up(0, 1, 0);
  square(s, 0.5, 10, -up, surf, 0);  // a pane at y = 0.5
  square(s, 0.7, 10, up, surf, 0);   // and another at 0.7, facing the other way
  test::quad(s, {2, 0.9, -10}, {10, 0.9, -10}, {10, 0.9, 10}, {2, 0.9, 10}, -up, surf, 2);  // opaque, x > 2
  test::quad(s, {-10, 0.9, -10}, {-2, 0.9, -10}, {-2, 0.9, 10}, {-10, 0.9, 10}, -up, surf, 1);  // thick glass, x < -2
  const PatchMesh mesh = PatchMesh::from_triangles(s.triangles);
  const RayEngine rays(mesh, s.materials);
  ASSERT_TRUE(rays.has_glazing());

  // Through one pane at normal incidence (here through the diagonal its two triangles share:
  // one crossing, not two), and at 60°.
  EXPECT_NEAR(rays.visibility({0, 0, 0}, up, {0, 0.6, 0}, -up), kTau, 1e-6);
  const double t60 = std::tan(60 * M_PI / 180);
  // (5e-4: the ends' ε offsets along the normals turn the ray by 0.03°.)
  EXPECT_NEAR(rays.visibility({0, 0, 0}, up, {0.6 * t60, 0.6, 0}, -up), kTau * clear_glass_angular_factor(0.5), 5e-4);
  // Through two panes: the product, whichever way the ray runs.
  EXPECT_NEAR(rays.visibility({0, 0, 0}, up, {0, 0.8, 0}, -up), kTau * kTau, 1e-6);
  EXPECT_NEAR(rays.visibility({0, 0.8, 0}, -up, {0, 0, 0}, up), kTau * kTau, 1e-6);
  // Through the panes and then an opaque patch, or a thick refracting one: nothing.
  EXPECT_EQ(rays.visibility({3, 0, 0}, up, {3, 1, 0}, -up), 0.0);
  EXPECT_EQ(rays.visibility({-3, 0, 0}, up, {-3, 1, 0}, -up), 0.0);
  // Between the panes: nothing in the way.
  EXPECT_EQ(rays.visibility({0, 0.55, 0}, up, {0, 0.65, 0}, -up), 1.0);

  // Many at once: the same values, and the count of those that pass.
  const Vec3 p[3] = {{0, 0, 0}, {3, 0, 0}, {0.5, 0, 0.5}};
  const Vec3 q[3] = {{0, 0.6, 0}, {3, 1, 0}, {0.5, 0.8, 0.5}};
  float vis[3];
  EXPECT_EQ(rays.visibility_many(p, up, q, -up, 3, vis), 2);
  EXPECT_NEAR(vis[0], kTau, 1e-6);
  EXPECT_EQ(vis[1], 0.0f);
  EXPECT_NEAR(vis[2], kTau * kTau, 1e-6);

  // Built from the mesh alone, every patch is opaque.
  const RayEngine opaque(mesh);
  EXPECT_FALSE(opaque.has_glazing());
  EXPECT_EQ(opaque.visibility({0, 0, 0}, up, {0, 0.6, 0}, -up), 0.0);
  EXPECT_NEAR(rays.patch_transmittance(0), kTau, 1e-7);
  EXPECT_EQ(opaque.patch_transmittance(0), 0.0);
}

// A point source 2 m over a black floor, a pane at 1 m between: E = I cosθ/r² τ(θ) exactly
// (nothing reflects), at points out to θ = 56°.
TEST(Glazing, PointSourceThroughAPane) {
  for (SolveMethod method : {SolveMethod::GaussSeidel, SolveMethod::Hierarchical}) {
    Scene s;
    s.materials = {pane_material("pane", kTau)};
    const int black = test::material(s, "black", Rgb::Zero());
    square(s, 0, 4, {0, 1, 0}, test::surface(s, "floor"), black);
    square(s, 1, 4, {0, -1, 0}, test::surface(s, "pane"), 0);
    s.meshing.max_edge_m = 1.0;
    PointLight l;
    l.name = "lamp";
    l.position_m = {0, 2, 0};
    l.intensity_cd = 100;
    s.lights.push_back(l);
    Grid g;
    g.name = "floor";
    for (double x : {0.0, 1.0, 2.0, 3.0}) g.points.push_back({{x, 0, 0.3 * x}, {0, 1, 0}});
    s.grids.push_back(g);
    const test::Solved r = test::solve(s, test::settings(method, 1e-6));
    const FormFactors ff(r.mesh, *r.rays);
    const GridResult res = grid_illuminance(r.scene, r.scene.grids[0], r.mesh, *r.rays, ff, r.sol);
    for (const PointIlluminance &p : res.points) {
      const Vec3 d = l.position_m - p.position_m;
      const double cos_t = d.y() / d.norm();
      const double want = l.intensity_cd * cos_t / d.squaredNorm() * kTau * clear_glass_angular_factor(cos_t);
      EXPECT_NEAR(p.total_lx(), want, 1e-4 * want) << method_name(method) << " at x = " << p.position_m.x();
    }
  }
}

// A 1 × 1 m luminous square (M = 1000 lm/m²) 2 m over a 1 × 1 m floor (ρ 0.5), a pane
// between at 1 m: the floor's flux M/π ∫∫ τ(θ) cos²θ / r² dA dA, and the illuminance under
// the centre, against 16-point Gauss-Legendre rules (the planes are parallel, so θ is the
// same at both ends and at the pane).
TEST(Glazing, LuminousSquareThroughAPane) {
  constexpr double kM = 1000, kH = 2, kRho = 0.5;
  const lwtest::GaussLegendre g(16);
  auto kernel = [&](double dx, double dz, bool glazed) {
    const double r2 = dx * dx + kH * kH + dz * dz, c = kH / std::sqrt(r2);
    return (glazed ? kTau * clear_glass_angular_factor(c) : 1.0) * c * c / r2 / M_PI;
  };
  double flux_ref = 0, e_ref = 0, e_open = 0;  // lm, lx, lx
  for (int a = 0; a < 16; ++a)
    for (int b = 0; b < 16; ++b) {
      const double xe = 0.5 * g.x[a], ze = 0.5 * g.x[b], we = 0.25 * g.w[a] * g.w[b];
      e_ref += kM * we * kernel(xe, ze, true);
      e_open += kM * we * kernel(xe, ze, false);
      for (int c = 0; c < 16; ++c)
        for (int d = 0; d < 16; ++d)
          flux_ref += kM * we * 0.25 * g.w[c] * g.w[d] * kernel(xe - 0.5 * g.x[c], ze - 0.5 * g.x[d], true);
    }
  // A solve that ignored the pane (or stopped at it) would fail.
  ASSERT_NEAR(e_ref / e_open, kTau, 0.01);

  for (SolveMethod method : {SolveMethod::GaussSeidel, SolveMethod::Hierarchical}) {
    Scene s;
    s.materials = {pane_material("pane", kTau)};
    const int floor_mat = test::material(s, "floor", Rgb::Constant(kRho));
    const int lum = test::material(s, "luminous", Rgb::Zero(), Rgb::Constant(kM));
    const int floor = test::surface(s, "floor");
    square(s, 0, 0.5, {0, 1, 0}, floor, floor_mat);
    square(s, 1, 1.5, {0, -1, 0}, test::surface(s, "pane"), 0);
    square(s, kH, 0.5, {0, -1, 0}, test::surface(s, "luminous"), lum);
    s.meshing.max_edge_m = 0.25;
    Grid gr;
    gr.name = "centre";
    gr.points.push_back({{0, 0, 0}, {0, 1, 0}});
    s.grids.push_back(gr);
    const test::Solved r = test::solve(s, test::settings(method, 1e-7));
    const PatchMesh &P = r.sol.patches(r.mesh);
    double flux = 0;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (P[i].surface == floor) flux += luminance_y(r.sol.irradiance_lx[i]) * P[i].area_m2;
    EXPECT_NEAR(flux, flux_ref, 2e-3 * flux_ref) << method_name(method);
    const FormFactors ff(r.mesh, *r.rays);
    const GridResult res = grid_illuminance(r.scene, r.scene.grids[0], r.mesh, *r.rays, ff, r.sol);
    EXPECT_NEAR(res.points[0].total_lx(), e_ref, 2e-3 * e_ref) << method_name(method);
  }
}

}  // namespace
