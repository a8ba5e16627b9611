// lightwell — deterministic sampling, shared by the solver and the render pass:
// counter-based hashes, a splitmix64 stream, and stratified points on squares and triangles.
// Every sample position is a pure function of (ids, seed), never of the thread that asks,
// so results are bit-identical for any thread count. Header-only, in lw::detail.
#pragma once

#include "lightwell/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace lw::detail {

// splitmix64's finaliser: a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Hash of an ordered pair (a, b).
inline std::uint64_t hash2(std::uint64_t a, std::uint64_t b) { return mix64(mix64(a) ^ (b + 0x632be59bd9b4e019ull)); }

// Hash of an ordered tuple (a, b, c): the seed of one pair's sample pattern.
inline std::uint64_t hash3(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return mix64(hash2(a, b) ^ (c + 0x85157af5ull));
}

// A splitmix64 stream: cheap, and good enough for jitter.
class Rng {
public:
  explicit Rng(std::uint64_t state) : s_(state) {}
  std::uint64_t next() {
    s_ += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = s_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }

private:
  std::uint64_t s_;
};

// Base-2 radical inverse of k, in [0, 1).
inline double radical_inverse2(std::uint32_t k) {
  k = (k << 16) | (k >> 16);
  k = ((k & 0x00ff00ffu) << 8) | ((k & 0xff00ff00u) >> 8);
  k = ((k & 0x0f0f0f0fu) << 4) | ((k & 0xf0f0f0f0u) >> 4);
  k = ((k & 0x33333333u) << 2) | ((k & 0xccccccccu) >> 2);
  k = ((k & 0x55555555u) << 1) | ((k & 0xaaaaaaaau) >> 1);
  return double(k) * 0x1.0p-32;
}

// Point s of n in the unit square: a Hammersley set under a toroidal shift (ru, rv).
inline void hammersley(int s, int n, double ru, double rv, double *u, double *v) {
  double a = (s + 0.5) / n + ru, b = radical_inverse2(std::uint32_t(s)) + rv;
  *u = a - std::floor(a);
  *v = b - std::floor(b);
}

// An orthonormal basis (t, b) around unit n.
inline void basis(const Vec3 &n, Vec3 *t, Vec3 *b) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  *t = a.cross(n).normalized();
  *b = n.cross(*t);
}

// Samples keep this share of a triangle's size inside its edges: a visibility ray never
// starts or ends on an edge that a wall meets, where walls drawn back to back between two
// rooms would let it pass between them (the offset ε along the normal alone cannot keep it
// in its room there). The bias is far below the estimators' noise.
constexpr double kSampleInset = 1e-4;

// Maps the unit square onto the triangle, area-uniformly and continuously (the square-root
// warp), so strata of the square stay strata of the triangle; the triangle is shrunk about
// its centroid by kSampleInset.
inline Vec3 square_to_triangle(const Vec3 &a, const Vec3 &b, const Vec3 &c, double u, double v) {
  const double su = std::sqrt(u), k = 1 - kSampleInset, m = kSampleInset / 3;
  return (k * (1 - su) + m) * a + (k * su * (1 - v) + m) * b + (k * su * v + m) * c;
}

// Point s of n on a triangle: a Hammersley set (u = (s + ½)/n, v = radical inverse of s)
// under a random toroidal shift (ru, rv): stratified for any n, and uniform for each s.
inline Vec3 hammersley_on_triangle(const Vec3 *tri, int s, int n, double ru, double rv) {
  double u = (s + 0.5) / n + ru, v = radical_inverse2(std::uint32_t(s)) + rv;
  u -= std::floor(u);
  v -= std::floor(v);
  return square_to_triangle(tri[0], tri[1], tri[2], u, v);
}

}  // namespace lw::detail

namespace lw::detail {

// A point on triangle `tri` (plane normal `n`) seen from x, uniform in the solid angle the
// triangle subtends (Arvo, "Stratified sampling of spherical triangles", SIGGRAPH 1995, in
// the form of pbrt-v4's SampleSphericalTriangle): (u, v) in [0, 1)² map to the triangle
// continuously, so stratified (u, v) give stratified directions. Returns false when the
// triangle subtends too little for the method to be accurate (callers then sample area).
inline bool sample_spherical_triangle(const Vec3 &x, const Vec3 *tri, const Vec3 &n, double u, double v, Vec3 *y,
                                      double *solid_angle) {
  constexpr double kPi = 3.14159265358979323846;
  const Vec3 a = (tri[0] - x).normalized(), b = (tri[1] - x).normalized(), c = (tri[2] - x).normalized();
  Vec3 n_ab = a.cross(b), n_bc = b.cross(c), n_ca = c.cross(a);
  const double l_ab = n_ab.norm(), l_bc = n_bc.norm(), l_ca = n_ca.norm();
  if (!(l_ab > 1e-12 && l_bc > 1e-12 && l_ca > 1e-12)) return false;
  n_ab /= l_ab;
  n_bc /= l_bc;
  n_ca /= l_ca;
  auto angle = [](const Vec3 &p, const Vec3 &q) {  // angle between unit vectors, stable
    return std::atan2(p.cross(q).norm(), p.dot(q));
  };
  const double alpha = angle(n_ab, -n_ca), beta = angle(n_bc, -n_ab), gamma = angle(n_ca, -n_bc);
  const double a_pi = alpha + beta + gamma;
  *solid_angle = a_pi - kPi;
  if (!(*solid_angle > 1e-6)) return false;
  const double ap_pi = kPi + u * (a_pi - kPi);
  const double cos_alpha = std::cos(alpha), sin_alpha = std::sin(alpha);
  const double sin_phi = std::sin(ap_pi) * cos_alpha - std::cos(ap_pi) * sin_alpha;
  const double cos_phi = std::cos(ap_pi) * cos_alpha + std::sin(ap_pi) * sin_alpha;
  const double k1 = cos_phi + cos_alpha;
  const double k2 = sin_phi - sin_alpha * a.dot(b);
  double cos_bp = (k2 + (k2 * cos_phi - k1 * sin_phi) * cos_alpha) / ((k2 * sin_phi + k1 * cos_phi) * sin_alpha);
  cos_bp = std::clamp(cos_bp, -1.0, 1.0);
  const double sin_bp = std::sqrt(std::max(0.0, 1 - cos_bp * cos_bp));
  const Vec3 ca = c - c.dot(a) * a;
  if (!(ca.squaredNorm() > 0)) return false;
  const Vec3 cp = cos_bp * a + sin_bp * ca.normalized();
  const double cos_t = 1 - v * (1 - cp.dot(b));
  const double sin_t = std::sqrt(std::max(0.0, 1 - cos_t * cos_t));
  const Vec3 cpb = cp - cp.dot(b) * b;
  const Vec3 w = cpb.squaredNorm() > 0 ? Vec3(cos_t * b + sin_t * cpb.normalized()) : b;
  const double denom = n.dot(w);
  if (!(std::abs(denom) > 1e-300)) return false;
  const double t = n.dot(tri[0] - x) / denom;
  if (!(t > 0) || !std::isfinite(t)) return false;
  *y = x + t * w;
  return true;
}

}  // namespace lw::detail
