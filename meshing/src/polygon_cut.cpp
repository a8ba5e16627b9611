// Cutting holes out of planar polygons by a trapezoidal decomposition: the polygon's plane
// is cut into vertical slabs at every vertex and every crossing of two edges; inside a slab
// no edges cross, so the region (inside the outline, outside every hole) is a set of
// trapezoids found by the parity of the edges crossing the slab's middle.
#include "polygon_cut.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace lw {

namespace {

using P2 = Eigen::Vector2d;

struct Edge {
  int ring;
  double u0, v0, u1, v1;  // u0 < u1
  double v_at(double u) const {
    if (u == u0) return v0;
    if (u == u1) return v1;
    return v0 + (u - u0) * (v1 - v0) / (u1 - u0);
  }
};

// Each value mapped to the first of its run of values less than `tol` apart.
std::map<double, double> cluster(std::vector<double> values, double tol) {
  std::sort(values.begin(), values.end());
  std::map<double, double> out;
  bool have = false;
  double rep = 0;
  for (double v : values) {
    if (!have || v - rep > tol) rep = v, have = true;
    out[v] = rep;
  }
  return out;
}

double area2d(const std::vector<P2> &poly) {
  double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const P2 &p = poly[i], &q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

constexpr double kMinArea_m2 = 1e-9;

std::vector<std::vector<P2>> subtract_2d(std::vector<std::vector<P2>> rings, double snap) {
  std::vector<double> all_u;
  for (const auto &r : rings)
    for (const P2 &p : r) all_u.push_back(p.x());
  const auto snapped = cluster(all_u, snap);
  for (auto &r : rings)
    for (P2 &p : r) p.x() = snapped.at(p.x());

  std::vector<Edge> edges;  // vertical edges bound no slab
  for (int k = 0; k < int(rings.size()); ++k)
    for (std::size_t i = 0; i < rings[k].size(); ++i) {
      const P2 &p = rings[k][i], &q = rings[k][(i + 1) % rings[k].size()];
      if (p.x() == q.x()) continue;
      edges.push_back(p.x() < q.x() ? Edge{k, p.x(), p.y(), q.x(), q.y()} : Edge{k, q.x(), q.y(), p.x(), p.y()});
    }
  std::set<double> us;
  for (const auto &[v, rep] : snapped) us.insert(rep);
  for (std::size_t i = 0; i < edges.size(); ++i)  // crossings inside their spans bound slabs too
    for (std::size_t j = i + 1; j < edges.size(); ++j) {
      const Edge &a = edges[i], &b = edges[j];
      const double lo = std::max(a.u0, b.u0), hi = std::min(a.u1, b.u1);
      if (hi - lo <= snap) continue;
      const double d0 = a.v_at(lo) - b.v_at(lo), d1 = a.v_at(hi) - b.v_at(hi);
      if (d0 * d1 < 0) {
        const double u = lo + (hi - lo) * d0 / (d0 - d1);
        if (u - lo > snap && hi - u > snap) us.insert(u);
      }
    }
  std::vector<double> cuts;
  for (double u : us)
    if (cuts.empty() || u - cuts.back() > snap) cuts.push_back(u);

  struct Trap {
    double ul, ur;
    const Edge *bottom, *top;
  };
  std::vector<Trap> traps;
  for (std::size_t s = 0; s + 1 < cuts.size(); ++s) {
    const double ul = cuts[s], ur = cuts[s + 1], um = 0.5 * (ul + ur);
    std::vector<std::pair<double, const Edge *>> crossing;
    for (const Edge &e : edges)
      if (e.u0 <= ul && e.u1 >= ur) crossing.push_back({e.v_at(um), &e});
    std::stable_sort(crossing.begin(), crossing.end(),
                     [](const auto &x, const auto &y) { return x.first < y.first; });
    std::vector<char> parity(rings.size(), 0);
    const Edge *run0 = nullptr, *run1 = nullptr;
    for (std::size_t i = 0; i + 1 < crossing.size(); ++i) {
      parity[crossing[i].second->ring] ^= 1;
      if (crossing[i + 1].first - crossing[i].first <= snap) continue;  // an empty interval
      const bool inside = parity[0] && std::none_of(parity.begin() + 1, parity.end(), [](char c) { return c; });
      if (inside) {
        if (!run0) run0 = crossing[i].second;
        run1 = crossing[i + 1].second;
      } else if (run0) {
        traps.push_back({ul, ur, run0, run1});
        run0 = run1 = nullptr;
      }
    }
    if (run0) traps.push_back({ul, ur, run0, run1});
  }

  // Every corner on each vertical line, so that neighbours share them.
  std::map<double, std::vector<double>> side;
  for (const Trap &t : traps)
    for (double u : {t.ul, t.ur}) {
      side[u].push_back(t.bottom->v_at(u));
      side[u].push_back(t.top->v_at(u));
    }
  std::map<double, std::map<double, double>> canon;
  std::map<double, std::vector<double>> points;
  for (const auto &[u, vs] : side) {
    canon[u] = cluster(vs, 1e-9);
    std::set<double> reps;
    for (const auto &[v, rep] : canon[u]) reps.insert(rep);
    points[u].assign(reps.begin(), reps.end());
  }
  std::vector<std::vector<P2>> polys;
  for (const Trap &t : traps) {
    const double bl = canon[t.ul][t.bottom->v_at(t.ul)], tl = canon[t.ul][t.top->v_at(t.ul)];
    const double br = canon[t.ur][t.bottom->v_at(t.ur)], tr = canon[t.ur][t.top->v_at(t.ur)];
    std::vector<P2> poly{{t.ul, bl}, {t.ur, br}};
    for (double v : points[t.ur])
      if (br < v && v < tr) poly.push_back({t.ur, v});
    poly.push_back({t.ur, tr});
    poly.push_back({t.ul, tl});
    for (auto it = points[t.ul].rbegin(); it != points[t.ul].rend(); ++it)
      if (bl < *it && *it < tl) poly.push_back({t.ul, *it});
    std::vector<P2> clean;
    for (std::size_t i = 0; i < poly.size(); ++i)
      if (poly[i] != poly[(i + poly.size() - 1) % poly.size()]) clean.push_back(poly[i]);
    if (clean.size() >= 3 && std::abs(area2d(clean)) > kMinArea_m2) polys.push_back(std::move(clean));
  }
  return polys;
}

}  // namespace

void plane_axes(const Vec3 &n, Vec3 *a, Vec3 *b) {
  *a = (std::abs(n.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX()).cross(n).normalized();
  *b = n.cross(*a);
}

Vec3 newell_normal(const std::vector<Vec3> &poly) {
  Vec3 n(0, 0, 0);
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3 &p = poly[i], &q = poly[(i + 1) % poly.size()];
    n.x() += (p.y() - q.y()) * (p.z() + q.z());
    n.y() += (p.z() - q.z()) * (p.x() + q.x());
    n.z() += (p.x() - q.x()) * (p.y() + q.y());
  }
  return n;
}

std::vector<std::vector<Vec3>> cut_holes(const std::vector<Vec3> &outer, const std::vector<std::vector<Vec3>> &holes,
                                         double snap_m) {
  const Vec3 n2 = newell_normal(outer);
  if (holes.empty() || !(n2.norm() > 0)) return {outer};
  const Vec3 n = n2.normalized();
  Vec3 a, b;
  plane_axes(n, &a, &b);
  // Coordinates relative to the outline's first corner keep their precision far from the origin.
  const Vec3 o = outer[0];
  auto flat = [&](const std::vector<Vec3> &poly) {
    std::vector<P2> out;
    for (const Vec3 &p : poly) out.push_back({(p - o).dot(a), (p - o).dot(b)});
    return out;
  };
  std::vector<std::vector<P2>> rings{flat(outer)};
  for (const auto &h : holes) {
    auto f = flat(h);
    if (f.size() >= 3 && std::abs(area2d(f)) > kMinArea_m2) rings.push_back(std::move(f));
  }
  if (rings.size() == 1) return {outer};
  std::vector<std::vector<Vec3>> out;
  for (const auto &poly : subtract_2d(std::move(rings), snap_m)) {
    std::vector<Vec3> p3;
    for (const P2 &q : poly) p3.push_back(o + q.x() * a + q.y() * b);
    out.push_back(std::move(p3));
  }
  return out;
}

}  // namespace lw
