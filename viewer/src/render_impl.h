// Private: the renderer's state and its tracing (Renderer::Impl), shared by render.cpp
// (construction and the single-ray queries) and render_frame.cpp (the frame loop). The final
// ray-traced pass (Whitted, 1980) over the baked radiosities: trace() finds the closest hit,
// shade() adds the baked diffuse radiance, the specular highlights of the light sources, and
// spawns the reflected and refracted rays. docs/render.md gives the method.
#pragma once

#include "lightwell/render.h"

#include "lightwell/progress.h"
#include "render_luminaires.h"
#include "render_sampling.h"
#include "lw_parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>
#include <numeric>
#include <stdexcept>

namespace lw {

using namespace render_detail;

namespace render_internal {

constexpr double kPi = 3.14159265358979323846;

// Purposes, mixed into the hashes so that no two uses share random numbers.
constexpr std::uint64_t kSaltJitter = 0x6a6974746572ull;     // "jitter"
constexpr std::uint64_t kSaltPath = 0x70617468ull;           // "path"
constexpr std::uint64_t kSaltRooks = 0x726f6f6b73ull;        // "rooks"
constexpr std::uint64_t kSaltLight = 0x6c69676874ull;        // "light"
constexpr std::uint64_t kSaltLobe = 0x6c6f6265ull;           // "lobe"
constexpr std::uint64_t kSaltGather = 0x676174686572ull;     // "gather"
constexpr std::uint64_t kSaltLattice = 0x6c617474696365ull;  // "lattice"

// A light sample worth less than this fraction of its emitter's radiance casts no ray.
constexpr double kNegligibleContribution = 1e-5;
// The highlight lobe ends where its distribution falls below this fraction of its peak:
// beyond, it holds about this fraction of its weight.
constexpr double kLobeCut = 1e-6;
// Faces of one specular surface that meet at less than this angle share shading normals.
constexpr double kCreaseDeg = 40;

struct Counters {
  std::uint64_t secondary = 0, shadow = 0;
};

// What a surface does with a ray arriving along d (unit), n facing the ray.
struct Scatter {
  Rgb w_r{0, 0, 0}, w_t{0, 0, 0};  // weights of the reflected and refracted rays
  Vec3 r{0, 0, 0}, t{0, 0, 0};
  bool total_internal = false;
};

inline Scatter scatter(const Material &m, const Vec3 &d, const Vec3 &n, bool front) {
  Scatter s;
  s.r = optics::reflect(d, n);
  s.w_r = m.specular;
  if (m.thin_glazing()) {
    // A thin pane: straight through, with clear glass's angular transmittance, as the
    // solve's visibility rays see it.
    s.w_t = m.transmittance * clear_glass_angular_factor(d.dot(n));
    s.t = d;
  } else if (m.transmittance.maxCoeff() > 0) {
    // Entering through the front (the patch normal's side), leaving through the back.
    const double n1 = front ? 1.0 : m.ior, n2 = front ? m.ior : 1.0;
    const optics::FresnelSplit f = optics::fresnel_split(d, n, n1, n2);
    s.w_r += m.transmittance * f.reflect;
    s.w_t = m.transmittance * f.transmit;
    s.t = f.transmitted;
    s.total_internal = f.total_internal;
  }
  return s;
}

// Veach's power heuristic (β = 2): the weight of a sample drawn by the technique of
// density-times-count a, against the other technique's b.
inline double power_heuristic(double a, double b) {
  a *= a;
  b *= b;
  return a + b > 0 ? a / (a + b) : 0.0;
}

inline bool mostly_specular(const Material &m) {
  return (m.specular + m.transmittance).maxCoeff() > m.diffuse.maxCoeff();
}

}  // namespace render_internal

using namespace render_internal;

// ---- The renderer -----------------------------------------------------------------------

struct Renderer::Impl {
  BakedSolution b;
  FormFactorSettings solve_ff;
  PatchMesh mesh;  // patch i is baked face i, corners in the face's vertex order
  std::unique_ptr<RayEngine> engine;
  double eps = 0;

