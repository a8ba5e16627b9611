// Links and their oracle (links.h, docs/hierarchical.md): how a pair of nodes is judged,
// split or accepted, and how its coefficients and visibility are estimated.
#include "links.h"

#include "ff_kernels.h"
#include "lw_parallel.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <random>

namespace lw::hr {

namespace {

// Kernel links need their bounding spheres this far apart: r ≥ kSeparation (ρ_a + ρ_b).
constexpr double kSeparation = 1.5;
// The remainder of the moment-corrected kernel, relative: kIntegral (s/r)⁴, s = ρ_a + ρ_b.
constexpr double kIntegral = 10;
// A partly hidden link spreads its mean visibility over the nodes it joins, lighting what
// its rays found in shadow: with a cluster on a side it may carry at most this share of ε,
// so that such links refine to the elements near shadow boundaries.
constexpr double kPartialShare = 0.05;
// Visibility rays of a kernel link: Φ/ε, within [kMinRays, kMaxRays] (see evaluate()); a set
// of n that agree may be off by Φ/(n + 2), so two suffice for Φ ≤ 4ε.
constexpr int kMinRays = 2;
// A penumbra's visible fraction from kPenumbraRays Φ/ε rays, at most kMaxPenumbraRays.
constexpr double kPenumbraRays = 16;
constexpr int kMaxPenumbraRays = 256;
constexpr int kMaxRays = 64;
// A pair dropped as hidden before it splits takes kHiddenRays Φ/ε rays a set, two sets, at
// most kMaxHiddenRays: see proven_hidden in evaluate().
constexpr double kHiddenRays = 4;
constexpr int kMaxHiddenRays = 256;
constexpr std::uint64_t kElementSalt = 0x656c656d656e7473ull;  // "elements"
constexpr std::uint64_t kKernelSalt = 0x6b65726e656c7321ull;   // "kernel!"
constexpr std::uint64_t kCutSalt = 0x6375742d70616972ull;      // "cut-pair"
// Samples per set for a pair that a plane cuts (see sample_cut in evaluate()).
constexpr int kCutSamples = 16;

using Clock = std::chrono::steady_clock;

// A node as the oracle sees it: its geometry, groups and current radiosity estimate.
struct View {
  NodeRef ref = 0;
  std::uint32_t id = kNone;  // kNone: an element that is not yet a node
  bool cluster = false, splittable = false;
  Vec3 centre{0, 0, 0};
  double radius = 0, area = 0;
  const Group *groups = nullptr;
  int ng = 0;
  Group own;  // an element that is not a node
  std::array<Vec3, 3> tri;
  Vec3 normal{0, 0, 1};
  double b[kMaxGroups] = {};  // mean radiosity of each group, Y (lm/m²)
  double tol = 1;             // the share of ε for links into it (Estimate::tolerance)
};

double longest_edge(const std::array<Vec3, 3> &t) {
  return std::max({(t[1] - t[0]).norm(), (t[2] - t[1]).norm(), (t[0] - t[2]).norm()});
}

}  // namespace

void RefineStats::operator+=(const RefineStats &o) {
  evaluated += o.evaluated;
  element_links += o.element_links;
  kernel_links += o.kernel_links;
  partial_links += o.partial_links;
  hidden += o.hidden;
  sampled_links += o.sampled_links;
  splits += o.splits;
  split_near += o.split_near;
  split_cut += o.split_cut;
  split_error += o.split_error;
  split_visibility += o.split_visibility;
  split_partial += o.split_partial;
  rays += o.rays;
  visibility_seconds += o.visibility_seconds;
}

namespace {

// Sample t on a side: an element uniformly in area; a cluster by radix descent over its
// children (every part tried before any twice), weighted by area over probability. Each end
// also gives its radiosity estimate (its patch's), which weighs a ray.
Vec3 point_on(const Hierarchy &h, const std::vector<double> &group_b, const View &v, std::uint64_t t, double u2,
              double u3, Vec3 *n, double *weight, double *b) {
  if (!v.cluster) {
    *n = v.normal;
    *weight = v.area;
    *b = v.b[0];
    return detail::square_to_triangle(v.tri[0], v.tri[1], v.tri[2], u2, u3);
  }
  std::uint32_t patch = 0;
  const Vec3 p = h.sample(v.id, t, u2, u3, n, weight, &patch);
  *b = group_b[h.node(patch).group_begin];
  return p;
}

// The two sides of a pair take the even and the odd bits of a sample's index, so that their
// parts pair up in every combination.
std::uint64_t bits(std::uint64_t t, int first) {
  std::uint64_t out = 0;
  for (int b = 0; b < 32; ++b) out |= ((t >> (2 * b + first)) & 1u) << b;
  return out;
}

}  // namespace

struct Refiner::Work {
  std::vector<std::pair<NodeRef, NodeRef>> pending;
  RefineOutput out;
  ff::ReceiverIntegral *quad = nullptr;
};

namespace {

// An accepted kernel link: its coefficients K_gh × vis, inline for one group each side.
void store(RefLink &l, const double (&K)[kMaxGroups][kMaxGroups], double vis, const View &va, const View &vb,
           Refiner::Work &w) {
  l.vis = float(vis);
  if (va.ng == 1 && vb.ng == 1) {
    l.k = float(K[0][0] * vis);
  } else {
    l.pool = std::uint32_t(w.out.pool.size());
    for (int g = 0; g < va.ng; ++g)
      for (int hh = 0; hh < vb.ng; ++hh) w.out.pool.push_back(float(K[g][hh] * vis));
  }
  w.out.links.push_back(l);
}

}  // namespace

namespace {

struct Scratch {
  std::unique_ptr<ff::ReceiverIntegral> quad = std::make_unique<ff::ReceiverIntegral>();
};

// The children of a node, as references.
void children_of(const Hierarchy &h, const View &v, std::vector<NodeRef> &out) {
  out.clear();
  if (v.cluster) {
    const Node &n = h.node(v.id);
    for (int k = 0; k < n.child_count; ++k) out.push_back(h.ref(h.child(n, k)));
  } else {
    for (int k = 0; k < 4; ++k) out.push_back(child_ref(v.ref, k));
  }
}

}  // namespace

Refiner::Refiner(const Hierarchy &h, const RayEngine &rays, const OracleSettings &s, const Estimate &estimate)
    : h_(h), rays_(rays), s_(s), group_b_(estimate.b), group_tol_(estimate.tolerance),
      coplanar_tolerance_(1e-7 * rays.scene_diagonal_m()) {
  if (s.form_factors.cull_unoccludable) {
    occluders_ = OccluderSet(h.mesh(), coplanar_tolerance_, rays.epsilon_m());
    convex_ = occluders_.enabled() && occluders_.occluder_count() == 0;
  }
}

namespace {

View make_view(const Hierarchy &h, const std::vector<double> &group_b, const std::vector<double> &group_tol,
               double min_element_m, NodeRef r) {
  View v;
  v.ref = r;
  if (is_cluster(r)) {
    v.id = std::uint32_t(r);
    const Node &n = h.node(v.id);
    v.cluster = true;
    v.splittable = true;
    v.centre = n.centre_m;
    v.radius = n.radius_m;
    v.area = n.area_m2;
    v.groups = &h.group(n.group_begin);
    v.ng = n.group_count;
    v.tol = 1;
    for (int k = 0; k < v.ng; ++k) {
      v.b[k] = group_b[n.group_begin + std::uint32_t(k)];
      v.tol = std::min(v.tol, group_tol[n.group_begin + std::uint32_t(k)]);
    }
    return v;
  }
  v.id = h.find(r);
  v.tri = h.triangle(r);
  const Patch &p = h.mesh()[ref_patch(r)];
  v.normal = p.normal;
  v.splittable = ref_depth(r) < kMaxDepth && longest_edge(v.tri) >= 2 * min_element_m;
  if (v.id != kNone) {
    const Node &n = h.node(v.id);
    v.groups = &h.group(n.group_begin);
    v.b[0] = group_b[n.group_begin];
    v.tol = group_tol[n.group_begin];
  } else {
    v.own = Hierarchy::triangle_group(v.tri, p.normal);
    v.own.area_m2 = std::ldexp(p.area_m2, -2 * ref_depth(r));  // exact: four children tile a parent
    v.groups = &v.own;
    const std::uint32_t g = h.node(h.existing_ancestor(r)).group_begin;
    v.b[0] = group_b[g];
    v.tol = group_tol[g];
  }
  v.ng = 1;
  v.centre = v.groups[0].centroid_m;
  v.radius = v.groups[0].radius_m;
  v.area = v.groups[0].area_m2;
  return v;
}

}  // namespace

void Refiner::evaluate(NodeRef ra, NodeRef rb, Work &w) const {
  RefineStats &st = w.out.stats;
  if (ra > rb) std::swap(ra, rb);
  if (ra == rb) {  // a node with itself: a cluster's children with each other; a plane sees nothing of itself
    if (!is_cluster(ra)) return;
    const Node &n = h_.node(std::uint32_t(ra));
    for (int i = n.child_count - 1; i >= 0; --i)
      for (int j = n.child_count - 1; j >= i; --j)
        w.pending.emplace_back(h_.ref(h_.child(n, i)), h_.ref(h_.child(n, j)));
    return;
  }
  ++st.evaluated;
  // Views live in the scratch: a cluster's groups are pointers into the hierarchy, an
  // element's own group lies in the view itself.
  View va = make_view(h_, group_b_, group_tol_, s_.min_element_m, ra);
  View vb = make_view(h_, group_b_, group_tol_, s_.min_element_m, rb);
  if (!va.cluster) va.groups = va.id != kNone ? &h_.group(h_.node(va.id).group_begin) : &va.own;
  if (!vb.cluster) vb.groups = vb.id != kNone ? &h_.group(h_.node(vb.id).group_begin) : &vb.own;
  // ε of the flux into each side, and the smaller for what both directions share.
  const double eps_a = s_.epsilon_lm * va.tol, eps_b = s_.epsilon_lm * vb.tol;
  const double eps = std::min(eps_a, eps_b);
  const Vec3 d = vb.centre - va.centre;
  const double r = d.norm(), sum_radii = va.radius + vb.radius;

  auto split = [&](const View &side) {
    ++st.splits;
    std::vector<NodeRef> kids;
    children_of(h_, side, kids);
    const NodeRef other = &side == &va ? vb.ref : va.ref;
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) w.pending.emplace_back(*it, other);
  };
  // Of the sides whose error is over ε and that may split, the larger; false if none.
  auto split_worst = [&](double err_a, double err_b) {
    const bool can_a = err_a > eps_a && va.splittable, can_b = err_b > eps_b && vb.splittable;
    if (!can_a && !can_b) return false;
    split(can_a && (!can_b || va.radius >= vb.radius) ? va : vb);
    return true;
  };

