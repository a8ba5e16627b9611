// Vertex values from patch values: a mean-preserving least-squares reconstruction
// (docs/render.md, "Interpolation").
//
// A patch's value B_i is the mean of the field over the patch. The renderer and the viewer
// interpolate vertex values linearly over each patch, so the interpolant's mean over patch i
// is the mean of its three corner values. The vertex values v of each planar region solve
//
//   min_v  Σ_i A_i (v̄_i − B_i)²  +  λ Σ_e A_e² |∇v_i − ∇v_j|²  +  ε Σ_i A_i² |∇v_i|²,
//
// where v̄_i = (v_a + v_b + v_c) / 3 is patch i's interpolated mean, ∇v_i the interpolant's
// (constant) gradient on patch i, the second sum runs over the region's interior edges e
// between patches i and j, with A_e = (A_i + A_j) / 2, and every term has the unit of
// A · B². The first term asks that each patch keep its mean; a region has about twice as
// many patches as vertices, so it holds in the least-squares sense. The second penalises the
// kinks of the interpolant between patches (its discrete curvature), which the first cannot
// see: without it, a pattern of vertex values whose three corners sum to zero on every
// patch (a triangular lattice's three-colouring) is free. It vanishes on linear fields, so a
// linear field is reproduced exactly, at the region's boundary too. The third, tiny, makes
// the fit unique where a region has too few patches to fix a plane (one or two patches).
//
// Both penalties vanish on constant fields, so summing the normal equations over a region's
// vertices gives Σ_i A_i v̄_i = Σ_i A_i B_i: each region's (and so each surface's) integral
// is kept exactly, whatever λ. Vertex values are clamped at zero afterwards (radiosity is not
// negative), which can break that only where the fit undershoots beside a dark patch.
#include "lightwell/radiosity.h"

#include "lw_parallel.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <map>
#include <utility>
#include <vector>