  struct Emitter {
    int patch = -1;
    Vec3 v[3];
    Vec3 n;
    Vec3 centre;            // of its bounding sphere (the centroid)
    double radius = 0;      // bounding sphere (m)
    double area = 0;
    Rgb exitance{0, 0, 0};  // E (lm/m²)
    Rgb radiance{0, 0, 0};  // E / π (cd/m²)
  };
  std::vector<Emitter> emitters;
  std::vector<int> emitter_of;  // per face: index into emitters, or −1

  // Shading normals of specular faces (3 per face, in corner order): the mean of the normals
  // of the specular faces of its surface and material that meet at the corner's position
  // within kCreaseDeg, so that a meshed sphere reflects and refracts as a sphere does.
  std::vector<Vec3> corner_normal;
  std::vector<char> smooth_face;

  // Vertex smoothing over the baked topology (lazy): the solver's vertex_values() on a
  // patch mesh whose regions are the connected pieces of the baked faces.
  std::once_flag topo_once;
  PatchMesh topo;
  bool topo_ok = false;
  std::vector<int> topo_order;   // topo patch k is baked face topo_order[k]
  std::vector<int> topo_corner;  // 3 f + c: the topo vertex of face f's corner c

  std::once_flag irradiance_once;
  std::vector<Rgb> vertex_irradiance;  // lx

  std::once_flag gather_once;
  std::unique_ptr<FormFactors> ff;
  std::vector<Rgb> face_direct, face_indirect, vertex_indirect;  // lx
  double gather_seconds = 0;

  void build_shading_normals() {
    const std::size_t nf = mesh.size();
    corner_normal.resize(3 * nf);
    smooth_face.assign(nf, 0);
    struct Key {
      int surface, material;
      double x, y, z;
      bool operator<(const Key &o) const {
        return std::tie(surface, material, x, y, z) < std::tie(o.surface, o.material, o.x, o.y, o.z);
      }
    };
    std::map<Key, std::vector<int>> at;  // specular faces meeting at a position
    auto key = [&](std::size_t f, int c) {
      const Vec3 &q = mesh[f].v[c];
      const double g = 1e-9;  // m: positions equal to round-off are one
      return Key{b.face_surface[f], b.face_material[f], std::round(q.x() / g), std::round(q.y() / g),
                 std::round(q.z() / g)};
    };
    for (std::size_t f = 0; f < nf; ++f) {
      for (int c = 0; c < 3; ++c) corner_normal[3 * f + std::size_t(c)] = mesh[f].normal;
      const Material &mat = b.materials[std::size_t(b.face_material[f])];
      if (!((mat.specular + mat.transmittance).maxCoeff() > 0)) continue;
      for (int c = 0; c < 3; ++c) at[key(f, c)].push_back(int(f));
    }
    const double cos_crease = std::cos(kCreaseDeg * kPi / 180);
    for (const auto &[k, faces] : at) {
      if (faces.size() < 2) continue;
      for (int f : faces) {
        const Vec3 &nf_ = mesh[std::size_t(f)].normal;
        Vec3 sum(0, 0, 0);
        for (int g : faces)
          if (mesh[std::size_t(g)].normal.dot(nf_) >= cos_crease) sum += mesh[std::size_t(g)].normal;
        const Vec3 ns = sum.normalized();
        if ((ns - nf_).norm() < 1e-12) continue;
        for (int c = 0; c < 3; ++c)
          if (!(key(std::size_t(f), c) < k) && !(k < key(std::size_t(f), c))) corner_normal[3 * std::size_t(f) + std::size_t(c)] = ns;
        smooth_face[std::size_t(f)] = 1;
      }
    }
  }

  // The shading normal at barycentrics (u, v) of face f, on the side of n (the geometric
  // normal facing the ray).
  Vec3 shading_normal(int f, double u, double v, const Vec3 &n, bool smooth) const {
    if (!smooth || !smooth_face[std::size_t(f)]) return n;
    const std::size_t i = 3 * std::size_t(f);
    Vec3 ns = ((1 - u - v) * corner_normal[i] + u * corner_normal[i + 1] + v * corner_normal[i + 2]).normalized();
    return ns.dot(n) >= 0 ? ns : Vec3(-ns);
  }

