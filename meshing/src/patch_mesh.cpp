// Planar regions, their refinement into patches, and the OpenMesh patch mesh.
#include "lightwell/meshing.h"
#include "lightwell/progress.h"

#include "refine.h"
#include "lw_parallel.h"


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace lw {

namespace {

// Triangles of one surface and material whose normals stay within this angle of the
// region's seed triangle form one planar region. The Cornell Box's left wall, a quad that
// is 3 mm out of plane over 0.55 m (0.3°), stays one region.
constexpr double kRegionCosTolerance = 0.99985;  // cos 1°

Vec3 tri_normal(const InputTriangle &t) { return (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]); }

// Disconnected pieces of one surface closer than this to a common plane are one region.
constexpr double kCoplanarDistance_m = 1e-4;
// Merging disconnected pieces compares every pair; curved surfaces with many pieces skip it.
constexpr std::size_t kMaxPiecesToMerge = 64;

// Welds the corners of `members` (indices into `tris`) by exact position: per member, the
// ids of its three corners; `*count` is the number of distinct positions.
std::vector<std::array<int, 3>> weld_corners(const std::vector<InputTriangle> &tris, const std::vector<int> &members,
                                             std::size_t *count) {
  std::unordered_map<Vec3, int, PositionHash> weld;
  std::vector<std::array<int, 3>> vid(members.size());
  for (std::size_t i = 0; i < members.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3 &p = tris[members[i]].p[k];
      vid[i][k] = weld.emplace(p, int(weld.size())).first->second;
    }
  *count = weld.size();
  return vid;
}

// Splits the triangles (indices into `tris`) of one surface and material into near-coplanar
// regions: grown across shared vertices while the normal stays within 1° of the seed's,
// then coplanar pieces (touching at T-junctions, or apart) are merged.
std::vector<std::vector<int>> planar_regions(const std::vector<InputTriangle> &tris,
                                             const std::vector<int> &members) {
  std::size_t corners = 0;
  const std::vector<std::array<int, 3>> vid = weld_corners(tris, members, &corners);
  std::vector<std::vector<int>> vertex_faces(corners);
  for (std::size_t i = 0; i < members.size(); ++i)
    for (int k = 0; k < 3; ++k) vertex_faces[vid[i][k]].push_back(int(i));

  std::vector<Vec3> normal(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) normal[i] = tri_normal(tris[members[i]]).normalized();
  std::vector<int> region(members.size(), -1);
  std::vector<std::vector<int>> pieces;  // indices into members
  for (std::size_t s = 0; s < members.size(); ++s) {
    if (region[s] >= 0) continue;
    const int r = int(pieces.size());
    pieces.emplace_back();
    std::vector<int> stack{int(s)};
    region[s] = r;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      pieces[r].push_back(i);
      for (int k = 0; k < 3; ++k)
        for (int j : vertex_faces[vid[i][k]])
          if (region[j] < 0 && normal[j].dot(normal[s]) >= kRegionCosTolerance) {
            region[j] = r;
            stack.push_back(j);
          }
    }
  }

  // Union of coplanar pieces: same orientation, and every vertex near the other's plane.
  std::vector<int> parent(pieces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  if (pieces.size() > 1 && pieces.size() <= kMaxPiecesToMerge) {
    for (std::size_t a = 0; a < pieces.size(); ++a)
      for (std::size_t b = a + 1; b < pieces.size(); ++b) {
        const int sa = pieces[a][0], sb = pieces[b][0];
        if (normal[sa].dot(normal[sb]) < kRegionCosTolerance) continue;
        const Vec3 &o = tris[members[sa]].p[0];
        bool coplanar = true;
        for (int i : pieces[b])
          for (int k = 0; k < 3 && coplanar; ++k)
            coplanar = std::abs(normal[sa].dot(tris[members[i]].p[k] - o)) <= kCoplanarDistance_m;
        if (coplanar) parent[find(int(b))] = find(int(a));
      }
  }
  std::map<int, std::vector<int>> merged;
  for (std::size_t p = 0; p < pieces.size(); ++p)
    for (int i : pieces[p]) merged[find(int(p))].push_back(members[i]);
  std::vector<std::vector<int>> out;
  for (auto &[root, list] : merged) out.push_back(std::move(list));
  return out;
}

struct RegionPatches {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  int surface = -1, material = -1;
  bool size_only = false;  // refined to the size bound alone (detail::Refined2D)
};

// Which input edges of a region the refinement must keep (per member, edge k from corner k
// to k+1): all but those shared by two consistently oriented triangles of one plane, such
// as the diagonal of a planar quad. A kept diagonal would be a needless constraint, and a
// long thin quad's diagonal meets its sides at a small angle, around which Delaunay
// refinement packs tiny patches. Creases (the 1° a region may bend) stay constrained, so
// that every patch lies in one plane.
std::vector<std::array<bool, 3>> constrained_edges(const std::vector<InputTriangle> &tris,
                                                   const std::vector<int> &members) {
  std::vector<std::array<bool, 3>> constrained(members.size(), {true, true, true});
  std::size_t corners = 0;
  const std::vector<std::array<int, 3>> vid = weld_corners(tris, members, &corners);
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> uses;  // edge -> (member, k)
  for (std::size_t i = 0; i < members.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = vid[i][k], b = vid[i][(k + 1) % 3];
      uses[{std::min(a, b), std::max(a, b)}].push_back({int(i), k});
    }
  auto longest = [&](const InputTriangle &t) {
    return std::max({(t.p[1] - t.p[0]).norm(), (t.p[2] - t.p[1]).norm(), (t.p[0] - t.p[2]).norm()});
  };
  for (const auto &[edge, u] : uses) {
    if (u.size() != 2) continue;
    const auto [i, ki] = u[0];
    const auto [j, kj] = u[1];
    if (vid[i][ki] != vid[j][(kj + 1) % 3]) continue;  // both run the same way: a fold
    const InputTriangle &ti = tris[members[i]], &tj = tris[members[j]];
    const Vec3 ni = tri_normal(ti).normalized(), nj = tri_normal(tj).normalized();
    // Coplanar: each triangle's far corner lies on the other's plane, to round-off.
    const double tol = 1e-9 * std::max(longest(ti), longest(tj));
    if (std::abs(ni.dot(tj.p[(kj + 2) % 3] - ti.p[ki])) <= tol &&
        std::abs(nj.dot(ti.p[(ki + 2) % 3] - tj.p[kj])) <= tol)
      constrained[i][ki] = constrained[j][kj] = false;
  }
  return constrained;
}

// Refines one region: project to its mean plane, refine in 2D, and lift every vertex back
// with the affine map of the input triangle that holds it. Each patch lies in one input
// triangle, or across input triangles of one plane (where those maps agree), so the
// patches tile the input exactly and the area is conserved.
RegionPatches refine_region_3d(const std::vector<InputTriangle> &tris, const std::vector<int> &members,
                               double max_edge_m) {
  RegionPatches out;
  out.surface = tris[members[0]].surface;
  out.material = tris[members[0]].material;

  double longest = 0;
  for (int i : members)
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (tris[i].p[(k + 1) % 3] - tris[i].p[k]).norm());
  if (longest <= max_edge_m) {  // already fine enough: the input triangles are the patches
    std::unordered_map<Vec3, int, PositionHash> weld;
    for (int i : members) {
      std::array<int, 3> f;
      for (int k = 0; k < 3; ++k) {
        const Vec3 &p = tris[i].p[k];
        auto [it, fresh] = weld.emplace(p, int(out.vertices.size()));
        if (fresh) out.vertices.push_back(p);
        f[k] = it->second;
      }
      out.faces.push_back(f);
    }
    return out;
  }

  Vec3 n(0, 0, 0);
  for (int i : members) n += tri_normal(tris[i]);
  n.normalize();
  const Vec3 a = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  const Vec3 b = n.cross(a);
  const Vec3 o = tris[members[0]].p[0];
  double min_cos = 1;
  std::vector<std::array<Eigen::Vector2d, 3>> flat(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    const InputTriangle &t = tris[members[i]];
    min_cos = std::min(min_cos, tri_normal(t).normalized().dot(n));
    for (int k = 0; k < 3; ++k) flat[i][k] = {(t.p[k] - o).dot(a), (t.p[k] - o).dot(b)};
  }
  // Projection shortens an edge by at most the cosine of its triangle's tilt, so the 2D
  // bound is tightened by it to keep the 3D edges under max_edge_m.
  const detail::Refined2D r =
      detail::refine_region(flat, constrained_edges(tris, members), max_edge_m * min_cos * (1 - 1e-9));

  out.size_only = r.size_only;
  std::vector<int> holder(r.vertices.size(), -1);
  for (std::size_t f = 0; f < r.faces.size(); ++f)
    for (int v : r.faces[f])
      if (holder[v] < 0) holder[v] = r.source[f];
  std::vector<int> remap(r.vertices.size(), -1);
  for (std::size_t v = 0; v < r.vertices.size(); ++v) {
    if (holder[v] < 0) continue;
    const auto &t2 = flat[holder[v]];
    const InputTriangle &t3 = tris[members[holder[v]]];
    auto cross = [](const Eigen::Vector2d &p, const Eigen::Vector2d &q, const Eigen::Vector2d &s) {
      return (q - p).x() * (s - p).y() - (q - p).y() * (s - p).x();
    };
    const Eigen::Vector2d &p = r.vertices[v];
    const double area = cross(t2[0], t2[1], t2[2]);
    const double b0 = cross(p, t2[1], t2[2]) / area, b1 = cross(t2[0], p, t2[2]) / area;
    remap[v] = int(out.vertices.size());
    out.vertices.push_back(b0 * t3.p[0] + b1 * t3.p[1] + (1 - b0 - b1) * t3.p[2]);
  }
  for (const auto &f : r.faces) out.faces.push_back({remap[f[0]], remap[f[1]], remap[f[2]]});
  return out;
}

}  // namespace

