// Point-source direct light on patches, vertex radiosities, and illuminance at measurement
// points (direct and indirect, with visibility).
#include "lightwell/radiosity.h"

#include "direct_light.h"
#include "hierarchical.h"

#include "lightwell/progress.h"
#include "lightwell/sampling.h"
#include "lw_parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <set>

namespace lw {

namespace {

constexpr std::uint64_t kPointLightSalt = 0x706f696e746c6974ull;  // "pointlit"
constexpr std::uint64_t kGridSalt = 0x6772696400000000ull;        // "grid"

std::uint64_t hash_string(const std::string &s) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
  return h;
}

}  // namespace

Rgb direct::point_light_on_triangle(const PointLight &light, std::size_t l, const Vec3 *tri, const Vec3 &normal,
                                   double area_m2, std::uint64_t key, std::uint64_t seed, int samples,
                                   const RayEngine &rays, std::uint64_t *rays_cast, bool *partial) {
  *partial = false;
  const double size = light.opening().size_m();
  if (size > 0) {
    // A luminaire's opening is an area source within kNearFieldSizes × its size.
    const Vec3 c = (tri[0] + tri[1] + tri[2]) / 3;
    double radius = 0;
    for (int k = 0; k < 3; ++k) radius = std::max(radius, (tri[k] - c).norm());
    const double distance = std::max(0.0, (light.position_m - c).norm() - radius);
    if (distance < kNearFieldSizes * size)
      return luminaire_on_near_triangle(light, l, tri, normal, area_m2, distance, key, seed, samples, rays,
                                        rays_cast, partial);
  }
  if (!(normal.dot(light.position_m - tri[0]) > 0)) return Rgb(0, 0, 0);  // behind or in the plane
  // Shadow rays to stratified points, weighted by the local illuminance I cos / r².
  detail::Rng rng(detail::hash3(seed, kPointLightSalt ^ l, key));
  const double ru = rng.uniform(), rv = rng.uniform();
  double w_all = 0, w_vis = 0, geo_all = 0;
  int cast = 0, seen = 0;
  for (int s = 0; s < samples; ++s) {
    const Vec3 q = detail::hammersley_on_triangle(tri, s, samples, ru, rv);
    const Vec3 d = light.position_m - q;
    const double r2 = d.squaredNorm();
    const Vec3 dir = d / std::sqrt(r2);
    const double geo = std::max(0.0, normal.dot(dir)) / r2;
    geo_all += geo;
    const double w = light.intensity_towards_cd(-dir) * geo;
    if (!(w > 0)) continue;
    w_all += w;
    ++cast;
    if (const double vis = rays.visibility(q, normal, light.position_m, -dir); vis > 0) w_vis += w * vis, ++seen;
  }
  *rays_cast += std::uint64_t(cast);
  *partial = seen > 0 && seen < cast;
  if (!(w_all > 0)) return Rgb(0, 0, 0);
  // Unoccluded flux onto the triangle (lm per unit of the light's colour): exact for the
  // isotropic and Lambertian distributions; for a photometric one the exact solid angle
  // times the mean intensity over it (samples uniform in area have the solid-angle
  // density cos / r², hence the ratio).
  double flux;
  const Vec3 a = tri[0] - light.position_m, b = tri[1] - light.position_m, cc = tri[2] - light.position_m;
  switch (light.distribution) {
    case LightDistribution::Isotropic: flux = light.intensity_cd * solid_angle(a, b, cc); break;
    case LightDistribution::Lambertian:
      flux = light.intensity_cd * M_PI * point_to_polygon(light.position_m, light.axis, tri, 3);
      break;
    default: flux = solid_angle(a, b, cc) * w_all / geo_all; break;
  }
  if (!(flux > 0)) return Rgb(0, 0, 0);
  return light.color * (flux / area_m2) * (w_vis / w_all);
}

std::uint64_t direct::grid_point_salt(const std::string &name, std::size_t k) {
  return detail::hash3(kGridSalt, hash_string(name), k);
}

