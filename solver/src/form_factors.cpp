// Form factors with visibility: the analytic point-to-polygon contour integral integrated
// adaptively over the receiver (near pairs) or the point kernel on a 3 × 3 rule (far pairs),
// times a visible fraction from an adaptive number of rays. docs/form-factors.md has the
// formulas and the reasons.
#include "lightwell/form_factors.h"

#include "ff_kernels.h"

#include "lightwell/progress.h"
#include "lw_parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace lw {

using namespace ff;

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
  std::vector<Tri> p;
  double coplanar_tolerance = 0;  // heights below this count as in-plane (m)
  OccluderSet occluders;
  std::atomic<std::uint64_t> rays{0};
};

namespace {
using RowStats = PairStats;
}  // namespace

FormFactors::FormFactors(const PatchMesh &mesh, const RayEngine &rays, FormFactorSettings settings)
    : mesh_(mesh), rays_(rays), settings_(settings), cache_(std::make_shared<Cache>()) {
  Cache &c = *cache_;
  c.p.resize(mesh.size());
  for (std::size_t i = 0; i < mesh.size(); ++i) c.p[i] = Tri::make(mesh[i].v, mesh[i].normal, mesh[i].area_m2);
  c.coplanar_tolerance = 1e-7 * rays.scene_diagonal_m();
  if (settings_.cull_unoccludable) c.occluders = OccluderSet(mesh, c.coplanar_tolerance, rays.epsilon_m());
}

std::size_t FormFactors::size() const { return mesh_.size(); }
std::uint64_t FormFactors::rays_cast() const { return cache_->rays.load(); }

PairEstimate ff::estimate_pair(const Tri &P, const Tri &Q, std::uint64_t seed, const FormFactorSettings &s,
                               const RayEngine &engine, double coplanar_tolerance, const OccluderSet::Row *occ,
                               bool occ_of_source, ReceiverIntegral &quad, PairStats &st) {
  PairEstimate out;
  const double tol = coplanar_tolerance;
  const double far_ratio = s.far_field_ratio;
  Vec3 org[kMaxRays], dst[kMaxRays];
  float vis[kMaxRays];
  double wgt[kMaxRays];
  {
    const Vec3 r = Q.centroid - P.centroid;
    // Quick rejection by bounding radius, then the exact corner tests.
    if (P.normal.dot(r) < -Q.radius || Q.normal.dot(r) > P.radius) return out;
    const auto [jmin, jmax] = heights(Q.v, P.centroid, P.normal);  // j above i's plane
    if (jmax <= tol) return out;  // j behind or in i's plane
    const auto [imin, imax] = heights(P.v, Q.centroid, Q.normal);  // i above j's plane
    if (imax <= tol) return out;
    ++st.evaluated;
    out.front = true;
    // Strictly on both sides (a corner merely touching the plane does not count).
    const bool straddle = jmin < -tol || imin < -tol;
    const double r2 = r.squaredNorm();
    const double rad2 = std::max(P.radius2, Q.radius2);
    const bool far = !straddle && r2 > far_ratio * rad2;
    const double offset = 1e-9 * Q.radius;

    out.far = far;
    detail::Rng rng(seed);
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
    out.f_unoccluded = f_unocc;
    if (!(f_unocc > 0)) return out;

    const Tri &other = occ_of_source ? P : Q;
    if (occ && occ->unoccludable(other.centroid, other.radius, other.normal)) {
      ++st.unoccludable;
      out.f = float(f_unocc);
      return out;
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
      const int seen = engine.visibility_many(org, P.normal, dst, Q.normal, m, vis);
      st.rays += std::uint64_t(m);
      out.rays_cast += m;
      out.rays_seen += seen;
      for (int t = 0; t < m; ++t) {
        wsum += wgt[t];
        wvis += double(vis[t]) * wgt[t];
      }
      return std::pair<int, int>(seen, m);
    };
    const int nr = rays_for(s, f_unocc);
    auto [seen, cast] = batch(nr);
    // No ray carried weight: every sample fell where the kernel vanishes (a pair straddling
    // a plane, whose small front part the few rays missed). Taking such a pair as wholly
    // visible let light through walls; it gets more rays, and counts as hidden if even
    // kMaxRays find none of its front part.
    for (int tried = nr; !(wsum > 0) && tried < kMaxRays;) {
      const int more = std::min(kMaxRays - tried, std::max(nr, 8));
      std::tie(seen, cast) = batch(more);
      tried += more;
    }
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
    const double vis_fraction = wsum > 0 ? wvis / wsum : 0.0;
    out.f = float(f_unocc * vis_fraction);
    return out;
  }
}

