// The form-factor estimator's building blocks, shared by the dense matrix (form_factors.cpp)
// and the hierarchical solver's element links (hr_links.cpp), so that both estimate a pair
// of triangles in exactly the same way. Private to solver/src. docs/form-factors.md has the
// formulas and the reasons.
#pragma once

#include "lightwell/form_factors.h"
#include "lightwell/sampling.h"
#include "occluders.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace lw::ff {

constexpr double kInvPi = 0.31830988618379067154;
constexpr double kInv2Pi = 0.15915494309189533577;

// The receiver integral ∫_Ai F(x → A_j) dA_x of near pairs is adaptive: a triangle's
// three-point (degree-2) estimate is compared with the sum over its four midpoint children,
// and refined where they differ, so the work goes to where the integrand varies (the shared
// edge of adjacent patches, where F(x → A_j) has a logarithmic kink). The error budget per
// pair is kAbsTol + kRelTol × F in form-factor units.
constexpr double kAbsTol = 2e-6;
constexpr double kRelTol = 2e-4;
constexpr int kMaxDepth = 10;
constexpr double kTouchRatio = 4;  // distance² < 4 × larger bounding radius²: "touching"
constexpr int kMaxLeaves = 4096;
constexpr int kMaxRays = 256;

// Polygons here are convex and small: a triangle clipped by one plane has at most 4 corners.
constexpr int kMaxClipped = 8;

// Sutherland–Hodgman against the half-space n·(y − p) ≥ offset. Returns the count kept.
inline int clip_to_halfspace(const Vec3 *in, int count, const Vec3 &p, const Vec3 &n, double offset, Vec3 *out,
                             int capacity) {
  int m = 0;
  for (int k = 0; k < count; ++k) {
    const Vec3 &a = in[k], &b = in[(k + 1) % count];
    const double da = n.dot(a - p) - offset, db = n.dot(b - p) - offset;
    if (da >= 0 && m < capacity) out[m++] = a;
    if ((da >= 0) != (db >= 0) && m < capacity) out[m++] = a + (da / (da - db)) * (b - a);
  }
  return m;
}

// atan2(y, x) for y ≥ 0, to 1e-10 rad: the contour integral's inner loop, where libm's
// atan2 is most of the time. The ratio is reduced to |t| ≤ tan(π/8) (atan a = π/4 +
// atan((a − 1)/(a + 1))), where atan's odd Taylor series to t²¹ leaves |t|²³/23 < 1e-10.
inline double atan2_nonneg(double y, double x) {
  constexpr double kPi = 3.14159265358979323846;
  const double ax = std::abs(x);
  const double hi = std::max(ax, y), lo = std::min(ax, y);
  if (!(hi > 0)) return 0;
  double a = lo / hi, base = 0;
  if (a > 0.41421356237309504880) {  // tan(π/8)
    a = (a - 1) / (a + 1);
    base = 0.25 * kPi;
  }
  const double s = a * a;
  double p = 1.0 / 21;
  for (int k = 19; k >= 1; k -= 2) p = 1.0 / k - s * p;
  double r = base + a * p;
  if (y > ax) r = 0.5 * kPi - r;
  return x < 0 ? kPi - r : r;
}

// Lambert's contour integral for a polygon wholly in p's front half-space and facing p:
// F = 1/(2π) Σ_k β_k n·(R_k × R_{k+1}) / |R_k × R_{k+1}|, β_k = ∠(R_k, R_{k+1}), taken with
// atan2 (stable at all angles) and the sign that makes a polygon counter-clockwise about its
// own normal (facing p) positive.
inline double contour_integral(const Vec3 &p, const Vec3 &n, const Vec3 *poly, int count) {
  double sum = 0;
  Vec3 a = poly[count - 1] - p;
  for (int k = 0; k < count; ++k) {
    const Vec3 b = poly[k] - p;
    const Vec3 c = a.cross(b);
    const double cn = c.norm(), d = a.dot(b);
    if (cn > 1e-14 * std::sqrt(a.squaredNorm() * b.squaredNorm())) {
      sum += atan2_nonneg(cn, d) / cn * n.dot(c);
    } else if (d > 0) {
      sum += n.dot(c) / d;  // β → |c|/d as the edge lines up with p (off its end)
    }
    // Else p lies on the edge itself: a set of measure zero for the sampled receivers.
    a = b;
  }
  return std::max(0.0, -kInv2Pi * sum);
}