  if (!va.cluster && !vb.cluster) {
    if (s_.near_field_patches > 0) return;  // a rough estimate leaves the near field out
    // Two elements: the dense estimator, with the dense seed for two patches.
    const ff::Tri P = ff::Tri::make(va.tri.data(), va.normal, va.area);
    const ff::Tri Q = ff::Tri::make(vb.tri.data(), vb.normal, vb.area);
    const bool patches = ref_depth(ra) == 0 && ref_depth(rb) == 0;
    const std::uint64_t seed = patches ? detail::hash3(ref_patch(ra), ref_patch(rb), s_.form_factors.seed)
                                       : detail::hash3(ra, rb, s_.form_factors.seed ^ kElementSalt);
    ff::PairStats ps;
    const auto t0 = Clock::now();
    OccluderSet::Row occ;
    if (occluders_.enabled()) occ = occluders_.row(P.centroid, P.radius, P.normal);
    const ff::PairEstimate e = ff::estimate_pair(P, Q, seed, s_.form_factors, rays_, coplanar_tolerance_,
                                                 occluders_.enabled() ? &occ : nullptr, false, *w.quad, ps);
    st.visibility_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    st.rays += ps.rays;
    if (!e.front || !(e.f_unoccluded > 0)) return;
    if (!(e.f > 0)) {
      ++st.hidden;
      return;
    }
    // How the irradiance varies across each side: over the receiver's integration pieces,
    // and at the source's interior points (far pairs: the 1/r² change across them).
    double spread_a = 4 * va.radius / std::max(r - sum_radii, 1e-12 * r);
    double spread_b = 4 * vb.radius / std::max(r - sum_radii, 1e-12 * r);
    if (!e.far) {
      double lo = 1e300, hi = 0;
      for (int l = 0; l < w.quad->leaves(); ++l) {
        const ff::Leaf &lf = w.quad->leaf(l);
        const double q = lf.q / lf.area;
        lo = std::min(lo, q), hi = std::max(hi, q);
      }
      spread_a = (hi - lo) / e.f_unoccluded;
      lo = 1e300, hi = 0;
      const double offset = 1e-9 * P.radius;
      for (const Vec3 &y : {Q.q[0], Q.q[1], Q.q[2], Q.centroid}) {
        const double f = ff::point_to_triangle(y, Q.normal, P.v, P.normal, offset);
        lo = std::min(lo, f), hi = std::max(hi, f);
      }
      const double mean_b = e.f_unoccluded * P.area / Q.area;
      spread_b = mean_b > 0 ? (hi - lo) / mean_b : 0;
    }
    const bool partial = e.rays_seen > 0 && e.rays_seen < e.rays_cast;
    // Only a shadow boundary splits an element: the rays of an unoccluded pair vary across it
    // too (wildly, where two elements share an edge), but the sum of all its links does not
    // (a closed box of even light is even), and the dense solve resolves neither.
    auto eta = [&](const View &v, double spread) {
      if (!v.splittable || !partial) return 0.0;
      return std::max(1.0, spread);
    };
    const double k_unocc = P.area * e.f_unoccluded;
    RefLink l;
    l.a = ra;
    l.b = rb;
    l.eta_a = float(eta(va, spread_a));
    l.eta_b = float(eta(vb, spread_b));
    if (split_worst(k_unocc * vb.b[0] * l.eta_a, k_unocc * va.b[0] * l.eta_b)) {
      ++st.split_partial;
      return;
    }
    l.k = float(P.area * double(e.f));
    l.vis = float(double(e.f) / e.f_unoccluded);
    if (partial) ++st.partial_links;
    ++st.element_links;
    w.out.links.push_back(l);
    return;
  }

