// Reflection, refraction (Snell's law) and the Fresnel split (Schlick) of the final pass.
#include "lightwell/render.h"

#include <algorithm>
#include <cmath>

namespace lw::optics {

Vec3 reflect(const Vec3 &i, const Vec3 &n) { return i - 2.0 * n.dot(i) * n; }

bool refract(const Vec3 &i, const Vec3 &n, double eta, Vec3 *t) {
  const double c1 = -n.dot(i);
  const double c2sq = 1.0 - eta * eta * (1.0 - c1 * c1);
  if (c2sq < 0) return false;  // total internal reflection
  const double c2 = std::sqrt(c2sq);
  *t = (eta * i + (eta * c1 - c2) * n).normalized();
  return true;
}

double schlick(double cos_i, double n1, double n2) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  double r0 = (n1 - n2) / (n1 + n2);
  r0 *= r0;
  double c = cos_i;
  if (n1 > n2) {  // Schlick's formula holds for the cosine on the thinner side
    const double eta = n1 / n2;
    const double s2 = eta * eta * (1.0 - cos_i * cos_i);
    if (s2 >= 1.0) return 1.0;
    c = std::sqrt(1.0 - s2);
  }
  const double m = 1.0 - c;
  return r0 + (1.0 - r0) * m * m * m * m * m;
}

FresnelSplit fresnel_split(const Vec3 &i, const Vec3 &n, double n1, double n2) {
  FresnelSplit s;
  s.reflected = reflect(i, n);
  Vec3 t;
  if (!refract(i, n, n1 / n2, &t)) {
    s.total_internal = true;
    s.reflect = 1;
    s.transmit = 0;
    return s;
  }
  s.transmitted = t;
  s.reflect = schlick(-n.dot(i), n1, n2);
  s.transmit = 1.0 - s.reflect;
  return s;
}

double critical_angle(double n1, double n2) { return n1 <= n2 ? M_PI / 2 : std::asin(n2 / n1); }

}  // namespace lw::optics
