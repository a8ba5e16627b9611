// The CIE general skies, the Moon–Spencer sky, the ground beyond the scene, and the sun's
// position (sky.h).
#include "lightwell/sky.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <utility>
#include <vector>

namespace lw {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
const double kPerezHorizonCos = std::sin(6 * kDeg);

// CIE S 011/E:2003, table 1: gradation (a, b) and indicatrix (c, d, e) of the 15 skies.
const CieSkyType kCie[15] = {
    {1, 4.0, -0.70, 0, -1.0, 0.00, "standard overcast, steep gradation towards the zenith, azimuthal uniformity"},
    {2, 4.0, -0.70, 2, -1.5, 0.15, "overcast, steep gradation, slight brightening towards the sun"},
    {3, 1.1, -0.80, 0, -1.0, 0.00, "overcast, moderate gradation, azimuthal uniformity"},
    {4, 1.1, -0.80, 2, -1.5, 0.15, "overcast, moderate gradation, slight brightening towards the sun"},
    {5, 0.0, -1.00, 0, -1.0, 0.00, "sky of uniform luminance"},
    {6, 0.0, -1.00, 2, -1.5, 0.15, "partly cloudy, no gradation, slight brightening towards the sun"},
    {7, 0.0, -1.00, 5, -2.5, 0.30, "partly cloudy, no gradation, brighter circumsolar region"},
    {8, 0.0, -1.00, 10, -3.0, 0.45, "partly cloudy, no gradation, distinct solar corona"},
    {9, -1.0, -0.55, 2, -1.5, 0.15, "partly cloudy, the sun obscured"},
    {10, -1.0, -0.55, 5, -2.5, 0.30, "partly cloudy, brighter circumsolar region"},
    {11, -1.0, -0.55, 10, -3.0, 0.45, "white-blue sky, distinct solar corona"},
    {12, -1.0, -0.32, 10, -3.0, 0.45, "standard clear sky, low atmospheric turbidity"},
    {13, -1.0, -0.32, 16, -3.0, 0.30, "standard clear sky, polluted atmosphere"},
    {14, -1.0, -0.15, 16, -3.0, 0.30, "cloudless turbid sky, broad solar corona"},
    {15, -1.0, -0.15, 24, -2.8, 0.15, "white-blue turbid sky, broad solar corona"},
};

double gradation(const CieSkyType &t, double zenith_rad) {
  const double c = std::cos(zenith_rad);
  return c > 1e-9 ? 1 + t.a * std::exp(t.b / c) : 1.0;  // φ(π/2) = 1
}

double indicatrix(const CieSkyType &t, double chi_rad) {
  const double c = std::cos(chi_rad);
  return 1 + t.c * (std::exp(t.d * chi_rad) - std::exp(t.d * kPi / 2)) + t.e * c * c;
}

double wrap(double x, double period) {
  x = std::fmod(x, period);
  return x < 0 ? x + period : x;
}

}  // namespace

const CieSkyType &cie_sky_type(int type) {
  if (type < 1 || type > 15)
    throw std::out_of_range("CIE sky type " + std::to_string(type) + ": CIE S 011 defines types 1 to 15");
  return kCie[type - 1];
}

double cie_relative_luminance(const CieSkyType &t, double zenith_rad, double chi_rad, double sun_zenith_rad) {
  if (zenith_rad >= kPi / 2) return 0.0;
  return indicatrix(t, chi_rad) * gradation(t, zenith_rad) / (indicatrix(t, sun_zenith_rad) * gradation(t, 0.0));
}

