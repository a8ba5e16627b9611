// Daylight at points: the CIE general skies and the Moon–Spencer sky against their closed
// forms, the sun's position against Radiance's gensky, the scene's "sky" and its errors, and
// the sky component under a roof opening and beside a façade opening, unglazed and glazed
// (the geometry of CIE 171:2006 TC 5.9–5.12 as we model it), against numerical integrals
// over the opening that the test computes itself.
#include "lightwell/daylight.h"
#include "lightwell/meshing.h"

#include "daylight_cases.h"
#include "scene_builder.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>

namespace {

using namespace lw;

constexpr double kPi = 3.14159265358979323846;

using Gauss = lwtest::GaussLegendre;

// ∫ f over the upper hemisphere about `up` (cos Z weighted when asked), Gauss–Legendre in Z
// and the midpoint rule in azimuth.
double hemisphere(const SkyDistribution &sky, bool cosine, const std::function<double(const Vec3 &)> &f) {
  const Gauss g(48);
  double sum = 0;
  const int na = 720;
  for (std::size_t i = 0; i < g.x.size(); ++i) {
    const double z = (g.x[i] + 1) * kPi / 4, wz = g.w[i] * kPi / 4;
    for (int k = 0; k < na; ++k) {
      const double az = (k + 0.5) * 2 * kPi / na;
      const Vec3 d = std::sin(z) * (std::cos(az) * sky.north() + std::sin(az) * sky.east()) + std::cos(z) * sky.up();
      sum += wz * (2 * kPi / na) * std::sin(z) * (cosine ? std::cos(z) : 1.0) * f(d);
    }
  }
  return sum;
}

TEST(Sky, ClosedFormsOfTheStandardSkies) {
  Sky uniform;
  uniform.cie_type = 5;
  uniform.diffuse_horizontal_lx = 10000;
  const SkyDistribution u(uniform, Vec3::UnitY());
  EXPECT_NEAR(u.zenith_luminance_cd_m2(), 10000 / kPi, 1e-5 * 10000 / kPi);
  EXPECT_NEAR(u.luminance_cd_m2(Vec3(1, 0.01, 0).normalized()), 10000 / kPi, 1e-5 * 10000 / kPi);

  Sky ms;
  ms.model = Sky::Model::MoonSpencer;
  const SkyDistribution m(ms, Vec3::UnitZ());
  EXPECT_NEAR(m.zenith_luminance_cd_m2(), 10000 * 9 / (7 * kPi), 1e-4 * 10000 * 9 / (7 * kPi));
  EXPECT_NEAR(m.luminance_cd_m2(Vec3(1, 0, 1e-9).normalized()) / m.zenith_luminance_cd_m2(), 1.0 / 3, 1e-6);

  // CIE type 1: the horizon at 1/(1 + 4 e^−0.7) of the zenith, close to Moon–Spencer's 1/3.
  Sky overcast;
  const SkyDistribution o(overcast, Vec3::UnitZ());
  EXPECT_NEAR(o.luminance_cd_m2(Vec3(0, 1, 1e-12).normalized()) / o.zenith_luminance_cd_m2(),
              1 / (1 + 4 * std::exp(-0.7)), 1e-6);
  // The ground beyond the scene: ρ E_h / π.
  EXPECT_NEAR(o.luminance_cd_m2(Vec3(0, 0.3, -1).normalized()), 0.2 * 10000 / kPi, 1e-9);
}

// Every CIE type gives back its horizontal illuminance (an independent cubature), and the
// skies with a sun term are brightest towards the sun.
TEST(Sky, EveryCieTypeIsNormalisedToItsHorizontalIlluminance) {
  for (int type = 1; type <= 15; ++type) {
    Sky s;
    s.cie_type = type;
    s.diffuse_horizontal_lx = 20000;
    s.sun = SunPosition{35, 200};
    const SkyDistribution sky(s, Vec3::UnitZ());
    const double e = hemisphere(sky, true, [&](const Vec3 &d) { return sky.luminance_cd_m2(d); });
    EXPECT_NEAR(e, 20000, 2e-4 * 20000) << "type " << type;
    if (cie_sky_type(type).needs_sun()) {
      const Vec3 near_sun = sky.direction(36, 200), away = sky.direction(36, 20);
      EXPECT_GT(sky.luminance_cd_m2(near_sun), sky.luminance_cd_m2(away)) << "type " << type;
    }
  }
  EXPECT_THROW(cie_sky_type(16), std::out_of_range);
  EXPECT_THROW(cie_sky_type(0), std::out_of_range);
}

// NOAA's equations against NREL's Solar Position Algorithm (pvlib's, accurate to 0.0003°),
// from tests/reference/daylight/sun_positions.py (its output is sun_positions.txt), at five
// places and times: within 0.01°. (Radiance's gensky, with coarser equations, is up to
// 0.65° off at these.)
TEST(Sky, SunPositionMatchesNrelSpa) {
  struct Case {
    double lat, lon, utc;
    int month, day;
    double hour, alt, az;
  };
  for (const Case &c : {Case{40, -105, -7, 6, 21, 12.0, 73.4368, 178.4868}, Case{51.5, 0, 0, 12, 21, 9.5, 8.4324, 146.0759},
                        Case{-33.9, 151.2, 10, 3, 20, 15.0, 36.5618, 299.5888},
                        Case{60.2, 11.1, 1, 9, 15, 17.25, 9.4481, 259.2431}, Case{1.3, 103.8, 8, 1, 5, 7.75, 7.6853, 113.0390}}) {
    const SunPosition s = sun_position(c.lat, c.lon, c.utc, 2026, c.month, c.day, c.hour);
    EXPECT_NEAR(s.altitude_deg, c.alt, 0.01) << c.lat;
    EXPECT_NEAR(s.azimuth_deg, c.az, 0.01) << c.lat;
  }
}

TEST(Sky, SceneSkyAndItsErrors) {
  lwtest::TempDir dir;
  dir.write("sq.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl grey\nf 1 2 3 4\n");
  const auto scene = [&](const std::string &sky) {
    return dir.write("scene.json", R"({"up": "z", "geometry": [{"file": "sq.obj"}],
        "materials": {"grey": {}}, "sky": )" + sky + "}");
  };
  const Scene s = load_scene(scene(R"({"type": "clear", "diffuse_horizontal_lx": 15000, "direct_normal_lx": 80000,
      "sun": {"latitude_deg": 51.5, "longitude_deg": 0, "utc_offset_h": 0, "date": "2026-12-21", "time": "09:30"}})"));
  ASSERT_TRUE(s.sky);
  EXPECT_EQ(s.sky->cie_type, 12);
  EXPECT_NEAR(s.sky->sun->altitude_deg, 8.4324, 0.01);
  EXPECT_EQ(s.sky->direct_normal_lx, 80000);
  EXPECT_EQ(load_scene(scene(R"({"type": "moon-spencer"})")).sky->model, Sky::Model::MoonSpencer);
  EXPECT_EQ(load_scene(scene(R"({"type": "cie-3"})")).sky->cie_type, 3);