  // The scatter of a ray at a face, with the shading normal ns where the directions it gives
  // stay on their sides of the true (geometric) surface n, else with n itself.
  static Scatter scatter_at(const Material &m, const Vec3 &d, const Vec3 &n, const Vec3 &ns, bool front) {
    if (ns != n) {
      const Scatter sc = scatter(m, d, ns, front);
      const bool t_ok = !(sc.w_t.maxCoeff() > 0) || sc.t.dot(n) < 0;
      if (sc.r.dot(n) > 0 && t_ok) return sc;
    }
    return scatter(m, d, n, front);
  }

  // ----------------------------------------------------------------------------------
  void build_topology() {
    const std::size_t nf = b.faces.size();
    std::vector<int> parent(b.vertices_m.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[std::size_t(x)] != x) x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
      return x;
    };
    for (const auto &f : b.faces) {
      const int r0 = find(f[0]);
      for (int c = 1; c < 3; ++c) parent[std::size_t(find(f[c]))] = r0;
    }
    std::vector<InputTriangle> tris(nf);
    std::vector<int> regions(nf);
    for (std::size_t i = 0; i < nf; ++i) {
      for (int c = 0; c < 3; ++c) tris[i].p[c] = b.vertices_m[std::size_t(b.faces[i][c])];
      tris[i].surface = b.face_surface[i];
      tris[i].material = b.face_material[i];
      regions[i] = find(b.faces[i][0]);
    }
    topo = PatchMesh::from_triangles(tris, regions);
    // from_triangles orders its patches by region, then by input order.
    topo_order.resize(nf);
    std::iota(topo_order.begin(), topo_order.end(), 0);
    std::stable_sort(topo_order.begin(), topo_order.end(),
                     [&](int a, int c) { return regions[std::size_t(a)] < regions[std::size_t(c)]; });
    topo_ok = topo.size() == nf;
    topo_corner.assign(3 * nf, -1);
    for (std::size_t k = 0; topo_ok && k < nf; ++k) {
      const std::size_t f = std::size_t(topo_order[k]);
      for (int c = 0; c < 3; ++c) {
        if (topo[k].v[c] != tris[f].p[c]) topo_ok = false;
        topo_corner[3 * f + std::size_t(c)] = topo[k].vertex[c];
      }
    }
  }

  // Per-face values to per-baked-vertex values, as the solve smooths its radiosities.
  std::vector<Rgb> smooth(const std::vector<Rgb> &face_values) {
    std::call_once(topo_once, [&] { build_topology(); });
    std::vector<Rgb> out(b.vertices_m.size(), Rgb(0, 0, 0));
    if (!topo_ok) {  // fallback: area-weighted means over each vertex's faces
      std::vector<double> area(out.size(), 0.0);
      for (std::size_t f = 0; f < b.faces.size(); ++f)
        for (int c = 0; c < 3; ++c) {
          out[std::size_t(b.faces[f][c])] += mesh[f].area_m2 * face_values[f];
          area[std::size_t(b.faces[f][c])] += mesh[f].area_m2;
        }
      for (std::size_t v = 0; v < out.size(); ++v)
        if (area[v] > 0) out[v] /= area[v];
      return out;
    }
    std::vector<Rgb> ordered(face_values.size());
    for (std::size_t k = 0; k < ordered.size(); ++k) ordered[k] = face_values[std::size_t(topo_order[k])];
    const std::vector<Rgb> vv = vertex_values(topo, ordered);
    for (std::size_t f = 0; f < b.faces.size(); ++f)
      for (int c = 0; c < 3; ++c)
        out[std::size_t(b.faces[f][c])] = vv[std::size_t(topo_corner[3 * f + std::size_t(c)])];
    return out;
  }

  void ensure_irradiance() {
    std::call_once(irradiance_once, [&] { vertex_irradiance = smooth(b.face_irradiance_lx); });
  }

