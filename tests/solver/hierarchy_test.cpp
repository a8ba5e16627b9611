// The hierarchy, the links' oracle and the transport operator, against brute force
// (docs/hierarchical.md). These tests see the solver's private headers.
#include "ff_kernels.h"
#include "hierarchy.h"
#include "links.h"
#include "transport.h"

#include "analytic.h"

#include "lightwell/radiosity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace lw::hr {
namespace {

Vec3 normal_of(const std::array<Vec3, 3> &t) { return (t[1] - t[0]).cross(t[2] - t[0]).normalized(); }

// ∫_P ∫_Q max(0, cos) max(0, cos') / (π r²) dA dA' by the midpoint rule over a 4^levels
// split of both triangles: the reference for the kernels.
double brute_kernel(const std::array<Vec3, 3> &p, const std::array<Vec3, 3> &q, int levels) {
  const Vec3 np = normal_of(p), nq = normal_of(q);
  std::vector<std::array<Vec3, 3>> a{p}, b{q};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<Vec3, 3>> na, nb;
    for (const auto &t : a)
      for (int k = 0; k < 4; ++k) na.push_back(child_triangle(t, k));
    for (const auto &t : b)
      for (int k = 0; k < 4; ++k) nb.push_back(child_triangle(t, k));
    a.swap(na);
    b.swap(nb);
  }
  const double aa = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm() / double(a.size());
  const double ab = 0.5 * (q[1] - q[0]).cross(q[2] - q[0]).norm() / double(b.size());
  double sum = 0;
  for (const auto &s : a) {
    const Vec3 x = (s[0] + s[1] + s[2]) / 3.0;
    for (const auto &t : b) {
      const Vec3 d = (t[0] + t[1] + t[2]) / 3.0 - x;
      const double r2 = d.squaredNorm();
      sum += std::max(0.0, np.dot(d)) * std::max(0.0, -nq.dot(d)) / (r2 * r2);
    }
  }
  return sum * aa * ab / M_PI;
}

// Random pairs of triangles facing each other at distances 3 to 8 times their size.
template <class F>
void facing_pairs(int trials, F &&f) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < trials; ++trial) {
    std::array<Vec3, 3> p{Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0)};
    if (normal_of(p).z() < 0) std::swap(p[1], p[2]);
    const Eigen::AngleAxisd rot(2.5 * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized());
    std::array<Vec3, 3> q0{Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0)};
    if (normal_of(q0).z() > 0) std::swap(q0[1], q0[2]);
    for (double dist : {3.0, 5.0, 8.0}) {
      std::array<Vec3, 3> q;
      for (int k = 0; k < 3; ++k) q[k] = rot * q0[k] * 0.5 + Vec3(0.3 * u(rng), 0.3 * u(rng), dist);
      bool front = true;  // wholly in front of each other: the kernel is for those
      for (const Vec3 &y : q) front &= normal_of(p).dot(y - p[0]) > 0.05;
      for (const Vec3 &x : p) front &= normal_of(q).dot(x - q[0]) > 0.05;
      if (front) f(p, q);
    }
  }
}

// The moment-corrected kernel against quadrature: within the oracle's remainder
// 10 (s/r)⁴, better than the bare point kernel, and never above its bound.
TEST(GroupKernel, MatchesQuadratureWithinItsRemainderAndBound) {
  int cases = 0;
  facing_pairs(40, [&](const std::array<Vec3, 3> &p, const std::array<Vec3, 3> &q) {
    const Group gp = Hierarchy::triangle_group(p, normal_of(p)), gq = Hierarchy::triangle_group(q, normal_of(q));
    const double ref = brute_kernel(p, q, 5);
    if (!(ref > 1e-9)) return;
    const double k = group_kernel(gp, gq);
    const double r = (gq.centroid_m - gp.centroid_m).norm(), s = gp.radius_m + gq.radius_m;
    EXPECT_LE(std::abs(k / ref - 1), 10 * std::pow(s / r, 4) + 2e-3) << "s/r " << s / r;
    const Vec3 d = gq.centroid_m - gp.centroid_m;
    const double point = std::max(0.0, gp.normal.dot(d)) * std::max(0.0, -gq.normal.dot(d)) /
                         std::pow(d.squaredNorm(), 2) * gp.area_m2 * gq.area_m2 / M_PI;
    EXPECT_LE(std::abs(k - ref), std::abs(point - ref) + 1e-4 * ref);
    EXPECT_LE(ref, kernel_bound(gp, gq));
    ++cases;
  });
  EXPECT_GT(cases, 30);
}