  auto expect_error = [&](const std::string &sky, const std::string &where, const std::string &what) {
    const auto p = scene(sky);
    try {
      load_scene(p);
      ADD_FAILURE() << "no error for " << sky;
    } catch (const InputError &e) {
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_NE(e.reason().find(what), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"type": 16})", "/sky/type", "CIE S 011 defines types 1 to 15");
  expect_error(R"({"type": "cie-16"})", "/sky/type", "cie-1 to cie-15");
  expect_error(R"({"type": "sunny"})", "/sky/type", "unknown sky");
  expect_error(R"({"type": 12})", "/sky", "give \"sun\"");
  expect_error(R"({"sun": {"latitude_deg": 95, "longitude_deg": 0, "utc_offset_h": 0, "date": "2026-01-01", "time": "12:00"}})",
               "/sky/sun/latitude_deg", "[-90, 90]");
  expect_error(R"({"sun": {"latitude_deg": 45, "longitude_deg": 0, "utc_offset_h": 0, "date": "2026-02-30", "time": "12:00"}})",
               "/sky/sun/date", "not in month 2");
  expect_error(R"({"sun": {"latitude_deg": 45, "longitude_deg": 0, "utc_offset_h": 0, "date": "2026-02-03", "time": "25:00"}})",
               "/sky/sun/time", "not a time of day");
  expect_error(R"({"direct_normal_lx": 5000})", "/sky/direct_normal_lx", "needs \"sun\"");
  expect_error(R"({"ground_reflectance": 1.5})", "/sky/ground_reflectance", "[0, 1]");
}

using lwtest::black_room;
using lwtest::through_opening;
using Room = lwtest::DaylightRoom;

// The sky component at points under a roof opening and beside a façade opening, for the
// uniform and the CIE overcast skies, unglazed and glazed (τ_n 0.88), within 1 % of the
// integral over the opening (TC 5.9–5.12 allow 1 %; here it holds to about 0.1 %).
TEST(SkyComponent, ThroughRoofAndFacadeOpenings) {
  double worst = 0;
  std::uint64_t rays_max = 0;
  for (bool roof : {true, false})
    for (double tau : {0.0, 0.88})
      for (int type : {5, 1}) {
        const Room r = black_room(roof, tau);
        const PatchMesh mesh = PatchMesh::from_triangles(r.scene.triangles);
        const RayEngine rays(mesh, r.scene.materials);
        Sky s;
        s.cie_type = type;
        s.diffuse_horizontal_lx = 10000;
        const SkyDistribution sky(s, Vec3::UnitZ());
        for (const lwtest::DaylightPoint &pt : lwtest::sky_component_points(roof)) {
          std::uint64_t cast = 0;
          const double e = sky_illuminance_lx(sky, rays, pt.p, pt.n, {}, &cast);
          const double want = through_opening(r, sky, pt.p, pt.n, tau);
          ASSERT_GT(want, 1.0);
          EXPECT_NEAR(e, want, 0.01 * want) << (roof ? "roof" : "facade") << " τ " << tau << " type " << type
                                            << " at " << pt.p.transpose() << " (" << cast << " rays)";
          worst = std::max(worst, std::abs(e / want - 1));
          rays_max = std::max(rays_max, cast);
        }
      }
  std::printf("sky component: worst relative error %.2e, at most %llu rays a point\n", worst,
              (unsigned long long)rays_max);
  EXPECT_LT(worst, 3e-3);  // the 1 % holds by a margin
}

}  // namespace

