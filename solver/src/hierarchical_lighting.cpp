// Light at the leaves and at measurement points through the hierarchy (hierarchical.h):
// point sources, whose rays prove whole clusters hidden; and grids, which gather from each
// node at the level the point needs.
#include "hierarchical.h"

#include "direct_light.h"
#include "ff_kernels.h"

#include "lightwell/progress.h"
#include "lw_parallel.h"


#include <algorithm>
#include <cmath>

namespace lw::hr {

namespace {

// A cluster of at least this many patches is tested for being hidden from a light, by
// kCullRays rays over its cone, if they then lie at most kCullSpacing (rad) apart.
constexpr std::uint32_t kCullPatches = 8;
constexpr int kCullRays = 64;
constexpr double kCullSpacing = 0.05;
constexpr double kCullMargin = 1.05;
constexpr std::uint64_t kCullSalt = 0x63756c6c6c697421ull;    // "culllit!"
constexpr std::uint64_t kGridNodeSalt = 0x677269646e6f6465ull;  // "gridnode"
constexpr std::uint64_t kSubSalt = 0x7375622d656c656dull;     // "sub-elem"

// Gathering at a point: a node's kernel needs it this far: r ≥ kSeparation ρ.
constexpr double kSeparation = 1.5;
constexpr double kIntegral = 10;  // as links.cpp: remainder of the moment kernel, kIntegral (ρ/r)⁴
constexpr int kMinRays = 2, kMaxRays = 16;
constexpr double kPenumbraRays = 16;  // as links.cpp
constexpr int kMaxPenumbraRays = 64;
constexpr double kPartialShare = 0.05;  // as links.cpp
constexpr double kGridShare = 0.1;
constexpr double kCoarseLook = 4;  // the first look's ε, in τ × the scene's mean  // of τ, relative to the point's own illuminance
constexpr double kDimFloor = 0.02;  // at least this share of the scene's mean (points are few: a dark corner is read closely)

// Whether every point of group g lies behind (or in) the plane through p with normal n as
// seen from p: the group cannot face p.
bool group_faces(const Group &g, const Vec3 &p) {
  const double s = std::sin(g.spread_rad);
  return g.normal.dot(p - g.centroid_m) + g.radius_m * s + s * ((p - g.centroid_m).norm() + g.radius_m) > 0;
}



// Whether the light sees nothing of cluster id: rays from the light over the cone its
// bounding sphere subtends all stop first at a patch outside it. (Rays to points drawn on
// the cluster cannot show this: a small part that the light sees, a wall of its own room in
// a cluster of the house, may get no point.) Only narrow cones are tested, so that the rays
// lie closer than kCullSpacing apart, finer than any door; wider ones are descended.
bool hidden_from(const Hierarchy &h, std::uint32_t id, const PointLight &light, std::size_t l, std::uint64_t seed,
                 const RayEngine &rays, std::uint64_t *cast) {
  const Node &nd = h.node(id);
  const Vec3 axis = nd.centre_m - light.position_m;
  const double d = axis.norm();
  if (!(d > kCullMargin * nd.radius_m)) return false;  // the light is in or at the cluster
  const double sin_a = nd.radius_m / d, cos_a = std::sqrt(std::max(0.0, 1 - sin_a * sin_a));
  if (std::asin(sin_a) * 2 / std::sqrt(double(kCullRays)) > kCullSpacing) return false;
  Vec3 t, b;
  const Vec3 w = axis / d;
  detail::basis(w, &t, &b);
  detail::Rng rng(detail::hash3(seed, kCullSalt ^ l, id));
  const double ru = rng.uniform(), rv = rng.uniform();
  for (int k = 0; k < kCullRays; ++k) {
    double u, v;
    detail::hammersley(k, kCullRays, ru, rv, &u, &v);
    const double cos_t = 1 - u * (1 - cos_a), sin_t = std::sqrt(std::max(0.0, 1 - cos_t * cos_t));
    const double phi = 2 * M_PI * v;
    const Vec3 dir = cos_t * w + sin_t * (std::cos(phi) * t + std::sin(phi) * b);
    ++*cast;
    const RayEngine::Hit hit = rays.intersect(light.position_m, dir, 0, d + nd.radius_m);
    // Through, onto it, or onto glazing (which the light may pass): not hidden.
    if (!hit.hit || h.holds(id, std::uint32_t(hit.patch)) || rays.patch_transmittance(hit.patch) > 0) return false;
  }
  return true;
}

}  // namespace

PatchDirect patch_direct(const Scene &scene, const Hierarchy &h, const RayEngine &rays, const FormFactorSettings &ff) {
  const std::size_t n = h.patch_count();
  PatchDirect out;
  out.lx.assign(n, Rgb::Zero());
  out.partial.assign(n, 0);
  out.light_begin.assign(n + 1, 0);
  out.daylight.assign(n, Rgb::Zero());
  const int samples = std::max(1, ff.rays_per_pair);
  if (const auto sky = direct::sky_of(scene)) {
    // Daylight on every patch: the sky is everywhere, so no culling by cluster.
    Progress progress("daylight", n);
    std::vector<std::uint64_t> cast(n, 0);
    lw::par::parallel_for(std::size_t(0), n, [&](std::size_t i) {
      const Patch &p = h.mesh()[i];
      bool part = false;
      out.daylight[i] = direct::daylight_on_triangle(*sky, p.v, p.normal, i, ff.seed, samples, rays, &cast[i], &part);
      out.lx[i] += out.daylight[i];
      out.partial[i] |= part;
      progress.add();
    });
    for (auto c : cast) out.rays += c;
  }
  if (scene.lights.empty()) return out;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> reached;  // (patch, light)
  Progress progress("point sources", scene.lights.size());
  for (std::size_t l = 0; l < scene.lights.size(); ++l) {
    const PointLight &light = scene.lights[l];
    // Down the tree, level by level: clusters behind the light or hidden from it stop.
    std::vector<std::uint32_t> frontier{h.root()}, patches;
    while (!frontier.empty()) {
      std::vector<std::vector<std::uint32_t>> next(frontier.size());
      std::vector<std::uint64_t> cast(frontier.size(), 0);
      lw::par::parallel_for(std::size_t(0), frontier.size(), [&](std::size_t i) {
        const std::uint32_t id = frontier[i];
        const Node &nd = h.node(id);
        if (nd.is_element()) {
          next[i].push_back(id | 0x80000000u);  // a patch: evaluate it
          return;
        }
        bool faces = false;
        for (std::uint32_t g = nd.group_begin; g < nd.group_begin + nd.group_count && !faces; ++g)
          faces = group_faces(h.group(g), light.position_m);
        if (!faces) return;
        if (nd.leaf_end - nd.leaf_begin >= kCullPatches && hidden_from(h, id, light, l, ff.seed, rays, &cast[i]))
          return;
        for (int k = 0; k < nd.child_count; ++k) next[i].push_back(h.child(nd, k));
      });
      frontier.clear();
      for (std::size_t i = 0; i < next.size(); ++i) {
        out.rays += cast[i];
        for (std::uint32_t id : next[i]) {
          if (id & 0x80000000u) patches.push_back(id & 0x7fffffffu);
          else frontier.push_back(id);
        }
      }
    }
    // At the patches: lighting.cpp's kernel with the dense seeds.
    std::vector<Rgb> e(patches.size());
    std::vector<std::uint8_t> partial(patches.size());
    std::vector<std::uint64_t> cast(patches.size(), 0);
    lw::par::parallel_for(std::size_t(0), patches.size(), [&](std::size_t k) {
      const Patch &p = h.mesh()[patches[k]];
      bool part = false;
      e[k] = direct::point_light_on_triangle(light, l, p.v, p.normal, p.area_m2, patches[k], ff.seed, samples, rays,
                                             &cast[k], &part);
      partial[k] = part;
    });
    for (std::size_t k = 0; k < patches.size(); ++k) {
      out.rays += cast[k];
      if (!(e[k].maxCoeff() > 0)) continue;
      out.lx[patches[k]] += e[k];
      out.partial[patches[k]] |= partial[k];
      reached.emplace_back(patches[k], std::uint32_t(l));
    }
    progress.add();
  }
  std::sort(reached.begin(), reached.end());
  for (const auto &pl : reached) ++out.light_begin[pl.first + 1];
  for (std::size_t i = 0; i < n; ++i) out.light_begin[i + 1] += out.light_begin[i];
  out.light.reserve(reached.size());
  for (const auto &pl : reached) out.light.push_back(pl.second);
  return out;
}

namespace {

// The light that reaches a point (x facing nx) from the hierarchy's surfaces: each node at
// the level the point needs, a contribution wrong by at most eps (lx). Adds the emitters'
// own exitance to `direct` and the reflected rest to `indirect` (lx per channel).
// With `record`, it also keeps each term's weights, so that the same gather can be replayed
// on other radiosities (GatherTerm).
void gather_at(const HierarchicalSolve &hs, const RayEngine &rays, const Vec3 &x, const Vec3 &nx, std::uint64_t salt,
               double eps, Rgb &direct, Rgb &indirect, std::vector<GatherTerm> *record = nullptr) {
  const Hierarchy &h = hs.h;
  const FormFactorSettings &ff = hs.form_factors;
  Group at;  // the point as a group of unit area
  at.normal = nx;
  at.centroid_m = x;
  at.area_m2 = 1;
  std::vector<std::uint32_t> stack{h.root()};
  while (!stack.empty()) {
    const std::uint32_t id = stack.back();
    stack.pop_back();
    const Node &nd = h.node(id);
    // A leaf's exact contribution, as the dense grid computes it: contour integral and rays.
    auto exact = [&] {
      const Rgb &B = hs.group_b[nd.group_begin], &E = hs.group_e[nd.group_begin];
      if (B.maxCoeff() <= 0) return;
      const std::array<Vec3, 3> t = h.triangle(h.ref(id));
      const Vec3 &normal = h.group(nd.group_begin).normal;
      const ff::Tri tri = ff::Tri::make(t.data(), normal, nd.area_m2);
      const std::uint64_t key = nd.depth == 0 ? std::uint64_t(nd.patch) : (h.ref(id) ^ kSubSalt);
      int cast = 0;
      const double f = ff::point_to_triangle_visible(x, nx, tri, ff::point_seed(salt, key, ff.seed), ff, rays, &cast);
      if (f <= 0) return;
      direct += f * E;
      indirect += f * (B - E).max(0.0);
      if (record) record->push_back({nd.group_begin, float(f), {0, 0, 0}});
    };
    // What the kernel cannot hold at this node: its children, or a leaf exactly. A leaf far
    // enough and small enough for the kernel takes it (and a few rays) instead.
    auto open = [&] {
      if (nd.is_element() && nd.is_leaf()) exact();
      for (int c = nd.child_count - 1; c >= 0; --c) stack.push_back(h.child(nd, c));
    };
    const double r = (nd.centre_m - x).norm();
    if (r < kSeparation * nd.radius_m) {
      open();
      continue;
    }
    // The node's groups as sources: the moment-corrected kernel of their mean, and their
    // first moments (radiosity that is not even over a group); the oracle's error is what
    // that leaves of the kernel's variation over them, and the kernel's remainder.
    double F[kMaxGroups] = {}, e_unocc = 0, err = 0;
    Vec3 grad[kMaxGroups];
    bool cut = false;  // the point's plane cuts a group through its centroid
    const double integral = kIntegral * std::pow(nd.radius_m / r, 4);
    for (int g = 0; g < nd.group_count; ++g) {
      const std::uint32_t gi = nd.group_begin + std::uint32_t(g);
      const Group &G = h.group(gi);
      const double tol_g = G.radius_m * std::sin(G.spread_rad);
      const auto [lo, hi] = heights(G, nx, x);
      const double above = G.normal.dot(x - G.centroid_m);
      if (hi <= 0 || above <= tol_g) continue;  // behind the point, or the point behind it
      // A group that the point's plane cuts (a wall beside a work plane): the smooth kernel
      // counts its part behind, at most |lowest height| / centroid height of its light, as
      // links.cpp; through the centroid, it holds nothing.
      const double m = nx.dot(G.centroid_m - x);
      const double behind = lo < 0 ? (m > 0 ? -lo / m : 1e9) : 0.0;
      if (behind >= 1 || above - tol_g < G.radius_m * 1e-9) {
        cut = true;
        break;
      }
      F[g] = group_kernel(at, G);
      grad[g] = kernel_gradient(at, G);
      const double e = F[g] * luminance_y(hs.group_b[gi]);
      e_unocc += e;
      err += e * (integral + behind + kernel_residual(G, x, nx));
    }
    if (cut) {
      open();
      continue;
    }
    if (!(e_unocc > 0)) continue;
    if (err > eps || e_unocc > kMaxRays * eps) {
      open();
      continue;
    }
    // Visibility of the node from the point: rays to points drawn over it (every part before
    // any twice), each weighted by the kernel; n = E/ε of them (the Laplace bound, as
    // links), in two independent sets: one decides whether to open the node, the other gives
    // an accepted node's visible fraction (as links.cpp, which says why).
    const int nr = std::clamp(int(std::ceil(e_unocc / eps)), kMinRays, kMaxRays);
    detail::Rng rng(detail::hash3(salt, kGridNodeSalt ^ id, ff.seed));
    struct Rays {
      int valid = 0, seen = 0;
      double wsum = 0, wvis = 0;
    };
    auto cast = [&](int n) {
      const std::uint64_t off = rng.next() >> 40;
      const double su = rng.uniform(), sv = rng.uniform();
      Rays out;
      for (int s = 0; s < 2 * n && out.valid < n; ++s) {
        double u, v;
        detail::hammersley(s, 2 * n, su, sv, &u, &v);
        Vec3 ny;
        double wy;
        const Vec3 y = h.sample(id, std::uint64_t(s) + off, u, v, &ny, &wy);
        const Vec3 d = y - x;
        const double r2 = d.squaredNorm();
        const double w = wy * std::max(0.0, nx.dot(d)) * std::max(0.0, -ny.dot(d)) / (r2 * r2);
        if (!(w > 0)) continue;
        ++out.valid;
        const double vis = rays.visibility(x, nx, y, ny);
        out.seen += vis > 0;
        out.wsum += w;
        out.wvis += vis * w;
      }
      return out;
    };
    const Rays decide = cast(nr);
    const bool partial = decide.seen > 0 && decide.seen < decide.valid;
    if (decide.valid == 0 || (partial && e_unocc > kPartialShare * eps)) {
      open();
      continue;
    }
    const Rays value = cast(partial ? std::clamp(int(std::ceil(kPenumbraRays * e_unocc / eps)), nr, kMaxPenumbraRays) : nr);
    if (value.seen == 0 || !(value.wsum > 0)) continue;
    const double wsum = value.wsum, wvis = value.wvis;
    const double vis = wvis / wsum;
    for (int g = 0; g < nd.group_count; ++g) {
      if (!(F[g] > 0)) continue;
      const std::uint32_t gi = nd.group_begin + std::uint32_t(g);
      const Rgb b = F[g] * hs.group_b[gi] + (grad[g].transpose() * hs.group_b1[gi]).transpose().array() / M_PI;
      const Rgb e = F[g] * hs.group_e[gi] + (grad[g].transpose() * hs.group_e1[gi]).transpose().array() / M_PI;
      direct += vis * e.max(0.0);
      indirect += vis * (b - e).max(0.0);
      if (record)
        record->push_back({gi, float(vis * F[g]),
                           {float(vis * grad[g].x() / M_PI), float(vis * grad[g].y() / M_PI), float(vis * grad[g].z() / M_PI)}});
    }
  }
}

// A grid point's gather: a coarse look first (ε from the scene's mean), then the gather itself
// with ε relative to what the point receives (its `direct` light and the look's reflected
// light): a dark corner is read as closely as a bright desk.
void gather_point(const HierarchicalSolve &hs, const RayEngine &rays, const Vec3 &x, const Vec3 &nx, std::uint64_t salt,
                  Rgb &direct, Rgb &indirect, std::vector<GatherTerm> *record = nullptr) {
  const double coarse = kCoarseLook * hs.link_tolerance * hs.mean_irradiance_lx;
  Rgb d1 = direct, i1(0, 0, 0);
  gather_at(hs, rays, x, nx, salt, coarse, d1, i1);
  const double e1 = luminance_y(d1 + i1);
  gather_at(hs, rays, x, nx, salt, kGridShare * hs.link_tolerance * std::max(e1, kDimFloor * hs.mean_irradiance_lx),
            direct, indirect, record);
}

}  // namespace

GridResult grid_from_hierarchy(const Scene &scene, const Grid &grid, const HierarchicalSolve &hs,
                               const RayEngine &rays) {
  return direct::illuminance_over_grid(
      scene, grid, rays, [&](const Vec3 &x, const Vec3 &nx, std::uint64_t salt, Rgb &direct, Rgb &indirect) {
        gather_point(hs, rays, x, nx, salt, direct, indirect);
      });
}

std::vector<GatherTerm> record_gather(const HierarchicalSolve &hs, const RayEngine &rays, const Vec3 &x,
                                      const Vec3 &nx, std::uint64_t salt, const Rgb &direct_lx) {
  std::vector<GatherTerm> terms;
  Rgb direct = direct_lx, indirect(0, 0, 0);
  gather_point(hs, rays, x, nx, salt, direct, indirect, &terms);
  return terms;
}

Rgb replay_gather(const HierarchicalSolve &hs, const std::vector<GatherTerm> &terms) {
  Rgb sum = Rgb::Zero();
  for (const GatherTerm &t : terms) {
    const Eigen::Vector3d g(t.grad[0], t.grad[1], t.grad[2]);
    sum += double(t.weight) * hs.group_b[t.group] + (g.transpose() * hs.group_b1[t.group]).transpose().array();
  }
  return sum;
}

}  // namespace lw::hr
