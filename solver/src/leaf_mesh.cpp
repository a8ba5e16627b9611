// The leaves of the hierarchy as a conforming patch mesh (hierarchical.h).
//
// Elements split at their edge midpoints, computed as ½(a + b), which floating point gives
// bit for bit whichever side computes it. So a T-vertex, where a split element meets an
// unsplit neighbour, lies exactly at a point of the neighbour's edge that is itself a corner
// of some leaf of the same region: looking up the midpoint of each leaf edge among the
// region's corners finds them all, recursively for deeper splits.
#include "hierarchical.h"
#include "lw_parallel.h"


#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <unordered_set>

namespace lw::hr {

namespace {

using CornerSet = std::unordered_set<Vec3, PositionHash>;

// The corners of the region's leaves strictly inside edge (a, b), in order from a.
void edge_points(const CornerSet &corners, const Vec3 &a, const Vec3 &b, int depth,
                 std::vector<Vec3> &out) {
  if (depth > 2 * kMaxDepth) return;
  const Vec3 m = 0.5 * (a + b);
  if (!corners.count(m)) return;
  edge_points(corners, a, m, depth + 1, out);
  out.push_back(m);
  edge_points(corners, m, b, depth + 1, out);
}

}  // namespace

PatchMesh conforming_leaf_mesh(const Hierarchy &h, const std::vector<std::uint32_t> &leaves,
                               std::vector<std::uint32_t> *face_leaf) {
  const PatchMesh &mesh = h.mesh();
  std::vector<std::array<Vec3, 3>> tri(leaves.size());
  lw::par::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t i) { tri[i] = h.triangle(h.ref(leaves[i])); });
  // Corners per region (only regions with a split element can have T-vertices).
  std::vector<char> split_region(std::size_t(mesh.region_count()), 0);
  for (std::uint32_t id : leaves)
    if (h.node(id).depth > 0) split_region[std::size_t(mesh[h.node(id).patch].region)] = 1;
  std::vector<CornerSet> corners(split_region.size());
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    const int region = mesh[h.node(leaves[i]).patch].region;
    if (split_region[std::size_t(region)])
      for (const Vec3 &v : tri[i]) corners[std::size_t(region)].insert(v);
  }
  // Each leaf's polygon with its T-vertices, then its triangles: the leaf itself, or a fan
  // about its centroid through them.
  std::vector<std::vector<InputTriangle>> faces(leaves.size());
  lw::par::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t i) {
    const Patch &p = mesh[h.node(leaves[i]).patch];
    const auto &t = tri[i];
    std::vector<Vec3> poly;
    if (split_region[std::size_t(p.region)]) {
      for (int k = 0; k < 3; ++k) {
        poly.push_back(t[k]);
        edge_points(corners[std::size_t(p.region)], t[k], t[(k + 1) % 3], 0, poly);
      }
    }
    if (poly.size() <= 3) {
      faces[i].push_back({{t[0], t[1], t[2]}, p.surface, p.material});
      return;
    }
    const Vec3 c = (t[0] + t[1] + t[2]) / 3.0;
    for (std::size_t k = 0; k < poly.size(); ++k) faces[i].push_back({{c, poly[k], poly[(k + 1) % poly.size()]}, p.surface, p.material});
  });
  // PatchMesh::from_triangles lays faces out region by region, in order within each: so do
  // we, so that face f of the mesh is all[f].
  std::vector<std::size_t> order(leaves.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return mesh[h.node(leaves[a]).patch].region < mesh[h.node(leaves[b]).patch].region;
  });
  std::vector<InputTriangle> all;
  std::vector<int> regions;
  face_leaf->clear();
  for (std::size_t i : order)
    for (const InputTriangle &f : faces[i]) {
      all.push_back(f);
      regions.push_back(mesh[h.node(leaves[i]).patch].region);
      face_leaf->push_back(std::uint32_t(i));
    }
  PatchMesh out = PatchMesh::from_triangles(all, regions);
  if (out.size() != all.size())
    throw std::logic_error("hierarchical: a leaf face was degenerate in the leaf mesh");
  return out;
}

}  // namespace lw::hr