std::size_t PositionHash::operator()(const Vec3 &p) const {
  std::uint64_t h = 1469598103934665603ull, b;  // FNV-1a over the coordinates' bits
  for (double d : {p.x(), p.y(), p.z()}) {
    d = d == 0 ? 0 : d;  // -0 == +0
    std::memcpy(&b, &d, 8);
    h = (h ^ b) * 1099511628211ull;
  }
  return std::size_t(h);
}

// Assembles PatchMesh objects from per-region vertex and face lists.
class PatchMeshBuilder {
public:
  static PatchMesh build(const std::vector<RegionPatches> &regions) {
    PatchMesh pm;
    OMesh &m = pm.mesh_;
    PatchProperties &h = pm.props_;
    m.add_property(h.area_m2, "area_m2");
    m.add_property(h.normal, "normal");
    m.add_property(h.centroid_m, "centroid_m");
    m.add_property(h.surface, "surface_id");
    m.add_property(h.material, "material_id");
    m.add_property(h.region, "region_id");
    for (std::size_t r = 0; r < regions.size(); ++r) {
      const RegionPatches &rp = regions[r];
      // A vertex is added when a kept face first uses it, so that dropped faces leave no
      // loose vertices behind.
      std::vector<OMesh::VertexHandle> vh(rp.vertices.size());
      auto vertex = [&](int v) {
        if (!vh[v].is_valid()) {
          const Vec3 &p = rp.vertices[v];
          vh[v] = m.add_vertex(OMesh::Point(p.x(), p.y(), p.z()));
        }
        return vh[v];
      };
      for (const auto &f : rp.faces) {
        const Vec3 &p0 = rp.vertices[f[0]], &p1 = rp.vertices[f[1]], &p2 = rp.vertices[f[2]];
        const Vec3 cr = (p1 - p0).cross(p2 - p0);
        const double l2 = std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()});
        if (!(cr.norm() > 1e-12 * l2)) continue;  // a refinement sliver of no area
        OMesh::VertexHandle w[3] = {vertex(f[0]), vertex(f[1]), vertex(f[2])};
        OMesh::FaceHandle fh = m.add_face(w[0], w[1], w[2]);
        if (!fh.is_valid()) {
          // Non-manifold input within a region: the face gets its own vertices.
          for (int k = 0; k < 3; ++k) {
            const Vec3 &p = rp.vertices[f[k]];
            w[k] = m.add_vertex(OMesh::Point(p.x(), p.y(), p.z()));
          }
          fh = m.add_face(w[0], w[1], w[2]);
        }
        Patch patch;
        for (int k = 0; k < 3; ++k) patch.vertex[k] = w[k].idx();
        patch.v[0] = p0;
        patch.v[1] = p1;
        patch.v[2] = p2;
        patch.normal = cr.normalized();
        patch.area_m2 = 0.5 * cr.norm();
        patch.centroid_m = (p0 + p1 + p2) / 3.0;
        patch.surface = rp.surface;
        patch.material = rp.material;
        patch.region = int(r);
        if (std::size_t(fh.idx()) != pm.patches_.size())
          throw std::logic_error("patch mesh: face index out of step with patch list");
        m.property(h.area_m2, fh) = patch.area_m2;
        m.property(h.normal, fh) = patch.normal;
        m.property(h.centroid_m, fh) = patch.centroid_m;
        m.property(h.surface, fh) = patch.surface;
        m.property(h.material, fh) = patch.material;
        m.property(h.region, fh) = patch.region;
        pm.patches_.push_back(patch);
      }
    }
    pm.region_count_ = int(regions.size());
    return pm;
  }
};