  // Final gather's split: each face's direct illuminance exactly as the solve computed it
  // (point sources by the solver's own routine; emitters through the solver's form factors
  // F_ij, one column per emitter patch), and the indirect rest H_i − H_direct_i.
  void ensure_gather() {
    std::call_once(gather_once, [&] {
      const auto t0 = std::chrono::steady_clock::now();
      ff = std::make_unique<FormFactors>(mesh, *engine, solve_ff);
      const std::size_t n = mesh.size();
      Scene lights_only;
      lights_only.lights = b.lights;
      face_direct = point_source_irradiance(lights_only, mesh, *engine, solve_ff);
      std::vector<std::vector<float>> cols(emitters.size());
      {
        Progress progress("final gather: emitters", emitters.size());
        lw::par::parallel_for(std::size_t(0), emitters.size(), [&](std::size_t e) {
          ff->column(emitters[e].patch, cols[e]);
          progress.add();
        });
      }
      for (std::size_t e = 0; e < emitters.size(); ++e)  // in order: deterministic sums
        for (std::size_t i = 0; i < n; ++i)
          if (cols[e][i] > 0) face_direct[i] += double(cols[e][i]) * emitters[e].exitance;
      face_indirect.resize(n);
      for (std::size_t i = 0; i < n; ++i) face_indirect[i] = (b.face_irradiance_lx[i] - face_direct[i]).max(0.0);
      vertex_indirect = smooth(face_indirect);
      gather_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    });
  }

  // ----------------------------------------------------------------------------------
  struct Ctx {
    const RenderSettings &s;
    Counters &count;
  };

  template <class V>
  static V interpolate(const std::vector<V> &values, const std::array<int, 3> &f, double u, double v) {
    return (1 - u - v) * values[std::size_t(f[0])] + u * values[std::size_t(f[1])] + v * values[std::size_t(f[2])];
  }

  // Direct illuminance (lx, RGB) at p on face f (unit normal n, its front): point sources and
  // luminaires as the solve's grid points take them (a shadow ray each, or one per cell of a
  // near luminaire's opening), emitter patches by the solver's point-to-patch form factor.
  Rgb direct_at(const Vec3 &p, const Vec3 &n, int f, std::uint64_t seed, Ctx &ctx) const {
    Rgb e(0, 0, 0);
    for (const PointLight &l : b.lights) e += l.color * light_illuminance_at(l, *engine, p, n, &ctx.count.shadow);
    for (std::size_t j = 0; j < emitters.size(); ++j) {
      const Emitter &em = emitters[j];
      if (em.patch == f) continue;
      const double F = ff->point_to_patch(p, n, em.patch, hash2(seed, j));
      if (F > 0) e += F * em.exitance;
    }
    return e;
  }

  // The baked diffuse radiance (cd/m²) at a front hit on face f; `emission` false leaves out
  // the face's own exitance (it is then counted by the highlights instead).
  Rgb diffuse(int f, double u, double v, const Vec3 &p, bool emission, std::uint64_t seed, Ctx &ctx,
              double *lux) const {
    const std::size_t fi = std::size_t(f);
    const Material &m = b.materials[std::size_t(b.face_material[fi])];
    const Rgb &E = b.face_emission[fi];
    Rgb B(0, 0, 0);
    switch (ctx.s.diffuse) {
      case DiffuseMode::Flat:
        B = b.face_radiosity[fi];
        if (lux) *lux = luminance_y(b.face_irradiance_lx[fi]);
        break;
      case DiffuseMode::Interpolated:
        B = interpolate(b.vertex_radiosity, b.faces[fi], u, v).max(0.0);
        if (lux) *lux = luminance_y(interpolate(vertex_irradiance, b.faces[fi], u, v).max(0.0));
        break;
      case DiffuseMode::FinalGather: {
        const Rgb H = direct_at(p, mesh[fi].normal, f, hash2(seed, kSaltGather), ctx) +
                      interpolate(vertex_indirect, b.faces[fi], u, v).max(0.0);
        B = E + m.diffuse * H;
        if (lux) *lux = luminance_y(H);
        break;
      }
    }
    if (!emission) B = (B - E).max(0.0);
    return B / kPi;
  }

