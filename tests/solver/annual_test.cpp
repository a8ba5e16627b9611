// Annual daylight: the daylight coefficients against direct solves with each hour's own Perez
// sky and sun (the office, a clear, an overcast and an intermediate day of the bundled PVGIS
// year, 5 points, 2 hours each), and the LM-83 metrics' definitions on the hourly values.
#include "lightwell/annual.h"
#include "lightwell/daylight.h"
#include "lightwell/meshing.h"

#include "scene_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <functional>
#include <cmath>
#include <cstdio>

namespace {

using namespace lw;

const std::string kEpw = std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw";

std::size_t hour_index(const Weather &w, int month, int day, int hour) {
  for (std::size_t i = 0; i < w.hours.size(); ++i)
    if (w.hours[i].month == month && w.hours[i].day == day && w.hours[i].hour == hour) return i;
  throw std::runtime_error("no such hour");
}

struct Office {
  Scene scene;
  PatchMesh mesh;
  std::unique_ptr<RayEngine> rays;
};

Office office(double max_edge_m) {
  Office o;
  o.scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/office/scene.json");
  o.scene.meshing.max_edge_m = max_edge_m;
  switch_off_electric_light(o.scene);
  o.mesh = mesh_scene(o.scene);
  o.rays = std::make_unique<RayEngine>(o.mesh, o.scene.materials);
  return o;
}

// The weather's hours of some days only (a short "year": the same coefficients, fewer suns).
Weather days_of(const Weather &w, const std::vector<std::array<int, 2>> &days) {
  Weather out = w;
  out.hours.clear();
  for (const WeatherHour &h : w.hours)
    for (const auto &d : days)
      if (h.month == d[0] && h.day == d[1]) out.hours.push_back(h);
  return out;
}

// Each day's given hours at the given points of every grid: the coefficients' hourly
// illuminance against a direct solve with that hour's own Perez sky and sun, within 1 %.
void compare_with_direct_solves(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                const std::vector<std::array<int, 2>> &days, const std::vector<int> &hours,
                                const std::function<std::vector<std::size_t>(std::size_t)> &points_of) {
  const Weather w = days_of(read_epw(kEpw), days);
  const SolveSettings st = test::settings(SolveMethod::Hierarchical, 1e-5);
  AnnualSettings an;
  const AnnualResult a = annual_daylight(scene, mesh, rays, w, st, an);
  EXPECT_EQ(a.grids.size(), scene.grids.size());
  std::printf("annual: %zu patches, %zu sky, %zu sun right-hand sides; %zu direct patches\n", mesh.size(),
              a.stats.sky_patches, a.stats.sun_patches, a.stats.direct_patches);
  for (const auto &s : a.stats.stages) std::printf("  %-28s %.2f s\n", s.stage.c_str(), s.seconds);
  double worst = 0;
  for (const auto &d : days)
    for (int hour : hours) {
      const std::size_t i = hour_index(w, d[0], d[1], hour);
      Scene s = scene;
      s.sky = weather_sky(w, w.hours[i], an.ground_reflectance, an.north_deg);
      const RadiositySolution sol = solve_radiosity(s, mesh, rays, st);
      const FormFactors ff(mesh, rays);
      for (std::size_t gi = 0; gi < a.grids.size(); ++gi) {
        const AnnualGrid &g = a.grids[gi];
        const GridResult direct = grid_illuminance(s, s.grids[gi], mesh, rays, ff, sol);
        for (std::size_t k : points_of(g.positions_m.size())) {
          const double want = direct.points[k].total_lx(), got = g.hourly_lx[k * g.hours + i];
          const double rel = got / want - 1;
          worst = std::max(worst, std::abs(rel));
          std::printf("%s %02d-%02d h%02d point %3zu: coefficients %9.1f lx, direct solve %9.1f lx (%+.2f %%)\n",
                      g.name.c_str(), d[0], d[1], hour, k, got, want, 100 * rel);
          EXPECT_LT(std::abs(rel), 0.01) << g.name << " " << d[0] << "-" << d[1] << " hour " << hour << " point " << k;
        }
      }
    }
  std::printf("worst %.2f %%\n", 100 * worst);
}

// A clear, an overcast and an in-between day of the bundled year.
const std::vector<std::array<int, 2>> kDays = {{5, 28}, {4, 23}, {3, 20}};

// The full year's version, with every daylit hour of the three days, and real models (the
// single-family home, the tiny house of model_radiance_grid_views.hbjson), is
// tests/bench/bench_annual.cpp.
TEST(Annual, CoefficientsMatchDirectSolvesOfTheOffice) {
  Office o = office(1.0);
  // Five points across the work plane: by the window, the middle, the back, the corners.
  compare_with_direct_solves(o.scene, o.mesh, *o.rays, kDays, {9, 15}, [](std::size_t n) {
    return std::vector<std::size_t>{n - 1, n - 5, n / 2, 0, 4};
  });
}

// Points that see the whole sky (above a ground plane, facing up): each hour's illuminance is
// the weather's global horizontal illuminance E_dh + E_n sin(altitude), its direct sunlight
// E_n sin(altitude), and DA, cDA, sun hours, sDA and ASE follow from those, over the whole
// bundled year, computed here on their own.
TEST(Annual, MetricsUnderAnOpenSky) {
  const Weather w = read_epw(kEpw);
  Scene s;
  s.up = Vec3(0, 0, 1);
  const int ground = test::material(s, "ground", Rgb::Constant(0.2));
  test::quad(s, {-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}, Vec3(0, 0, 1), test::surface(s, "ground"),
             ground);
  s.meshing.max_edge_m = 10;
  Grid g;
  g.name = "open";
  for (double x : {-1.0, 1.0}) g.points.push_back({Vec3(x, 0, 0.8), Vec3(0, 0, 1)});
  s.grids.push_back(g);
  const PatchMesh mesh = mesh_scene(s);
  const RayEngine rays(mesh, s.materials);
  AnnualSettings an;
  const AnnualResult a = annual_daylight(s, mesh, rays, w, test::settings(SolveMethod::Hierarchical, 1e-5), an);
  ASSERT_EQ(a.grids.size(), 1u);
  const AnnualGrid &r = a.grids[0];
  ASSERT_EQ(r.hours, 8760u);
  std::size_t occupied = 0;
  std::vector<double> da(2, 0), cda(2, 0);
  std::vector<int> sun_hours(2, 0);
  double worst = 0, worst_low = 0;
  std::size_t worst_hour = 0, worst_low_hour = 0;
  for (std::size_t i = 0; i < w.hours.size(); ++i) {
    const Sky sky = weather_sky(w, w.hours[i], an.ground_reflectance, an.north_deg);
    const double sun = sky.direct_normal_lx * std::max(0.0, std::sin(sky.sun->altitude_deg * M_PI / 180));
    const double global = sky.diffuse_horizontal_lx + sun;
    const bool occ = w.hours[i].hour >= 9 && w.hours[i].hour <= 18;
    occupied += occ;
    for (std::size_t k = 0; k < 2; ++k) {
      const double e = r.hourly_lx[k * r.hours + i], es = r.hourly_sun_lx[k * r.hours + i];
      if (global > 100) {
        // A sun within 5° of the horizon puts its circumsolar peak (the cusp of exp(d γ)) inside
        // the lowest patches, where a patch's mean and slope do not hold it: up to 2 % there.
        const bool low = sky.sun->altitude_deg < 5;
        double &worst_of = low ? worst_low : worst;
        if (std::abs(e / global - 1) > worst_of) worst_of = std::abs(e / global - 1), (low ? worst_low_hour : worst_hour) = i;
      } else {
        EXPECT_NEAR(e, global, 1.0) << "hour " << i;
      }
      EXPECT_NEAR(es, sun, 1e-3 * sun + 1e-3);
      if (occ) {
        da[k] += global >= 300;
        cda[k] += std::min(1.0, global / 300);
        sun_hours[k] += sun > 1000;
      }
    }
  }
  std::printf("open sky: worst hour %.3f %% (hour %zu), with the sun below 5° %.3f %% (hour %zu), from E_dh + E_n sin(altitude)\n",
              100 * worst, worst_hour, 100 * worst_low, worst_low_hour);
  EXPECT_LT(worst, 0.003);
  EXPECT_LT(worst_low, 0.02);
  ASSERT_EQ(a.stats.occupied_hours, occupied);
  EXPECT_EQ(occupied, 3650u);
  for (std::size_t k = 0; k < 2; ++k) {
    // An hour at 300 lx ± 0.3 % may fall either side of the threshold.
    EXPECT_NEAR(r.da[k], da[k] / double(occupied), 3.0 / double(occupied));
    EXPECT_NEAR(r.cda[k], cda[k] / double(occupied), 1e-3);
    EXPECT_NEAR(r.sun_hours[k], sun_hours[k], 1);
    EXPECT_GT(r.sun_hours[k], 250);  // Piedmont's sun, unobstructed
  }
  EXPECT_DOUBLE_EQ(r.sda, r.da[0] >= 0.5 && r.da[1] >= 0.5 ? 1.0 : r.da[0] >= 0.5 || r.da[1] >= 0.5 ? 0.5 : 0.0);
  EXPECT_DOUBLE_EQ(r.ase, 1.0);
}

}  // namespace

