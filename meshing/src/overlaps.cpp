// Repairs of messy input geometry, on the scene's input triangles.
//
// Cracks: corners closer than a tolerance are welded (weld_corners), so that a wall that
// misses the floor by 2 mm meets it.
//
// Coplanar overlapping faces (a window drawn on top of its wall, a face drawn twice): the
// later face wins. Faces are grouped by plane and orientation; within a plane, a triangle
// that a later one overlaps with area is cut by polygon_cut, so that every point of the
// plane is covered once, by the last face drawn there. Faces back to back (opposite
// orientations) are two sides, not an overlap, and are kept.
#include "geometry_io.h"
#include "polygon_cut.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

namespace lw {

namespace {

using P2 = Eigen::Vector2d;

// Whether two 2D triangles share an area: no edge direction of either separates them by
// more than -tol (touching along an edge or at a corner is no overlap).
bool overlap2d(const std::array<P2, 3> &a, const std::array<P2, 3> &b, double tol) {
  for (const auto *t : {&a, &b})
    for (int k = 0; k < 3; ++k) {
      const P2 e = (*t)[(k + 1) % 3] - (*t)[k];
      const P2 axis(-e.y(), e.x());
      const double len = axis.norm();
      if (!(len > 0)) continue;
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const P2 &p : a) amin = std::min(amin, p.dot(axis) / len), amax = std::max(amax, p.dot(axis) / len);
      for (const P2 &p : b) bmin = std::min(bmin, p.dot(axis) / len), bmax = std::max(bmax, p.dot(axis) / len);
      if (amax <= bmin + tol || bmax <= amin + tol) return false;
    }
  return true;
}

}  // namespace

std::size_t weld_corners(Scene &scene, double tol_m) {
  if (!(tol_m > 0) || scene.triangles.empty()) return 0;
  const std::size_t n = 3 * scene.triangles.size();
  auto corner = [&](std::size_t k) -> Vec3 & { return scene.triangles[k / 3].p[k % 3]; };
  // Corners hashed into cells of tol_m, relative to the first corner (precision far out).
  const Vec3 o = corner(0);
  struct Key {
    long long x, y, z;
    bool operator==(const Key &k) const { return x == k.x && y == k.y && z == k.z; }
  };
  struct Hash {
    std::size_t operator()(const Key &k) const {
      return std::size_t(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
    }
  };
  auto key_of = [&](const Vec3 &p) {
    const Vec3 q = (p - o) / tol_m;
    return Key{std::llround(std::floor(q.x())), std::llround(std::floor(q.y())), std::llround(std::floor(q.z()))};
  };
  std::unordered_map<Key, std::vector<std::size_t>, Hash> cells;
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t(0));
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // Corners in order: each joins every earlier corner within tol_m; a set's representative
  // is its first corner, so the result does not depend on hashing or threads.
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = corner(i);
    const Key k = key_of(p);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          auto it = cells.find(Key{k.x + dx, k.y + dy, k.z + dz});
          if (it == cells.end()) continue;
          for (std::size_t j : it->second)
            if ((corner(j) - p).norm() <= tol_m) {
              const std::size_t a = find(i), b = find(j);
              if (a != b) parent[std::max(a, b)] = std::min(a, b);
            }
        }
    cells[k].push_back(i);
  }
  std::size_t moved = 0;
  std::vector<Vec3> rep(n);
  for (std::size_t i = 0; i < n; ++i) rep[i] = corner(find(i));
  for (std::size_t i = 0; i < n; ++i)
    if (rep[i] != corner(i)) corner(i) = rep[i], ++moved;
  if (!moved) return 0;
  // Faces that welding collapsed are dropped, as degenerate faces are.
  std::vector<InputTriangle> kept;
  kept.reserve(scene.triangles.size());
  scene.input_area_m2 = 0;
  for (const auto &t : scene.triangles) {
    if (!bounds_area(t)) {
      ++scene.dropped_degenerate;
      continue;
    }
    scene.input_area_m2 += t.area_m2();
    kept.push_back(t);
  }
  scene.triangles = std::move(kept);
  return moved;
}

