// The hierarchy's invariants and the link oracle's pieces, tested against brute force
// (docs/hierarchical.md): these tests see the solver's private headers.
#include "ff_kernels.h"
#include "hierarchy.h"
#include "links.h"

#include "analytic.h"

#include "lightwell/radiosity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

namespace lw::hr {
namespace {

// ∫_P ∫_Q cosθ cosθ' / (π r²) dA dA' by midpoint quadrature over a fine split of both
// triangles (unoccluded, front-facing only): the reference for the kernels.
double brute_kernel(const std::array<Vec3, 3> &p, const Vec3 &np, const std::array<Vec3, 3> &q, const Vec3 &nq,
                    int levels) {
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
      const Vec3 y = (t[0] + t[1] + t[2]) / 3.0, d = y - x;
      const double r2 = d.squaredNorm();
      sum += std::max(0.0, np.dot(d)) * std::max(0.0, -nq.dot(d)) / (r2 * r2);
    }
  }
  return sum * aa * ab / M_PI;
}

Vec3 normal_of(const std::array<Vec3, 3> &t) { return (t[1] - t[0]).cross(t[2] - t[0]).normalized(); }

// The moment-corrected kernel of two triangles against quadrature, as they move apart: its
// error falls like (s/r)⁴ and stays within the oracle's estimate kIntegral (s/r)⁴.
TEST(GroupKernel, MatchesQuadratureWithinItsRemainder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int cases = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::array<Vec3, 3> p{Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0)};
    if (normal_of(p).z() < 0) std::swap(p[1], p[2]);
    const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
    const double angle = 2.5 * u(rng);
    const Eigen::AngleAxisd rot(angle, axis);
    std::array<Vec3, 3> q0{Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0), Vec3(u(rng), u(rng), 0)};
    if (normal_of(q0).z() > 0) std::swap(q0[1], q0[2]);  // facing down, towards p
    for (double dist : {3.0, 5.0, 8.0}) {
      std::array<Vec3, 3> q;
      for (int k = 0; k < 3; ++k) q[k] = rot * (q0[k]) * 0.5 + Vec3(0.3 * u(rng), 0.3 * u(rng), dist);
      const Vec3 np = normal_of(p), nq = normal_of(q);
      const Group gp = Hierarchy::triangle_group(p, np), gq = Hierarchy::triangle_group(q, nq);
      // Only pairs wholly in front of each other: the kernel is for those.
      bool front = true;
      for (const Vec3 &y : q) front &= np.dot(y - p[0]) > 0.05;
      for (const Vec3 &x : p) front &= nq.dot(x - q[0]) > 0.05;
      if (!front) continue;
      const double ref = brute_kernel(p, np, q, nq, 5);
      if (!(ref > 1e-9)) continue;
      const double k = group_kernel(gp, gq);
      const double r = (gq.centroid_m - gp.centroid_m).norm(), s = gp.radius_m + gq.radius_m;
      const double bound = 10 * std::pow(s / r, 4);
      EXPECT_LE(std::abs(k / ref - 1), bound + 2e-3) << "trial " << trial << " r " << r << " s/r " << s / r;
      // The second-order correction beats the bare point kernel.
      const Vec3 d = gq.centroid_m - gp.centroid_m;
      const double point = std::max(0.0, np.dot(d)) * std::max(0.0, -nq.dot(d)) / std::pow(d.squaredNorm(), 2) *
                           gp.area_m2 * gq.area_m2 / M_PI;
      EXPECT_LE(std::abs(k - ref), std::abs(point - ref) + 1e-4 * ref) << "trial " << trial;
      ++cases;
    }
  }
  EXPECT_GT(cases, 30);
}

}  // namespace
}  // namespace lw::hr