namespace {

// LM-83's metrics on hours made up to know the answer: 100 points, 10 hours, all occupied
// but the last. Every point has 400 lx each hour; in hours 0–2, k points get 1500 lx of
// direct sun (k = 1, 2, 3), so only hour 2 passes the 2 % trigger and closes the blinds.
TEST(Annual, MetricsAndTheBlindsOnHoursMadeUp) {
  AnnualGrid g;
  g.name = "made up";
  g.positions_m.assign(100, Vec3::Zero());
  g.normals.assign(100, Vec3::UnitZ());
  g.hours = 10;
  g.hourly_lx.assign(100 * 10, 400.0f);
  g.hourly_sun_lx.assign(100 * 10, 0.0f);
  for (int h = 0; h < 3; ++h)
    for (int k = 0; k <= h; ++k) g.hourly_sun_lx[std::size_t(k) * 10 + std::size_t(h)] = 1500.0f;
  std::vector<std::uint8_t> occupied(10, 1);
  occupied[9] = 0;
  AnnualSettings an;
  an.ase_hours = 1;  // a point with more than one sunny hour counts for ASE

  annual_metrics(g, occupied, an);  // no blinds
  EXPECT_EQ(g.blinds_closed_hours, 0u);
  for (std::size_t k = 0; k < 100; ++k) EXPECT_DOUBLE_EQ(g.da[k], 1.0) << k;
  EXPECT_DOUBLE_EQ(g.sda, 1.0);
  EXPECT_EQ(g.sun_hours[0], 3);
  EXPECT_EQ(g.sun_hours[1], 2);
  EXPECT_EQ(g.sun_hours[2], 1);
  EXPECT_DOUBLE_EQ(g.ase, 0.02);  // points 0 and 1

  an.blind_transmittance = 0.5;  // closed, 200 lx: below 300 lx at every point
  annual_metrics(g, occupied, an);
  EXPECT_EQ(g.blinds_closed_hours, 1u);
  EXPECT_EQ(std::count(g.blinds_closed.begin(), g.blinds_closed.end(), 1), 1);
  EXPECT_EQ(g.blinds_closed[2], 1);
  for (std::size_t k = 0; k < 100; ++k) {
    EXPECT_DOUBLE_EQ(g.da[k], 8.0 / 9.0) << k;
    EXPECT_DOUBLE_EQ(g.cda[k], (8 + 200.0 / 300.0) / 9.0) << k;
  }
  EXPECT_DOUBLE_EQ(g.ase, 0.02);  // ASE counts the sun with the blinds open
  // An unoccupied hour closes nothing that counts.
  g.hourly_sun_lx.assign(100 * 10, 0.0f);
  for (int k = 0; k < 10; ++k) g.hourly_sun_lx[std::size_t(k) * 10 + 9] = 1500.0f;
  annual_metrics(g, occupied, an);
  EXPECT_EQ(g.blinds_closed[9], 1);
  EXPECT_EQ(g.blinds_closed_hours, 0u);
  EXPECT_DOUBLE_EQ(g.mean_da, 1.0);
  // sDA: half the points below 300 lx in 5 of the 9 hours.
  an.blind_transmittance = 1;
  for (std::size_t k = 0; k < 50; ++k)
    for (std::size_t h = 0; h < 5; ++h) g.hourly_lx[k * 10 + h] = 100.0f;
  annual_metrics(g, occupied, an);
  EXPECT_DOUBLE_EQ(g.sda, 0.5);
  EXPECT_DOUBLE_EQ(g.mean_da, 0.5 * (4.0 / 9.0) + 0.5);
}

}  // namespace