// The kernel's gradient against central differences of the point kernel.
TEST(GroupKernel, GradientMatchesDifferences) {
  facing_pairs(10, [&](const std::array<Vec3, 3> &p, const std::array<Vec3, 3> &q) {
    Group g = Hierarchy::triangle_group(p, normal_of(p)), h = Hierarchy::triangle_group(q, normal_of(q));
    auto k = [&](const Vec3 &d) {
      return std::max(0.0, g.normal.dot(d)) * std::max(0.0, -h.normal.dot(d)) / std::pow(d.squaredNorm(), 2);
    };
    const Vec3 d = h.centroid_m - g.centroid_m, grad = kernel_gradient(g, h);
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 e = Vec3::Zero();
      e[axis] = 1e-5;
      EXPECT_NEAR(grad[axis], (k(d + e) - k(d - e)) / 2e-5, 1e-6 * grad.norm() + 1e-9);
    }
  });
}

TEST(Kernels, FastAtan2MatchesLibm) {
  double worst = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double ang = M_PI * i / 20000;
    for (double r : {1e-12, 1e-3, 1.0, 7e5}) {
      const double y = std::max(0.0, r * std::sin(ang)), x = r * std::cos(ang);
      worst = std::max(worst, std::abs(ff::atan2_nonneg(y, x) - std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 2e-10);
  EXPECT_EQ(ff::atan2_nonneg(0, 0), 0.0);
  EXPECT_NEAR(ff::atan2_nonneg(0, -1), M_PI, 1e-15);
}

PatchMesh cornell_mesh(double max_edge_m) {
  Scene scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
  scene.meshing.max_edge_m = max_edge_m;
  return mesh_scene(scene);
}

// The tree: children's areas sum to their parent's, every group's to its node's and to the
// parent group it maps to, the leaf ranges tile the patches in order, and a cluster's sphere
// holds its patches.
TEST(Hierarchy, AreasAndRangesAddUp) {
  const PatchMesh mesh = cornell_mesh(0.1);
  const Hierarchy h(mesh);
  ASSERT_EQ(h.node(h.root()).leaf_begin, 0u);
  ASSERT_EQ(h.node(h.root()).leaf_end, mesh.size());
  EXPECT_NEAR(h.node(h.root()).area_m2, mesh.total_area_m2(), 1e-12 * mesh.total_area_m2());
  std::vector<double> into_group(h.group_count(), 0.0);
  for (std::uint32_t id = 0; id < h.size(); ++id) {
    const Node &n = h.node(id);
    double groups = 0;
    for (std::uint32_t g = n.group_begin; g < n.group_begin + n.group_count; ++g) {
      groups += h.group(g).area_m2;
      if (h.group(g).parent != kNone) into_group[h.group(g).parent] += h.group(g).area_m2;
    }
    EXPECT_NEAR(groups, n.area_m2, 1e-12 * n.area_m2) << "node " << id;
    EXPECT_LE(n.group_count, kMaxGroups);
    if (n.is_leaf()) {
      EXPECT_TRUE(n.is_element());
      EXPECT_EQ(n.leaf_end - n.leaf_begin, 1u);
      EXPECT_EQ(h.order()[n.leaf_begin], n.patch);
      continue;
    }
    double children = 0;
    std::uint32_t next = n.leaf_begin;
    for (int k = 0; k < n.child_count; ++k) {
      const Node &c = h.node(h.child(n, k));
      children += c.area_m2;
      EXPECT_EQ(c.parent, id);
      EXPECT_EQ(c.leaf_begin, next) << "children's ranges follow each other";
      next = c.leaf_end;
    }
    EXPECT_EQ(next, n.leaf_end);
    EXPECT_NEAR(children, n.area_m2, 1e-12 * n.area_m2) << "node " << id;
    for (std::uint32_t k = n.leaf_begin; k < n.leaf_end; ++k)
      for (const Vec3 &v : mesh[h.order()[k]].v) EXPECT_LE((v - n.centre_m).norm(), n.radius_m * (1 + 1e-12));
  }
  for (std::uint32_t g = 0; g < h.group_count(); ++g)
    if (into_group[g] > 0) {
      EXPECT_NEAR(into_group[g], h.group(g).area_m2, 1e-12 * h.group(g).area_m2);
    }
}

// A group's centroid and second moment are those of its patches' points (by brute force).
TEST(Hierarchy, GroupMomentsAreTheirMembers) {
  const PatchMesh mesh = cornell_mesh(0.15);
  const Hierarchy h(mesh);
  int checked = 0;
  for (std::uint32_t id = std::uint32_t(mesh.size()); id < h.size(); id += 7) {
    const Node &n = h.node(id);
    if (n.group_count != 1) continue;  // a planar cluster: all its patches are its group
    Vec3 c = Vec3::Zero();
    double area = 0;
    for (std::uint32_t k = n.leaf_begin; k < n.leaf_end; ++k) {
      const Patch &p = mesh[h.order()[k]];
      c += p.area_m2 * p.centroid_m;
      area += p.area_m2;
    }
    c /= area;
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = n.leaf_begin; k < n.leaf_end; ++k) {
      const Patch &p = mesh[h.order()[k]];
      for (const Vec3 &v : p.v) m += p.area_m2 / 12 * (v - p.centroid_m) * (v - p.centroid_m).transpose();
      m += p.area_m2 * (p.centroid_m - c) * (p.centroid_m - c).transpose();
    }
    m /= area;
    const Group &g = h.group(n.group_begin);
    EXPECT_LT((g.centroid_m - c).norm(), 1e-9);
    const double scale = m.norm();
    EXPECT_NEAR(g.moment[0], m(0, 0), 1e-5 * scale);
    EXPECT_NEAR(g.moment[1], m(1, 1), 1e-5 * scale);
    EXPECT_NEAR(g.moment[2], m(2, 2), 1e-5 * scale);
    EXPECT_NEAR(g.moment[3], m(0, 1), 1e-5 * scale);
    EXPECT_NEAR(g.moment[4], m(0, 2), 1e-5 * scale);
    EXPECT_NEAR(g.moment[5], m(1, 2), 1e-5 * scale);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// Elements split into four that tile them: areas exactly a quarter, corners the parent's
// corners and midpoints, one normal.
TEST(Hierarchy, ElementsSplitIntoFourThatTileThem) {
  const PatchMesh mesh = cornell_mesh(0.2);
  Hierarchy h(mesh);
  const std::uint32_t first = h.split({3, 7});
  ASSERT_EQ(h.size(), first + 8);
  for (std::uint32_t e : {3u, 7u}) {
    const Node &n = h.node(e);
    ASSERT_EQ(n.child_count, 4);
    const auto t = h.triangle(h.ref(e));
    double area = 0;
    for (int k = 0; k < 4; ++k) {
      const Node &c = h.node(h.child(n, k));
      area += c.area_m2;
      EXPECT_DOUBLE_EQ(c.area_m2, 0.25 * n.area_m2);
      EXPECT_EQ(h.find(h.ref(h.child(n, k))), h.child(n, k));
      const auto ct = h.triangle(h.ref(h.child(n, k)));
      EXPECT_NEAR(normal_of(ct).dot(mesh[e].normal), 1.0, 1e-12);
      EXPECT_NEAR(0.5 * (ct[1] - ct[0]).cross(ct[2] - ct[0]).norm(), 0.25 * mesh[e].area_m2, 1e-12 * mesh[e].area_m2);
    }
    EXPECT_DOUBLE_EQ(area, n.area_m2);
    EXPECT_EQ(h.triangle(h.ref(h.child(n, 0)))[0], t[0]);
    EXPECT_EQ(h.triangle(h.ref(h.child(n, 1)))[0], 0.5 * (t[0] + t[1]));
  }
  EXPECT_THROW(h.split({3}), std::logic_error) << "only leaf elements split";
}

// ---- the links and the transport -----------------------------------------------------

struct Refined {
  std::vector<Link> links;
  std::vector<float> pool;
  RefineStats stats;
};

// Pass-1 links of a mesh under uniform radiosity 1 (no elements below the patches).
Refined refine_uniform(const Hierarchy &h, const RayEngine &rays, double tau) {
  Estimate est;
  est.b.assign(h.group_count(), 1.0);
  est.tolerance.assign(h.group_count(), 1.0);
  OracleSettings os;
  os.epsilon_lm = tau * h.mesh().total_area_m2() / double(h.mesh().size());
  os.min_element_m = 1e9;
  const Refiner ref(h, rays, os, est);
  RefineOutput out;
  const auto pairs = ref.expand_root(64, out);
  RefineOutput more = ref.refine(pairs);
  Refined r;
  for (const RefineOutput *o : {&out, &more}) {
    const std::uint32_t base = std::uint32_t(r.pool.size());
    for (const RefLink &x : o->links) {
      Link l;
      l.a = h.find(x.a);
      l.b = h.find(x.b);
      l.k = x.k;
      l.pool = x.pool == kNone || x.pool == kConstantOnly ? x.pool : x.pool + base;
      l.eta_a = x.eta_a;
      l.eta_b = x.eta_b;
      l.vis = x.vis;
      r.links.push_back(l);
    }
    r.pool.insert(r.pool.end(), o->pool.begin(), o->pool.end());
    r.stats += o->stats;
  }
  return r;
}

struct Leaves {
  std::vector<std::uint32_t> ids, of;
  explicit Leaves(const Hierarchy &h) : of(h.size(), kNone) {
    for (std::uint32_t p = 0; p < h.mesh().size(); ++p) of[p] = p, ids.push_back(p);
  }
};

// Pull conserves flux (the root's groups hold Σ A B), and the operator is symmetric in the
// areas (Σ A b F c = Σ A c F b for any b, c), which the conjugate-gradient solve relies on:
// with the linear terms, the links' gradients and the sources' first moments pair up.
TEST(Transport, PullConservesFluxAndTheOperatorIsSymmetric) {
  const PatchMesh mesh = cornell_mesh(0.1);
  const RayEngine rays(mesh);
  const Hierarchy h(mesh);
  const Refined r = refine_uniform(h, rays, 0.03);
  const Leaves leaves(h);
  Transport t(h, r.links, r.pool, leaves.ids, leaves.of);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 2);
  std::vector<Rgb> b(mesh.size()), c(mesh.size()), fb, fc;
  Rgb flux = Rgb::Zero();
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    b[i] = Rgb(u(rng), u(rng), u(rng));
    c[i] = Rgb(u(rng), u(rng), u(rng));
    flux += mesh[i].area_m2 * b[i];
  }
  t.pull(b);
  Rgb root = Rgb::Zero();
  for (std::uint32_t g = h.node(h.root()).group_begin; g < h.node(h.root()).group_begin + h.node(h.root()).group_count; ++g)
    root += t.flux(g);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(root[k], flux[k], 1e-12 * flux[k]);
  t.apply(b, fb);
  t.apply(c, fc);
  Rgb lhs = Rgb::Zero(), rhs = Rgb::Zero();
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    lhs += mesh[i].area_m2 * c[i] * fb[i];
    rhs += mesh[i].area_m2 * b[i] * fc[i];
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(lhs[k], rhs[k], 1e-6 * std::abs(lhs[k])) << "channel " << k;
}

// Push conserves flux: the irradiance it spreads over the leaves, Σ A H, is the flux the
// links carry, Σ K_gh B_h both ways (the linear terms add nothing to it).
TEST(Transport, PushConservesFlux) {
  const PatchMesh mesh = cornell_mesh(0.1);
  const RayEngine rays(mesh);
  const Hierarchy h(mesh);
  const Refined r = refine_uniform(h, rays, 0.03);
  const Leaves leaves(h);
  Transport t(h, r.links, r.pool, leaves.ids, leaves.of);
  std::vector<Rgb> ones(mesh.size(), Rgb::Ones()), hh;
  t.apply(ones, hh);
  double pushed = 0, carried = 0;
  for (std::size_t i = 0; i < mesh.size(); ++i) pushed += mesh[i].area_m2 * hh[i][0];
  for (const Link &l : r.links) {
    const std::size_t n = l.pool == kNone || l.pool == kConstantOnly
                              ? 1
                              : std::size_t(h.node(l.a).group_count) * h.node(l.b).group_count;
    for (std::size_t k = 0; k < n; ++k) carried += 2 * double(n == 1 ? l.k : r.pool[l.pool + k]);
  }
  EXPECT_NEAR(pushed, carried, 1e-9 * carried);
  // and the row sums of a closed box are 1 per patch, as the dense matrix's
  lwtest::Geometry g;
  g.box(Vec3(0, 0, 0), Vec3(1, 0.8, 1.2), false);
  const PatchMesh box = g.refined(0.1);
  const RayEngine box_rays(box);
  const Hierarchy bh(box);
  const Refined br = refine_uniform(bh, box_rays, 0.03);
  const Leaves bl(bh);
  Transport bt(bh, br.links, br.pool, bl.ids, bl.of);
  std::vector<Rgb> bones(box.size(), Rgb::Ones()), rows;
  bt.apply(bones, rows);
  double mean = 0, worst = 0, area = 0;
  for (std::size_t i = 0; i < box.size(); ++i) {
    mean += box[i].area_m2 * std::abs(rows[i][0] - 1);
    area += box[i].area_m2;
    worst = std::max(worst, std::abs(rows[i][0] - 1));
  }
  EXPECT_LT(mean / area, 0.005) << "mean row-sum error over " << box.size() << " patches";
  EXPECT_LT(worst, 0.05);
}

// Every accepted link: its coefficients within their bound, and, against the dense matrix,
// the flux it carries into a patch-by-patch within the error the oracle claimed for it
// (summed over the links: the claim is a bound, the actual error far below it).
TEST(Oracle, AcceptedLinksStayWithinTheirBoundsAndClaims) {
  lwtest::Geometry g;
  g.box(Vec3(0, 0, 0), Vec3(1, 0.8, 1.2), false);
  const PatchMesh mesh = g.refined(0.12);
  const RayEngine rays(mesh);
  const Hierarchy h(mesh);
  const Refined r = refine_uniform(h, rays, 0.03);
  const FormFactors ff(mesh, rays);
  const std::vector<float> F = ff.dense_matrix();
  const std::size_t n = mesh.size();
  double claimed = 0, actual = 0, carried = 0;
  int kernel_links = 0;
  for (const Link &l : r.links) {
    const Node &a = h.node(l.a), &b = h.node(l.b);
    double k = 0;
    for (std::uint32_t gg = 0; gg < a.group_count; ++gg)
      for (std::uint32_t hh = 0; hh < b.group_count; ++hh) {
        const double kk = a.group_count * b.group_count == 1 ? l.k : r.pool[l.pool + gg * b.group_count + hh];
        k += kk;
        if (!(a.is_element() && b.is_element())) {
          EXPECT_LE(kk, kernel_bound(h.group(a.group_begin + gg), h.group(b.group_begin + hh)) * (1 + 1e-6));
        }
      }
    if (a.is_element() && b.is_element()) continue;  // the dense estimator's own entry
    ++kernel_links;
    // Into a, linearly over it (its one group), against Σ_{i∈a} A_i Σ_{j∈b} F_ij.
    if (a.group_count != 1 || b.group_count != 1) continue;
    const Group &ga = h.group(a.group_begin), &gb = h.group(b.group_begin);
    const Vec3 grad = kernel_gradient(ga, gb);
    double err = 0;
    for (std::uint32_t p = a.leaf_begin; p < a.leaf_end; ++p) {
      const std::uint32_t i = h.order()[p];
      double exact = 0;
      for (std::uint32_t q = b.leaf_begin; q < b.leaf_end; ++q) exact += F[std::size_t(i) * n + h.order()[q]];
      const double lin = k / a.area_m2 - double(l.vis) * b.area_m2 / M_PI * grad.dot(mesh[i].centroid_m - ga.centroid_m);
      err += mesh[i].area_m2 * std::abs(exact - lin);
    }
    actual += err;
    claimed += double(l.eta_a) * k / double(l.vis);
    carried += k;
  }
  EXPECT_GT(kernel_links, 1000);
  EXPECT_LT(actual, claimed) << "links' error against the dense matrix over what they claimed";
  // Measured 1.1 % (the dense entries' own quadrature error included), claimed 60 %.
  EXPECT_LT(actual, 0.02 * carried) << "cluster links carry their flux within 2 % (L1, patch by patch); claimed "
                                    << claimed / carried;
}

// A refined link carries the same flux as its unrefined parent, within the oracle's error:
// a cluster pair's kernel against the sum over its children's pairs.
TEST(Oracle, RefinedLinksCarryTheirParentsFlux) {
  const PatchMesh mesh = cornell_mesh(0.08);
  const Hierarchy h(mesh);
  int checked = 0;
  for (std::uint32_t pa = std::uint32_t(mesh.size()); pa < h.size() && checked < 400; pa += 13)
    for (std::uint32_t pb = pa + 29; pb < h.size() && checked < 400; pb += 97) {
      const Node &a = h.node(pa), &b = h.node(pb);
      if (a.group_count != 1 || b.group_count != 1 || a.is_leaf() || b.is_leaf()) continue;
      const Group &ga = h.group(a.group_begin), &gb = h.group(b.group_begin);
      const double r = (a.centre_m - b.centre_m).norm(), s = a.radius_m + b.radius_m;
      if (r < 1.5 * s) continue;
      if (heights(gb, ga.normal, ga.centroid_m).first < 0 || heights(ga, gb.normal, gb.centroid_m).first < 0) continue;
      const double parent = group_kernel(ga, gb);
      if (!(parent > 0)) continue;
      const double eta = kernel_error(ga, gb, true, true, 10 * std::pow(s / r, 4));
      double children = 0;
      for (int i = 0; i < a.child_count; ++i)
        for (int j = 0; j < b.child_count; ++j) {
          const Node &ca = h.node(h.child(a, i)), &cb = h.node(h.child(b, j));
          children += group_kernel(h.group(ca.group_begin), h.group(cb.group_begin));
        }
      EXPECT_LE(std::abs(children - parent), eta * parent + 1e-12) << "nodes " << pa << ", " << pb;
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace lw::hr