PatchMesh PatchMesh::from_triangles(const std::vector<InputTriangle> &tris, const std::vector<int> &regions) {
  std::map<int, RegionPatches> by_region;
  std::map<int, std::unordered_map<Vec3, int, PositionHash>> weld;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const int r = regions.empty() ? int(i) : regions[i];
    RegionPatches &rp = by_region[r];
    auto &w = weld[r];
    rp.surface = tris[i].surface;
    rp.material = tris[i].material;
    std::array<int, 3> f;
    for (int k = 0; k < 3; ++k) {
      const Vec3 &p = tris[i].p[k];
      auto [it, fresh] = w.emplace(p, int(rp.vertices.size()));
      if (fresh) rp.vertices.push_back(p);
      f[k] = it->second;
    }
    rp.faces.push_back(f);
  }
  std::vector<RegionPatches> list;
  for (auto &[r, rp] : by_region) list.push_back(std::move(rp));
  return PatchMeshBuilder::build(list);
}

double PatchMesh::total_area_m2() const {
  double a = 0;
  for (const auto &p : patches_) a += p.area_m2;
  return a;
}

double PatchMesh::max_edge_m() const {
  double e = 0;
  for (const auto &p : patches_)
    for (int k = 0; k < 3; ++k) e = std::max(e, (p.v[(k + 1) % 3] - p.v[k]).norm());
  return e;
}