namespace {

// Daylight in the solve: a 4 × 4 × 3 m room, walls and floor of reflectance 0.5, with a
// 1 × 1 m opening in its roof under the CIE overcast sky (10,000 lx). The
// direct daylight that lands inside is all that passes the opening, E_h × 1 m² = 10,000 lm
// (a horizontal opening sees only sky); the books balance; the work plane gets the sky
// component directly and more by interreflection; dense and hierarchical agree.
TEST(DaylightSolve, RoofOpeningLetsInItsHorizontalFlux) {
  for (int type : {1}) {
    std::map<SolveMethod, double> grid_mean;
    for (SolveMethod method : {SolveMethod::GaussSeidel, SolveMethod::Hierarchical}) {
      Room r = black_room(true, 0.0);
      r.scene.materials[std::size_t(r.scene.find_material("black"))].diffuse = Rgb::Constant(0.5);
      Sky s;
      s.cie_type = type;
      s.diffuse_horizontal_lx = 10000;
      r.scene.sky = s;
      r.scene.meshing.max_edge_m = 0.75;
      Grid g;
      g.name = "work plane";
      for (double x : {0.5, 1.5, 2.5, 3.5})
        for (double y : {0.5, 1.5, 2.5, 3.5}) g.points.push_back({{x, y, 0.85}, Vec3::UnitZ()});
      r.scene.grids.push_back(g);
      const test::Solved solved = test::solve(r.scene, test::settings(method, 1e-6));
      const PatchMesh &P = solved.sol.patches(solved.mesh);
      ASSERT_EQ(solved.sol.direct_daylight_lx.size(), P.size());
      double landed = 0;
      for (std::size_t i = 0; i < P.size(); ++i) landed += luminance_y(solved.sol.direct_daylight_lx[i]) * P[i].area_m2;
      EXPECT_NEAR(landed, 10000, 60) << method_name(method) << " type " << type;
      EXPECT_LT(solved.sol.energy.relative_error(), 0.01) << method_name(method);
      const FormFactors ff(solved.mesh, *solved.rays);
      const GridResult res = grid_illuminance(solved.scene, solved.scene.grids[0], solved.mesh, *solved.rays, ff, solved.sol);
      const SkyDistribution sky(s, Vec3::UnitZ());
      for (const PointIlluminance &p : res.points) {
        const double sc = through_opening(r, sky, p.position_m, p.normal, 0);
        EXPECT_NEAR(p.direct_lx, sc, 0.01 * sc) << "the sky component at " << p.position_m.transpose();
        EXPECT_GT(p.indirect_lx, 0.05 * p.direct_lx);
      }
      grid_mean[method] = res.e_avg_lx;
      std::printf("%s, CIE type %d: %.1f lm landed, energy error %.2e, work plane %.2f lx (DF %.3f %%)\n",
                  method_name(method), type, landed, solved.sol.energy.relative_error(), res.e_avg_lx,
                  100 * res.e_avg_lx / 10000);
    }
    EXPECT_NEAR(grid_mean[SolveMethod::Hierarchical], grid_mean[SolveMethod::GaussSeidel],
                0.02 * grid_mean[SolveMethod::GaussSeidel]);
  }
}

}  // namespace

namespace {

TEST(DaylightFactors, MeanMedianAndShareAboveTwoPercent) {
  GridResult g;
  for (double e : {100.0, 150.0, 200.0, 450.0, 1000.0}) {
    PointIlluminance p;
    p.direct_lx = 0.25 * e;
    p.indirect_lx = 0.75 * e;
    g.points.push_back(p);
  }
  DaylightFactorSummary d = daylight_factors(g, 10000);
  ASSERT_EQ(d.df_percent.size(), 5u);
  EXPECT_DOUBLE_EQ(d.df_percent[3], 4.5);
  EXPECT_DOUBLE_EQ(d.mean_percent, 3.8);
  EXPECT_DOUBLE_EQ(d.median_percent, 2.0);
  EXPECT_DOUBLE_EQ(d.min_percent, 1.0);
  EXPECT_DOUBLE_EQ(d.max_percent, 10.0);
  EXPECT_DOUBLE_EQ(d.fraction_above, 0.6);  // 2 % counts as at or above
  EXPECT_EQ(d.area_m2, 0.0);                // a list of points has no area
  g.cell_area_m2 = 0.5;
  g.points.pop_back();  // an even count: the median is the mean of the middle two
  d = daylight_factors(g, 10000);
  EXPECT_DOUBLE_EQ(d.median_percent, 1.75);
  EXPECT_DOUBLE_EQ(d.area_m2, 2.0);
  EXPECT_DOUBLE_EQ(d.area_above_m2, 1.0);
  EXPECT_THROW(daylight_factors(g, 0), std::invalid_argument);
}

}  // namespace
