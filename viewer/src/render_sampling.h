// Deterministic sampling for the final pass: every random number is a pure function of
// (pixel, sample, ray-tree branch, purpose), never of the thread that asks, so an image is
// the same for any thread count or tile size.
#pragma once

#include "lightwell/scene.h"

#include <cmath>
#include <cstdint>

namespace lw::render_detail {

// splitmix64's finaliser: a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline std::uint64_t hash2(std::uint64_t a, std::uint64_t b) { return mix64(mix64(a) ^ (b + 0x632be59bd9b4e019ull)); }
inline std::uint64_t hash3(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return mix64(hash2(a, b) ^ (c + 0x85157af5ull));
}

// A splitmix64 stream.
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
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)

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

// The unit square onto a triangle, area-uniformly (square-root warp).
inline Vec3 square_to_triangle(const Vec3 &a, const Vec3 &b, const Vec3 &c, double u, double v) {
  const double su = std::sqrt(u);
  return (1 - su) * a + (su * (1 - v)) * b + (su * v) * c;
}

// An orthonormal basis (t, b) around unit n.
inline void basis(const Vec3 &n, Vec3 *t, Vec3 *b) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  *t = a.cross(n).normalized();
  *b = n.cross(*t);
}

}  // namespace lw::render_detail