namespace {

// Peak memory per patch of meshing and a hierarchical solve (bytes): 5.3 KiB measured on the
// Honeybee house between 26,260 and 103,132 patches (313 and 720 MB peak resident).
constexpr double kBytesPerPatch = 5.5 * 1024;

// A face's edge-length target: its surface's, else its material's, else the scene's (m).
double target_edge_m(const Scene &scene, const InputTriangle &t) {
  double edge = scene.meshing.max_edge_m;
  if (scene.materials[t.material].max_edge_m) edge = *scene.materials[t.material].max_edge_m;
  if (scene.surfaces[t.surface].max_edge_m) edge = *scene.surfaces[t.surface].max_edge_m;
  return edge;
}

std::string thousands(double v) {
  std::string s = std::to_string(static_cast<unsigned long long>(std::min(v, 1.8e19)));
  for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(std::size_t(i), ",");
  return s;
}

}  // namespace

double estimate_patches(const Scene &scene) {
  // Delaunay refinement to a maximum edge e leaves triangles of mean area about
  // kMeanPatchShare × the equilateral √3/4 e² (measured on the bundled scenes), and every
  // input face is at least one patch.
  constexpr double kMeanPatchShare = 0.5;
  double n = 0;
  for (const InputTriangle &t : scene.triangles) {
    const double e_m = target_edge_m(scene, t);
    n += std::max(1.0, t.area_m2() / (kMeanPatchShare * std::sqrt(3.0) / 4 * e_m * e_m));
  }
  return n;
}