std::size_t cut_coplanar_overlaps(Scene &scene, double tol_m) {
  const std::size_t n = scene.triangles.size();
  // Plane keys: the unit normal to 10⁻⁶ and the offset to tol_m. Faces whose planes differ by
  // less than that but round apart are left as they are.
  std::vector<std::pair<std::array<long long, 4>, int>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto &t = scene.triangles[i];
    const Vec3 nn = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
    const double d = nn.dot(t.p[0]);
    keyed[i] = {{std::llround(nn.x() * 1e6), std::llround(nn.y() * 1e6), std::llround(nn.z() * 1e6),
                 std::llround(d / tol_m)},
                int(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::map<int, std::vector<int>> cutters;  // triangle -> the later triangles that overlap it
  for (std::size_t g0 = 0; g0 < n;) {
    std::size_t g1 = g0 + 1;
    while (g1 < n && keyed[g1].first == keyed[g0].first) ++g1;
    if (g1 - g0 > 1) {
      const auto &t0 = scene.triangles[std::size_t(keyed[g0].second)];
      const Vec3 nn = (t0.p[1] - t0.p[0]).cross(t0.p[2] - t0.p[0]).normalized();
      Vec3 a, b;
      plane_axes(nn, &a, &b);
      const Vec3 o = t0.p[0];
      struct Flat {
        int tri;
        std::array<P2, 3> p;
        double lo, hi;  // extent along a
      };
      std::vector<Flat> flat;
      for (std::size_t k = g0; k < g1; ++k) {
        Flat f{keyed[k].second, {}, 1e300, -1e300};
        for (int c = 0; c < 3; ++c) {
          const Vec3 q = scene.triangles[std::size_t(f.tri)].p[c] - o;
          f.p[std::size_t(c)] = P2(q.dot(a), q.dot(b));
          f.lo = std::min(f.lo, f.p[std::size_t(c)].x());
          f.hi = std::max(f.hi, f.p[std::size_t(c)].x());
        }
        flat.push_back(f);
      }
      // A sweep along a: only triangles whose extents meet are tested.
      std::sort(flat.begin(), flat.end(), [](const Flat &x, const Flat &y) { return x.lo < y.lo; });
      for (std::size_t i = 0; i < flat.size(); ++i)
        for (std::size_t j = i + 1; j < flat.size() && flat[j].lo < flat[i].hi - tol_m; ++j) {
          if (!overlap2d(flat[i].p, flat[j].p, tol_m)) continue;
          const auto [early, late] = std::minmax(flat[i].tri, flat[j].tri);
          cutters[early].push_back(late);
        }
    }
    g0 = g1;
  }
  if (cutters.empty()) return 0;

  std::vector<InputTriangle> out;
  out.reserve(n + 4 * cutters.size());
  for (std::size_t i = 0; i < n; ++i) {
    const InputTriangle &t = scene.triangles[i];
    auto it = cutters.find(int(i));
    if (it == cutters.end()) {
      out.push_back(t);
      continue;
    }
    std::vector<std::vector<Vec3>> holes;
    for (int j : it->second) {
      const auto &h = scene.triangles[std::size_t(j)];
      holes.push_back({h.p[0], h.p[1], h.p[2]});
    }
    for (const auto &piece : cut_holes({t.p[0], t.p[1], t.p[2]}, holes, 1e-3 * tol_m))
      for (const auto &tri : triangulate_polygon(piece)) {
        InputTriangle c{{piece[std::size_t(tri[0])], piece[std::size_t(tri[1])], piece[std::size_t(tri[2])]},
                        t.surface, t.material};
        if (c.area_m2() > tol_m * tol_m) out.push_back(c);
      }
  }
  scene.triangles = std::move(out);
  scene.input_area_m2 = 0;
  for (const auto &t : scene.triangles) scene.input_area_m2 += t.area_m2();
  return cutters.size();
}

}  // namespace lw