  // A cluster on one side at least: the moment-corrected kernel per pair of groups, which
  // needs the two apart.
  auto bigger_cluster = [&]() -> const View & {
    if (va.cluster && vb.cluster) return va.radius >= vb.radius ? va : vb;
    return va.cluster ? va : vb;
  };
  // Stratified pairs of points, one on each node: a set of n pairs has its own offset into
  // the clusters' radix descent and its own shifts, drawn from `g`; pair t of the set is
  // given by its points, normals, area weights (1 / probability) and radiosities.
  struct PairSet {
    std::uint64_t off;
    double sa, sb, ta, tb;
    int n;
  };
  auto pair_set = [](detail::Rng &g, int n) {
    PairSet set;
    set.off = g.next() >> 40;
    set.sa = g.uniform(), set.sb = g.uniform(), set.ta = g.uniform(), set.tb = g.uniform();
    set.n = n;
    return set;
  };
  struct PairPoints {
    Vec3 x, y, nx, ny;
    double wx, wy, bx, by;
  };
  auto pair_points = [&](const PairSet &set, int t) {
    const std::uint64_t ti = std::uint64_t(t) + set.off;
    double u2 = (t + 0.5) / set.n + set.sa, u3 = detail::radical_inverse2(std::uint32_t(t)) + set.ta;
    double v2 = detail::radical_inverse2(std::uint32_t(set.n - 1 - t)) + set.sb, v3 = (t + 0.5) / set.n + set.tb;
    u2 -= std::floor(u2), u3 -= std::floor(u3), v2 -= std::floor(v2), v3 -= std::floor(v3);
    PairPoints p;
    p.x = point_on(h_, group_b_, va, vb.cluster ? bits(ti, 0) : ti, u2, u3, &p.nx, &p.wx, &p.bx);
    p.y = point_on(h_, group_b_, vb, va.cluster ? bits(ti, 1) : ti, v2, v3, &p.ny, &p.wy, &p.by);
    return p;
  };
  // Rays between the two nodes: each weighted by the kernel of its ends and the flux it
  // carries both ways (see the visibility section below).
  detail::Rng rng(detail::hash3(ra, rb, s_.form_factors.seed ^ kKernelSalt));
  struct Rays {
    int valid = 0, seen = 0;
    double wsum = 0, wvis = 0;
  };
  // One stratified set of nr rays of its own random shifts (stopping at the first visible one
  // if asked: a decision that only needs to know whether any is).
  auto cast = [&](int nr, bool until_visible = false) {
    const PairSet set = pair_set(rng, 2 * nr);
    Rays out;
    for (int t = 0; t < 2 * nr && out.valid < nr; ++t) {
      const PairPoints p = pair_points(set, t);
      const Vec3 dd = p.y - p.x;
      const double r2 = dd.squaredNorm();
      // The kernel, and the flux the ray carries both ways: where a cluster holds a bright
      // part (a luminaire in a ceiling), the visible fraction is that of its light.
      const double flux = p.bx + p.by > 0 ? p.bx + p.by : 1.0;
      const double wt = flux * p.wx * p.wy * std::max(0.0, p.nx.dot(dd)) * std::max(0.0, -p.ny.dot(dd)) / (r2 * r2);
      if (!(wt > 0)) continue;
      ++out.valid;
      const double vis = rays_.visibility(p.x, p.nx, p.y, p.ny);  // glazing passes a fraction
      out.seen += vis > 0;
      out.wsum += wt;
      out.wvis += vis * wt;
      if (vis > 0 && until_visible) break;
    }
    st.rays += std::uint64_t(out.valid);
    return out;
  };
  // A pair too near for the kernel that carries no light at all need not split: where its
  // flux bound is small enough for rays to judge (kHiddenRays Φ/ε rays a set, so that a set
  // that sees nothing misses at most about ε/kHiddenRays), a decision set whose rays all stop,
  // then an independent set whose rays all stop too, drop it. Rooms behind walls so stop at
  // the clusters that hold them. (Dropping pairs over ε this way too, before an error split,
  // biased the rooms beyond a door by −0.5 %: the selection keeps only the sets that missed.)
  auto proven_hidden = [&](double phi_bound) {
    if (!(phi_bound * kHiddenRays <= kMaxHiddenRays * eps) || convex_) return false;
    const int n = std::clamp(int(std::ceil(kHiddenRays * phi_bound / eps)), kMinRays, kMaxHiddenRays);
    const auto t0 = Clock::now();
    const Rays first = cast(n, true);
    const bool hidden = first.valid > 0 && first.seen == 0 && [&] {
      const Rays second = cast(n, true);
      return second.valid > 0 && second.seen == 0;
    }();
    st.visibility_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    if (hidden) ++st.hidden;
    return hidden;
  };
  // A pair of one group a side that a plane cuts: its clamped kernel and visible part by Monte
  // Carlo over both sides (the mean of area / probability × max(0, cos) max(0, cos') / r⁴ over
  // all samples, those behind a plane counting zero), with the standard error as the oracle's
  // error. One set of samples decides, an independent one gives the value, as below.
  auto sample_cut = [&]() {
    detail::Rng rng(detail::hash3(ra, rb, s_.form_factors.seed ^ kCutSalt));
    struct Sum {
      double k = 0, kv = 0, kv2 = 0;
      int valid = 0, seen = 0;
    };
    auto draw = [&](int m) {
      const PairSet set = pair_set(rng, m);
      Sum out;
      for (int t = 0; t < m; ++t) {
        const PairPoints p = pair_points(set, t);
        const Vec3 dd = p.y - p.x;
        const double r2 = dd.squaredNorm();
        const double k = p.wx * p.wy * std::max(0.0, p.nx.dot(dd)) * std::max(0.0, -p.ny.dot(dd)) / (r2 * r2) * ff::kInvPi;
        if (!(k > 0)) continue;
        ++out.valid;
        const double vis = convex_ ? 1.0 : rays_.visibility(p.x, p.nx, p.y, p.ny);
        out.seen += vis > 0;
        out.k += k;
        out.kv += k * vis, out.kv2 += k * vis * k * vis;
      }
      if (!convex_) st.rays += std::uint64_t(out.valid);
      out.k /= m;
      out.kv /= m;
      out.kv2 /= m;
      return out;
    };
    const auto t0 = Clock::now();
    const Sum decide = draw(kCutSamples);
    st.visibility_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    const double se = std::sqrt(std::max(0.0, decide.kv2 - decide.kv * decide.kv) / kCutSamples);
    const double bmax = std::max(va.b[0], vb.b[0]);
    // The error of the flux into each side: the standard error, and the kernel's share where
    // its rays disagree (a partly hidden pair spreads its mean, as kernel links do).
    const bool partial = decide.seen > 0 && decide.seen < decide.valid;
    double err = (se + (partial ? decide.k / kPartialShare : 0.0)) * bmax;
    if (decide.valid == 0) err = 0;  // nothing in front of anything: no light either way
    const double eta = decide.kv > 0 ? err / (decide.kv * bmax) : 0.0;
    if (split_worst(va.cluster ? err * (vb.b[0] / bmax) : 0.0, vb.cluster ? err * (va.b[0] / bmax) : 0.0)) {
      ++st.split_cut;
      return;
    }
    const auto t1 = Clock::now();
    const Sum value = draw(kCutSamples);
    st.visibility_seconds += std::chrono::duration<double>(Clock::now() - t1).count();
    if (!(value.kv > 0)) {
      ++st.hidden;
      return;
    }
    RefLink l;
    l.a = ra;
    l.b = rb;
    l.k = float(value.kv);
    l.pool = kConstantOnly;
    l.vis = float(value.kv / value.k);
    l.eta_a = float(va.cluster ? eta : 0.0);
    l.eta_b = float(vb.cluster ? eta : 0.0);
    ++st.sampled_links;
    w.out.links.push_back(l);
  };

