// The daylight rows of the validation report: the sky component through roof and façade
// openings, unglazed and glazed (CIE 171:2006 TC 5.9–5.12 as we model them), an external
// obstruction's reflected component (TC 5.13), against numerical integrals that
// tests/support/daylight_cases.h computes from the geometry; the Perez sky against Radiance's
// gendaylit and gendaymtx; the side-lit office's daylight factors against Radiance; and a year
// of the bundled weather under an open sky.
#include "validation.h"

#include "daylight_cases.h"
#include "scene_builder.h"

#include "lightwell/annual.h"
#include "lightwell/daylight.h"
#include "lightwell/form_factors.h"
#include "lightwell/radiosity.h"
#include "lightwell/weather.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lwvalidate {
namespace {

using namespace lw;

// The worst of a set of values against their references, by relative error.
struct Worst {
  double ref = 1, val = 1;
  void see(double r, double v) {
    if (std::abs(v / r - 1) > std::abs(val / ref - 1)) ref = r, val = v;
  }
};

Sky cie_sky(int type, double ground_reflectance) {
  Sky s;
  s.cie_type = type;
  s.diffuse_horizontal_lx = 10000;
  s.ground_reflectance = ground_reflectance;
  return s;
}

// TC 5.9–5.12: the sky component at five points of each room (sky_component_points), from
// the rays of the direct daylight pass, under the uniform sky and the CIE overcast sky.
void sky_components(const std::string &g) {
  struct Case {
    const char *tc;
    bool roof;
    double tau;
  };
  for (const Case &c : {Case{"TC 5.9 roof opening", true, 0.0}, Case{"TC 5.10 facade opening", false, 0.0},
                        Case{"TC 5.11 glazed roof opening", true, 0.88}, Case{"TC 5.12 glazed facade opening", false, 0.88}})
    for (int type : {5, 1}) {
      const lwtest::DaylightRoom r = lwtest::black_room(c.roof, c.tau);
      const PatchMesh mesh = PatchMesh::from_triangles(r.scene.triangles);
      const RayEngine rays(mesh, r.scene.materials);
      const SkyDistribution sky(cie_sky(type, 0.2), Vec3::UnitZ());
      Worst w;
      for (const lwtest::DaylightPoint &pt : lwtest::sky_component_points(c.roof))
        w.see(lwtest::through_opening(r, sky, pt.p, pt.n, c.tau), sky_illuminance_lx(sky, rays, pt.p, pt.n));
      add(g, std::string(c.tc) + (type == 5 ? ", uniform sky" : ", CIE overcast sky") + ", worst of 5 points",
          "sky component", "lx", w.ref, w.val, 0.01);
    }
}

// TC 5.13: the façade room facing a lit wall across the street (obstructed_room), solved by
// Gauss-Seidel at 0.5 m patches under the CIE overcast sky on a black ground: at five points
// inside, the light that the wall reflects through the opening, and the sky component above
// the wall's top edge where a point sees it.
void external_obstruction(const std::string &g) {
  lwtest::ObstructedRoom o = lwtest::obstructed_room();
  const Sky sky = cie_sky(1, 0);
  Scene &s = o.room.scene;
  s.sky = sky;
  s.meshing.max_edge_m = 0.5;
  Grid grid;
  grid.name = "inside";
  for (const lwtest::DaylightPoint &p : lwtest::obstruction_points()) grid.points.push_back({p.p, p.n});
  s.grids.push_back(grid);
  const test::Solved solved = test::solve(s, test::settings(SolveMethod::GaussSeidel, 1e-6));
  const FormFactors ff(solved.mesh, *solved.rays);
  const GridResult res = grid_illuminance(solved.scene, solved.scene.grids[0], solved.mesh, *solved.rays, ff, solved.sol);
  const SkyDistribution d(sky, Vec3::UnitZ());
  Worst reflected, direct;
  int seen = 0;
  for (const PointIlluminance &p : res.points) {
    const lwtest::SkyAndReflected want = lwtest::obstructed_components(o, d, p.position_m, p.normal);
    reflected.see(want.reflected_lx, p.indirect_lx);
    if (want.sky_lx > 1) direct.see(want.sky_lx, p.direct_lx), ++seen;
  }
  add(g, "TC 5.13 external obstruction, reflected component, worst of 5 points", "E", "lx", reflected.ref,
      reflected.val, 0.02);
  add(g, "TC 5.13 external obstruction, sky component, worst of " + std::to_string(seen) + " points", "E", "lx",
      direct.ref, direct.val, 0.01);
}

// The side-lit office (data/office, its window an opening) under the Moon–Spencer overcast
// sky of 10,000 lx on a ground of 0.2: its work plane's daylight factors against Radiance's
// (tests/reference/daylight/office_radiance.py: gensky -c, rtrace -I -ab 12).
void office_against_radiance(const std::string &g) {
  std::ifstream in(std::string(LIGHTWELL_REFERENCE_DIR) + "/daylight/office_radiance_df.csv");
  std::vector<std::pair<Vec3, double>> ref;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    std::stringstream ss(line);
    Vec3 p;
    double df;
    char c;
    ss >> p.x() >> c >> p.y() >> c >> p.z() >> c >> df;
    ref.emplace_back(p, df);
  }
  Scene scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/office/scene.json");
  scene.lights.clear();
  Sky sky;
  sky.model = Sky::Model::MoonSpencer;
  sky.diffuse_horizontal_lx = 10000;
  sky.ground_reflectance = 0.2;
  scene.sky = sky;
  const test::Solved solved = test::solve(scene, test::settings(SolveMethod::Auto, 1e-5));
  const FormFactors ff(solved.mesh, *solved.rays);
  const GridResult grid = grid_illuminance(solved.scene, solved.scene.grids[0], solved.mesh, *solved.rays, ff, solved.sol);
  const DaylightFactorSummary df = daylight_factors(grid, 10000);
  if (ref.size() != 45 || grid.points.size() != ref.size())
    throw std::runtime_error("office_radiance_df.csv does not hold the office's 45 grid points");
  Worst point;
  double mean_ref = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    if ((grid.points[k].position_m - ref[k].first).norm() > 1e-3)
      throw std::runtime_error("office_radiance_df.csv: point " + std::to_string(k) + " is not the grid's");
    point.see(ref[k].second, df.df_percent[k]);
    mean_ref += ref[k].second / double(ref.size());
  }
  add(g, "office, DF against Radiance -ab 12, worst of 45 points", "DF", "%", point.ref, point.val, 0.05);
  add(g, "office, DF against Radiance -ab 12, mean", "DF", "%", mean_ref, df.mean_percent, 0.02);
}

}  // namespace