PatchMesh mesh_scene(const Scene &scene, MeshingStats *stats) {
  // Absurd sizes fail fast, before any work: a target of 0.5 mm, or one vertex 4,000 km out.
  const double n = estimate_patches(scene);
  if (n > double(scene.meshing.max_patches)) {
    const double gib = n * kBytesPerPatch / double(1ull << 30);
    char mem[64], edge[64];
    std::snprintf(mem, sizeof mem, "%.3g", gib);
    std::snprintf(edge, sizeof edge, "%g", scene.meshing.max_edge_m);
    throw InputError(scene.source.string(), "/meshing/max_patches",
                     "the scene would make about " + thousands(n) + " patches (about " + mem +
                         " GiB to mesh and solve), over the limit of " + thousands(double(scene.meshing.max_patches)) +
                         ": raise max_edge_m (now " + edge +
                         " m), check the model's scale and far-away vertices, or raise meshing.max_patches");
  }
  // Nor may a scene mesh itself into more memory than this machine has free.
  if (const double avail = available_memory_bytes(); avail > 0 && n * kBytesPerPatch > avail) {
    char need[64], have[64], edge[64];
    std::snprintf(need, sizeof need, "%.3g", n * kBytesPerPatch / double(1ull << 30));
    std::snprintf(have, sizeof have, "%.3g", avail / double(1ull << 30));
    std::snprintf(edge, sizeof edge, "%g", scene.meshing.max_edge_m);
    throw InputError(scene.source.string(), "/meshing/max_edge_m",
                     "the scene would make about " + thousands(n) + " patches, about " + need +
                         " GiB to mesh and solve, more than the " + have +
                         " GiB of memory free on this machine: raise max_edge_m (now " + edge +
                         " m) or solve it where there is more memory");
  }
  // Group by (surface, material), then split into planar regions.
  std::map<std::pair<int, int>, std::vector<int>> groups;
  for (std::size_t i = 0; i < scene.triangles.size(); ++i)
    groups[{scene.triangles[i].surface, scene.triangles[i].material}].push_back(int(i));
  std::vector<std::vector<int>> regions;
  for (const auto &[key, members] : groups)
    for (auto &r : planar_regions(scene.triangles, members)) regions.push_back(std::move(r));

  // Progress in patches to make, roughly: a region's area over its target edge squared.
  std::vector<std::size_t> work(regions.size());
  std::size_t total_work = 0;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const double edge_m = target_edge_m(scene, scene.triangles[regions[r][0]]);
    double area_m2 = 0;
    for (const int t : regions[r]) area_m2 += scene.triangles[t].area_m2();
    work[r] = 1 + std::size_t(std::min(1e9, 2.3 * area_m2 / (edge_m * edge_m)));
    total_work += work[r];
  }
  Progress progress("meshing", total_work);
  std::vector<RegionPatches> refined(regions.size());
  lw::par::parallel_for(std::size_t(0), regions.size(), [&](std::size_t r) {
    const InputTriangle &first = scene.triangles[regions[r][0]];
    try {
      refined[r] = refine_region_3d(scene.triangles, regions[r], target_edge_m(scene, first));
      progress.add(work[r]);
    } catch (const std::length_error &e) {
      const Surface &s = scene.surfaces[std::size_t(first.surface)];
      throw InputError(s.file, "surface \"" + s.name + "\"",
                       std::string(e.what()) + ": its faces have angles too sharp to mesh (needles); remove them "
                                               "or snap their corners (meshing.weld_m)");
    }
  });
  PatchMesh mesh = PatchMeshBuilder::build(refined);
  progress.finish();

  if (stats) {
    *stats = MeshingStats{};
    stats->surfaces = scene.surfaces.size();
    stats->regions = regions.size();
    stats->patches = mesh.size();
    stats->vertices = mesh.mesh().n_vertices();
    stats->dropped_degenerate = scene.dropped_degenerate;
    stats->input_area_m2 = scene.input_area_m2;
    stats->patch_area_m2 = mesh.total_area_m2();
    stats->max_edge_m = mesh.max_edge_m();
    std::set<int> needles;
    for (const RegionPatches &r : refined)
      if (r.size_only) needles.insert(r.surface);
    for (int s : needles)
      stats->warnings.push_back(scene.surfaces[std::size_t(s)].file + ": surface \"" + scene.surfaces[std::size_t(s)].name +
                                "\" has faces with angles too sharp for quality triangles (needles): they were meshed "
                                "to the edge length alone, with slivers");
    if (!mesh.patches().empty()) {
      auto [lo, hi] = std::minmax_element(mesh.patches().begin(), mesh.patches().end(),
                                          [](const Patch &x, const Patch &y) { return x.area_m2 < y.area_m2; });
      stats->min_patch_area_m2 = lo->area_m2;
      stats->max_patch_area_m2 = hi->area_m2;
    }
  }
  return mesh;
}

}  // namespace lw