  // The illuminance (lx, Y) at a front hit on face f, as diffuse() reads it.
  double illuminance_at(int f, double u, double v, const Vec3 &p, std::uint64_t seed, Ctx &ctx) const {
    double lux = 0;
    diffuse(f, u, v, p, true, seed, ctx, &lux);
    return lux;
  }

  // Specular highlights (cd/m²) of the point sources and emitter patches at p, seen along v
  // (unit, towards the viewer), for a specular reflectance w_r and Blinn-Phong exponent e.
  // The lobe is Blinn-Phong's distribution D = (e + 2)/(2π) (n·h)^e in microfacet form,
  // f = w_r D / (4 (v·h) max(n·l, n·v)), which tends to a mirror of reflectance w_r as e
  // grows. Emitters combine light samples and lobe samples by the power heuristic.
  // n is the geometric normal (facing the viewer: shadow rays and offsets), ns the shading
  // normal (the lobe).
  Rgb highlights(int f, const Vec3 &p, const Vec3 &n, const Vec3 &ns, const Vec3 &v, const Rgb &w_r, double e,
                 std::uint64_t seed, Ctx &ctx) const {
    Rgb L(0, 0, 0);
    const double cos_o = ns.dot(v);
    if (!(cos_o > 0)) return L;
    const double norm = (e + 2) / (2 * kPi);
    // f / w_r, and the lobe's sampling density (per solid angle) of l.
    auto lobe = [&](const Vec3 &l, double *pdf) {
      *pdf = 0;
      const double cos_i = ns.dot(l);
      if (!(cos_i > 0) || !(n.dot(l) > 0)) return 0.0;
      const Vec3 h = (l + v).normalized();
      const double nh = ns.dot(h), vh = v.dot(h);
      if (!(nh > 0) || !(vh > 0)) return 0.0;
      const double D = norm * std::pow(nh, e);
      *pdf = D * nh / (4 * vh);
      return D / (4 * vh * std::max(cos_i, cos_o));
    };
    double pdf = 0;
    for (const PointLight &l : b.lights) {
      const Vec3 d = l.position_m - p;
      const double r2 = d.squaredNorm();
      if (!(r2 > 0)) continue;
      const Vec3 w = d / std::sqrt(r2);
      const double fr = lobe(w, &pdf);
      if (!(fr > 0)) continue;
      const Rgb c = w_r * l.color * (fr * ns.dot(w) * l.intensity_towards_cd(-w) / r2);
      if (!(c.maxCoeff() > 0)) continue;
      ++ctx.count.shadow;
      L += c * engine->visibility(p, n, l.position_m, -w);
    }
    if (emitters.empty()) return L;
    const int nl = std::max(0, ctx.s.emitter_samples), nb = std::max(0, ctx.s.lobe_samples);
    // The emitter patches the lobe can see: D falls below kLobeCut of its peak past the half
    // angle θ_c, where cos θ_c = kLobeCut^(1/e), so the reflected directions that matter lie
    // within 2 θ_c of the mirror direction; a patch whose bounding cone from p lies wholly
    // outside that cone, or that p is behind, takes no samples of either kind.
    const Vec3 mirror = 2 * cos_o * ns - v;
    const double cone = 2 * std::acos(std::exp(std::log(kLobeCut) / std::max(e, 1e-9)));
    const bool cull = cone < kPi / 2;  // wider lobes see every emitter in front of them
    const double cos_cone = std::cos(cone), sin_cone = std::sin(cone);
    thread_local std::vector<std::uint32_t> candidates;
    candidates.clear();
    for (std::size_t j = 0; j < emitters.size(); ++j) {
      const Emitter &em = emitters[j];
      if (em.patch == f || !(em.n.dot(p - em.v[0]) > 0)) continue;  // p behind the emitter
      const Vec3 to = em.centre - p;
      const double dist = to.norm();
      if (cull && dist > em.radius) {
        // Outside when the angle to the centre exceeds cone + the bounding cone's half angle
        // h (both below π/2): cos(angle) < cos(cone + h).
        const double sin_h = em.radius / dist, cos_h = std::sqrt(1 - sin_h * sin_h);
        if (mirror.dot(to) < dist * (cos_cone * cos_h - sin_cone * sin_h)) continue;
      }
      candidates.push_back(std::uint32_t(j));
    }
    if (candidates.empty()) return L;
    // Light samples: stratified points on each emitter patch.
    for (std::size_t c_i = 0; nl > 0 && c_i < candidates.size(); ++c_i) {
      const std::size_t j = candidates[c_i];
      const Emitter &em = emitters[j];
      Rng rng(hash3(seed, kSaltLight, j));
      const double ru = rng.uniform(), rv = rng.uniform();
      for (int k = 0; k < nl; ++k) {
        double a, c;
        hammersley(k, nl, ru, rv, &a, &c);
        const Vec3 y = square_to_triangle(em.v[0], em.v[1], em.v[2], a, c);
        const Vec3 d = y - p;
        const double r2 = d.squaredNorm();
        const Vec3 w = d / std::sqrt(r2);
        const double cos_j = -em.n.dot(w);
        if (!(cos_j > 0)) continue;
        const double fr = lobe(w, &pdf);
        if (!(fr > 0)) continue;
        const double p_light = r2 / (cos_j * em.area);
        const double mis = power_heuristic(nl * p_light, nb * pdf);
        const double weight = mis * fr * ns.dot(w) / (p_light * nl);  // per unit of radiance
        if (weight * w_r.maxCoeff() < kNegligibleContribution) continue;
        ++ctx.count.shadow;
        L += w_r * em.radiance * (weight * engine->visibility(p, n, y, em.n));
      }
    }
    // Lobe samples: half vectors from D(h) (n·h); a sample counts where it first hits an emitter.
    if (nb > 0) {
      Vec3 t, bt;
      basis(ns, &t, &bt);
      Rng rng(hash2(seed, kSaltLobe));
      const double ru = rng.uniform(), rv = rng.uniform();
      const Vec3 o = p + eps * n;
      for (int k = 0; k < nb; ++k) {
        double a, c;
        hammersley(k, nb, ru, rv, &a, &c);
        const double cos_h = std::pow(a, 1.0 / (e + 2)), sin_h = std::sqrt(std::max(0.0, 1 - cos_h * cos_h));
        const double phi = 2 * kPi * c;
        const Vec3 h = cos_h * ns + sin_h * (std::cos(phi) * t + std::sin(phi) * bt);
        const Vec3 w = (2 * v.dot(h) * h - v).normalized();
        const double fr = lobe(w, &pdf);
        if (!(fr > 0) || !(pdf > 0)) continue;
        ++ctx.count.secondary;
        const RayEngine::Hit hit = engine->intersect(o, w, 0.0, std::numeric_limits<double>::infinity());
        if (!hit.hit) continue;
        const int j = emitter_of[std::size_t(hit.patch)];
        if (j < 0 || std::find(candidates.begin(), candidates.end(), std::uint32_t(j)) == candidates.end()) continue;
        const Emitter &em = emitters[std::size_t(j)];
        const double cos_j = -em.n.dot(w);
        if (!(cos_j > 0)) continue;
        const double p_light = hit.t * hit.t / (cos_j * em.area);
        const double mis = power_heuristic(nb * pdf, nl * p_light);
        L += w_r * em.radiance * (mis * fr * ns.dot(w) / (pdf * nb));
      }
    }
    return L;
  }