namespace lw {

namespace {

constexpr double kCurvatureWeight = 0.05;  // λ: against the patches' means (0.01 and 0.2 fit the Cornell Box worse)
constexpr double kGradientWeight = 1e-6;   // ε: a tie-breaker only (it moves linear fields by < 1e-6)

// The gradients of patch p's three barycentric coordinates (1/m): ∇λ_k = n × e_k / (2A) with
// e_k the edge opposite corner k, counter-clockwise about n.
std::array<Vec3, 3> barycentric_gradients(const Patch &p) {
  std::array<Vec3, 3> g;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = p.v[(k + 2) % 3] - p.v[(k + 1) % 3];
    g[std::size_t(k)] = p.normal.cross(e) / (2 * p.area_m2);
  }
  return g;
}

// The area-weighted mean of the patches around each vertex: the fallback where a region's
// system cannot be factored (it is positive definite for any region of non-degenerate
// patches, so this is a guard, not a path).
void area_means(const PatchMesh &pm, const std::vector<int> &faces, const std::vector<Rgb> &values,
                std::vector<Rgb> &out) {
  std::map<int, std::pair<double, Rgb>> acc;
  for (int f : faces) {
    const Patch &p = pm[std::size_t(f)];
    for (int c = 0; c < 3; ++c) {
      auto &a = acc.try_emplace(p.vertex[c], 0.0, Rgb::Zero()).first->second;
      a.first += p.area_m2;
      a.second += p.area_m2 * values[std::size_t(f)];
    }
  }
  for (const auto &[v, a] : acc)
    if (a.first > 0) out[std::size_t(v)] = a.second / a.first;
}

void fit_region(const PatchMesh &pm, const std::vector<int> &faces, const std::vector<Rgb> &values,
                std::vector<Rgb> &out) {
  // Local vertex numbering, in order of first appearance (deterministic).
  std::map<int, int> local;
  std::vector<int> global;
  for (int f : faces)
    for (int c = 0; c < 3; ++c) {
      const int v = pm[std::size_t(f)].vertex[c];
      if (local.emplace(v, int(global.size())).second) global.push_back(v);
    }
  const int nv = int(global.size());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(faces.size() * 9 * 6);
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(nv, 3);
  std::vector<std::array<Vec3, 3>> grad(faces.size());
  std::vector<std::array<int, 3>> corner(faces.size());
  // Interior edges: the two patches on each (sorted vertex pair).
  std::map<std::pair<int, int>, std::array<int, 2>> edges;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const Patch &p = pm[std::size_t(faces[k])];
    const double A = p.area_m2;
    grad[k] = barycentric_gradients(p);
    for (int a = 0; a < 3; ++a) corner[k][std::size_t(a)] = local.at(p.vertex[a]);
    for (int a = 0; a < 3; ++a) {
      rhs.row(corner[k][std::size_t(a)]) += (A / 3) * values[std::size_t(faces[k])].matrix().transpose();
      for (int b = 0; b < 3; ++b) {
        const double stiffness = A * grad[k][std::size_t(a)].dot(grad[k][std::size_t(b)]);
        t.emplace_back(corner[k][std::size_t(a)], corner[k][std::size_t(b)], A / 9 + kGradientWeight * A * stiffness);
      }
      const int u = corner[k][std::size_t(a)], w = corner[k][std::size_t((a + 1) % 3)];
      auto &e = edges.try_emplace({std::min(u, w), std::max(u, w)}, std::array<int, 2>{-1, -1}).first->second;
      (e[0] < 0 ? e[0] : e[1]) = int(k);
    }
  }
  for (const auto &[key, e] : edges) {
    if (e[1] < 0) continue;  // a boundary edge
    const std::size_t i = std::size_t(e[0]), j = std::size_t(e[1]);
    const double Ae = 0.5 * (pm[std::size_t(faces[i])].area_m2 + pm[std::size_t(faces[j])].area_m2);
    const double w = kCurvatureWeight * Ae * Ae;
    // ∇v_i − ∇v_j = Σ_k c_k v_k over the (up to four) vertices of the two patches.
    std::array<int, 6> idx{};
    std::array<Vec3, 6> coef{};
    for (int a = 0; a < 3; ++a) {
      idx[std::size_t(a)] = corner[i][std::size_t(a)];
      coef[std::size_t(a)] = grad[i][std::size_t(a)];
      idx[std::size_t(a + 3)] = corner[j][std::size_t(a)];
      coef[std::size_t(a + 3)] = -grad[j][std::size_t(a)];
    }
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b)
        t.emplace_back(idx[std::size_t(a)], idx[std::size_t(b)], w * coef[std::size_t(a)].dot(coef[std::size_t(b)]));
  }
  Eigen::SparseMatrix<double> M(nv, nv);
  M.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(M);
  Eigen::MatrixX3d v;
  if (ldlt.info() == Eigen::Success) v = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !v.allFinite()) {
    area_means(pm, faces, values, out);
    return;
  }
  for (int k = 0; k < nv; ++k)
    for (int c = 0; c < 3; ++c) out[std::size_t(global[std::size_t(k)])][c] = std::max(0.0, v(k, c));
}

}  // namespace

std::vector<Rgb> vertex_values(const PatchMesh &pm, const std::vector<Rgb> &values) {
  std::vector<Rgb> out(pm.mesh().n_vertices(), Rgb::Zero());
  std::vector<std::vector<int>> regions(std::size_t(std::max(pm.region_count(), 0)));
  for (std::size_t i = 0; i < pm.size(); ++i) {
    const Patch &p = pm[i];
    if (p.region < 0 || p.area_m2 <= 0) continue;
    if (std::size_t(p.region) >= regions.size()) regions.resize(std::size_t(p.region) + 1);
    regions[std::size_t(p.region)].push_back(int(i));
  }
  // Regions share no vertices, so they are fitted independently, each the same on any
  // thread count.
  lw::par::parallel_for(std::size_t(0), regions.size(), [&](std::size_t r) {
    if (!regions[r].empty()) fit_region(pm, regions[r], values, out);
  });
  return out;
}

}  // namespace lw