SunPosition sun_position(double latitude_deg, double longitude_deg, double utc_offset_h, int year, int month,
                         int day, double hour) {
  // Julian day of the moment (Meeus, ch. 7), and Julian centuries from J2000.0.
  int y = year, m = month;
  if (m <= 2) y -= 1, m += 12;
  const int A = y / 100, B = 2 - A + A / 4;
  const double jd = std::floor(365.25 * (y + 4716)) + std::floor(30.6001 * (m + 1)) + day + B - 1524.5 +
                    (hour - utc_offset_h) / 24.0;
  const double T = (jd - 2451545.0) / 36525.0;

  const double L0 = wrap(280.46646 + T * (36000.76983 + T * 0.0003032), 360);  // mean longitude (°)
  const double M = 357.52911 + T * (35999.05029 - 0.0001537 * T);              // mean anomaly (°)
  const double e = 0.016708634 - T * (0.000042037 + 0.0000001267 * T);          // eccentricity
  const double C = std::sin(M * kDeg) * (1.914602 - T * (0.004817 + 0.000014 * T)) +
                   std::sin(2 * M * kDeg) * (0.019993 - 0.000101 * T) + std::sin(3 * M * kDeg) * 0.000289;
  const double omega = 125.04 - 1934.136 * T;
  const double lambda = L0 + C - 0.00569 - 0.00478 * std::sin(omega * kDeg);  // apparent longitude (°)
  const double eps0 = 23 + (26 + (21.448 - T * (46.815 + T * (0.00059 - T * 0.001813))) / 60) / 60;
  const double eps = eps0 + 0.00256 * std::cos(omega * kDeg);  // corrected obliquity (°)
  const double decl = std::asin(std::sin(eps * kDeg) * std::sin(lambda * kDeg));  // rad
  const double vy = std::pow(std::tan(eps * kDeg / 2), 2);
  const double eq_time_min =
      4 / kDeg *
      (vy * std::sin(2 * L0 * kDeg) - 2 * e * std::sin(M * kDeg) +
       4 * e * vy * std::sin(M * kDeg) * std::cos(2 * L0 * kDeg) - 0.5 * vy * vy * std::sin(4 * L0 * kDeg) -
       1.25 * e * e * std::sin(2 * M * kDeg));
  const double true_solar_min = wrap(hour * 60 + eq_time_min + 4 * longitude_deg - 60 * utc_offset_h, 1440);
  const double hour_angle = (true_solar_min / 4 < 0 ? true_solar_min / 4 + 180 : true_solar_min / 4 - 180) * kDeg;

  const double lat = latitude_deg * kDeg;
  const double cos_z = std::clamp(
      std::sin(lat) * std::sin(decl) + std::cos(lat) * std::cos(decl) * std::cos(hour_angle), -1.0, 1.0);
  const double zenith = std::acos(cos_z);
  double elevation = 90 - zenith / kDeg;
  // Atmospheric refraction (NOAA's fit), in degrees.
  double refr = 0;
  const double te = std::tan(elevation * kDeg);
  if (elevation > 85) refr = 0;
  else if (elevation > 5) refr = (58.1 / te - 0.07 / (te * te * te) + 0.000086 / std::pow(te, 5)) / 3600;
  else if (elevation > -0.575)
    refr = (1735 + elevation * (-518.2 + elevation * (103.4 + elevation * (-12.79 + elevation * 0.711)))) / 3600;
  else refr = -20.772 / te / 3600;
  elevation += refr;

  SunPosition s;
  s.altitude_deg = elevation;
  const double sz = std::sin(zenith);
  if (sz < 1e-9 || std::abs(std::cos(lat)) < 1e-12) {
    s.azimuth_deg = 180;  // the sun at the zenith, or an observer at a pole
  } else {
    const double c = std::clamp((std::sin(lat) * cos_z - std::sin(decl)) / (std::cos(lat) * sz), -1.0, 1.0);
    const double a = std::acos(c) / kDeg;
    s.azimuth_deg = hour_angle > 0 ? wrap(a + 180, 360) : wrap(540 - a, 360);
  }
  return s;
}

bool set_sky_type(Sky &sky, const std::string &name, std::string *why) {
  static const std::pair<const char *, int> named[] = {{"overcast", 1}, {"uniform", 5}, {"clear", 12}, {"clear-turbid", 13}};
  if (name == "moon-spencer") {
    sky.model = Sky::Model::MoonSpencer;
    return true;
  }
  for (const auto &[n, t] : named)
    if (name == n) {
      sky.model = Sky::Model::Cie;
      sky.cie_type = t;
      return true;
    }
  if (name.rfind("cie-", 0) == 0) {
    char *end = nullptr;
    const long k = std::strtol(name.c_str() + 4, &end, 10);
    if (name.size() > 4 && *end == 0 && k >= 1 && k <= 15) {
      sky.model = Sky::Model::Cie;
      sky.cie_type = int(k);
      return true;
    }
    *why = "unknown sky \"" + name + "\": CIE S 011 defines types cie-1 to cie-15";
    return false;
  }
  *why = "unknown sky \"" + name + "\" (overcast, uniform, clear, clear-turbid, moon-spencer, cie-1 … cie-15)";
  return false;
}

std::string Sky::name() const {
  if (model == Model::MoonSpencer) return "Moon-Spencer overcast";
  if (model == Model::Perez) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "Perez all-weather (clearness %.3g, brightness %.3g)", perez_epsilon, perez_delta);
    return buf;
  }
  const CieSkyType &t = cie_sky_type(cie_type);
  return "CIE type " + std::to_string(cie_type) + " (" + t.description + ")";
}