GridResult direct::illuminance_over_grid(const Scene &scene, const Grid &grid, const RayEngine &rays,
                                         const GridGather &gather) {
  GridResult out;
  out.name = grid.name;
  out.points.resize(grid.points.size());
  out.cell_area_m2 = grid.cell_area_m2;
  Progress progress("grid " + grid.name, grid.points.size());
  // Fixed blocks of points, each summing its lights' shares in order, then the blocks in
  // order: the same sums whatever the thread count.
  constexpr std::size_t kBlock = 256;
  const std::size_t nl = scene.lights.size(), blocks = (grid.points.size() + kBlock - 1) / kBlock;
  std::vector<double> block_lx(blocks * nl, 0.0);
  // Daylight first, a point at a time (each costs 10⁴–10⁵ rays): white, at full sky resolution.
  std::vector<double> daylight_lx;
  if (const auto sky = sky_of(scene)) {
    daylight_lx.resize(grid.points.size());
    lw::par::parallel_for(std::size_t(0), grid.points.size(), [&](std::size_t k) {
      const GridPoint &gp = grid.points[k];
      daylight_lx[k] = sky_illuminance_lx(*sky, rays, gp.position_m, gp.normal) +
                       sun_illuminance_lx(*sky, rays, gp.position_m, gp.normal);
    });
  }
  lw::par::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
    for (std::size_t k = b * kBlock; k < std::min(grid.points.size(), (b + 1) * kBlock); ++k) {
      const GridPoint &gp = grid.points[k];
      PointIlluminance &pi = out.points[k];
      pi.position_m = gp.position_m;
      pi.normal = gp.normal;
      Rgb direct = point_lights_at(scene, rays, gp.position_m, gp.normal, nl ? &block_lx[b * nl] : nullptr);
      if (!daylight_lx.empty()) direct += Rgb::Constant(daylight_lx[k]);
      Rgb indirect(0, 0, 0);
      gather(gp.position_m, gp.normal, grid_point_salt(grid.name, k), direct, indirect);
      pi.direct_rgb = direct;
      pi.indirect_rgb = indirect;
      pi.direct_lx = luminance_y(direct);
      pi.indirect_lx = luminance_y(indirect);
      progress.add();
    }
  });
  // Each light's direct flux onto the grid's surface (lm): its illuminance over the cells.
  out.light_flux_lm.assign(nl, 0.0);
  for (std::size_t b = 0; b < blocks; ++b)
    for (std::size_t l = 0; l < nl; ++l) out.light_flux_lm[l] += block_lx[b * nl + l] * grid.cell_area_m2;
  return out;
}

Rgb direct::point_lights_at(const Scene &scene, const RayEngine &rays, const Vec3 &p, const Vec3 &n,
                            double *per_light_lx) {
  Rgb direct(0, 0, 0);
  for (std::size_t k = 0; k < scene.lights.size(); ++k) {
    const PointLight &l = scene.lights[k];
    const double e = light_illuminance_at(l, rays, p, n);
    direct += l.color * e;
    if (per_light_lx) per_light_lx[k] += e;  // colours are normalised to Y = 1
  }
  return direct;
}

std::vector<Rgb> point_source_irradiance(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                         const FormFactorSettings &ff, std::uint64_t *rays_cast) {
  const std::size_t n = mesh.size();
  std::vector<Rgb> E(n, Rgb(0, 0, 0));
  if (scene.lights.empty()) return E;
  const int samples = std::max(1, ff.rays_per_pair);
  std::vector<std::uint64_t> cast(n, 0);
  Progress progress("point sources", n);
  lw::par::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    const Patch &p = mesh[i];
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
      bool partial = false;
      E[i] += direct::point_light_on_triangle(scene.lights[l], l, p.v, p.normal, p.area_m2, i, ff.seed, samples, rays,
                                              &cast[i], &partial);
    }
    progress.add();
  });
  if (rays_cast) {
    *rays_cast = 0;
    for (auto c : cast) *rays_cast += c;
  }
  return E;
}

std::vector<Rgb> daylight_irradiance(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                     const FormFactorSettings &ff, std::uint64_t *rays_cast) {
  const auto sky = direct::sky_of(scene);
  if (!sky) return {};
  const std::size_t n = mesh.size();
  std::vector<Rgb> E(n, Rgb::Zero());
  std::vector<std::uint64_t> cast(n, 0);
  const int samples = std::max(1, ff.rays_per_pair);
  Progress progress("daylight", n);
  lw::par::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    const Patch &p = mesh[i];
    bool partial = false;
    E[i] = direct::daylight_on_triangle(*sky, p.v, p.normal, i, ff.seed, samples, rays, &cast[i], &partial);
    progress.add();
  });
  if (rays_cast)
    for (auto c : cast) *rays_cast += c;
  return E;
}

namespace {

// The dense path: every patch's contribution to every point.
GridResult dense_grid(const Scene &scene, const Grid &grid, const PatchMesh &mesh, const RayEngine &rays,
                      const FormFactors &ff, const RadiositySolution &sol) {
  const std::size_t n = mesh.size();
  return direct::illuminance_over_grid(
      scene, grid, rays, [&](const Vec3 &x, const Vec3 &nx, std::uint64_t salt, Rgb &direct, Rgb &indirect) {
        for (std::size_t j = 0; j < n; ++j) {
          const Rgb &B = sol.radiosity[j], &E = sol.emission[j];
          if (B.maxCoeff() <= 0) continue;
          const double f = ff.point_to_patch(x, nx, int(j), salt);
          if (f <= 0) continue;
          direct += f * E;
          indirect += f * (B - E).max(0.0);
        }
      });
}

}  // namespace

GridResult grid_illuminance(const Scene &scene, const Grid &grid, const PatchMesh &mesh, const RayEngine &rays,
                            const FormFactors &ff, const RadiositySolution &sol) {
  GridResult out = sol.hierarchy ? hr::grid_from_hierarchy(scene, grid, *sol.hierarchy, rays)
                                 : dense_grid(scene, grid, mesh, rays, ff, sol);
  if (!out.points.empty()) {
    double sum = 0;
    out.e_min_lx = out.e_max_lx = out.points[0].total_lx();
    for (const auto &p : out.points) {
      sum += p.total_lx();
      out.e_min_lx = std::min(out.e_min_lx, p.total_lx());
      out.e_max_lx = std::max(out.e_max_lx, p.total_lx());
    }
    out.e_avg_lx = sum / double(out.points.size());
  }
  return out;
}

}  // namespace lw
