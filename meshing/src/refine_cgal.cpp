// The one CGAL translation unit: constrained Delaunay refinement of a planar region.
#include "refine.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/exceptions.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/exceptions.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace lw::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Exact predicates: touching or T-junction constraints from neighbouring input faces are
// split where they meet instead of aborting the triangulation.
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using Point = CDT::Point;

// A uniform grid of input-triangle bounding boxes, to find the triangle holding a point.
class TriangleLocator {
public:
  explicit TriangleLocator(const std::vector<std::array<Eigen::Vector2d, 3>> &tris) : tris_(tris) {
    lo_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
    Eigen::Vector2d hi = -lo_;
    for (const auto &t : tris)
      for (const auto &p : t) {
        lo_ = lo_.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    n_ = std::max(1, int(std::sqrt(double(tris.size()))));
    cell_ = ((hi - lo_) / n_).cwiseMax(Eigen::Vector2d::Constant(1e-300));
    cells_.resize(std::size_t(n_) * n_);
    for (int i = 0; i < int(tris.size()); ++i) {
      Eigen::Vector2d a = tris[i][0].cwiseMin(tris[i][1]).cwiseMin(tris[i][2]);
      Eigen::Vector2d b = tris[i][0].cwiseMax(tris[i][1]).cwiseMax(tris[i][2]);
      auto [x0, y0] = cell_of(a);
      auto [x1, y1] = cell_of(b);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) cells_[std::size_t(y) * n_ + x].push_back(i);
    }
  }

  // The triangle whose smallest barycentric coordinate of p is largest (p inside it, or
  // nearest to inside where round-off puts p on an edge).
  int locate(const Eigen::Vector2d &p) const {
    auto [x, y] = cell_of(p);
    int best = -1;
    double best_min = -std::numeric_limits<double>::max();
    for (int i : cells_[std::size_t(y) * n_ + x]) {
      const auto &t = tris_[i];
      const double area = cross(t[0], t[1], t[2]);
      const double b0 = cross(p, t[1], t[2]) / area, b1 = cross(t[0], p, t[2]) / area;
      const double m = std::min({b0, b1, 1 - b0 - b1});
      if (m > best_min) {
        best_min = m;
        best = i;
      }
    }
    return best_min > -1e-6 ? best : -1;
  }

private:
  static double cross(const Eigen::Vector2d &o, const Eigen::Vector2d &a, const Eigen::Vector2d &b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  }
  std::pair<int, int> cell_of(const Eigen::Vector2d &p) const {
    auto clampi = [&](double v) { return std::clamp(int(v), 0, n_ - 1); };
    return {clampi((p.x() - lo_.x()) / cell_.x()), clampi((p.y() - lo_.y()) / cell_.y())};
  }
  const std::vector<std::array<Eigen::Vector2d, 3>> &tris_;
  Eigen::Vector2d lo_, cell_;
  int n_ = 1;
  std::vector<std::vector<int>> cells_;
};

// Snaps points closer than `tol` to one representative (the first seen), so that
// near-duplicate input vertices, such as a polygon's closing vertex at cos 2π, sin 2π
// instead of (1, 0), do not make constraints that meet at a vanishing angle: Delaunay
// refinement cannot resolve those, and CGAL's mesher recurses until it crashes.
class PointSnapper {
public:
  explicit PointSnapper(double tol) : tol_(tol) {}
  Eigen::Vector2d snap(const Eigen::Vector2d &p) {
    const long long cx = cell(p.x()), cy = cell(p.y());
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        auto it = grid_.find(key(cx + dx, cy + dy));
        if (it == grid_.end()) continue;
        for (const auto &q : it->second)
          if ((q - p).squaredNorm() <= tol_ * tol_) return q;
      }
    grid_[key(cx, cy)].push_back(p);
    return p;
  }

private:
  long long cell(double x) const { return (long long)std::floor(x / tol_); }
  static std::uint64_t key(long long x, long long y) {
    return std::uint64_t(x) * 0x9e3779b97f4a7c15ull ^ std::uint64_t(y);
  }
  double tol_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector2d>> grid_;
};

}  // namespace