  // Nodes of which no group faces any group of the other (pieces of one plane, the two sides
  // of a wall) exchange nothing, however near they are.
  {
    bool facing = false;
    for (int g = 0; g < va.ng && !facing; ++g)
      for (int hh = 0; hh < vb.ng && !facing; ++hh) {
        const Group &G = va.groups[g], &H = vb.groups[hh];
        const double tol_g = coplanar_tolerance_ + G.radius_m * std::sin(G.spread_rad);
        const double tol_h = coplanar_tolerance_ + H.radius_m * std::sin(H.spread_rad);
        facing = heights(H, G.normal, G.centroid_m).second > tol_g && heights(G, H.normal, H.centroid_m).second > tol_h;
      }
    if (!facing) return;
  }
  if (r < kSeparation * sum_radii) {
    auto patches = [&](const View &v) { return v.cluster ? h_.node(v.id).leaf_end - h_.node(v.id).leaf_begin : 1u; };
    if (s_.near_field_patches > 0 && patches(va) <= s_.near_field_patches && patches(vb) <= s_.near_field_patches)
      return;  // a rough estimate leaves the near field out
    double bound = 0;  // the pair's flux at most, both ways
    for (int g = 0; g < va.ng; ++g)
      for (int hh = 0; hh < vb.ng; ++hh)
        bound += kernel_bound(va.groups[g], vb.groups[hh]) * std::max(va.b[g], vb.b[hh]);
    if (proven_hidden(bound)) return;
    ++st.split_near;
    split(bigger_cluster());
    return;
  }
  double K[kMaxGroups][kMaxGroups];
  double phi_a = 0, phi_b = 0, k_total = 0, err_a = 0, err_b = 0;
  bool cut = false;  // a group's centroid behind (or in) the other's plane, yet part in front
  const double integral = kIntegral * std::pow(sum_radii / r, 4);
  for (int g = 0; g < va.ng; ++g)
    for (int hh = 0; hh < vb.ng; ++hh) {
      const Group &G = va.groups[g], &H = vb.groups[hh];
      K[g][hh] = 0;
      // The heights of each group above the other's plane; a group whose normals spread is
      // that much off its own plane.
      const double tol_g = coplanar_tolerance_ + G.radius_m * std::sin(G.spread_rad);
      const double tol_h = coplanar_tolerance_ + H.radius_m * std::sin(H.spread_rad);
      const auto [h_lo, h_hi] = heights(H, G.normal, G.centroid_m);
      const auto [g_lo, g_hi] = heights(G, H.normal, H.centroid_m);
      if (h_hi <= tol_g || g_hi <= tol_h) continue;  // wholly behind (or in) one another's plane
      // A group that the other's plane cuts (the plane of a wall runs on through far rooms):
      // the smooth kernel counts its part behind, at most |lowest height| / centroid height
      // of the pair's flux. A centroid behind the plane leaves the kernel nothing to hold.
      const double m_h = G.normal.dot(H.centroid_m - G.centroid_m), m_g = H.normal.dot(G.centroid_m - H.centroid_m);
      double behind = 0;
      if (h_lo < -tol_g) behind = m_h > tol_g ? -h_lo / m_h : 1e9;
      if (g_lo < -tol_h) behind = std::max(behind, m_g > tol_h ? -g_lo / m_g : 1e9);
      if (behind >= 1) {
        cut = true;
        continue;
      }
      // The moment-corrected kernel, never above its bound (the expansion cannot blow up).
      K[g][hh] = std::min(group_kernel(G, H), kernel_bound(G, H));
      k_total += K[g][hh];
      const double eta = kernel_error(G, H, va.cluster, vb.cluster, integral + behind);
      phi_a += K[g][hh] * vb.b[hh];
      phi_b += K[g][hh] * va.b[g];
      err_a += K[g][hh] * vb.b[hh] * eta;
      err_b += K[g][hh] * va.b[g] * eta;
    }
  // A pair of groups the kernel cannot hold (a plane cuts one through its centroid): with one
  // group a side, sampled; otherwise the pieces are judged apart.
  if (cut) {
    if (va.ng == 1 && vb.ng == 1) {
      sample_cut();
    } else {
      ++st.split_cut;
      split(bigger_cluster());
    }
    return;
  }
  if (!(k_total > 0)) return;
  // As factors of the flux, for rechecks under a new estimate; elements never split here.
  const double eta_a = va.cluster && phi_a > 0 ? err_a / phi_a : 0.0;
  const double eta_b = vb.cluster && phi_b > 0 ? err_b / phi_b : 0.0;
  if ((phi_a * eta_a > eps_a && va.splittable) || (phi_b * eta_b > eps_b && vb.splittable)) {
    split_worst(phi_a * eta_a, phi_b * eta_b);
    ++st.split_error;
    return;
  }

