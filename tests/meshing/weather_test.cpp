// Climate data: the EPW reader on the bundled PVGIS year and on malformed copies of it; the
// Perez all-weather sky against Radiance's gendaylit (tests/reference/daylight/
// perez_gendaylit.py); the Tregenza and Reinhart subdivisions.
#include "lightwell/scene.h"
#include "lightwell/weather.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace lw;

constexpr double kPi = 3.14159265358979323846;
const std::string kEpw = std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw";

std::vector<std::string> lines_of(const std::string &path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The bundled file with `edit` applied to its lines, written to a temporary file.
std::string edited(const std::string &name, const std::function<void(std::vector<std::string> &)> &edit) {
  std::vector<std::string> l = lines_of(kEpw);
  edit(l);
  const std::string path = (std::filesystem::temp_directory_path() / ("lw_epw_" + name + ".epw")).string();
  std::ofstream out(path);
  for (const std::string &s : l) out << s << '\n';
  return path;
}

std::string error_of(const std::string &path) {
  try {
    read_epw(path);
  } catch (const InputError &e) {
    return e.what();
  }
  return "";
}

// Replaces field k (0-based) of a CSV line.
std::string with_field(const std::string &line, int k, const std::string &value) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  f[std::size_t(k)] = value;
  std::string out;
  for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
  return out;
}

TEST(Epw, ReadsTheBundledYear) {
  const Weather w = read_epw(kEpw);
  EXPECT_EQ(w.hours.size(), 8760u);
  EXPECT_DOUBLE_EQ(w.latitude_deg, 45.0);
  EXPECT_DOUBLE_EQ(w.longitude_deg, 8.0);
  EXPECT_DOUBLE_EQ(w.utc_offset_h, 1.0);
  EXPECT_DOUBLE_EQ(w.elevation_m, 250.0);
  EXPECT_EQ(w.year, 2019);  // a typical year mixes years: a common year's calendar
  // Line 4000 of the file: 2013,6,16,8 with GHI 510, DNI 625.36, DHI 160 W/m², dew point 18.79 °C.
  const WeatherHour &h = w.hours[4000 - 9];
  EXPECT_EQ(h.month, 6);
  EXPECT_EQ(h.day, 16);
  EXPECT_EQ(h.hour, 8);
  EXPECT_DOUBLE_EQ(h.global_horizontal_w_m2, 510.0);
  EXPECT_DOUBLE_EQ(h.direct_normal_w_m2, 625.36);
  EXPECT_DOUBLE_EQ(h.diffuse_horizontal_w_m2, 160.0);
  EXPECT_DOUBLE_EQ(h.dew_point_c, 18.79);
  // The year's global horizontal irradiation: Piedmont's is some 1.4–1.6 MWh/m².
  double kwh = 0;
  for (const WeatherHour &x : w.hours) kwh += x.global_horizontal_w_m2 / 1000;
  EXPECT_GT(kwh, 1300);
  EXPECT_LT(kwh, 1700);
  // Closure: GHI = DHI + DNI sin(altitude) at the hour's middle, within a few % over the year
  // (the file's own sun and ours agree).
  double ghi = 0, sum = 0;
  for (const WeatherHour &x : w.hours) {
    const SunPosition s = sun_position(w.latitude_deg, w.longitude_deg, w.utc_offset_h, w.year, x.month, x.day,
                                       x.hour - 0.5);
    if (s.altitude_deg <= 0) continue;
    ghi += x.global_horizontal_w_m2;
    sum += x.diffuse_horizontal_w_m2 + x.direct_normal_w_m2 * std::sin(s.altitude_deg * kPi / 180);
  }
  EXPECT_NEAR(sum / ghi, 1.0, 0.03);
}