SkyDistribution::SkyDistribution(const Sky &sky, const Vec3 &up) : sky_(sky), up_(up.normalized()) {
  if (sky.model == Sky::Model::Cie) cie_ = cie_sky_type(sky.cie_type);
  // North and east: the scene's own north (+y for z-up, −z otherwise), turned by north_deg
  // counter-clockwise about up.
  const Vec3 base = std::abs(up_.z()) > 0.5 ? Vec3(0, 1, 0) : Vec3(0, 0, -1);
  const Vec3 n0 = (base - base.dot(up_) * up_).normalized();
  north_ = Eigen::AngleAxisd(sky.north_deg * kDeg, up_) * n0;
  east_ = north_.cross(up_);
  if (sky.sun) {
    sun_dir_ = direction(sky.sun->altitude_deg, sky.sun->azimuth_deg);
    sun_zenith_rad_ = std::acos(std::clamp(sun_dir_.dot(up_), -1.0, 1.0));
  } else {
    sun_dir_ = up_;
    sun_zenith_rad_ = 0;
  }
  if (sky.model == Sky::Model::Cie && cie_.needs_sun() && !sky.sun)
    throw std::invalid_argument("CIE sky type " + std::to_string(sky.cie_type) + " needs the sun's position");
  if (sky.model == Sky::Model::Perez) {
    if (!sky.sun) throw std::invalid_argument("the Perez sky needs the sun's position");
    if (!(sky.perez_epsilon >= 1 && sky.perez_epsilon <= 12.01) || !(sky.perez_delta >= 0 && sky.perez_delta < 10))
      throw std::invalid_argument("Perez sky: clearness must be 1…12 and brightness 0…10");
    // The model describes the sky of a sun above the horizon: at twilight (its air mass of 36
    // gives a large Δ) its parameters can make the sky negative nearly everywhere. Twilight's
    // diffuse light is taken as uniform.
    if (sky.sun->altitude_deg > 0) perez_ = perez_parameters(sky.perez_epsilon, sky.perez_delta, sun_zenith_rad_);
  }
  // L_z from the horizontal illuminance: E_h = L_z ∫ (L/L_z) cos Z dω, by the midpoint rule on
  // a grid in (Z, azimuth): 360 × 720 for the smooth CIE skies (error below 10⁻⁵), 90 × 360
  // for the Perez sky of each hour of a year (below 10⁻⁴ for ε ≤ 12; daylight_test.cpp).
  const bool perez = sky.model == Sky::Model::Perez;
  const int nz = perez ? 90 : 360, na = perez ? 360 : 720;
  std::vector<Vec3> ring(static_cast<std::size_t>(na));  // the horizontal directions of the azimuths
  for (int k = 0; k < na; ++k) {
    const double az = (k + 0.5) * 2 * kPi / na;
    ring[std::size_t(k)] = std::cos(az) * north_ + std::sin(az) * east_;
  }
  double integral = 0;
  for (int i = 0; i < nz; ++i) {
    const double z = (i + 0.5) * (kPi / 2) / nz;
    const double w = std::sin(z) * std::cos(z) * (kPi / 2 / nz) * (2 * kPi / na);
    double row = 0;
    for (int k = 0; k < na; ++k) row += relative(std::sin(z) * ring[std::size_t(k)] + std::cos(z) * up_);
    integral += w * row;
  }
  if (perez && !(integral > 1e-9)) {
    // A Perez sky that is nowhere positive (a twilight hour's parameters can make it so):
    // uniform instead, as Radiance's gendaymtx makes it.
    perez_ = PerezParameters{};
    integral = kPi;
  }
  zenith_cd_m2_ = integral > 0 ? sky.diffuse_horizontal_lx / integral : 0.0;
  const bool sun_up = sky.sun && sky.sun->altitude_deg > 0;
  sun_normal_lx_ = sun_up ? sky.direct_normal_lx : 0.0;
  const double global_h = sky.diffuse_horizontal_lx + sun_normal_lx_ * std::max(0.0, sun_dir_.dot(up_));
  ground_cd_m2_ = sky.ground_reflectance * global_h / kPi;
}

Vec3 SkyDistribution::direction(double altitude_deg, double azimuth_deg) const {
  const double alt = altitude_deg * kDeg, az = azimuth_deg * kDeg;
  return std::cos(alt) * (std::cos(az) * north_ + std::sin(az) * east_) + std::sin(alt) * up_;
}

double SkyDistribution::relative(const Vec3 &dir) const {
  const double cz = dir.dot(up_);
  if (cz <= 0) return 0.0;
  if (sky_.model == Sky::Model::MoonSpencer) return (1 + 2 * cz) / 3;
  const double c = std::clamp(dir.dot(sun_dir_), -1.0, 1.0), chi = std::acos(c);
  // Perez: where b > 0 (bright hours of the overcast bin, twilight) the gradation would grow
  // without bound towards the horizon: below 6° altitude (the lowest patch centres of
  // Radiance's gendaymtx) it keeps its value there. Negative where the model overshoots: none.
  if (sky_.model == Sky::Model::Perez) {
    const PerezParameters &p = perez_;
    const double czg = p.b > 0 ? std::max(cz, kPerezHorizonCos) : std::max(cz, 0.01);
    return std::max(0.0, (1 + p.a * std::exp(p.b / czg)) * (1 + p.c * std::exp(p.d * chi) + p.e * c * c));
  }
  return cie_relative_luminance(cie_, std::acos(std::min(1.0, cz)), chi, sun_zenith_rad_);
}

double SkyDistribution::luminance_cd_m2(const Vec3 &dir) const {
  return dir.dot(up_) > 0 ? zenith_cd_m2_ * relative(dir) : ground_cd_m2_;
}

}  // namespace lw