  // Visibility: rays between points of the two nodes, each weighted by the kernel
  // cosθ cosθ' / r⁴ of its ends (both sampled uniformly in area). When n rays agree, the
  // share they missed is about 1/(n + 2) (Laplace's rule of succession): a link judged
  // wholly hidden or wholly visible may be off by Φ/(n + 2), so it takes n = Φ/ε rays, and
  // one that would need more than kMaxRays is refined instead, its pieces judged apart.
  // The flux in units of ε, the worse direction's.
  const double phi = std::max(phi_a / eps_a, phi_b / eps_b) * eps;
  if (phi > kMaxRays * eps) {
    ++st.split_visibility;
    split(bigger_cluster());
    return;
  }
  if (convex_) {  // nothing can come between: wholly visible
    RefLink l;
    l.a = ra;
    l.b = rb;
    l.eta_a = float(eta_a);
    l.eta_b = float(eta_b);
    store(l, K, 1.0, va, vb, w);
    ++st.kernel_links;
    return;
  }
  const int nr = std::clamp(int(std::ceil(eps > 0 ? phi / eps : double(kMaxRays))), kMinRays, kMaxRays);
  // The decision (refine or accept) comes from one set of rays, the visible fraction of an
  // accepted link from a second, independent one: were both one set, the links whose rays
  // happened to agree would be accepted as wholly hidden or visible and the others refined,
  // which biases the light that reaches through an opening (low) or past an obstacle (high).
  const auto t0 = Clock::now();
  const Rays decide = cast(nr);
  st.visibility_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  if (decide.valid == 0) {  // no sampled points face each other: the groups' estimate is in doubt
    split(bigger_cluster());
    return;
  }
  bool partial = decide.seen > 0 && decide.seen < decide.valid;
  RefLink l;
  l.a = ra;
  l.b = rb;
  l.eta_a = float(partial && va.cluster ? std::max(eta_a, 1.0) / kPartialShare : eta_a);
  l.eta_b = float(partial && vb.cluster ? std::max(eta_b, 1.0) / kPartialShare : eta_b);
  if (partial && split_worst(phi_a * l.eta_a, phi_b * l.eta_b)) {
    ++st.split_partial;
    return;
  }
  const auto t1 = Clock::now();
  // A penumbra (the decision's rays disagreed): the visible fraction is what the estimate
  // hinges on, so it takes more rays, in proportion to the flux, as the dense estimator's
  // penumbra pairs do. The count comes from the decision, never from the value's own rays,
  // which would bias it again.
  const int value_rays = partial ? std::clamp(int(std::ceil(kPenumbraRays * phi / eps)), nr, kMaxPenumbraRays) : nr;
  const Rays value = cast(value_rays);
  st.visibility_seconds += std::chrono::duration<double>(Clock::now() - t1).count();
  if (value.seen == 0 || !(value.wsum > 0)) {
    ++st.hidden;
    return;
  }
  const double vis = value.wvis / value.wsum;
  if (!partial && value.seen < value.valid) {  // the second set saw a shadow the first missed
    partial = true;
    l.eta_a = float(va.cluster ? std::max(eta_a, 1.0) / kPartialShare : eta_a);
    l.eta_b = float(vb.cluster ? std::max(eta_b, 1.0) / kPartialShare : eta_b);
  }
  if (partial) ++st.partial_links;
  ++st.kernel_links;
  store(l, K, vis, va, vb, w);
}