Refined2D refine_region(const std::vector<std::array<Eigen::Vector2d, 3>> &tris_in,
                        const std::vector<std::array<bool, 3>> &constrained, double max_edge) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto &t : tris_in)
    for (const auto &p : t) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  PointSnapper snapper(1e-9 * std::max((hi - lo).maxCoeff(), 1e-300));
  std::vector<std::array<Eigen::Vector2d, 3>> tris(tris_in.size());
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (int k = 0; k < 3; ++k) tris[i][k] = snapper.snap(tris_in[i][k]);
  // Seeds inside every input triangle: the domain is exactly the union of the triangles,
  // so concave regions and holes are never meshed.
  std::vector<Point> seeds;
  seeds.reserve(tris.size());
  double area = 0, boundary = 0;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const auto &t = tris[i];
    const Eigen::Vector2d c = (t[0] + t[1] + t[2]) / 3.0;
    seeds.emplace_back(c.x(), c.y());
    area += 0.5 * std::abs((t[1] - t[0]).x() * (t[2] - t[0]).y() - (t[1] - t[0]).y() * (t[2] - t[0]).x());
    for (int k = 0; k < 3; ++k)
      if (constrained.empty() || constrained[i][k]) boundary += (t[(k + 1) % 3] - t[k]).norm();
  }
  // What refinement to `max_edge` should make: the area's triangles and the boundary's
  // splits. Refinement that inserts far more vertices than that is running away (angles of
  // a needle, far sharper than the 20.7° it works to, can make it insert points without end).
  // The bundled scenes and the three Honeybee models reach at most 3.6 times it with the
  // angle bound; the size bound alone makes about what it estimates. A needle reaches any cap
  // (a 367-byte PLY took 10 s to reach 50 times it), so the caps stay close: 10 times with the
  // angle bound, 5 times without.
  const double expected = area / (0.25 * max_edge * max_edge) + boundary / max_edge + double(tris.size());
  auto triangulate = [&](CDT &cdt, double aspect_bound, double cap) {
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const auto &t = tris[i];
      Point p[3] = {{t[0].x(), t[0].y()}, {t[1].x(), t[1].y()}, {t[2].x(), t[2].y()}};
      CDT::Vertex_handle v[3] = {cdt.insert(p[0]), cdt.insert(p[1]), cdt.insert(p[2])};
      for (int k = 0; k < 3; ++k)
        if ((constrained.empty() || constrained[i][k]) && v[k] != v[(k + 1) % 3])
          cdt.insert_constraint(v[k], v[(k + 1) % 3]);
    }
    CGAL::Delaunay_mesher_2<CDT, Criteria> mesher(cdt, Criteria(aspect_bound, max_edge));
    mesher.set_seeds(seeds.begin(), seeds.end(), true);
    mesher.init();
    while (!mesher.is_refinement_done()) {
      mesher.step_by_step_refine_mesh();
      if (double(cdt.number_of_vertices()) > cap) return false;
    }
    return true;
  };
  // Aspect bound 0.125 = sin² of a 20.7° smallest angle, which Delaunay refinement is
  // guaranteed to reach from input angles of 60° and more; the size bound is the longest
  // allowed edge. A region it cannot finish is meshed to the size bound alone.
  Refined2D out;
  CDT cdt;
  try {
    if (!triangulate(cdt, 0.125, 1000 + 10 * expected)) {
      out.size_only = true;
      cdt.clear();
      const double cap = 1000 + 5 * expected;
      if (!triangulate(cdt, 0.0, cap))
        throw std::length_error("meshing ran away: over " + std::to_string(long(cap)) + " vertices, against about " +
                                std::to_string(long(expected)) + " expected");
    }
  } catch (const CGAL::Failure_exception &e) {
    // A precondition of CGAL's (in builds with its assertions on) that such input breaks.
    throw std::length_error(std::string("CGAL could not triangulate it (") + e.expression() + ")");
  }

  std::unordered_map<CDT::Vertex_handle, int> vid;
  TriangleLocator locator(tris);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    Eigen::Vector2d c(0, 0);
    std::array<int, 3> face;
    for (int k = 0; k < 3; ++k) {
      auto v = f->vertex(k);
      auto it = vid.find(v);
      if (it == vid.end()) {
        it = vid.emplace(v, int(out.vertices.size())).first;
        out.vertices.emplace_back(v->point().x(), v->point().y());
      }
      face[k] = it->second;
      c += out.vertices[it->second];
    }
    const int src = locator.locate(c / 3.0);
    if (src < 0) continue;  // outside every input triangle (cannot happen with the seeds)
    out.faces.push_back(face);
    out.source.push_back(src);
  }
  return out;
}

}  // namespace lw::detail