  // Closest hit along o + t d (d unit); a miss is the background.
  Rgb trace(const Vec3 &o, const Vec3 &d, int depth, const Rgb &weight, bool emission, std::uint64_t seed, Ctx &ctx,
            double *lux) const {
    const RayEngine::Hit hit = engine->intersect(o, d, 0.0, std::numeric_limits<double>::infinity());
    // Camera rays see the luminaires' openings; later bounces take them as points (highlights).
    double t_lum;
    Rgb L_lum;
    if (depth == 1 && render::luminaire_along(b.lights, o, d, hit.hit ? hit.t : std::numeric_limits<double>::infinity(),
                                              &t_lum, &L_lum)) {
      if (lux) *lux = 0;
      return L_lum;
    }
    if (!hit.hit) {
      if (lux) *lux = 0;
      return ctx.s.background;
    }
    const Patch &P = mesh[std::size_t(hit.patch)];
    const Vec3 p = (1 - hit.u - hit.v) * P.v[0] + hit.u * P.v[1] + hit.v * P.v[2];
    const bool front = d.dot(P.normal) < 0;
    const Vec3 n = front ? P.normal : Vec3(-P.normal);  // facing the ray
    return shade(hit, p, n, front, d, depth, weight, emission, seed, ctx, lux);
  }