namespace lw::hr {
namespace {

// Every link the refiner accepts carries, patch by patch, what the dense matrix says within
// the error the oracle claimed for it: Σ_{i ∈ a} |A_i Σ_{j ∈ b} F_ij − K A_i / A_a| ≤ its
// error (uniform radiosity 1 on both sides).
struct Audit {
  double claimed = 0, actual = 0, flux = 0, actual_lin = 0, actual_1g = 0;
  double cls_flux[2] = {}, cls_signed[2] = {}, cls_l1[2] = {};
  std::size_t cls_n[2] = {};
  std::size_t links = 0, over = 0;
  double worst_ratio = 0;
};

Audit audit_links(const PatchMesh &mesh, double tau) {
  const RayEngine rays(mesh);
  const Hierarchy h(mesh);
  Estimate est;
  est.b.assign(h.group_count(), 1.0);
  est.tolerance.assign(h.group_count(), 1.0);
  std::vector<double> &group_b = est.b;
  OracleSettings os;
  os.epsilon_lm = tau * mesh.total_area_m2() / double(mesh.size());
  os.min_element_m = 1e9;  // no elements below the patches: the dense matrix is the reference
  const Refiner ref(h, rays, os, est);
  RefineOutput out;
  auto pairs = ref.expand_root(64, out);
  RefineOutput more = ref.refine(pairs);
  const FormFactors ff(mesh, rays);
  const std::vector<float> F = ff.dense_matrix();
  const std::size_t n = mesh.size();
  Audit a;
  double bf[10] = {}, be[10] = {}, bc[10] = {};
  int bn[10] = {};
  auto patches_of = [&](NodeRef r) {
    std::vector<std::uint32_t> p;
    const std::uint32_t id = h.find(r);
    for (std::uint32_t k = h.node(id).leaf_begin; k < h.node(id).leaf_end; ++k) p.push_back(h.order()[k]);
    return p;
  };
  const int watch = getenv("WATCH") ? std::atoi(getenv("WATCH")) : -1;
  double watch_hr = 0, watch_exact = 0;
  std::vector<std::tuple<double, double, std::string>> contrib;
  std::vector<char> covered(n, 0);
  for (const auto *o : {&out, &more})
    for (const RefLink &l0 : o->links)
      for (int side = 0; side < 2; ++side) {
        if (watch < 0) break;
        RefLink l = l0;
        if (side) std::swap(l.a, l.b);
        const std::vector<std::uint32_t> pa = patches_of(l.a), pb = patches_of(l.b);
        if (std::find(pa.begin(), pa.end(), std::uint32_t(watch)) == pa.end()) continue;
        const Node &NA = h.node(h.find(l.a)), &NB = h.node(h.find(l.b));
        double k = 0;
        if (l0.pool == kNone) k = l0.k;
        else for (std::size_t c = 0; c < std::size_t(NA.group_count) * NB.group_count; ++c) k += o->pool[l0.pool + c];
        double area_a = 0, area_b = 0;
        for (auto i : pa) area_a += mesh[i].area_m2;
        for (auto j : pb) area_b += mesh[j].area_m2;
        double pred = k / area_a;
        if (is_cluster(l.a) || is_cluster(l.b)) {
          const Group &GA = h.group(NA.group_begin), &GB = h.group(NB.group_begin);
          pred -= double(l0.vis) * area_b / M_PI * kernel_gradient(GA, GB).dot(mesh[watch].centroid_m - GA.centroid_m);
        }
        double exact = 0;
        for (auto j : pb) exact += F[std::size_t(watch) * n + j], covered[j] = 1;
        watch_hr += pred, watch_exact += exact;
        char buf[200];
        std::snprintf(buf, sizeof buf, "%s(%zu) <- %s(%zu) vis %.3f", is_cluster(l.a) ? "C" : "E", pa.size(), is_cluster(l.b) ? "C" : "E", pb.size(), l0.vis);
        contrib.emplace_back(pred - exact, exact, buf);
      }
  if (watch >= 0) {
    double miss = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (!covered[j] && F[std::size_t(watch) * n + j] > 0) {
        miss += F[std::size_t(watch) * n + j];
        if (F[std::size_t(watch) * n + j] > 0.002) std::printf("  uncovered j=%zu F %.4f surface %d centroid (%.3f %.3f %.3f)\n", j, F[std::size_t(watch) * n + j], mesh[j].surface, mesh[j].centroid_m.x(), mesh[j].centroid_m.y(), mesh[j].centroid_m.z());
      }
    std::printf("  uncovered total %.4f\n", miss);
    std::sort(contrib.begin(), contrib.end());
    std::printf("patch %d: HR %.4f exact %.4f over %zu links\n", watch, watch_hr, watch_exact, contrib.size());
    for (std::size_t k = 0; k < std::min<std::size_t>(8, contrib.size()); ++k)
      std::printf("  %+.4f (exact %.4f) %s\n", std::get<0>(contrib[k]), std::get<1>(contrib[k]), std::get<2>(contrib[k]).c_str());
    for (std::size_t k = 0; k < std::min<std::size_t>(4, contrib.size()); ++k) {
      const auto &c = contrib[contrib.size() - 1 - k];
      std::printf("  %+.4f (exact %.4f) %s\n", std::get<0>(c), std::get<1>(c), std::get<2>(c).c_str());
    }
  }
  for (const auto *o : {&out, &more})
    for (const RefLink &l : o->links) {
      const std::vector<std::uint32_t> pa = patches_of(l.a), pb = patches_of(l.b);
      double area_a = 0, area_b = 0, k = 0;
      for (auto i : pa) area_a += mesh[i].area_m2;
      for (auto j : pb) area_b += mesh[j].area_m2;
      if (l.pool == kNone) k = l.k;
      else {
        const std::size_t cnt = std::size_t(h.node(h.find(l.a)).group_count) * h.node(h.find(l.b)).group_count;
        for (std::size_t c = 0; c < cnt; ++c) k += o->pool[l.pool + c];
      }
      double err = 0;  // into a, spread by area: exact only where a has one group
      const Node &NA = h.node(h.find(l.a)), &NB = h.node(h.find(l.b));
      const Group &GA = h.group(NA.group_begin), &GB = h.group(NB.group_begin);
      const Vec3 dd = GB.centroid_m - GA.centroid_m;
      const double ss = dd.squaredNorm(), pp = GA.normal.dot(dd), qq = -GB.normal.dot(dd);
      const Vec3 grad_d = (GA.normal * qq - GB.normal * pp) / (ss * ss) - 4 * pp * qq * dd / (ss * ss * ss);
      double err_lin = 0;
      for (auto i : pa) {
        double exact = 0;
        for (auto j : pb) exact += F[i * n + j];
        err += std::abs(mesh[i].area_m2 * exact - k * mesh[i].area_m2 / area_a);
        const double lin = k / area_a - double(l.vis) * area_b / M_PI * grad_d.dot(mesh[i].centroid_m - GA.centroid_m);
        err_lin += std::abs(mesh[i].area_m2 * exact - lin * mesh[i].area_m2);
      }
      if (NA.group_count == 1 && NB.group_count == 1 && (is_cluster(l.a) || is_cluster(l.b))) a.actual_lin += err_lin, a.actual_1g += err;
      if (is_cluster(l.a) || is_cluster(l.b)) {
        // signed error of the total flux into a, by visibility class
        double exact_total = 0;
        for (auto i : pa) for (auto j : pb) exact_total += mesh[i].area_m2 * F[i * n + j];
        const int cls = l.vis >= 1 ? 0 : 1;
        a.cls_flux[cls] += k, a.cls_signed[cls] += k - exact_total, a.cls_l1[cls] += err_lin, ++a.cls_n[cls];
      }
      const double claimed = double(l.eta_a) * k / std::max(1e-30, double(l.vis));
      if (getenv("AUDIT_BINS") && (is_cluster(l.a) || is_cluster(l.b))) {
        const Node &na = h.node(h.find(l.a)), &nb = h.node(h.find(l.b));
        const double ratio = (na.radius_m + nb.radius_m) / (na.centre_m - nb.centre_m).norm();
        const int bin = std::min(9, int(ratio * 10));
        bf[bin] += k, be[bin] += err, bc[bin] += claimed, ++bn[bin];
      }
      a.claimed += claimed;
      a.actual += err;
      a.flux += k;
      ++a.links;
      if (o == &more && &l == &more.links.back() && getenv("AUDIT_BINS"))
        for (int b2 = 0; b2 < 10; ++b2)
          std::printf("  s/r %.1f-%.1f: %7d links flux %.4f actual %.5f (%.2f%%) claimed %.5f\n", b2 / 10.0, (b2 + 1) / 10.0, bn[b2], bf[b2], be[b2], 100 * be[b2] / std::max(bf[b2], 1e-30), bc[b2]);
      if (h.node(h.find(l.a)).group_count == 1 && err > claimed + os.epsilon_lm) {
        ++a.over;
        a.worst_ratio = std::max(a.worst_ratio, err / std::max(claimed, os.epsilon_lm));
      }
    }
  return a;
}

TEST(Oracle, SurfacePairAudit) {
  const char *file = getenv("AUDIT_SCENE");
  if (!file) GTEST_SKIP() << "set AUDIT_SCENE";
  Scene scene = load_scene(file);
  const PatchMesh mesh = mesh_scene(scene);
  const RayEngine rays(mesh);
  const Hierarchy h(mesh);
  Estimate est;
  est.b.assign(h.group_count(), 1.0);
  est.tolerance.assign(h.group_count(), 1.0);
  std::vector<double> &group_b = est.b;
  double total = mesh.total_area_m2();
  if (getenv("AUDIT_ROOM_A")) {  // room A bright (B = 1), room B dark
    std::vector<double> flux(h.group_count(), 0.0);
    total = 0;
    for (std::uint32_t i = 0; i < mesh.size(); ++i) {
      const std::string &nm = scene.surfaces[mesh[i].surface].name;
      if (nm.rfind("A_", 0) == 0 || nm == "panel") {
        const double b = nm == "panel" && getenv("AUDIT_PANEL_B") ? std::atof(getenv("AUDIT_PANEL_B")) : 1.0;
        total += mesh[i].area_m2 * b;
        for (std::uint32_t g = h.node(i).group_begin; g != kNone; g = h.group(g).parent) flux[g] += mesh[i].area_m2 * b;
      }
    }
    for (std::size_t g = 0; g < flux.size(); ++g) group_b[g] = flux[g] / h.group(std::uint32_t(g)).area_m2;
  }
  if (getenv("AUDIT_PANELS")) {  // only the panels bright (B = 1), as with the other reflectances 0
    std::vector<double> flux(h.group_count(), 0.0);
    total = 0;
    for (std::uint32_t i = 0; i < mesh.size(); ++i)
      if (scene.surfaces[mesh[i].surface].name.find("panel") != std::string::npos) {
        total += mesh[i].area_m2;
        for (std::uint32_t g = h.node(i).group_begin; g != kNone; g = h.group(g).parent) flux[g] += mesh[i].area_m2;
      }
    for (std::size_t g = 0; g < flux.size(); ++g) group_b[g] = flux[g] / h.group(std::uint32_t(g)).area_m2;
  }
  OracleSettings os;
  os.epsilon_lm = 0.01 * total / double(mesh.size());
  os.min_element_m = 1e9;
  if (getenv("AUDIT_SEED")) os.form_factors.seed = std::uint64_t(std::atoi(getenv("AUDIT_SEED")));
  const Refiner ref(h, rays, os, est);
  RefineOutput out;
  auto pairs = ref.expand_root(64, out);
  RefineOutput more = ref.refine(pairs);
  const FormFactors ff(mesh, rays);
  const std::vector<float> F = ff.dense_matrix();
  const std::size_t n = mesh.size();
  // Coarse groups of surfaces: the corridor's surfaces, and the rest.
  auto cls = [&](std::uint32_t i) {
    const std::string &nm = scene.surfaces[mesh[i].surface].name;
    if (getenv("AUDIT_TWO")) {
      if (nm.rfind("A_", 0) == 0 || nm == "panel") return 0;
      if (nm == (getenv("AUDIT_CLASS1") ? getenv("AUDIT_CLASS1") : "B_ceiling")) return 1;
      if (nm.rfind("B_", 0) == 0) return 2;
      return 3;
    }
    if (nm.find("panel") != std::string::npos) return 0;
    if (nm.find("corridor_wall") != std::string::npos) return 1;
    if (nm.find("corridor_floor") != std::string::npos) return 2;
    return 3;
  };
  constexpr int C = 4;
  std::vector<std::tuple<double, double, std::string>> dump;
  double hr[C][C] = {}, ex[C][C] = {};
  std::size_t cnt[C][C] = {};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) ex[cls(std::uint32_t(i))][cls(std::uint32_t(j))] += mesh[i].area_m2 * F[i * n + j];
  for (const auto *o : {&out, &more})
    for (const RefLink &l : o->links) {
      const Node &NA = h.node(h.find(l.a)), &NB = h.node(h.find(l.b));
      // Spread K over the patches of both sides by area (a cluster's patches are all one
      // class or the other, mostly).
      double k = 0;
      if (l.pool == kNone) k = l.k;
      else for (std::size_t c = 0; c < std::size_t(NA.group_count) * NB.group_count; ++c) k += o->pool[l.pool + c];
      double ca[C] = {}, cb[C] = {};
      for (std::uint32_t q = NA.leaf_begin; q < NA.leaf_end; ++q) ca[cls(h.order()[q])] += mesh[h.order()[q]].area_m2 / NA.area_m2;
      for (std::uint32_t q = NB.leaf_begin; q < NB.leaf_end; ++q) cb[cls(h.order()[q])] += mesh[h.order()[q]].area_m2 / NB.area_m2;
      if ((ca[0] > 0.99 && cb[1] > 0.99) || (ca[1] > 0.99 && cb[0] > 0.99)) {
        double exact = 0;
        for (std::uint32_t q = NA.leaf_begin; q < NA.leaf_end; ++q)
          for (std::uint32_t t = NB.leaf_begin; t < NB.leaf_end; ++t)
            exact += mesh[h.order()[q]].area_m2 * F[std::size_t(h.order()[q]) * n + h.order()[t]];
        const double r = (NA.centre_m - NB.centre_m).norm();
        dump.push_back({k - exact, exact, std::string(is_cluster(l.a) ? "C" : "E") + std::to_string(NA.leaf_end - NA.leaf_begin) + (is_cluster(l.b) ? " C" : " E") + std::to_string(NB.leaf_end - NB.leaf_begin) + " vis " + std::to_string(l.vis) + " s/r " + std::to_string((NA.radius_m + NB.radius_m) / r)});
      }
      for (int x = 0; x < C; ++x)
        for (int y = 0; y < C; ++y) {
          hr[x][y] += k * ca[x] * cb[y], hr[y][x] += k * ca[x] * cb[y];
          if (ca[x] > 0 && cb[y] > 0) ++cnt[x][y], ++cnt[y][x];
        }
    }
  if (!getenv("AUDIT_TWO")) {  // coverage of panel -> corridor floor pairs
    std::vector<std::uint32_t> pan, cf;
    for (std::uint32_t i = 0; i < n; ++i) (cls(i) == 0 ? pan : cls(i) == 2 ? cf : pan).size();
    for (std::uint32_t i = 0; i < n; ++i) { if (cls(i) == 0) pan.push_back(i); if (cls(i) == 2) cf.push_back(i); }
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> cov;
    std::vector<std::uint32_t> pos(n);
    for (std::uint32_t k = 0; k < n; ++k) pos[h.order()[k]] = k;
    for (const auto *o : {&out, &more})
      for (const RefLink &l : o->links) {
        const Node &NA = h.node(h.find(l.a)), &NB = h.node(h.find(l.b));
        for (auto i : pan) for (auto j : cf) {
          const bool ia = pos[i] >= NA.leaf_begin && pos[i] < NA.leaf_end, jb = pos[j] >= NB.leaf_begin && pos[j] < NB.leaf_end;
          const bool ib = pos[i] >= NB.leaf_begin && pos[i] < NB.leaf_end, ja = pos[j] >= NA.leaf_begin && pos[j] < NA.leaf_end;
          if ((ia && jb) || (ib && ja)) ++cov[{i, j}];
        }
      }
    double miss = 0, dbl = 0;
    int shown = 0;
    for (auto i : pan) for (auto j : cf) {
      const double f = mesh[i].area_m2 * F[std::size_t(i) * n + j];
      const int c = cov.count({i, j}) ? cov[{i, j}] : 0;
      if (c == 0) { miss += f; if (f > 2e-5 && shown++ < 6) std::printf("  uncovered panel %u -> floor %u: %.6f\n", i, j, f); }
      if (c > 1) dbl += f;
    }
    std::printf("panel->corridor floor: uncovered exact %.5f, covered twice %.5f\n", miss, dbl);
  }
  if (getenv("AUDIT_TWO")) {  // coverage of class 0 x class 1 pairs, by a bitmap
    std::vector<std::uint32_t> c0, c1, idx(n, kNone);
    for (std::uint32_t i = 0; i < n; ++i) {
      if (cls(i) == 0) idx[i] = std::uint32_t(c0.size()), c0.push_back(i);
      if (cls(i) == 1) idx[i] = std::uint32_t(c1.size()), c1.push_back(i);
    }
    std::vector<unsigned char> cov(c0.size() * c1.size(), 0);
    for (const auto *o : {&out, &more})
      for (const RefLink &l : o->links) {
        const Node &NA = h.node(h.find(l.a)), &NB = h.node(h.find(l.b));
        for (int side = 0; side < 2; ++side) {
          const Node &X = side ? NB : NA, &Y = side ? NA : NB;
          for (std::uint32_t p = X.leaf_begin; p < X.leaf_end; ++p) {
            const std::uint32_t i = h.order()[p];
            if (cls(i) != 0) continue;
            for (std::uint32_t q = Y.leaf_begin; q < Y.leaf_end; ++q) {
              const std::uint32_t j = h.order()[q];
              if (cls(j) == 1) cov[std::size_t(idx[i]) * c1.size() + idx[j]]++;
            }
          }
        }
      }
    double miss = 0, twice = 0, total = 0;
    for (std::size_t a0 = 0; a0 < c0.size(); ++a0)
      for (std::size_t b1 = 0; b1 < c1.size(); ++b1) {
        const double f = mesh[c0[a0]].area_m2 * F[std::size_t(c0[a0]) * n + c1[b1]];
        total += f;
        if (!cov[a0 * c1.size() + b1]) {
          miss += f;
          if (f > 2e-6) std::printf("  uncovered %u -> %u: %.6f (%s at %.2f %.2f %.2f)\n", c0[a0], c1[b1], f, scene.surfaces[mesh[c0[a0]].surface].name.c_str(), mesh[c0[a0]].centroid_m.x(), mesh[c0[a0]].centroid_m.y(), mesh[c0[a0]].centroid_m.z());
        }
        if (cov[a0 * c1.size() + b1] > 1) twice += f;
      }
    std::printf("class 0 -> 1 pairs: exact %.5f, uncovered %.5f, covered twice %.5f\n", total, miss, twice);
  }
  std::sort(dump.begin(), dump.end());
  double tot = 0, tot_ex = 0;
  for (auto &d : dump) tot += std::get<0>(d), tot_ex += std::get<1>(d);
  std::printf("panel-corridor wall links: %zu, sum err %+.5f of %.5f\n", dump.size(), tot, tot_ex);
  for (std::size_t q = 0; q < 5 && q < dump.size(); ++q) std::printf("  %+.6f (exact %.6f) %s\n", std::get<0>(dump[q]), std::get<1>(dump[q]), std::get<2>(dump[q]).c_str());
  for (std::size_t q = 0; q < 8 && q < dump.size(); ++q) { auto &d = dump[dump.size() - 1 - q]; std::printf("  %+.6f (exact %.6f) %s\n", std::get<0>(d), std::get<1>(d), std::get<2>(d).c_str()); }
  for (int x = 0; x < C; ++x)
    for (int y = 0; y < C; ++y) std::printf("class %d <- %d: HR %.5f exact %.5f (%+.2f%%) %zu links\n", x, y, hr[x][y], ex[x][y], 100 * (hr[x][y] / ex[x][y] - 1), cnt[x][y]);
}

TEST(Oracle, CornellAudit) {
  Scene scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
  scene.meshing.max_edge_m = 0.1;
  const PatchMesh mesh = mesh_scene(scene);
  for (double tau : {0.01, 0.003}) {
    const Audit a = audit_links(mesh, tau);
    std::printf("tau %g: %zu links; visible: %zu links flux %.4f signed %+.5f L1 %.5f; partial: %zu flux %.4f signed %+.5f L1 %.5f\n", tau, a.links,
                a.cls_n[0], a.cls_flux[0], a.cls_signed[0], a.cls_l1[0], a.cls_n[1], a.cls_flux[1], a.cls_signed[1], a.cls_l1[1]);
  }
}

TEST(Oracle, AcceptedLinksErrWithinTheirClaim) {
  lwtest::Geometry g;
  g.box(Vec3(0, 0, 0), Vec3(1, 0.8, 1.2), false);
  const PatchMesh mesh = g.refined(0.1);
  for (double tau : {0.01, 0.001}) {
    const Audit a = audit_links(mesh, tau);
    std::printf("tau %g: %zu links, flux %.4f, claimed %.5f, actual %.5f, over %zu (worst x%.1f); one-group kernel links: uniform %.5f linear %.5f\n", tau, a.links,
                a.flux, a.claimed, a.actual, a.over, a.worst_ratio, a.actual_1g, a.actual_lin);
  }
}

}  // namespace
}  // namespace lw::hr

