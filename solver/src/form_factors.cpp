// Form factors with visibility: the analytic point-to-polygon contour integral integrated
// adaptively over the receiver (near pairs) or the point kernel on a 3 × 3 rule (far pairs),
// times a visible fraction from an adaptive number of rays. docs/form-factors.md has the
// formulas and the reasons.
#include "lightwell/form_factors.h"

#include "lightwell/progress.h"
#include "occluders.h"
#include "lightwell/sampling.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace lw {

namespace {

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
int clip_to_halfspace(const Vec3 *in, int count, const Vec3 &p, const Vec3 &n, double offset, Vec3 *out,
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

// Lambert's contour integral for a polygon wholly in p's front half-space and facing p:
// F = 1/(2π) Σ_k β_k n·(R_k × R_{k+1}) / |R_k × R_{k+1}|, β_k = ∠(R_k, R_{k+1}), taken with
// atan2 (stable at all angles) and the sign that makes a polygon counter-clockwise about its
// own normal (facing p) positive.
double contour_integral(const Vec3 &p, const Vec3 &n, const Vec3 *poly, int count) {
  double sum = 0;
  Vec3 a = poly[count - 1] - p;
  for (int k = 0; k < count; ++k) {
    const Vec3 b = poly[k] - p;
    const Vec3 c = a.cross(b);
    const double cn = c.norm(), d = a.dot(b);
    if (cn > 1e-14 * std::sqrt(a.squaredNorm() * b.squaredNorm())) {
      sum += std::atan2(cn, d) / cn * n.dot(c);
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
double point_to_triangle(const Vec3 &p, const Vec3 &n, const Vec3 *tri, const Vec3 &tri_normal, double offset) {
  if (tri_normal.dot(p - tri[0]) <= 0) return 0;
  const double h0 = n.dot(tri[0] - p), h1 = n.dot(tri[1] - p), h2 = n.dot(tri[2] - p);
  if (h0 >= offset && h1 >= offset && h2 >= offset) return contour_integral(p, n, tri, 3);
  Vec3 clipped[kMaxClipped];
  const int m = clip_to_halfspace(tri, 3, p, n, offset, clipped, kMaxClipped);
  return m < 3 ? 0.0 : contour_integral(p, n, clipped, m);
}

// A piece of the receiver with its share of the integral ∫ F(x → A_j) dA_x (m²).
struct Leaf {
  Vec3 v[3];
  double area = 0, q = 0;
};

// Adaptive receiver integral (see kAbsTol): returns ∫_P F(x → Q) dA_x / A_P, and the pieces.
class ReceiverIntegral {
public:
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

}  // namespace

double point_to_polygon(const Vec3 &p, const Vec3 &n, const Vec3 *poly, int count) {
  if (count < 3) return 0;
  // Newell's normal: the polygon's own orientation and size.
  Vec3 pn = Vec3::Zero();
  double size2 = 0;
  for (int k = 0; k < count; ++k) {
    const Vec3 &a = poly[k], &b = poly[(k + 1) % count];
    pn += a.cross(b);
    size2 = std::max(size2, (b - a).squaredNorm());
  }
  if (!(pn.squaredNorm() > 0)) return 0;
  pn.normalize();
  if (pn.dot(p - poly[0]) <= 0) return 0;  // p sees the back, or lies in the plane
  const double offset = 1e-9 * std::sqrt(size2);
  std::vector<Vec3> clipped(std::size_t(count) + 1);
  const int m = clip_to_halfspace(poly, count, p, n, offset, clipped.data(), count + 1);
  if (m < 3) return 0;
  return contour_integral(p, n, clipped.data(), m);
}

// ---------------------------------------------------------------------------------------

struct FormFactors::Cache {
  struct PatchData {
    Vec3 v[3];
    Vec3 q[3];  // the degree-2 interior rule: (2/3, 1/6, 1/6) and its rotations
    Vec3 normal, centroid;
    double area = 0;
    double radius2 = 0;  // squared bounding radius about the centroid
    double radius = 0;
  };
  std::vector<PatchData> p;
  double coplanar_tolerance = 0;  // heights below this count as in-plane (m)
  OccluderSet occluders;
  std::atomic<std::uint64_t> rays{0};
};

namespace {

struct RowStats {
  std::uint64_t rays = 0, evaluated = 0, far = 0, analytic = 0, unoccludable = 0, penumbra = 0;
  void operator+=(const RowStats &o) {
    rays += o.rays;
    evaluated += o.evaluated;
    far += o.far;
    analytic += o.analytic;
    unoccludable += o.unoccludable;
    penumbra += o.penumbra;
  }
};

int rays_for(const FormFactorSettings &s, double f_unoccluded) {
  const int full = std::clamp(s.rays_per_pair, 1, kMaxRays);
  if (!(s.full_rays_form_factor > 0)) return full;
  const double want = std::ceil(full * f_unoccluded / s.full_rays_form_factor);
  const int lo = std::clamp(s.min_rays_per_pair, 1, full);
  return want >= full ? full : std::max(lo, int(want));
}

using PatchData = FormFactors::Cache::PatchData;

// Heights of a triangle's corners above a plane through c with normal n: (min, max).
inline std::pair<double, double> heights(const Vec3 *v, const Vec3 &c, const Vec3 &n) {
  const double a = n.dot(v[0] - c), b = n.dot(v[1] - c), d = n.dot(v[2] - c);
  return {std::min({a, b, d}), std::max({a, b, d})};
}

// Unoccluded far-field estimate: cosθi cosθj A_j / (π r²) on the 3 × 3 product of the
// degree-2 rules of both triangles.
inline double far_kernel(const PatchData &P, const PatchData &Q) {
  double s = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const Vec3 d = Q.q[b] - P.q[a];
      const double r2 = d.squaredNorm();
      s += std::max(0.0, P.normal.dot(d)) * std::max(0.0, -Q.normal.dot(d)) / (r2 * r2);
    }
  return s * Q.area * kInvPi / 9.0;
}

}  // namespace

FormFactors::FormFactors(const PatchMesh &mesh, const RayEngine &rays, FormFactorSettings settings)
    : mesh_(mesh), rays_(rays), settings_(settings), cache_(std::make_shared<Cache>()) {
  Cache &c = *cache_;
  c.p.resize(mesh.size());
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    const Patch &src = mesh[i];
    PatchData &d = c.p[i];
    for (int k = 0; k < 3; ++k) d.v[k] = src.v[k];
    for (int k = 0; k < 3; ++k)
      d.q[k] = (4.0 * src.v[k] + src.v[(k + 1) % 3] + src.v[(k + 2) % 3]) / 6.0;
    d.normal = src.normal;
    d.centroid = (src.v[0] + src.v[1] + src.v[2]) / 3.0;
    d.area = src.area_m2;
    for (int k = 0; k < 3; ++k) d.radius2 = std::max(d.radius2, (src.v[k] - d.centroid).squaredNorm());
    d.radius = std::sqrt(d.radius2);
  }
  c.coplanar_tolerance = 1e-7 * rays.scene_diagonal_m();
  if (settings_.cull_unoccludable) c.occluders = OccluderSet(mesh, c.coplanar_tolerance, rays.epsilon_m());
}

std::size_t FormFactors::size() const { return mesh_.size(); }
std::uint64_t FormFactors::rays_cast() const { return cache_->rays.load(); }

namespace {

// F_ij for one pair: receiver i, source j. The whole pattern comes from hash(i, j, seed),
// so the value does not depend on which row or column asks for it. `occ` is the occluder
// state of i (occ_of_source false) or of j (true); its capsule test is symmetric when given
// the other patch of the pair. `quad`: scratch for the receiver pieces (about 750 KB, so
// the caller allocates it once per row or column, on the heap).
float pair_form_factor(const FormFactors::Cache &c, const RayEngine &engine, const FormFactorSettings &s, int i,
                       int j, const OccluderSet::Row &occ, bool occ_of_source, ReceiverIntegral &quad,
                       RowStats &st) {
  if (j == i) return 0.0f;
  const PatchData &P = c.p[i];
  const double tol = c.coplanar_tolerance;
  const double far_ratio = s.far_field_ratio;
  Vec3 org[kMaxRays], dst[kMaxRays];
  unsigned char vis[kMaxRays];
  double wgt[kMaxRays];
  {
    const PatchData &Q = c.p[j];
    const Vec3 r = Q.centroid - P.centroid;
    // Quick rejection by bounding radius, then the exact corner tests.
    if (P.normal.dot(r) < -Q.radius || Q.normal.dot(r) > P.radius) return 0.0f;
    const auto [jmin, jmax] = heights(Q.v, P.centroid, P.normal);  // j above i's plane
    if (jmax <= tol) return 0.0f;  // j behind or in i's plane
    const auto [imin, imax] = heights(P.v, Q.centroid, Q.normal);  // i above j's plane
    if (imax <= tol) return 0.0f;
    ++st.evaluated;
    // Strictly on both sides (a corner merely touching the plane does not count).
    const bool straddle = jmin < -tol || imin < -tol;
    const double r2 = r.squaredNorm();
    const double rad2 = std::max(P.radius2, Q.radius2);
    const bool far = !straddle && r2 > far_ratio * rad2;
    const double offset = 1e-9 * Q.radius;

    detail::Rng rng(detail::hash3(std::uint64_t(i), std::uint64_t(j), s.seed));
    double f_unocc = 0;
    if (far) {
      ++st.far;
      f_unocc = far_kernel(P, Q);
    } else {
      ++st.analytic;
      const int min_depth = r2 < kTouchRatio * rad2 ? 2 : 1;
      f_unocc = quad.integrate(P.v, P.area, min_depth, [&](const Vec3 &x) {
        return point_to_triangle(x, P.normal, Q.v, Q.normal, offset);
      });
    }
    if (!(f_unocc > 0)) return 0.0f;

    const PatchData &other = occ_of_source ? P : Q;
    if (occ.unoccludable(other.centroid, other.radius, other.normal)) {
      ++st.unoccludable;
      return float(f_unocc);
    }

    // One batch of nr stratified rays: adds to the (weighted) visible and total counts.
    double wvis = 0, wsum = 0;
    auto batch = [&](int nr) {
      const double ru = rng.uniform(), rv = rng.uniform(), tu = rng.uniform(), tv = rng.uniform();
      int m = 0;
      // Each ray is weighted by the kernel cosθi cosθj / r² of its two ends (over its
      // origin's sampling density), and the visible fraction is the weighted mean: the
      // ratio ∫∫ k V / ∫∫ k that the estimator F = F_unoccluded × fraction needs, also
      // where the kernel varies across large or close patches.
      auto kernel = [&](const Vec3 &x, const Vec3 &y) {
        const Vec3 d = y - x;
        const double r2 = d.squaredNorm();
        return std::max(0.0, P.normal.dot(d)) * std::max(0.0, -Q.normal.dot(d)) / (r2 * r2);
      };
      if (far) {
        for (int k = 0; k < nr; ++k) {
          org[m] = detail::hammersley_on_triangle(P.v, k, nr, ru, rv);
          dst[m] = detail::hammersley_on_triangle(Q.v, nr - 1 - k, nr, tu, tv);
          wgt[m] = kernel(org[m], dst[m]);
          if (wgt[m] > 0) ++m;
        }
      } else {
        // Ray origins: a receiver piece drawn in proportion to its share of the integral
        // (systematic sampling, one random offset), then a uniform point in it; the
        // piece's density (its share over its area) divides the weight. Targets: uniform
        // in the solid angle that j subtends from the origin, so that the kernel's 1/r²
        // and cosθj (wild for close patches) are sampled, not weighted; the weight keeps
        // cosθi only. Where that is inaccurate (tiny solid angle), uniform in area with
        // the whole kernel as weight.
        const int nl = quad.leaves();
        double total = 0;
        for (int l = 0; l < nl; ++l) total += quad.leaf(l).q;
        const double step = total / nr;
        double next = ru * step, cum = 0;
        int l = 0;
        for (int t = 0; t < nr; ++t, next += step) {
          while (l < nl - 1 && cum + quad.leaf(l).q <= next) cum += quad.leaf(l++).q;
          const Leaf &lf = quad.leaf(l);
          const Vec3 x = detail::square_to_triangle(lf.v[0], lf.v[1], lf.v[2], rng.uniform(), rng.uniform());
          if (Q.normal.dot(x - Q.v[0]) <= 0) continue;  // x sees j's back: weight 0
          double su = (t + 0.5) / nr + tu, sv = detail::radical_inverse2(std::uint32_t(t)) + tv;
          su -= std::floor(su);
          sv -= std::floor(sv);
          Vec3 y;
          double omega = 0, w = 0;
          if (detail::sample_spherical_triangle(x, Q.v, Q.normal, su, sv, &y, &omega)) {
            w = std::max(0.0, P.normal.dot((y - x).normalized())) * omega;
          } else {
            y = detail::square_to_triangle(Q.v[0], Q.v[1], Q.v[2], su, sv);
            w = kernel(x, y) * Q.area;
          }
          w *= lf.area / std::max(lf.q, 1e-300);
          if (!(w > 0)) continue;  // y behind x's tangent plane: no ray
          org[m] = x;
          dst[m] = y;
          wgt[m++] = w;
        }
      }
      const int seen = engine.visible_many(org, P.normal, dst, Q.normal, m, vis);
      st.rays += std::uint64_t(m);
      for (int t = 0; t < m; ++t) {
        wsum += wgt[t];
        wvis += vis[t] ? wgt[t] : 0.0;
      }
      return std::pair<int, int>(seen, m);
    };
    const int nr = rays_for(s, f_unocc);
    const auto [seen, cast] = batch(nr);
    // Penumbra: the first rays disagree, so the visible fraction is what the estimate
    // hinges on; such pairs get more rays, in proportion to their form factor.
    if (seen > 0 && seen < cast && s.penumbra_rays_form_factor > 0) {
      const double want = std::ceil(std::clamp(s.rays_per_pair, 1, kMaxRays) * f_unocc / s.penumbra_rays_form_factor);
      const int more = int(std::min<double>(kMaxRays, want)) - cast;
      if (more > 0) {
        ++st.penumbra;
        batch(more);
      }
    }
    const double vis_fraction = wsum > 0 ? wvis / wsum : 1.0;
    return float(f_unocc * vis_fraction);
  }
}

// One row: out[j] = F_ij.
void compute_row(const FormFactors::Cache &c, const RayEngine &engine, const FormFactorSettings &s, int i,
                 float *out, RowStats &st) {
  const PatchData &P = c.p[i];
  const OccluderSet::Row occ = c.occluders.row(P.centroid, P.radius, P.normal);
  const auto quad = std::make_unique<ReceiverIntegral>();
  for (int j = 0, n = int(c.p.size()); j < n; ++j) out[j] = pair_form_factor(c, engine, s, i, j, occ, false, *quad, st);
}

}  // namespace

void FormFactors::row(int i, std::vector<float> &out) const {
  if (i < 0 || std::size_t(i) >= size()) throw std::out_of_range("FormFactors::row: patch index out of range");
  out.assign(size(), 0.0f);
  RowStats st;
  compute_row(*cache_, rays_, settings_, i, out.data(), st);
  cache_->rays += st.rays;
}

void FormFactors::column(int i, std::vector<float> &out) const {
  if (i < 0 || std::size_t(i) >= size()) throw std::out_of_range("FormFactors::column: patch index out of range");
  out.assign(size(), 0.0f);
  const Cache &c = *cache_;
  const PatchData &Q = c.p[std::size_t(i)];
  const OccluderSet::Row occ = c.occluders.row(Q.centroid, Q.radius, Q.normal);
  RowStats st;
  const auto quad = std::make_unique<ReceiverIntegral>();
  for (int j = 0, n = int(size()); j < n; ++j)
    out[std::size_t(j)] = pair_form_factor(c, rays_, settings_, j, i, occ, true, *quad, st);
  cache_->rays += st.rays;
}

double FormFactors::point_to_patch(const Vec3 &p, const Vec3 &n, int j, std::uint64_t salt) const {
  if (j < 0 || std::size_t(j) >= size())
    throw std::out_of_range("FormFactors::point_to_patch: patch index out of range");
  const PatchData &Q = cache_->p[std::size_t(j)];
  const double f = point_to_triangle(p, n, Q.v, Q.normal, 1e-9 * Q.radius);
  if (!(f > 0)) return 0;
  // Rays to points of j uniform in the solid angle it subtends from p (stratified),
  // weighted by cosθ at p: the visible fraction weighted as the form factor is.
  detail::Rng rng(detail::hash3(salt ^ 0x9f1e2d3c4b5a6978ull, std::uint64_t(j), settings_.seed));
  const int nr = rays_for(settings_, f);
  const double tu = rng.uniform(), tv = rng.uniform();
  Vec3 org[kMaxRays], dst[kMaxRays];
  double wgt[kMaxRays];
  unsigned char vis[kMaxRays];
  int m = 0;
  for (int k = 0; k < nr; ++k) {
    double su = (k + 0.5) / nr + tu, sv = detail::radical_inverse2(std::uint32_t(k)) + tv;
    su -= std::floor(su);
    sv -= std::floor(sv);
    Vec3 y;
    double omega = 0, w = 0;
    if (detail::sample_spherical_triangle(p, Q.v, Q.normal, su, sv, &y, &omega)) {
      w = std::max(0.0, n.dot((y - p).normalized()));
    } else {
      y = detail::square_to_triangle(Q.v[0], Q.v[1], Q.v[2], su, sv);
      const Vec3 d = y - p;
      const double r2 = d.squaredNorm();
      w = std::max(0.0, n.dot(d)) * std::max(0.0, -Q.normal.dot(d)) / (r2 * r2);
    }
    if (!(w > 0)) continue;
    org[m] = p;
    dst[m] = y;
    wgt[m++] = w;
  }
  if (m == 0) {  // j all but edge-on: aim at its centroid
    org[0] = p;
    dst[0] = Q.centroid;
    wgt[0] = 1;
    m = 1;
  }
  rays_.visible_many(org, n, dst, Q.normal, m, vis);
  cache_->rays += std::uint64_t(m);
  double wsum = 0, wvis = 0;
  for (int k = 0; k < m; ++k) {
    wsum += wgt[k];
    wvis += vis[k] ? wgt[k] : 0.0;
  }
  return wsum > 0 ? f * wvis / wsum : f;
}

std::vector<float> FormFactors::dense_matrix(FormFactorDiagnostics *diag) const {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = size();
  std::vector<float> F(n * n, 0.0f);
  tbb::combinable<RowStats> stats;
  Progress progress("form factors", n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const tbb::blocked_range<std::size_t> &r) {
    RowStats &st = stats.local();
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      RowStats row;
      compute_row(*cache_, rays_, settings_, int(i), F.data() + i * n, row);
      cache_->rays += row.rays;
      st += row;
      progress.add();
    }
  });
  progress.finish();
  if (diag) {
    RowStats total;
    stats.combine_each([&](const RowStats &s) { total += s; });
    *diag = diagnose(mesh_, F);
    diag->rays = total.rays;
    diag->pairs_evaluated = total.evaluated;
    diag->pairs_far = total.far;
    diag->pairs_analytic = total.analytic;
    diag->pairs_unoccludable = total.unoccludable;
    diag->pairs_penumbra = total.penumbra;
    diag->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return F;
}

FormFactorDiagnostics diagnose(const PatchMesh &mesh, const std::vector<float> &F) {
  const std::size_t n = mesh.size();
  if (F.size() != n * n) throw std::invalid_argument("diagnose: matrix size does not match the mesh");
  FormFactorDiagnostics d;
  if (n == 0) return d;
  std::vector<double> row_sum(n, 0.0);
  struct Rec {
    double sum = 0, max = 0;
    std::uint64_t count = 0;
  };
  tbb::combinable<Rec> rec;
  const double significant = 1.0 / double(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const tbb::blocked_range<std::size_t> &r) {
    Rec &local = rec.local();
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      double s = 0;
      const float *row = F.data() + i * n;
      const double ai = mesh[i].area_m2;
      for (std::size_t j = 0; j < n; ++j) {
        s += row[j];
        if (row[j] >= significant && j != i) {
          const double aij = ai * row[j], aji = mesh[j].area_m2 * F[j * n + i];
          const double e = std::abs(aij - aji) / aij;
          local.sum += e;
          local.max = std::max(local.max, e);
          ++local.count;
        }
      }
      row_sum[i] = s;
    }
  });
  Rec total;
  rec.combine_each([&](const Rec &x) {
    total.sum += x.sum;
    total.max = std::max(total.max, x.max);
    total.count += x.count;
  });
  d.row_sum_min = *std::min_element(row_sum.begin(), row_sum.end());
  d.row_sum_max = *std::max_element(row_sum.begin(), row_sum.end());
  double s = 0;
  for (double v : row_sum) s += v;
  d.row_sum_mean = s / double(n);
  d.reciprocity_pairs = total.count;
  d.reciprocity_error_mean = total.count ? total.sum / double(total.count) : 0.0;
  d.reciprocity_error_max = total.max;
  return d;
}

}  // namespace lw