RefineOutput Refiner::refine(const std::vector<std::pair<NodeRef, NodeRef>> &pairs,
                             const std::function<void()> &progress) const {
  tbb::enumerable_thread_specific<Scratch> scratch;
  std::vector<RefineOutput> parts(pairs.size());
  // The pairs in a fixed shuffled order: their costs differ a thousandfold (a room's near
  // field, a hidden pair) and lie in runs of the tree order, so that counting pairs in tree
  // order gives an ETA that grows. Shuffled, the share done is the share of the work done.
  // Each pair's links land in its own slot: the order changes nothing else.
  std::vector<std::uint32_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937 shuffle(0x6c69676874ull);
  for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[shuffle() % k]);
  lw::par::parallel_for(std::size_t(0), pairs.size(), [&](std::size_t k) {
    const std::size_t i = order[k];
    Work w;
    w.quad = scratch.local().quad.get();
    w.pending.push_back(pairs[i]);
    while (!w.pending.empty()) {
      const auto [a, b] = w.pending.back();
      w.pending.pop_back();
      evaluate(a, b, w);
    }
    parts[i] = std::move(w.out);
    if (progress) progress();
  });
  RefineOutput out;
  std::size_t links = 0, pool = 0;
  for (const auto &p : parts) links += p.links.size(), pool += p.pool.size();
  out.links.reserve(links);
  out.pool.reserve(pool);
  for (auto &p : parts) {
    const std::uint32_t base = std::uint32_t(out.pool.size());
    for (RefLink l : p.links) {
      if (l.pool != kNone && l.pool != kConstantOnly) l.pool += base;
      out.links.push_back(l);
    }
    out.pool.insert(out.pool.end(), p.pool.begin(), p.pool.end());
    out.stats += p.stats;
    std::vector<RefLink>().swap(p.links);
    std::vector<float>().swap(p.pool);
  }
  return out;
}