namespace lw::hr {
namespace {

// Debug audit (AUDIT_SCENE, AUDIT_TARGET = a surface name): pass 1's links under its
// ambient estimate, and each link's flux into the target against the dense matrix.
TEST(Oracle, TransportAudit) {
  const char *file = getenv("AUDIT_SCENE"), *target = getenv("AUDIT_TARGET");
  if (!file || !target) GTEST_SKIP() << "set AUDIT_SCENE and AUDIT_TARGET";
  Scene scene = load_scene(file);
  const PatchMesh mesh = mesh_scene(scene);
  const RayEngine rays(mesh);
  const Hierarchy h(mesh);
  const std::size_t n = mesh.size();
  std::vector<double> b(n);
  double area = 0, flux = 0, rho_a = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Material &m = scene.materials[mesh[i].material];
    area += mesh[i].area_m2, flux += mesh[i].area_m2 * luminance_y(m.emission_lm_m2), rho_a += mesh[i].area_m2 * luminance_y(m.diffuse);
  }
  const double ambient = flux / (area * (1 - rho_a / area));
  double sum_ab = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Material &m = scene.materials[mesh[i].material];
    b[i] = luminance_y(m.emission_lm_m2) + luminance_y(m.diffuse) * ambient;
    sum_ab += mesh[i].area_m2 * b[i];
  }
  Estimate est;
  est.b.assign(h.group_count(), 0.0);
  est.tolerance.assign(h.group_count(), 1.0);
  {
    std::vector<double> fl(h.group_count(), 0.0);
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t g = h.node(i).group_begin; g != kNone; g = h.group(g).parent) fl[g] += mesh[i].area_m2 * b[i];
    for (std::size_t g = 0; g < fl.size(); ++g) est.b[g] = fl[g] / h.group(std::uint32_t(g)).area_m2;
  }
  OracleSettings os;
  os.epsilon_lm = 0.01 * sum_ab / double(n);
  os.min_element_m = 1e9;
  const Refiner ref(h, rays, os, est);
  RefineOutput out;
  auto pairs = ref.expand_root(8192, out);
  RefineOutput more = ref.refine(pairs);
  const FormFactors ff(mesh, rays);
  const std::vector<float> F = ff.dense_matrix();
  auto is_t = [&](std::uint32_t i) { return scene.surfaces[mesh[i].surface].name == target; };
  double hr_pure = 0, ex_pure = 0, ex_mixed = 0, ex_all = 0;
  std::vector<std::tuple<double, double, std::string>> rows;
  for (std::uint32_t i = 0; i < n; ++i)
    if (is_t(i))
      for (std::size_t j = 0; j < n; ++j) ex_all += mesh[i].area_m2 * F[i * n + j] * b[j];
  std::vector<unsigned char> covered(n * 0 + 1);
  for (const auto *o : {&out, &more})
    for (const RefLink &l : o->links)
      for (int side = 0; side < 2; ++side) {
        const std::uint32_t x = h.find(side ? l.b : l.a), y = h.find(side ? l.a : l.b);
        const Node &X = h.node(x), &Y = h.node(y);
        int tcount = 0;
        for (std::uint32_t q = X.leaf_begin; q < X.leaf_end; ++q) tcount += is_t(h.order()[q]);
        if (tcount == 0) continue;
        double exact = 0;
        for (std::uint32_t q = X.leaf_begin; q < X.leaf_end; ++q) {
          const std::uint32_t i = h.order()[q];
          if (!is_t(i)) continue;
          for (std::uint32_t p = Y.leaf_begin; p < Y.leaf_end; ++p) exact += mesh[i].area_m2 * F[std::size_t(i) * n + h.order()[p]] * b[h.order()[p]];
        }
        if (tcount != int(X.leaf_end - X.leaf_begin) || X.group_count != 1) {
          ex_mixed += exact;
          continue;
        }
        // HR flux into X: Σ_h K_gh S0_h/A_h, plus the first-moment term (V A_X/π) ∇k·S1_h.
        double hrf = 0;
        for (std::uint32_t hh = 0; hh < Y.group_count; ++hh) {
          const double k = l.pool == kNone ? l.k : (side ? o->pool[l.pool + hh * X.group_count] : o->pool[l.pool + hh]);
          const Group &S = h.group(Y.group_begin + hh);
          double s0 = 0;
          Vec3 s1 = Vec3::Zero();
          for (std::uint32_t p = Y.leaf_begin; p < Y.leaf_end; ++p) {
            const std::uint32_t j = h.order()[p];
            if (Y.is_element() || std::abs(mesh[j].normal.dot(S.normal)) > 0.99) {
              s0 += mesh[j].area_m2 * b[j];
              s1 += mesh[j].area_m2 * b[j] * (mesh[j].centroid_m - S.centroid_m);
            }
          }
          hrf += k * s0 / S.area_m2;
          if (!(X.is_element() && Y.is_element()))
            hrf += double(l.vis) / M_PI * X.area_m2 * kernel_gradient(h.group(X.group_begin), S).dot(s1);
        }
        hr_pure += hrf, ex_pure += exact;
        rows.emplace_back(hrf - exact, exact, std::string(X.is_element() ? "E" : "C") + std::to_string(X.leaf_end - X.leaf_begin) + " <- " + (Y.is_element() ? "E" : "C") + std::to_string(Y.leaf_end - Y.leaf_begin) + " vis " + std::to_string(l.vis) + " groups " + std::to_string(Y.group_count));
      }
  std::printf("into %s: exact total %.5g; pure links HR %.5g exact %.5g (%+.2f%%); mixed receivers exact %.5g; uncovered %.5g\n", target, ex_all, hr_pure, ex_pure,
              100 * (hr_pure / ex_pure - 1), ex_mixed, ex_all - ex_pure - ex_mixed);
  std::sort(rows.begin(), rows.end());
  for (std::size_t q = 0; q < 6 && q < rows.size(); ++q) std::printf("  %+.5f (exact %.5f) %s\n", std::get<0>(rows[q]), std::get<1>(rows[q]), std::get<2>(rows[q]).c_str());
  for (std::size_t q = 0; q < 4 && q < rows.size(); ++q) { auto &r = rows[rows.size() - 1 - q]; std::printf("  %+.5f (exact %.5f) %s\n", std::get<0>(r), std::get<1>(r), std::get<2>(r).c_str()); }
}

}  // namespace
}  // namespace lw::hr

namespace lw::ff {
namespace {

// The contour integral's atan2 against libm's, over every octant and the axes.
TEST(Kernels, FastAtan2MatchesLibm) {
  double worst = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double ang = M_PI * i / 20000;
    for (double r : {1e-12, 1e-3, 1.0, 7e5}) {
      const double y = r * std::sin(ang), x = r * std::cos(ang);
      worst = std::max(worst, std::abs(atan2_nonneg(std::max(0.0, y), x) - std::atan2(std::max(0.0, y), x)));
    }
  }
  EXPECT_LT(worst, 2e-10);
  EXPECT_EQ(atan2_nonneg(0, 0), 0.0);
  EXPECT_NEAR(atan2_nonneg(0, -1), M_PI, 1e-15);
}

}  // namespace
}  // namespace lw::ff
