// The Perez all-weather sky: its parameters from ε, Δ and the sun (Perez, Seals and Michalsky
// 1993), ε and Δ from an hour's irradiances and the luminous efficacies that turn them into
// illuminances (Perez, Ineichen, Seals, Michalsky and Stewart 1990). weather.h, sky.h.
#include "lightwell/weather.h"

#include <algorithm>
#include <cmath>

namespace lw {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kSolarConstant_w_m2 = 1367;

// Perez et al. 1993, table 1: for each ε bin, a1…a4, b1…b4, c1…c4, d1…d4, e1…e4.
const double kPerez[8][20] = {
    {1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004, 1.2375, 1.0000, 1.8734,
     0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938},
    {-1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774, 6.4477, -0.1239, -1.5798,
     -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285},
    {-1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812, -37.7000, 34.8438,
     -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562},
    {-0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000, -62.2500, 52.0781,
     -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329},
    {-0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656, -21.5906, 7.2492, -3.5000,
     -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294},
    {-1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999, -7.1406, 7.5469, -3.4000,
     -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844},
    {-1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000, 1.2438, -1.9094, -4.0000,
     0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656},
    {-1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000, -46.1148, 55.3750, -7.2312,
     0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636},
};

// Perez et al. 1990, table 4: luminous efficacy (lm/W) = a + b W + c cos Z + d ln Δ (diffuse,
// eq. 7) and max(0, a + b W + c exp(5.73 Z − 5) + d Δ) (direct normal, eq. 8), Z in radians.
struct Efficacy {
  double a, b, c, d;
};
const Efficacy kDiffuse[8] = {{97.24, -0.46, 12.00, -8.91},   {107.22, 1.15, 0.59, -3.95},
                              {104.97, 2.96, -5.53, -8.77},   {102.39, 5.59, -13.95, -13.90},
                              {100.71, 5.94, -22.75, -23.74}, {106.42, 3.83, -36.15, -28.83},
                              {141.88, 1.90, -53.24, -14.03}, {152.23, 0.35, -45.27, -7.98}};
const Efficacy kDirect[8] = {{57.20, -4.55, -2.98, 117.12}, {98.99, -3.46, -1.21, 12.38},
                             {109.83, -4.90, -1.71, -8.81}, {110.34, -5.84, -1.99, -4.56},
                             {106.36, -3.97, -1.75, -6.16}, {107.19, -1.25, -1.51, -26.73},
                             {105.75, 0.77, -1.26, -34.44}, {101.18, 1.58, -1.10, -8.29}};

}  // namespace

int perez_category(double epsilon) {
  static const double upper[7] = {1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200};
  int k = 0;
  while (k < 7 && !(epsilon < upper[k])) ++k;
  return k;
}

PerezParameters perez_parameters(double epsilon, double delta, double sun_zenith_rad) {
  const int k = perez_category(epsilon);
  const double z = std::clamp(sun_zenith_rad, 0.0, kPi / 2);
  if (epsilon > 1.065 && epsilon < 2.8) delta = std::max(delta, 0.2);
  const double *x = kPerez[k];
  auto eq6 = [&](int i) { return x[4 * i] + x[4 * i + 1] * z + delta * (x[4 * i + 2] + x[4 * i + 3] * z); };
  PerezParameters p;
  p.a = eq6(0);
  p.b = eq6(1);
  p.e = eq6(4);
  if (k == 0) {  // the overcast bin: eqs. 7 and 8
    p.c = std::exp(std::pow(delta * (x[8] + x[9] * z), x[10])) - x[11];
    p.d = -std::exp(delta * (x[12] + x[13] * z)) + x[14] + delta * x[15];
  } else {
    p.c = eq6(2);
    p.d = eq6(3);
  }
  return p;
}

PerezSkyConditions perez_conditions(double diffuse_w_m2, double direct_w_m2, double sun_zenith_deg, int doy,
                                    double dew_point_c) {
  PerezSkyConditions out;
  if (!(diffuse_w_m2 > 0)) return out;
  const double z = std::clamp(sun_zenith_deg, 0.0, 90.0) * kDeg;
  // Eq. 1: clearness, with κ = 1.041 for Z in radians; Kasten's relative air mass; eq. 2:
  // brightness Δ = E_dh m / E_0, E_0 the extraterrestrial irradiance of the day.
  const double z3 = z * z * z;
  out.epsilon = std::clamp(((diffuse_w_m2 + std::max(0.0, direct_w_m2)) / diffuse_w_m2 + 1.041 * z3) / (1 + 1.041 * z3),
                           1.0, 12.0);
  const double air_mass = 1 / (std::cos(z) + 0.15 * std::pow(93.885 - z / kDeg, -1.253));
  const double g = (doy - 1) * 2 * kPi / 365;
  const double ecc = 1.00011 + 0.034221 * std::cos(g) + 0.00128 * std::sin(g) + 0.000719 * std::cos(2 * g) +
                     0.000077 * std::sin(2 * g);
  out.delta = std::max(0.01, diffuse_w_m2 * air_mass / (kSolarConstant_w_m2 * ecc));
  out.category = perez_category(out.epsilon);
  const double w_cm = std::exp(0.07 * dew_point_c - 0.075);
  const Efficacy &dk = kDiffuse[out.category], &bk = kDirect[out.category];
  const double diffuse_eff = dk.a + dk.b * w_cm + dk.c * std::cos(z) + dk.d * std::log(out.delta);
  const double direct_eff = std::max(0.0, bk.a + bk.b * w_cm + bk.c * std::exp(5.73 * z - 5) + bk.d * out.delta);
  out.diffuse_horizontal_lx = std::max(0.0, diffuse_w_m2 * diffuse_eff);
  out.direct_normal_lx = std::max(0.0, direct_w_m2) * direct_eff;
  return out;
}

Sky weather_sky(const Weather &w, const WeatherHour &h, double ground_reflectance, double north_deg) {
  Sky sky;
  sky.model = Sky::Model::Perez;
  sky.ground_reflectance = ground_reflectance;
  sky.north_deg = north_deg;
  // The hour's middle: the record of hour k is the mean over (k − 1, k].
  const SunPosition sun = sun_position(w.latitude_deg, w.longitude_deg, w.utc_offset_h, w.year, h.month, h.day,
                                       h.hour - 0.5);
  sky.sun = sun;
  const PerezSkyConditions c = perez_conditions(h.diffuse_horizontal_w_m2, h.direct_normal_w_m2,
                                                90 - sun.altitude_deg, day_of_year(w.year, h.month, h.day),
                                                h.dew_point_c);
  sky.perez_epsilon = c.epsilon;
  sky.perez_delta = c.delta;
  sky.diffuse_horizontal_lx = c.diffuse_horizontal_lx;
  sky.direct_normal_lx = sun.altitude_deg > 0 ? c.direct_normal_lx : 0.0;
  return sky;
}

}  // namespace lw