std::vector<std::pair<NodeRef, NodeRef>> Refiner::expand_root(std::size_t target, RefineOutput &out) const {
  std::vector<std::pair<NodeRef, NodeRef>> wave{{cluster_ref(h_.root()), cluster_ref(h_.root())}};
  tbb::enumerable_thread_specific<Scratch> scratch;
  while (!wave.empty() && wave.size() < target) {
    std::vector<Work> works(wave.size());
    lw::par::parallel_for(std::size_t(0), wave.size(), [&](std::size_t i) {
      works[i].quad = scratch.local().quad.get();
      evaluate(wave[i].first, wave[i].second, works[i]);
    });
    std::vector<std::pair<NodeRef, NodeRef>> next;
    for (Work &w : works) {
      const std::uint32_t base = std::uint32_t(out.pool.size());
      for (RefLink l : w.out.links) {
        if (l.pool != kNone && l.pool != kConstantOnly) l.pool += base;
        out.links.push_back(l);
      }
      out.pool.insert(out.pool.end(), w.out.pool.begin(), w.out.pool.end());
      out.stats += w.out.stats;
      // pending was pushed in reverse for depth-first popping: restore the order.
      next.insert(next.end(), w.pending.rbegin(), w.pending.rend());
    }
    wave = std::move(next);
  }
  return wave;
}

