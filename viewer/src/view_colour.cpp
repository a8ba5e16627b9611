// The viewer's colour pipeline: radiance to exposure-scaled sRGB, automatic exposure, and
// false colour. No VTK here: VTK only draws the colours computed below.
#include "lightwell/view.h"

#include <algorithm>
#include <cmath>

namespace lw {

double srgb_encode(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

Srgb8 srgb8(const Rgb &linear) {
  Srgb8 out;
  for (int k = 0; k < 3; ++k) out[k] = std::uint8_t(std::lround(255 * srgb_encode(linear[k])));
  return out;
}

Srgb8 display_colour(const Rgb &radiance_cd_m2, double exposure_ev) {
  return srgb8(radiance_cd_m2 * std::exp2(exposure_ev));
}

std::vector<Srgb8> vertex_display_colours(const BakedSolution &b, double exposure_ev) {
  std::vector<Srgb8> out;
  out.reserve(b.vertex_radiosity.size());
  // B/π: a Lambertian surface's radiance (cd/m²) from its radiosity (lm/m²).
  for (const Rgb &v : b.vertex_radiosity) out.push_back(display_colour(v / M_PI, exposure_ev));
  return out;
}

namespace {

double face_area_m2(const BakedSolution &b, std::size_t f) {
  const auto &t = b.faces[f];
  const Vec3 &p0 = b.vertices_m[std::size_t(t[0])], &p1 = b.vertices_m[std::size_t(t[1])],
             &p2 = b.vertices_m[std::size_t(t[2])];
  return 0.5 * (p1 - p0).cross(p2 - p0).norm();
}

bool face_emits(const BakedSolution &b, std::size_t f) {
  return f < b.face_emission.size() && b.face_emission[f].maxCoeff() > 0;
}

}  // namespace

double log_average_luminance_cd_m2(const BakedSolution &b) {
  const std::size_t n = std::min(b.faces.size(), b.face_radiosity.size());
  double area = 0, mean = 0;
  std::vector<double> a(n), l(n);
  for (std::size_t f = 0; f < n; ++f) {
    a[f] = face_area_m2(b, f);
    l[f] = std::max(0.0, luminance_y(b.face_radiosity[f]) / M_PI);
    area += a[f];
    mean += a[f] * l[f];
  }
  if (area <= 0 || mean <= 0) return 0;
  mean /= area;
  const double delta = 1e-4 * mean;
  double log_sum = 0;
  for (std::size_t f = 0; f < n; ++f) log_sum += a[f] * std::log(delta + l[f]);
  return std::exp(log_sum / area);
}

double auto_exposure_ev(const BakedSolution &b) {
  const double l = log_average_luminance_cd_m2(b);
  return l > 0 ? std::log2(0.18 / l) : 0.0;
}

const char *false_colour_title(FalseColour f) {
  switch (f) {
    case FalseColour::Illuminance: return "Illuminance (lx)";
    case FalseColour::Luminance: return "Luminance (cd/m\xc2\xb2)";
    case FalseColour::Off: break;
  }
  return "Radiance";
}

std::vector<double> vertex_illuminance_lx(const BakedSolution &b) {
  std::vector<double> sum(b.vertices_m.size(), 0.0), weight(b.vertices_m.size(), 0.0);
  const std::size_t n = std::min(b.faces.size(), b.face_irradiance_lx.size());
  for (std::size_t f = 0; f < n; ++f) {
    const double a = face_area_m2(b, f), e = luminance_y(b.face_irradiance_lx[f]);
    for (int v : b.faces[f]) {
      sum[std::size_t(v)] += a * e;
      weight[std::size_t(v)] += a;
    }
  }
  for (std::size_t v = 0; v < sum.size(); ++v) sum[v] = weight[v] > 0 ? sum[v] / weight[v] : 0.0;
  return sum;
}

std::vector<double> vertex_luminance_cd_m2(const BakedSolution &b) {
  std::vector<double> out;
  out.reserve(b.vertex_radiosity.size());
  for (const Rgb &v : b.vertex_radiosity) out.push_back(luminance_y(v) / M_PI);
  return out;
}

Srgb8 false_colour_ramp(double t) {
  // Turbo (A. Mikhailov, Google, 2019), its published polynomial fit. The map is defined in
  // display (sRGB-encoded) values, so it is not encoded again.
  const double x = std::clamp(t, 0.0, 1.0), x2 = x * x, x3 = x2 * x, x4 = x2 * x2, x5 = x4 * x;
  const double r = 0.13572138 + 4.61539260 * x - 42.66032258 * x2 + 132.13108234 * x3 - 152.94239396 * x4 +
                   59.28637943 * x5;
  const double g = 0.09140261 + 2.19418839 * x + 4.84296658 * x2 - 14.18503333 * x3 + 4.27729857 * x4 +
                   2.82956604 * x5;
  const double bl = 0.10667330 + 12.64194608 * x - 60.58204836 * x2 + 110.36276771 * x3 - 89.90310912 * x4 +
                    27.34824973 * x5;
  auto q = [](double c) { return std::uint8_t(std::lround(255 * std::clamp(c, 0.0, 1.0))); };
  return {q(r), q(g), q(bl)};
}

Srgb8 false_colour(double value, double lo, double hi) {
  if (!(hi > lo)) return false_colour_ramp(0);
  // A hair of slack so that the range's own maximum is in range, not "above".
  if (value > hi + 1e-9 * std::abs(hi)) return kAboveRangeColour;
  return false_colour_ramp((value - lo) / (hi - lo));
}

std::array<double, 2> false_colour_range(const BakedSolution &b, FalseColour f,
                                         const std::vector<double> &vertex_values,
                                         const std::vector<double> &grid_values_lx) {
  std::vector<char> on_plain_face(b.vertices_m.size(), 0);
  for (std::size_t i = 0; i < b.faces.size(); ++i)
    if (!face_emits(b, i))
      for (int v : b.faces[i]) on_plain_face[std::size_t(v)] = 1;
  double hi = 0;
  for (std::size_t v = 0; v < vertex_values.size() && v < on_plain_face.size(); ++v)
    if (on_plain_face[v]) hi = std::max(hi, vertex_values[v]);
  if (f == FalseColour::Illuminance)
    for (double e : grid_values_lx) hi = std::max(hi, e);
  if (!(hi > 0)) hi = 1;
  return {0.0, hi};
}

}  // namespace lw