TEST(Epw, MalformedFilesGetClearErrors) {
  struct Case {
    std::string name, expect;
    std::function<void(std::vector<std::string> &)> edit;
  };
  const std::vector<Case> cases = {
      {"latitude", "line 1: latitude 95° is outside", [](auto &l) { l[0] = with_field(l[0], 6, "95"); }},
      {"notepw", "line 1: expected the LOCATION line", [](auto &l) { l[0] = "hello,world"; }},
      {"nolat", "line 1: field 7 (latitude): \"north\" is not a number",
       [](auto &l) { l[0] = with_field(l[0], 6, "north"); }},
      {"short", "hourly records, not a year's 8760", [](auto &l) { l.resize(5000); }},
      {"header", "line 6: the file ends in its header", [](auto &l) { l.resize(5); }},
      {"month", "line 20: field 2 (month): 13 is not an integer in 1…12",
       [](auto &l) { l[19] = with_field(l[19], 1, "13"); }},
      {"fields", "line 30: a record has 35 fields, this one 18",
       [](auto &l) { l[29] = l[29].substr(0, l[29].find(",0.00,")) + ",1,2,3,4,5"; }},
      {"negative", "line 40: direct normal radiation -5 W/m² is outside",
       [](auto &l) { l[39] = with_field(l[39], 14, "-5"); }},
      {"nan", "line 41: field 16 (diffuse horizontal radiation): \"nan\" is not a number",
       [](auto &l) { l[40] = with_field(l[40], 15, "nan"); }},
      {"twice", "line 12: a second record for month 1, day 1, hour 3", [](auto &l) { l[11] = l[10]; }},
      {"feb30", "line 50: day 30 is not in month 2", [](auto &l) { l[49] = with_field(with_field(l[49], 1, "2"), 2, "30"); }},
  };
  for (const Case &c : cases) {
    const std::string path = edited(c.name, c.edit);
    const std::string e = error_of(path);
    EXPECT_NE(e.find(path), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
    std::filesystem::remove(path);
  }
  EXPECT_NE(error_of("/nonexistent/x.epw").find("cannot open"), std::string::npos);
}

// gendaylit's ε, Δ, Perez parameters and illuminances for twelve hours (one in each ε bin at
// least), given its own sun altitude: the sun's position is not what is compared here.
TEST(Perez, MatchesRadianceGendaylit) {
  std::ifstream in(std::string(LIGHTWELL_REFERENCE_DIR) + "/daylight/perez_gendaylit.txt");
  ASSERT_TRUE(in.good());
  int rows = 0;
  std::vector<int> bins(8, 0);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double month, day, hour, dn, dh, alt, eps, delta, edn, edh_gendaylit, edh;
    double p[5];
    ss >> month >> day >> hour >> dn >> dh >> alt >> eps >> delta >> p[0] >> p[1] >> p[2] >> p[3] >> p[4] >> edn >>
        edh_gendaylit >> edh;
    ASSERT_FALSE(ss.fail()) << line;
    ++rows;
    const int doy = day_of_year(2019, int(month), int(day));
    const PerezSkyConditions c = perez_conditions(dh, dn, 90 - alt, doy, 10.974);  // gendaylit's 2 cm of water
    EXPECT_NEAR(c.epsilon, eps, 2e-4 * eps + 6e-5) << line;
    EXPECT_NEAR(c.delta, delta, 3e-3 * delta) << line;
    ++bins[std::size_t(c.category)];
    const PerezParameters q = perez_parameters(eps, delta, (90 - alt) * kPi / 180);
    const double got[5] = {q.a, q.b, q.c, q.d, q.e};
    // gendaylit prints ε and Δ to 4 places: the parameters follow them to about 10⁻³.
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(got[k], p[k], 2e-3 * std::max(1.0, std::abs(p[k]))) << line << " #" << k;
    EXPECT_NEAR(c.direct_normal_lx, edn, 5e-3 * edn + 1) << line;
    // gendaymtx's diffuse illuminance (its patches normalised exactly), to its 2 cm vs our
    // 2.0037 cm of water and its 5 printed digits; gendaylit's own sky integrates 0.2–2 % low.
    EXPECT_NEAR(c.diffuse_horizontal_lx, edh, 1e-3 * edh) << line;
    EXPECT_NEAR(c.diffuse_horizontal_lx, edh_gendaylit, 0.025 * edh_gendaylit) << line;
  }
  EXPECT_EQ(rows, 12);
  for (int k = 0; k < 8; ++k) EXPECT_GT(bins[std::size_t(k)], 0) << "no hour in ε bin " << k;
}

// A z-up sky's unobstructed horizontal illuminance by the midpoint rule on nz × na cells in
// zenith angle and azimuth.
double horizontal_illuminance_lx(const SkyDistribution &d, int nz, int na) {
  double e = 0;
  for (int i = 0; i < nz; ++i) {
    const double z = (i + 0.5) * (kPi / 2) / nz;
    for (int k = 0; k < na; ++k) {
      const double az = (k + 0.5) * 2 * kPi / na;
      const Vec3 w(std::sin(z) * std::sin(az), std::sin(z) * std::cos(az), std::cos(z));
      e += d.luminance_cd_m2(w) * std::cos(z) * std::sin(z) * (kPi / 2 / nz) * (2 * kPi / na);
    }
  }
  return e;
}