void Refiner::flux(const Link &l, const std::vector<float> &pool, double *into_a, double *into_b) const {
  const Node &na = h_.node(l.a), &nb = h_.node(l.b);
  double fa = 0, fb = 0;
  if (l.pool == kNone || l.pool == kConstantOnly) {
    fa = double(l.k) * group_b_[nb.group_begin];
    fb = double(l.k) * group_b_[na.group_begin];
  } else {
    const float *k = pool.data() + l.pool;
    for (int g = 0; g < na.group_count; ++g)
      for (int hh = 0; hh < nb.group_count; ++hh) {
        const double kk = k[g * nb.group_count + hh];
        fa += kk * group_b_[nb.group_begin + std::uint32_t(hh)];
        fb += kk * group_b_[na.group_begin + std::uint32_t(g)];
      }
  }
  const double v = l.vis > 0 ? double(l.vis) : 1.0;
  *into_a = fa / v;
  *into_b = fb / v;
}

bool Refiner::recheck(const Link &l, const std::vector<float> &pool,
                      std::vector<std::pair<NodeRef, NodeRef>> *children) const {
  double fa, fb;
  flux(l, pool, &fa, &fb);
  const double err_a = fa * l.eta_a, err_b = fb * l.eta_b;
  const NodeRef ra = h_.ref(l.a), rb = h_.ref(l.b);
  const View va = make_view(h_, group_b_, group_tol_, s_.min_element_m, ra);
  const View vb = make_view(h_, group_b_, group_tol_, s_.min_element_m, rb);
  const double eps_a = s_.epsilon_lm * va.tol, eps_b = s_.epsilon_lm * vb.tol;
  const bool can_a = err_a > eps_a && va.splittable, can_b = err_b > eps_b && vb.splittable;
  if (!can_a && !can_b) return false;
  const View &side = can_a && (!can_b || va.radius >= vb.radius) ? va : vb;
  std::vector<NodeRef> kids;
  children_of(h_, side, kids);
  const NodeRef other = &side == &va ? rb : ra;
  children->clear();
  for (NodeRef k : kids) children->emplace_back(k, other);
  return true;
}

}  // namespace lw::hr