// Point-to-triangle form factor (unoccluded) for the hot loop: 0 when p is behind the
// triangle's plane; the triangle is clipped to p's tangent half-space with a tiny offset so
// that no clipped edge passes through p.
inline double point_to_triangle(const Vec3 &p, const Vec3 &n, const Vec3 *tri, const Vec3 &tri_normal,
                                double offset) {
  if (tri_normal.dot(p - tri[0]) <= 0) return 0;
  const double h0 = n.dot(tri[0] - p), h1 = n.dot(tri[1] - p), h2 = n.dot(tri[2] - p);
  if (h0 >= offset && h1 >= offset && h2 >= offset) return contour_integral(p, n, tri, 3);
  Vec3 clipped[kMaxClipped];
  const int m = clip_to_halfspace(tri, 3, p, n, offset, clipped, kMaxClipped);
  return m < 3 ? 0.0 : contour_integral(p, n, clipped, m);
}

// A piece of the receiver with its share of the integral ∫ F(x → A_j) dA_x (m²). Left
// uninitialised (ReceiverIntegral writes every leaf it hands out).
struct Leaf {
  Vec3 v[3];
  double area, q;  // m², m²
};

// Adaptive receiver integral (see kAbsTol): returns ∫_P F(x → Q) dA_x / A_P, and the pieces.
// About 750 KB: allocate one per thread, on the heap.
class ReceiverIntegral {
public:
  // User-provided, so that make_unique leaves the scratch arrays uninitialised: zeroing
  // 750 KB for each row of form factors took a quarter of a small scene's form-factor time
  // (and, under AddressSanitizer, an mmap and a page fault per page for each row). Both
  // arrays are written before they are read.
  ReceiverIntegral() {}

  // `min_depth` (≥ 1): levels refined whatever the estimates say. One level gives the error
  // estimate; touching pairs take two, as their integrand peaks at a shared corner that the
  // first points may all miss.
  template <class F>
  double integrate(const Vec3 *tri, double area, int min_depth, F &&f) {
    leaves_ = 0;
    auto q3 = [&](const Vec3 &a, const Vec3 &b, const Vec3 &c, double ar) {
      return ar / 3.0 * (f((4.0 * a + b + c) / 6.0) + f((a + 4.0 * b + c) / 6.0) + f((a + b + 4.0 * c) / 6.0));
    };
    const double root = q3(tri[0], tri[1], tri[2], area);
    const double tol = (kAbsTol + kRelTol * root / area) * area;
    int top = 0;
    stack_[top++] = {{tri[0], tri[1], tri[2]}, area, root, 0};
    double total = 0;
    while (top > 0) {
      const Pending t = stack_[--top];
      const Vec3 m01 = 0.5 * (t.v[0] + t.v[1]), m12 = 0.5 * (t.v[1] + t.v[2]), m20 = 0.5 * (t.v[2] + t.v[0]);
      const Vec3 kids[4][3] = {{t.v[0], m01, m20}, {m01, t.v[1], m12}, {m20, m12, t.v[2]}, {m12, m20, m01}};
      const double ka = 0.25 * t.area;
      double kq[4], sum = 0;
      for (int k = 0; k < 4; ++k) sum += kq[k] = q3(kids[k][0], kids[k][1], kids[k][2], ka);
      // Every pending piece ends as at least one leaf: leaves_ + top never exceeds the
      // capacity. Out of room, a piece keeps its own three-point estimate.
      const bool room = leaves_ + top + 4 <= kMaxLeaves;
      const bool done = (t.depth + 1 >= min_depth && std::abs(sum - t.q) <= tol * (t.area / area)) ||
                        t.depth + 1 >= kMaxDepth || !room;
      if (!room) {
        add_leaf(t.v[0], t.v[1], t.v[2], t.area, t.q);
        total += t.q;
        continue;
      }
      for (int k = 0; k < 4; ++k) {
        if (done) {
          add_leaf(kids[k][0], kids[k][1], kids[k][2], ka, kq[k]);
          total += kq[k];
        } else {
          stack_[top++] = {{kids[k][0], kids[k][1], kids[k][2]}, ka, kq[k], t.depth + 1};
        }
      }
    }
    return total / area;
  }

  int leaves() const { return leaves_; }
  const Leaf &leaf(int k) const { return leaf_[k]; }

private:
  struct Pending {
    Vec3 v[3];
    double area, q;
    int depth;
  };
  void add_leaf(const Vec3 &a, const Vec3 &b, const Vec3 &c, double area, double q) {
    Leaf &l = leaf_[leaves_++];
    l.v[0] = a;
    l.v[1] = b;
    l.v[2] = c;
    l.area = area;
    l.q = std::max(0.0, q);
  }
  Pending stack_[kMaxLeaves];
  Leaf leaf_[kMaxLeaves];
  int leaves_ = 0;
};

