// Shared by the daylight tests and the validation report: the rooms of CIE 171:2006 TC
// 5.9–5.13 as we model them, and the numerical integrals that are their references. The
// integrals are written here from the geometry alone (Gauss–Legendre over the opening and
// the faces that hide the sky, slab tests against the room), with no ray engine and nothing
// of lightwell but the sky's luminance distribution.
#pragma once

#include "lightwell/daylight.h"
#include "lightwell/meshing.h"

#include "analytic.h"
#include "scene_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

namespace lwtest {

using lw::Scene;
using lw::SkyDistribution;

// A black 4 × 4 × 3 m room (z up) with a 1 × 1 m opening: in the middle of its roof, or in
// the middle of its south wall (y = 0) from 1 to 2 m up. With `tau` > 0 the opening holds a
// pane of that normal transmittance.
struct DaylightRoom {
  Scene scene;
  std::array<Vec3, 4> opening;  // corners
  Vec3 opening_normal;          // into the room
};

inline DaylightRoom black_room(bool roof, double tau) {
  using namespace lw;
  DaylightRoom r;
  Scene &s = r.scene;
  s.up = Vec3::UnitZ();
  const int black = test::material(s, "black", Rgb::Zero());
  const int surf = test::surface(s, "room");
  const double W = 4, H = 3;
  auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d, const Vec3 &in, int mat) { test::quad(s, a, b, c, d, in, surf, mat); };
  quad({0, 0, 0}, {W, 0, 0}, {W, W, 0}, {0, W, 0}, Vec3::UnitZ(), black);   // floor
  quad({0, W, 0}, {W, W, 0}, {W, W, H}, {0, W, H}, -Vec3::UnitY(), black);  // north
  quad({0, 0, 0}, {0, W, 0}, {0, W, H}, {0, 0, H}, Vec3::UnitX(), black);   // west
  quad({W, 0, 0}, {W, W, 0}, {W, W, H}, {W, 0, H}, -Vec3::UnitX(), black);  // east
  // The face with the opening, as four rectangles around it.
  if (roof) {
    r.opening = {Vec3(1.5, 1.5, H), Vec3(2.5, 1.5, H), Vec3(2.5, 2.5, H), Vec3(1.5, 2.5, H)};
    r.opening_normal = -Vec3::UnitZ();
    quad({0, 0, H}, {W, 0, H}, {W, 1.5, H}, {0, 1.5, H}, -Vec3::UnitZ(), black);
    quad({0, 2.5, H}, {W, 2.5, H}, {W, W, H}, {0, W, H}, -Vec3::UnitZ(), black);
    quad({0, 1.5, H}, {1.5, 1.5, H}, {1.5, 2.5, H}, {0, 2.5, H}, -Vec3::UnitZ(), black);
    quad({2.5, 1.5, H}, {W, 1.5, H}, {W, 2.5, H}, {2.5, 2.5, H}, -Vec3::UnitZ(), black);
    quad({0, 0, 0}, {W, 0, 0}, {W, 0, H}, {0, 0, H}, Vec3::UnitY(), black);  // south
  } else {
    r.opening = {Vec3(1.5, 0, 1), Vec3(2.5, 0, 1), Vec3(2.5, 0, 2), Vec3(1.5, 0, 2)};
    r.opening_normal = Vec3::UnitY();
    quad({0, 0, 0}, {W, 0, 0}, {W, 0, 1}, {0, 0, 1}, Vec3::UnitY(), black);
    quad({0, 0, 2}, {W, 0, 2}, {W, 0, H}, {0, 0, H}, Vec3::UnitY(), black);
    quad({0, 0, 1}, {1.5, 0, 1}, {1.5, 0, 2}, {0, 0, 2}, Vec3::UnitY(), black);
    quad({2.5, 0, 1}, {W, 0, 1}, {W, 0, 2}, {2.5, 0, 2}, Vec3::UnitY(), black);
    quad({0, 0, H}, {W, 0, H}, {W, W, H}, {0, W, H}, -Vec3::UnitZ(), black);  // roof
  }
  if (tau > 0) {
    Material pane;
    pane.name = "pane";
    pane.diffuse = Rgb::Zero();
    pane.transmittance = Rgb::Constant(tau);
    s.materials.push_back(pane);
    const auto &o = r.opening;
    quad(o[0], o[1], o[2], o[3], r.opening_normal, int(s.materials.size()) - 1);
  }
  return r;
}

// The points of the sky-component cases: on the floor, the work plane (0.85 m) and a wall,
// under the roof opening or beside the façade opening.
struct DaylightPoint {
  Vec3 p, n;
};
inline std::vector<DaylightPoint> sky_component_points(bool roof) {
  if (roof)
    return {{{2, 2, 0}, Vec3::UnitZ()},
            {{1, 1, 0}, Vec3::UnitZ()},
            {{0.5, 2, 0.85}, Vec3::UnitZ()},
            {{3.5, 3.5, 0.85}, Vec3::UnitZ()},
            {{2, 3.9, 1.5}, -Vec3::UnitY()}};
  return {{{2, 0.5, 0.85}, Vec3::UnitZ()},
          {{2, 2, 0.85}, Vec3::UnitZ()},
          {{1, 3.5, 0.85}, Vec3::UnitZ()},
          {{3, 1, 0}, Vec3::UnitZ()},
          // facing the window from above its sill: it also sees the ground
          {{2, 3.9, 1.8}, -Vec3::UnitY()}};
}