// The Perez sky, normalised on its 90 × 360 grid, against a 4× finer midpoint rule: its
// horizontal illuminance is the diffuse illuminance asked for, within 10⁻⁴, in every ε bin.
TEST(Perez, NormalisedToItsDiffuseIlluminance) {
  for (double eps : {1.02, 1.15, 1.4, 1.7, 2.3, 3.5, 5.0, 9.0}) {
    Sky sky;
    sky.model = Sky::Model::Perez;
    sky.perez_epsilon = eps;
    sky.perez_delta = 0.15;
    sky.sun = SunPosition{35, 160};
    sky.diffuse_horizontal_lx = 20000;
    const SkyDistribution d(sky, Vec3(0, 0, 1));
    const double e = horizontal_illuminance_lx(d, 360, 1440);
    EXPECT_NEAR(e / 20000, 1.0, 1e-4) << "ε " << eps;
    // Brightest near the sun, for the clear skies.
    if (eps > 3) {
      EXPECT_GT(d.luminance_cd_m2(d.direction(36, 160)), 3 * d.luminance_cd_m2(d.direction(36, 340))) << eps;
    }
  }
}

// Twilight hours (the sun just below the horizon, its circumsolar peak on it) too.
TEST(Perez, TwilightNormalisedToItsDiffuseIlluminance) {
  const Weather w = read_epw(kEpw);
  for (std::size_t i : {std::size_t(1087), std::size_t(2741), std::size_t(6774)}) {
    const Sky sky = weather_sky(w, w.hours[i], 0.2, 0);
    ASSERT_GT(sky.diffuse_horizontal_lx, 0) << i;
    const SkyDistribution d(sky, Vec3(0, 0, 1));
    const double e = horizontal_illuminance_lx(d, 1440, 2880);
    EXPECT_NEAR(e / sky.diffuse_horizontal_lx, 1.0, 1e-3) << "hour " << i << ", sun at " << sky.sun->altitude_deg
                                                          << "°, ε " << sky.perez_epsilon << ", Δ " << sky.perez_delta;
  }
}

TEST(Perez, HourOfTheBundledYear) {
  const Weather w = read_epw(kEpw);
  const WeatherHour &h = w.hours[4000 - 9];  // 16 June, 07:00–08:00
  const Sky sky = weather_sky(w, h, 0.2, 0);
  ASSERT_TRUE(sky.sun.has_value());
  // The hour's middle, 07:30 UTC+1 at 45° N 8° E on 16 June 2019: pvlib's NREL SPA gives an
  // apparent altitude of 26.897° and an azimuth of 83.029°.
  EXPECT_NEAR(sky.sun->altitude_deg, 26.897, 0.02);
  EXPECT_NEAR(sky.sun->azimuth_deg, 83.029, 0.02);
  // 625 W/m² of sun and 160 W/m² of sky at Z = 63.1°: ε = (785/160 + 1.041 Z³)/(1 + 1.041 Z³).
  const double z = (90 - sky.sun->altitude_deg) * kPi / 180, k = 1.041 * z * z * z;
  EXPECT_NEAR(sky.perez_epsilon, (785.36 / 160 + k) / (1 + k), 1e-9);
  // Luminous efficacies of 80–160 lm/W.
  EXPECT_GT(sky.diffuse_horizontal_lx / 160, 80);
  EXPECT_LT(sky.diffuse_horizontal_lx / 160, 160);
  EXPECT_GT(sky.direct_normal_lx / 625.36, 80);
  EXPECT_LT(sky.direct_normal_lx / 625.36, 160);
  // Night: no sky.
  const Sky night = weather_sky(w, w.hours[0], 0.2, 0);
  EXPECT_EQ(night.diffuse_horizontal_lx, 0.0);
  EXPECT_EQ(night.direct_normal_lx, 0.0);
}

TEST(SkyPatches, TregenzaAndReinhart) {
  for (int m : {1, 2, 4}) {
    const SkyPatches p(m);
    const int expect = 144 * m * m + 2;  // ground, the rows, the cap
    ASSERT_EQ(p.size(), expect) << m;
    double omega = 0;
    for (int k = 1; k < p.size(); ++k) {
      omega += p.solid_angle_sr(k);
      EXPECT_EQ(p.patch(p.altitude_deg(k), p.azimuth_deg(k)), k) << m << " " << k;
    }
    EXPECT_NEAR(omega, 2 * kPi, 1e-9);
    EXPECT_EQ(p.patch(-5, 10), 0);
    // A patch is centred on its azimuth: just west of north is still the first patch.
    EXPECT_EQ(p.patch(0.5 * 90 / (7 * m + 0.5), 359.9), 1);
  }
  const SkyPatches t(1);
  EXPECT_NEAR(t.altitude_deg(1), 6.0, 1e-12);  // rows of 12°, the cap 6° across
  EXPECT_NEAR(t.altitude_deg(145), 90.0, 1e-12);
  EXPECT_EQ(t.patch(6, 84), 8);  // the eighth patch of the first row spans azimuths 78°–90°
  EXPECT_EQ(t.patch(85, 200), 145);
  EXPECT_THROW(SkyPatches(0), std::invalid_argument);
}

}  // namespace