// A triangle laid out for the hot loop: a patch, or an element below one.
struct Tri {
  Vec3 v[3];
  Vec3 q[3];  // the degree-2 interior rule: (2/3, 1/6, 1/6) and its rotations
  Vec3 normal, centroid;
  double area = 0;
  double radius2 = 0;  // squared bounding radius about the centroid
  double radius = 0;

  static Tri make(const Vec3 *corners, const Vec3 &unit_normal, double area_m2) {
    Tri d;
    for (int k = 0; k < 3; ++k) d.v[k] = corners[k];
    for (int k = 0; k < 3; ++k) d.q[k] = (4.0 * corners[k] + corners[(k + 1) % 3] + corners[(k + 2) % 3]) / 6.0;
    d.normal = unit_normal;
    d.centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
    d.area = area_m2;
    for (int k = 0; k < 3; ++k) d.radius2 = std::max(d.radius2, (corners[k] - d.centroid).squaredNorm());
    d.radius = std::sqrt(d.radius2);
    return d;
  }
};

// Heights of a triangle's corners above a plane through c with normal n: (min, max).
inline std::pair<double, double> heights(const Vec3 *v, const Vec3 &c, const Vec3 &n) {
  const double a = n.dot(v[0] - c), b = n.dot(v[1] - c), d = n.dot(v[2] - c);
  return {std::min({a, b, d}), std::max({a, b, d})};
}

// Unoccluded far-field estimate: cosθi cosθj A_j / (π r²) on the 3 × 3 product of the
// degree-2 rules of both triangles.
inline double far_kernel(const Tri &P, const Tri &Q) {
  double s = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const Vec3 d = Q.q[b] - P.q[a];
      const double r2 = d.squaredNorm();
      s += std::max(0.0, P.normal.dot(d)) * std::max(0.0, -Q.normal.dot(d)) / (r2 * r2);
    }
  return s * Q.area * kInvPi / 9.0;
}

// Rays for a pair whose unoccluded form factor is f (FormFactorSettings' adaptive budget).
inline int rays_for(const FormFactorSettings &s, double f_unoccluded) {
  const int full = std::clamp(s.rays_per_pair, 1, kMaxRays);
  if (!(s.full_rays_form_factor > 0)) return full;
  const double want = std::ceil(full * f_unoccluded / s.full_rays_form_factor);
  const int lo = std::clamp(s.min_rays_per_pair, 1, full);
  return want >= full ? full : std::max(lo, int(want));
}

// How the pairs of a row (or of any set) were treated, for the diagnostics.
struct PairStats {
  std::uint64_t rays = 0, evaluated = 0, far = 0, analytic = 0, unoccludable = 0, penumbra = 0;
  void operator+=(const PairStats &o) {
    rays += o.rays;
    evaluated += o.evaluated;
    far += o.far;
    analytic += o.analytic;
    unoccludable += o.unoccludable;
    penumbra += o.penumbra;
  }
};

// One pair's estimate, with what the hierarchical oracle needs to judge it.
struct PairEstimate {
  float f = 0;              // F_PQ with visibility (receiver P)
  double f_unoccluded = 0;  // F_PQ without it
  bool front = false;       // the two face each other (else f = 0 and nothing else is set)
  bool far = false;         // the 3 × 3 point rule was used (else the contour integral, and
                            // `quad` holds the receiver's pieces)
  int rays_cast = 0, rays_seen = 0;
};

// F_PQ for one pair of triangles: receiver P, source Q. The whole sample pattern comes from
// `seed`, so the value does not depend on who asks for it. `occ` (may be null) is the
// occluder state of P (occ_of_source false) or of Q (true); its capsule test is symmetric
// when given the other triangle of the pair. `quad`: scratch for the receiver pieces.
PairEstimate estimate_pair(const Tri &P, const Tri &Q, std::uint64_t seed, const FormFactorSettings &s,
                           const RayEngine &engine, double coplanar_tolerance, const OccluderSet::Row *occ,
                           bool occ_of_source, ReceiverIntegral &quad, PairStats &st);

// The seed of the rays from a measurement point (identified by `salt`) to triangle `key`.
inline std::uint64_t point_seed(std::uint64_t salt, std::uint64_t key, std::uint64_t seed) {
  return detail::hash3(salt ^ 0x9f1e2d3c4b5a6978ull, key, seed);
}

// Form factor from a differential receiver at p (unit normal n) to triangle Q, with
// visibility: the analytic contour integral times the visible share of rays aimed uniformly
// in Q's solid angle. `rays_cast` returns the rays it took.
double point_to_triangle_visible(const Vec3 &p, const Vec3 &n, const Tri &Q, std::uint64_t seed,
                                 const FormFactorSettings &s, const RayEngine &engine, int *rays_cast);

}  // namespace lw::ff