// ∫ over the rectangle o + u eu + v ev (u, v in [0, 1]) of f(y) dA, n × n Gauss–Legendre
// points on each span of v between the breaks (where f jumps along a line of constant v).
template <class F>
double over_rectangle(const Vec3 &o, const Vec3 &eu, const Vec3 &ev, std::vector<double> v_breaks, int n, F &&f) {
  const GaussLegendre g(n);
  v_breaks.push_back(0);
  v_breaks.push_back(1);
  std::sort(v_breaks.begin(), v_breaks.end());
  const double area = eu.cross(ev).norm();
  double sum = 0;
  for (std::size_t s = 0; s + 1 < v_breaks.size(); ++s) {
    const double v0 = std::max(0.0, v_breaks[s]), v1 = std::min(1.0, v_breaks[s + 1]);
    if (v1 <= v0) continue;
    for (std::size_t i = 0; i < g.x.size(); ++i)
      for (std::size_t k = 0; k < g.x.size(); ++k) {
        const double v = v0 + (g.x[k] + 1) / 2 * (v1 - v0);
        sum += g.w[i] * g.w[k] / 4 * (v1 - v0) * area * f(o + (g.x[i] + 1) / 2 * eu + v * ev);
      }
  }
  return sum;
}

// The v at which the line of constant height z crosses the rectangle's v edge (none if it is
// horizontal or the height lies outside it).
inline std::vector<double> height_break(const Vec3 &o, const Vec3 &ev, double z) {
  if (std::abs(ev.z()) < 1e-12) return {};
  const double v = (z - o.z()) / ev.z();
  return v > 0 && v < 1 ? std::vector<double>{v} : std::vector<double>{};
}

// The sky component at p (normal n) of a room's opening: ∫ over the opening of
// L(ω) τ(θ_o) cos θ_p cos θ_o / r² dA, 32 × 32 Gauss–Legendre points. A vertical opening is
// split at p's height, where the sky meets the ground (a jump that Gauss–Legendre would not
// integrate).
inline double through_opening(const DaylightRoom &r, const SkyDistribution &sky, const Vec3 &p, const Vec3 &n,
                              double tau) {
  const Vec3 o = r.opening[0], eu = r.opening[1] - o, ev = r.opening[3] - o;
  return over_rectangle(o, eu, ev, height_break(o, ev, p.z()), 32, [&](const Vec3 &y) {
    const Vec3 d = y - p;
    const double r2 = d.squaredNorm();
    const Vec3 w = d / std::sqrt(r2);
    const double cp = n.dot(w), co = std::abs(r.opening_normal.dot(w));
    if (cp <= 0) return 0.0;
    const double t = tau > 0 ? tau * lw::clear_glass_angular_factor(co) : 1.0;
    return sky.luminance_cd_m2(w) * t * cp * co / r2;
  });
}

// ---- TC 5.13: an external obstruction --------------------------------------------------------

// The façade room (unglazed) facing a wall across the street: a Lambertian plane of
// reflectance 0.5 at y = −4 m, 24 m long (x −10…14 m) and 4 m high, facing the room, on a
// black ground (the sky's ground reflectance 0). The room stays black, so that the light at a
// point inside is the sky through the opening above the obstruction's top edge (the sky
// component) and the obstruction's reflection (the externally reflected component).
struct ObstructedRoom {
  DaylightRoom room;
  double distance_m = 4, height_m = 4, x0_m = -10, x1_m = 14, reflectance = 0.5;
};

// Points that see the wall through the opening: on the work plane (0.85 m, facing up) near
// the opening and deep in the room, and on the back wall facing the opening.
inline std::vector<DaylightPoint> obstruction_points() {
  return {{{2, 0.5, 0.85}, Vec3::UnitZ()},
          {{2, 1.5, 0.85}, Vec3::UnitZ()},
          {{1, 1, 0.85}, Vec3::UnitZ()},
          {{3, 2.5, 0.85}, Vec3::UnitZ()},
          {{2, 3.9, 1.5}, -Vec3::UnitY()}};
}

inline ObstructedRoom obstructed_room() {
  using namespace lw;
  ObstructedRoom o;
  o.room = black_room(false, 0);
  Scene &s = o.room.scene;
  const int wall = test::material(s, "obstruction", Rgb::Constant(o.reflectance));
  const double y = -o.distance_m;
  test::quad(s, {o.x0_m, y, 0}, {o.x1_m, y, 0}, {o.x1_m, y, o.height_m}, {o.x0_m, y, o.height_m}, Vec3::UnitY(),
             test::surface(s, "obstruction"), wall);
  return o;
}

