// Shared by the tests and the validation report: the closed forms of
// shared/reference/analytic.md and the geometry of their configurations.
#pragma once

#include "lightwell/meshing.h"
#include "lightwell/scene.h"

#include <cmath>
#include <string>
#include <vector>

namespace lwtest {

using lw::Vec3;
constexpr double kPi = 3.14159265358979323846;

// Gauss–Legendre nodes and weights on [-1, 1], by Newton's iteration on P_n.
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(std::size_t(n)), w(std::size_t(n)) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), pp = 1;
      for (int it = 0; it < 100; ++it) {
        double p1 = 1, p2 = 0;
        for (int j = 0; j < n; ++j) {
          const double p3 = p2;
          p2 = p1;
          p1 = ((2 * j + 1) * z * p2 - j * p3) / (j + 1);
        }
        pp = n * (z * p1 - p2) / (z * z - 1);
        const double dz = p1 / pp;
        z -= dz;
        if (std::abs(dz) < 1e-15) break;
      }
      x[std::size_t(i)] = z;
      w[std::size_t(i)] = 2 / ((1 - z * z) * pp * pp);
    }
  }
};

// ---- closed forms (Howell's catalogue, as in analytic.md) ----------------------------

inline double c11_parallel(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double X2 = X * X, Y2 = Y * Y;
  return 2.0 / (kPi * X * Y) *
         (std::log(std::sqrt((1 + X2) * (1 + Y2) / (1 + X2 + Y2))) + X * std::sqrt(1 + Y2) * std::atan(X / std::sqrt(1 + Y2)) +
          Y * std::sqrt(1 + X2) * std::atan(Y / std::sqrt(1 + X2)) - X * std::atan(X) - Y * std::atan(Y));
}

inline double c14_perpendicular(double l, double w, double h) {
  const double W = w / l, H = h / l, W2 = W * W, H2 = H * H;
  const double s = std::sqrt(H2 + W2);
  const double log_arg = (1 + W2) * (1 + H2) / (1 + W2 + H2) *
                         std::pow(W2 * (1 + W2 + H2) / ((1 + W2) * (W2 + H2)), W2) *
                         std::pow(H2 * (1 + W2 + H2) / ((1 + H2) * (W2 + H2)), H2);
  return 1.0 / (kPi * W) * (W * std::atan(1 / W) + H * std::atan(1 / H) - s * std::atan(1 / s) + 0.25 * std::log(log_arg));
}

inline double c41_disks(double r1, double r2, double h) {
  const double R1 = r1 / h, R2 = r2 / h, X = 1 + (1 + R2 * R2) / (R1 * R1);
  return 0.5 * (X - std::sqrt(X * X - 4 * (R2 / R1) * (R2 / R1)));
}

inline double b3_corner(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  return 1.0 / (2 * kPi) *
         (X / std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) +
          Y / std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y)));
}

// ---- geometry -------------------------------------------------------------------------

struct Geometry {
  std::vector<lw::InputTriangle> tris;
  int surfaces = 0;

  // Parallelogram o + s u + t v, s, t in [0, 1], facing u × v, as nu × nv cells of two
  // triangles each. Returns the surface id.
  int quad(const Vec3 &o, const Vec3 &u, const Vec3 &v, int nu = 1, int nv = 1) {
    const int id = surfaces++;
    for (int a = 0; a < nu; ++a)
      for (int b = 0; b < nv; ++b) {
        auto p = [&](int da, int db) { return Vec3(o + u * double(a + da) / nu + v * double(b + db) / nv); };
        tris.push_back({{p(0, 0), p(1, 0), p(1, 1)}, id, 0});
        tris.push_back({{p(0, 0), p(1, 1), p(0, 1)}, id, 0});
      }
    return id;
  }
  // Regular polygon of `sides` sides and circumradius `radius` about c, as a fan, facing
  // +z (up) or −z.
  // With rings > 1 the polygon is cut into `rings` concentric bands of trapezoids (two
  // triangles each) around a central fan: a subdivision that keeps the polygon exact.
  int disk(const Vec3 &c, double radius, int sides, bool up, int rings = 1) {
    const int id = surfaces++;
    auto add = [&](const Vec3 &a, const Vec3 &b, const Vec3 &d) {
      if (up) tris.push_back({{a, b, d}, id, 0});
      else tris.push_back({{a, d, b}, id, 0});
    };
    auto at = [&](int ring, int k) {
      const double a = 2 * kPi * k / sides, rr = radius * ring / rings;
      return Vec3(c + rr * Vec3(std::cos(a), std::sin(a), 0));
    };
    for (int k = 0; k < sides; ++k) {
      add(c, at(1, k), at(1, k + 1));
      for (int ring = 1; ring < rings; ++ring) {
        add(at(ring, k), at(ring + 1, k), at(ring + 1, k + 1));
        add(at(ring, k), at(ring + 1, k + 1), at(ring, k + 1));
      }
    }
    return id;
  }
  // Axis-aligned box [lo, hi], faces outward (outward = true) or inward.
  void box(const Vec3 &lo, const Vec3 &hi, bool outward, int cells = 1) {
    const Vec3 d = hi - lo;
    const Vec3 X(d.x(), 0, 0), Y(0, d.y(), 0), Z(0, 0, d.z());
    auto face = [&](const Vec3 &o, const Vec3 &u, const Vec3 &v) {  // u × v points outward
      if (outward) quad(o, u, v, cells, cells);
      else quad(o, v, u, cells, cells);
    };
    face(lo, Y, X);          // z = lo, outward −z
    face(lo + Z, X, Y);      // z = hi, +z
    face(lo, Z, Y);          // x = lo, −x
    face(lo + X, Y, Z);      // x = hi, +x
    face(lo, X, Z);          // y = lo, −y
    face(lo + Y, Z, X);      // y = hi, +y
  }

  lw::PatchMesh single() const { return lw::PatchMesh::from_triangles(tris); }
  // Through the meshing library: CGAL refinement of each surface to max_edge_m.
  lw::PatchMesh refined(double max_edge_m) const {
    lw::Scene scene;
    scene.materials.push_back(lw::Material{});
    for (int s = 0; s < surfaces; ++s) scene.surfaces.push_back(lw::Surface{"s" + std::to_string(s), "test", {}});
    scene.triangles = tris;
    scene.meshing.max_edge_m = max_edge_m;
    return lw::mesh_scene(scene);
  }
};

// F from surface a to surface b: Σ_{i∈a} A_i Σ_{j∈b} F_ij / A_a.
inline double surface_factor(const lw::PatchMesh &mesh, const std::vector<float> &F, int a, int b) {
  const std::size_t n = mesh.size();
  double num = 0, area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (mesh[i].surface != a) continue;
    double s = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (mesh[j].surface == b) s += F[i * n + j];
    num += mesh[i].area_m2 * s;
    area += mesh[i].area_m2;
  }
  return num / area;
}

}  // namespace lwtest