namespace {

// F_ij for one pair of patches: receiver i, source j, the pattern seeded by hash(i, j, seed)
// so that the value does not depend on which row or column asks for it. `quad`: scratch for
// the receiver pieces (about 750 KB, so the caller allocates it once per row or column, on
// the heap).
float pair_form_factor(const FormFactors::Cache &c, const RayEngine &engine, const FormFactorSettings &s, int i,
                       int j, const OccluderSet::Row &occ, bool occ_of_source, ReceiverIntegral &quad,
                       RowStats &st) {
  if (j == i) return 0.0f;
  const std::uint64_t seed = detail::hash3(std::uint64_t(i), std::uint64_t(j), s.seed);
  return estimate_pair(c.p[std::size_t(i)], c.p[std::size_t(j)], seed, s, engine, c.coplanar_tolerance, &occ,
                       occ_of_source, quad, st)
      .f;
}


// One row: out[j] = F_ij.
void compute_row(const FormFactors::Cache &c, const RayEngine &engine, const FormFactorSettings &s, int i,
                 float *out, RowStats &st) {
  const Tri &P = c.p[i];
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
  const Tri &Q = c.p[std::size_t(i)];
  const OccluderSet::Row occ = c.occluders.row(Q.centroid, Q.radius, Q.normal);
  RowStats st;
  const auto quad = std::make_unique<ReceiverIntegral>();
  for (int j = 0, n = int(size()); j < n; ++j)
    out[std::size_t(j)] = pair_form_factor(c, rays_, settings_, j, i, occ, true, *quad, st);
  cache_->rays += st.rays;
}

double ff::point_to_triangle_visible(const Vec3 &p, const Vec3 &n, const Tri &Q, std::uint64_t seed,
                                    const FormFactorSettings &s, const RayEngine &engine, int *rays_cast) {
  *rays_cast = 0;
  const double f = point_to_triangle(p, n, Q.v, Q.normal, 1e-9 * Q.radius);
  if (!(f > 0)) return 0;
  // Rays to points of Q uniform in the solid angle it subtends from p (stratified),
  // weighted by cosθ at p: the visible fraction weighted as the form factor is.
  detail::Rng rng(seed);
  const int nr = rays_for(s, f);
  const double tu = rng.uniform(), tv = rng.uniform();
  Vec3 org[kMaxRays], dst[kMaxRays];
  double wgt[kMaxRays];
  float vis[kMaxRays];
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
  if (m == 0) {  // Q all but edge-on: aim at its centroid
    org[0] = p;
    dst[0] = Q.centroid;
    wgt[0] = 1;
    m = 1;
  }
  engine.visibility_many(org, n, dst, Q.normal, m, vis);
  *rays_cast = m;
  double wsum = 0, wvis = 0;
  for (int k = 0; k < m; ++k) {
    wsum += wgt[k];
    wvis += double(vis[k]) * wgt[k];
  }
  return wsum > 0 ? f * wvis / wsum : f;
}

double FormFactors::point_to_patch(const Vec3 &p, const Vec3 &n, int j, std::uint64_t salt) const {
  if (j < 0 || std::size_t(j) >= size())
    throw std::out_of_range("FormFactors::point_to_patch: patch index out of range");
  int cast = 0;
  const double f = point_to_triangle_visible(p, n, cache_->p[std::size_t(j)], point_seed(salt, std::uint64_t(j), settings_.seed),
                                             settings_, rays_, &cast);
  cache_->rays += std::uint64_t(cast);
  return f;
}

std::vector<float> FormFactors::dense_matrix(FormFactorDiagnostics *diag) const {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = size();
  std::vector<float> F(n * n, 0.0f);
  tbb::combinable<RowStats> stats;
  Progress progress("form factors", n);
  lw::par::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const tbb::blocked_range<std::size_t> &r) {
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
  // Per row, then summed in row order: the same bits whatever the threads' schedule.
  std::vector<double> row_sum(n, 0.0), row_error_sum(n, 0.0), row_error_max(n, 0.0);
  std::vector<std::uint64_t> row_pairs(n, 0);
  const double significant = 1.0 / double(n);
  lw::par::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const tbb::blocked_range<std::size_t> &r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      double s = 0, error_sum = 0, error_max = 0;
      std::uint64_t pairs = 0;
      const float *row = F.data() + i * n;
      const double ai = mesh[i].area_m2;
      for (std::size_t j = 0; j < n; ++j) {
        s += row[j];
        if (row[j] >= significant && j != i) {
          const double aij = ai * row[j], aji = mesh[j].area_m2 * F[j * n + i];
          const double e = std::abs(aij - aji) / aij;
          error_sum += e;
          error_max = std::max(error_max, e);
          ++pairs;
        }
      }
      row_sum[i] = s, row_error_sum[i] = error_sum, row_error_max[i] = error_max, row_pairs[i] = pairs;
    }
  });
  struct {
    double sum = 0, max = 0;
    std::uint64_t count = 0;
  } total;
  for (std::size_t i = 0; i < n; ++i) {
    total.sum += row_error_sum[i];
    total.max = std::max(total.max, row_error_max[i]);
    total.count += row_pairs[i];
  }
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