// The sky's illuminance at a point q of the obstruction (its face looks along +y): the sky
// above the horizon that it sees (`open_lx`, the same everywhere on it), less what the room
// (the box [0, 4]² × [0, 3] m) hides. The open sky is a Gauss–Legendre integral in altitude
// and azimuth; the hidden part is the integral over the room's faces that q sees, above q's
// horizon, of L cos θ_q cos θ_f / r².
inline double open_sky_on_obstruction_lx(const SkyDistribution &sky) {
  const GaussLegendre g(48);
  double open = 0;  // ∫ over altitude a ∈ [0, π/2], azimuth φ ∈ [0, π] (w.y ≥ 0) of L cos θ dω
  for (std::size_t i = 0; i < g.x.size(); ++i) {
    const double a = (g.x[i] + 1) * kPi / 4, wa = g.w[i] * kPi / 4;
    for (std::size_t k = 0; k < g.x.size(); ++k) {
      const double phi = (g.x[k] + 1) * kPi / 2, wp = g.w[k] * kPi / 2;
      const Vec3 w(std::cos(a) * std::cos(phi), std::cos(a) * std::sin(phi), std::sin(a));
      open += wa * wp * std::cos(a) * sky.luminance_cd_m2(w) * w.y();
    }
  }
  return open;
}

inline double obstruction_sky_lx(const SkyDistribution &sky, const Vec3 &q, double open_lx) {
  // The room's faces that face q: its south face (y = 0) always; its roof if q is above it;
  // its west or east face if q is beside them. Each only above q's horizon.
  const double W = 4, H = 3;
  struct Face {
    Vec3 o, eu, ev, n;  // n: outward
  };
  std::vector<Face> faces = {{Vec3(0, 0, 0), Vec3(W, 0, 0), Vec3(0, 0, H), -Vec3::UnitY()}};
  if (q.z() > H) faces.push_back({Vec3(0, 0, H), Vec3(W, 0, 0), Vec3(0, W, 0), Vec3::UnitZ()});
  if (q.x() < 0) faces.push_back({Vec3(0, 0, 0), Vec3(0, W, 0), Vec3(0, 0, H), -Vec3::UnitX()});
  if (q.x() > W) faces.push_back({Vec3(W, 0, 0), Vec3(0, W, 0), Vec3(0, 0, H), Vec3::UnitX()});
  double hidden = 0;
  for (const Face &f : faces)
    hidden += over_rectangle(f.o, f.eu, f.ev, height_break(f.o, f.ev, q.z()), 16, [&](const Vec3 &y) {
      const Vec3 d = y - q;
      const double r2 = d.squaredNorm();
      const Vec3 w = d / std::sqrt(r2);
      if (w.z() <= 0) return 0.0;  // below the horizon: the black ground is hidden, not the sky
      return sky.luminance_cd_m2(w) * w.y() * std::max(0.0, -f.n.dot(w)) / r2;
    });
  return open_lx - hidden;
}

// The sky component and the externally reflected component at p (normal n) inside the
// obstructed room (lx): the integral over the opening, split at the obstruction's top edge
// (seen from p, a line of constant height on the opening) and at p's horizon. Where a ray
// through the opening meets the obstruction, it sees ρ E(q) / π.
struct SkyAndReflected {
  double sky_lx = 0, reflected_lx = 0;
};

inline SkyAndReflected obstructed_components(const ObstructedRoom &o, const SkyDistribution &sky, const Vec3 &p,
                                             const Vec3 &n) {
  const DaylightRoom &r = o.room;
  const Vec3 a = r.opening[0], eu = r.opening[1] - a, ev = r.opening[3] - a;
  const double yq = -o.distance_m;
  // The top edge (y = −d, z = h) seen from p crosses the opening's plane y = 0 at this height.
  const double t = (0 - p.y()) / (yq - p.y());
  const double z_edge = p.z() + (o.height_m - p.z()) * t;
  std::vector<double> breaks = height_break(a, ev, z_edge);
  for (double v : height_break(a, ev, p.z())) breaks.push_back(v);
  const double open_lx = open_sky_on_obstruction_lx(sky);
  auto part = [&](bool reflected) {
    return over_rectangle(a, eu, ev, breaks, 32, [&](const Vec3 &y) {
      const Vec3 d = y - p;
      const double r2 = d.squaredNorm();
      const Vec3 w = d / std::sqrt(r2);
      const double cp = n.dot(w), co = std::abs(r.opening_normal.dot(w));
      if (cp <= 0 || w.y() >= 0) return 0.0;
      const Vec3 q = p + w * ((yq - p.y()) / w.y());
      const bool on_wall = q.z() >= 0 && q.z() <= o.height_m && q.x() >= o.x0_m && q.x() <= o.x1_m;
      if (on_wall != reflected) return 0.0;
      const double L = on_wall ? o.reflectance * obstruction_sky_lx(sky, q, open_lx) / kPi : sky.luminance_cd_m2(w);
      return L * cp * co / r2;
    });
  };
  return {part(false), part(true)};
}

}  // namespace lwtest