  Rgb shade(const RayEngine::Hit &hit, const Vec3 &p, const Vec3 &n, bool front, const Vec3 &d, int depth,
            const Rgb &weight, bool emission, std::uint64_t seed, Ctx &ctx, double *lux) const {
    const int f = hit.patch;
    const Material &m = b.materials[std::size_t(b.face_material[std::size_t(f)])];
    const bool transmissive = m.transmittance.maxCoeff() > 0;
    if (lux) *lux = 0;
    // Patches are one-sided: the back of an opaque one shows nothing. Transmissive patches
    // bound solids, and their back is the inside.
    if (!front && !transmissive) return Rgb(0, 0, 0);
    const bool lux_here = lux && !mostly_specular(m);
    Rgb L(0, 0, 0);
    if (front) L += diffuse(f, hit.u, hit.v, p, emission, seed, ctx, lux_here ? lux : nullptr);

    const Vec3 ns = shading_normal(f, hit.u, hit.v, n, ctx.s.smooth_normals);
    const Scatter sc = scatter_at(m, d, n, ns, front);
    // Direct light reaches the inside of a solid only through its surface, which this pass
    // does not trace from the lights: no highlights inside.
    if (front && sc.w_r.maxCoeff() > 0) L += highlights(f, p, n, ns, -d, sc.w_r, m.phong_exponent, seed, ctx);

    // The illuminance follows the stronger specular branch to the first diffuse surface.
    double *lux_r = nullptr, *lux_t = nullptr;
    if (lux && !lux_here) (sc.w_t.maxCoeff() > sc.w_r.maxCoeff() ? lux_t : lux_r) = lux;
    const Rgb wr = weight * sc.w_r, wt = weight * sc.w_t;
    const bool go_r = depth < ctx.s.max_depth && wr.maxCoeff() >= ctx.s.min_weight;
    const bool go_t = depth < ctx.s.max_depth && wt.maxCoeff() >= ctx.s.min_weight;
    if (front && ((lux_r && !go_r) || (lux_t && !go_t))) *lux = illuminance_at(f, hit.u, hit.v, p, seed, ctx);
    {
      if (go_r) {
        ++ctx.count.secondary;
        // Emitters seen in a reflection count as highlights already (above): leave their
        // exitance out here, so that it is not counted twice.
        const bool highlights_on = ctx.s.emitter_samples > 0 || ctx.s.lobe_samples > 0;
        L += sc.w_r * trace(p + eps * n, sc.r, depth + 1, wr, !highlights_on, hash2(seed, 1), ctx, lux_r);
      }
      if (go_t) {
        ++ctx.count.secondary;
        L += sc.w_t * trace(p - eps * n, sc.t, depth + 1, wt, true, hash2(seed, 2), ctx, lux_t);
      }
    }
    return L;
  }

  struct Sample {
    Rgb L{0, 0, 0};
    double lux = 0;
  };

  Sample camera_sample(const Camera &cam, double x, double y, std::uint64_t seed, Ctx &ctx) const {
    Sample s;
    s.L = trace(cam.eye, cam.direction(x, y), 1, Rgb(1, 1, 1), true, seed, ctx, ctx.s.illuminance ? &s.lux : nullptr);
    return s;
  }
};

}  // namespace lw