void daylight_cases() {
  const std::string g = "daylight";
  sky_components(g);
  external_obstruction(g);
  office_against_radiance(g);
  // gendaylit 2.5 / gendaymtx for twelve hours in all eight ε bins (perez_gendaylit.py):
  // the worst of each quantity, our value against theirs.
  std::ifstream in(std::string(LIGHTWELL_REFERENCE_DIR) + "/daylight/perez_gendaylit.txt");
  Worst eps, delta, dn, dh;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double m, d, h, wdn, wdh, alt, e, dl, p[5], edn, edh_gendaylit, edh;
    ss >> m >> d >> h >> wdn >> wdh >> alt >> e >> dl >> p[0] >> p[1] >> p[2] >> p[3] >> p[4] >> edn >> edh_gendaylit >> edh;
    const PerezSkyConditions c = perez_conditions(wdh, wdn, 90 - alt, day_of_year(2019, int(m), int(d)), 10.974);
    eps.see(e, c.epsilon);
    delta.see(dl, c.delta);
    if (edn > 0) dn.see(edn, c.direct_normal_lx);
    dh.see(edh, c.diffuse_horizontal_lx);
  }
  add(g, "Perez clearness, gendaylit, worst of 12 h", "epsilon", "", eps.ref, eps.val, 0.001);
  add(g, "Perez brightness, gendaylit, worst of 12 h", "Delta", "", delta.ref, delta.val, 0.005);
  add(g, "Perez direct normal, gendaylit, worst of 12 h", "E_n", "lx", dn.ref, dn.val, 0.005);
  add(g, "Perez diffuse horizontal, gendaymtx, worst of 12 h", "E_dh", "lx", dh.ref, dh.val, 0.002);
  // A year of the bundled weather at a point that sees the whole sky: E_dh + E_n sin(altitude)
  // every hour (the sun 5° or more up), and its daylight autonomy from the weather alone.
  const Weather w = read_epw(std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw");
  Scene s;
  s.up = Vec3(0, 0, 1);
  const int ground = test::material(s, "ground", Rgb::Constant(0.2));
  test::quad(s, {-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}, Vec3(0, 0, 1), test::surface(s, "ground"), ground);
  s.meshing.max_edge_m = 10;
  Grid grid;
  grid.name = "open";
  grid.points.push_back({Vec3(0, 0, 0.8), Vec3(0, 0, 1)});
  s.grids.push_back(grid);
  const PatchMesh mesh = mesh_scene(s);
  const RayEngine rays(mesh, s.materials);
  SolveSettings st;
  st.method = SolveMethod::Hierarchical;
  const AnnualResult a = annual_daylight(s, mesh, rays, w, st);
  const AnnualGrid &r = a.grids.at(0);
  Worst hour;
  double da = 0;
  for (std::size_t i = 0; i < w.hours.size(); ++i) {
    const Sky sky = weather_sky(w, w.hours[i]);
    const double global = sky.diffuse_horizontal_lx + sky.direct_normal_lx * std::max(0.0, std::sin(sky.sun->altitude_deg * M_PI / 180));
    if (sky.sun->altitude_deg >= 5 && global > 100) hour.see(global, r.hourly_lx[i]);
    da += w.hours[i].hour >= 9 && w.hours[i].hour <= 18 && global >= 300;
  }
  add(g, "annual, open sky, worst hour (sun 5° up or more)", "E", "lx", hour.ref, hour.val, 0.003);
  add(g, "annual, open sky, daylight autonomy (300 lx)", "DA", "", da / 3650, r.da[0], 0.002);
}

}  // namespace lwvalidate
