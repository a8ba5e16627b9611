// Annual daylight by daylight coefficients (annual.h; docs/daylight.md, "Annual daylight").
//
// The illuminance at a grid point p in hour t is linear in the sky's luminances L_k(t) and the
// sun's direct normal illuminance S(t):
//   E_p(t) = Σ_f D_pf L_f(t)                 the sky seen directly, in fine patches f
//          + Σ_k I_pk L_k(t)                 the sky's light reflected by the surfaces, coarse patches k
//          + S(t) (cos θ V(p, s(t)) + J_p,σ(t))   the sun, direct (exact) and reflected (its patch σ's)
// D comes from the grid point's own cubature binned by patch (sky_coefficients). I and J come
// from one hierarchy: a right-hand side per coarse patch (each leaf's direct light from that
// patch at unit luminance, by the same binned cubature) and per sun patch (each leaf's sunlight
// at unit direct normal illuminance through shadow rays), each solved on the same links and
// read at the points by replaying their recorded gathers.
#include "lightwell/annual.h"

#include "direct_light.h"
#include "hierarchical.h"

#include "lightwell/daylight.h"
#include "lightwell/progress.h"
#include "lightwell/sampling.h"
#include "lw_parallel.h"


#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <memory>
#include <stdexcept>

namespace lw {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double kDeg = 3.14159265358979323846 / 180;
constexpr std::uint64_t kLeafSkySalt = 0x6c6561662d736b79ull;  // "leaf-sky"
constexpr std::uint64_t kLeafSunSalt = 0x6c6561662d73756eull;  // "leaf-sun"

// A grid point's direct view of the sky: its non-zero fine-patch coefficients.
struct SparseRow {
  std::vector<std::uint32_t> patch;
  std::vector<float> coef;        // lx per cd/m²
  std::vector<float> ds, dphi;    // its first moments (PatchMeans' gradients multiply them)
};

struct Point {
  Vec3 x, n;
  std::uint64_t salt = 0;
  SparseRow direct;
  std::vector<GatherTerm> gather;
};

// One hour's sun.
struct HourSun {
  bool dark = true;  // no sky
  Vec3 sun{0, 0, 1};
  double sun_normal_lx = 0;
  // Its reflected light: from up to three sun patches' right-hand sides, weighted so that
  // their centres' weighted mean is the sun (barycentric, about the sun's direction).
  std::array<int, 3> sun_rhs{-1, -1, -1};
  std::array<double, 3> sun_w{0, 0, 0};
};

// Weights of c[0..2] whose combination is s, to first order: barycentric coordinates of s's
// gnomonic projection in the triangle of theirs. False if s is outside it (or it is flat).
bool barycentric(const Vec3 &s, const std::array<Vec3, 3> &c, std::array<double, 3> *w) {
  Vec3 t, b;
  detail::basis(s, &t, &b);
  Eigen::Vector2d p[3];
  for (int k = 0; k < 3; ++k) {
    const double z = c[std::size_t(k)].dot(s);
    if (!(z > 0.5)) return false;
    p[k] = Eigen::Vector2d(c[std::size_t(k)].dot(t), c[std::size_t(k)].dot(b)) / z;
  }
  const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
  const double det = e1.x() * e2.y() - e1.y() * e2.x();
  if (!(std::abs(det) > 1e-12)) return false;
  const Eigen::Vector2d q = -p[0];
  const double w1 = (q.x() * e2.y() - q.y() * e2.x()) / det, w2 = (e1.x() * q.y() - e1.y() * q.x()) / det;
  *w = {1 - w1 - w2, w1, w2};
  return (*w)[0] >= -1e-9 && w1 >= -1e-9 && w2 >= -1e-9;
}

}  // namespace

std::pair<std::size_t, std::size_t> switch_off_electric_light(Scene &scene) {
  std::size_t emitters = 0;
  for (Material &m : scene.materials)
    if (m.emissive()) {
      ++emitters;
      m.emission_lm_m2 = Rgb::Zero();
      m.emission_flux_lm.reset();
    }
  const std::size_t lights = scene.lights.size();
  scene.lights.clear();
  return {lights, emitters};
}

AnnualResult annual_daylight(const Scene &scene_in, const PatchMesh &mesh, const RayEngine &rays,
                             const Weather &weather, const SolveSettings &settings, const AnnualSettings &an) {
  if (scene_in.grids.empty()) throw std::invalid_argument("annual daylight needs grids: the scene has none");
  if (weather.hours.empty()) throw std::invalid_argument("annual daylight needs a weather file's hours");
  if (!(an.blind_transmittance >= 0 && an.blind_transmittance <= 1))
    throw std::invalid_argument("the blinds' transmittance must be in [0, 1]");
  AnnualResult out;
  out.weather = weather;
  AnnualStats &stats = out.stats;
  auto t = Clock::now();

  // The scene under the overcast sky, for the hierarchy's refinement and the gathers' ε.
  Scene scene = scene_in;
  switch_off_electric_light(scene);
  Sky reference;
  reference.ground_reflectance = an.ground_reflectance;
  reference.north_deg = an.north_deg;
  scene.sky = reference;
  SolveSettings st = settings;
  st.method = SolveMethod::Hierarchical;
  const SkyDistribution frame(reference, scene.up);
  const SkyPatches coarse(an.sky_subdivisions), fine(an.direct_subdivisions), suns(an.sun_subdivisions);
  const std::size_t nk = std::size_t(coarse.size()), nf = std::size_t(fine.size());

  // The year's suns, and the sun patches they pass through.
  const std::size_t nh = weather.hours.size();
  std::vector<HourSun> year(nh);
  std::vector<Sky> skies(nh);
  lw::par::parallel_for(std::size_t(0), nh, [&](std::size_t i) {
    skies[i] = weather_sky(weather, weather.hours[i], an.ground_reflectance, an.north_deg);
    HourSun &h = year[i];
    h.dark = !(skies[i].diffuse_horizontal_lx > 0);
    if (!h.dark && skies[i].direct_normal_lx > 0) {
      h.sun = frame.direction(skies[i].sun->altitude_deg, skies[i].sun->azimuth_deg);
      h.sun_normal_lx = skies[i].direct_normal_lx;
    }
  });
  std::set<int> sun_patches;  // the patches the year's sun passes through, in order
  for (std::size_t i = 0; i < nh; ++i)
    if (year[i].sun_normal_lx > 0) {
      const Vec3 &s = year[i].sun;
      const double alt = std::asin(std::clamp(s.dot(frame.up()), -1.0, 1.0)) / kDeg;
      const double az = std::atan2(s.dot(frame.east()), s.dot(frame.north())) / kDeg;
      sun_patches.insert(suns.patch(alt, az));
    }
  std::vector<Vec3> sun_dir;
  for (int p : sun_patches) sun_dir.push_back(frame.direction(suns.altitude_deg(p), suns.azimuth_deg(p)));
  // Each hour's sun between the nearest patch centres: the triangle of three of the four
  // nearest (within two patch heights) that holds it, else the nearest alone (at the edge of
  // the year's path).
  const double near_cos = std::cos(2 * 90.0 / (7 * an.sun_subdivisions + 0.5) * kDeg);
  lw::par::parallel_for(std::size_t(0), nh, [&](std::size_t i) {
    HourSun &h = year[i];
    if (!(h.sun_normal_lx > 0)) return;
    std::array<std::pair<double, int>, 4> near;
    near.fill({-2.0, -1});
    for (std::size_t j = 0; j < sun_dir.size(); ++j) {
      const double d = sun_dir[j].dot(h.sun);
      if (d < near_cos && near[0].second >= 0) continue;
      for (std::size_t q = 0; q < near.size(); ++q)
        if (d > near[q].first) {
          for (std::size_t r = near.size() - 1; r > q; --r) near[r] = near[r - 1];
          near[q] = {d, int(j)};
          break;
        }
    }
    h.sun_rhs = {int(nk) + near[0].second, -1, -1};
    h.sun_w = {1, 0, 0};
    static const int tri[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    for (const auto &t3 : tri) {
      if (near[std::size_t(t3[2])].second < 0) break;
      std::array<double, 3> w;
      const std::array<Vec3, 3> c = {sun_dir[std::size_t(near[std::size_t(t3[0])].second)],
                                     sun_dir[std::size_t(near[std::size_t(t3[1])].second)],
                                     sun_dir[std::size_t(near[std::size_t(t3[2])].second)]};
      if (barycentric(h.sun, c, &w)) {
        for (int k = 0; k < 3; ++k) h.sun_rhs[std::size_t(k)] = int(nk) + near[std::size_t(t3[k])].second;
        h.sun_w = w;
        break;
      }
    }
  });
  const std::size_t nrhs = nk + sun_dir.size();
  stats.patches = mesh.size();
  stats.sky_patches = nk;
  stats.direct_patches = nf;
  stats.sun_patches = sun_dir.size();
  stats.stages.push_back({"suns of the year", seconds_since(t)});

  // The grid points: their direct view of the sky, binned finely.
  std::vector<std::vector<Point>> points(scene.grids.size());
  t = Clock::now();
  std::uint64_t point_rays = 0;
  for (std::size_t g = 0; g < scene.grids.size(); ++g) {
    const Grid &grid = scene.grids[g];
    std::vector<Point> &ps = points[g];
    ps.resize(grid.points.size());
    std::vector<std::uint64_t> cast(ps.size(), 0);
    Progress progress("annual: grid " + grid.name + " (sky)", ps.size());
    lw::par::parallel_for(std::size_t(0), ps.size(), [&](std::size_t k) {
      Point &p = ps[k];
      p.x = grid.points[k].position_m;
      p.n = grid.points[k].normal;
      p.salt = direct::grid_point_salt(grid.name, k);
      std::vector<double> c, m;
      sky_coefficients(frame, fine, rays, p.x, p.n, c, SkySampling{}, &cast[k], &m);
      for (std::size_t f = 0; f < c.size(); ++f)
        if (c[f] > 0) {
          p.direct.patch.push_back(std::uint32_t(f));
          p.direct.coef.push_back(float(c[f]));
          p.direct.ds.push_back(float(m[2 * f]));
          p.direct.dphi.push_back(float(m[2 * f + 1]));
        }
      progress.add();
    });
    for (std::uint64_t c : cast) point_rays += c;
  }
  stats.stages.push_back({"grid points' sky", seconds_since(t)});
  t = Clock::now();

  // One hierarchy, nrhs right-hand sides.
  std::vector<std::vector<double>> coef(scene.grids.size());  // [point × nrhs + r]: reflected light (lx)
  for (std::size_t g = 0; g < scene.grids.size(); ++g) coef[g].assign(points[g].size() * nrhs, 0.0);
  std::vector<float> leaf_sky;  // [leaf × nk + k]
  std::vector<std::array<Vec3, 3>> leaf_tri;
  std::vector<Vec3> leaf_normal;
  std::uint64_t leaf_rays = 0;
  std::unique_ptr<Progress> rhs_progress;
  const PatchMeans coarse_means(coarse, frame, 4), fine_means(fine, frame, 2, 4);
  const std::vector<double> reference_fine = fine_means(frame);
  ManyRhs many;
  many.count = nrhs;
  many.tolerance = std::max(an.tolerance, settings.tolerance);
  many.ready = [&](const HierarchicalSolve &hs) {
    stats.stages.push_back({"hierarchy (overcast sky)", seconds_since(t)});
    t = Clock::now();
    // The grids' gathers, with ε from the overcast sky's light.
    for (std::size_t g = 0; g < points.size(); ++g) {
      Progress progress("annual: grid " + scene.grids[g].name + " (gathers)", points[g].size());
      lw::par::parallel_for(std::size_t(0), points[g].size(), [&](std::size_t k) {
        Point &p = points[g][k];
        double direct = 0;
        for (std::size_t j = 0; j < p.direct.patch.size(); ++j) direct += p.direct.coef[j] * reference_fine[p.direct.patch[j]];
        p.gather = hr::record_gather(hs, rays, p.x, p.n, p.salt, Rgb::Constant(direct));
        progress.add();
      });
    }
    // The leaves' view of the sky, by coarse patch, at kSkyPoints stratified points each.
    const std::size_t nl = hs.leaf_nodes.size();
    leaf_sky.assign(nl * nk, 0.0f);
    leaf_tri.resize(nl);
    leaf_normal.resize(nl);
    std::vector<std::uint64_t> cast(nl, 0);
    Progress progress("annual: leaves (sky)", nl);
    lw::par::parallel_for(std::size_t(0), nl, [&](std::size_t i) {
      const std::uint32_t id = hs.leaf_nodes[i];
      const hr::Node &nd = hs.h.node(id);
      leaf_tri[i] = hs.h.triangle(hs.h.ref(id));
      leaf_normal[i] = mesh[nd.patch].normal;
      detail::Rng rng(detail::hash3(st.form_factors.seed, kLeafSkySalt, id));
      const double ru = rng.uniform(), rv = rng.uniform();
      std::vector<double> c;
      for (int s = 0; s < direct::kSkyPoints; ++s) {
        const Vec3 x = detail::hammersley_on_triangle(leaf_tri[i].data(), s, direct::kSkyPoints, ru, rv);
        sky_coefficients(frame, coarse, rays, x, leaf_normal[i], c, direct::kPatchSky, &cast[i]);
        for (std::size_t k = 0; k < nk; ++k) leaf_sky[i * nk + k] += float(c[k] / direct::kSkyPoints);
      }
      progress.add();
    });
    for (std::uint64_t c : cast) leaf_rays += c;
    stats.stages.push_back({"gathers and leaves' sky", seconds_since(t)});
    t = Clock::now();
    rhs_progress = std::make_unique<Progress>("annual: right-hand sides", nrhs);
  };
  const int samples = std::max(1, st.form_factors.rays_per_pair);
  std::vector<std::uint64_t> sun_cast(sun_dir.size(), 0);
  many.direct = [&](std::size_t r, std::vector<double> &lx) {
    const std::size_t nl = lx.size();
    if (r < nk) {
      for (std::size_t i = 0; i < nl; ++i) lx[i] = leaf_sky[i * nk + r];
      return;
    }
    const Vec3 s = sun_dir[r - nk];
    std::vector<std::uint64_t> cast(nl, 0);
    lw::par::parallel_for(std::size_t(0), nl, [&](std::size_t i) {
      const double c = leaf_normal[i].dot(s);
      if (!(c > 0)) return;
      detail::Rng rng(detail::hash3(st.form_factors.seed, kLeafSunSalt ^ r, std::uint64_t(i)));
      const double su = rng.uniform(), sv = rng.uniform();
      double vis = 0;
      for (int k = 0; k < samples; ++k)
        vis += rays.visibility_towards(detail::hammersley_on_triangle(leaf_tri[i].data(), k, samples, su, sv),
                                       leaf_normal[i], s);
      cast[i] = std::uint64_t(samples);
      lx[i] = c * vis / samples;
    });
    for (std::uint64_t c : cast) sun_cast[r - nk] += c;
  };
  many.done = [&](std::size_t r, const HierarchicalSolve &hs) {
    for (std::size_t g = 0; g < points.size(); ++g)
      lw::par::parallel_for(std::size_t(0), points[g].size(), [&](std::size_t k) {
        coef[g][k * nrhs + r] = luminance_y(hr::replay_gather(hs, points[g][k].gather));
      });
    rhs_progress->add();
  };
  solve_hierarchical(scene, mesh, rays, st, out.reference, &many);
  rhs_progress.reset();
  stats.stages.push_back({"right-hand sides", seconds_since(t)});
  for (std::uint64_t c : sun_cast) leaf_rays += c;
  stats.rays = out.reference.rays + point_rays + leaf_rays;
  for (std::size_t g = 0; g < points.size(); ++g) {
    stats.coefficient_bytes += double(coef[g].size()) * sizeof(double);
    for (const Point &p : points[g])
      stats.coefficient_bytes += double(p.direct.patch.size()) * 8 + double(p.gather.size()) * sizeof(GatherTerm);
  }

  // The hours.
  t = Clock::now();
  out.grids.resize(points.size());
  for (std::size_t g = 0; g < points.size(); ++g) {
    AnnualGrid &ag = out.grids[g];
    ag.name = scene.grids[g].name;
    ag.cell_area_m2 = scene.grids[g].cell_area_m2;
    ag.hours = nh;
    ag.hourly_lx.assign(points[g].size() * nh, 0.0f);
    ag.hourly_sun_lx.assign(points[g].size() * nh, 0.0f);
    for (const Point &p : points[g]) ag.positions_m.push_back(p.x), ag.normals.push_back(p.n);
  }
  {
    // Each hour's sky by patches (means, and slopes over the fine ones), then every point.
    Progress progress("annual: hours", nh);
    lw::par::parallel_for(std::size_t(0), nh, [&](std::size_t i) {
      const HourSun &h = year[i];
      if (h.dark) {
        progress.add();
        return;
      }
      const SkyDistribution d(skies[i], scene.up);
      std::vector<double> grad;
      const std::vector<double> lc = coarse_means(d), lf = fine_means(d, &grad);
      for (std::size_t g = 0; g < points.size(); ++g) {
        AnnualGrid &ag = out.grids[g];
        for (std::size_t k = 0; k < points[g].size(); ++k) {
          const Point &p = points[g][k];
          const SparseRow &row = p.direct;
          const double *c = &coef[g][k * nrhs];
          double e = 0;
          for (std::size_t j = 0; j < row.patch.size(); ++j) {
            const std::size_t f = row.patch[j];
            e += double(row.coef[j]) * lf[f] + double(row.ds[j]) * grad[2 * f] + double(row.dphi[j]) * grad[2 * f + 1];
          }
          for (std::size_t q = 0; q < nk; ++q) e += c[q] * lc[q];
          double sun = 0;
          if (h.sun_normal_lx > 0) {
            const double cs = p.n.dot(h.sun);
            if (cs > 0) sun = h.sun_normal_lx * cs * rays.visibility_towards(p.x, p.n, h.sun);
            double j = 0;
            for (int q = 0; q < 3; ++q)
              if (h.sun_rhs[std::size_t(q)] >= 0) j += h.sun_w[std::size_t(q)] * c[std::size_t(h.sun_rhs[std::size_t(q)])];
            e += sun + h.sun_normal_lx * j;
          }
          ag.hourly_lx[k * nh + i] = float(std::max(0.0, e));
          ag.hourly_sun_lx[k * nh + i] = float(sun);
        }
      }
      progress.add();
    });
  }
  std::vector<std::uint8_t> occupied(nh, 0);
  for (std::size_t i = 0; i < nh; ++i) {
    const int hour = weather.hours[i].hour;
    occupied[i] = hour >= an.first_hour && hour <= an.last_hour;
    stats.occupied_hours += occupied[i];
    stats.daylit_hours += !year[i].dark;
  }
  for (AnnualGrid &ag : out.grids) annual_metrics(ag, occupied, an);
  stats.stages.push_back({"hours", seconds_since(t)});
  return out;
}

void annual_metrics(AnnualGrid &ag, const std::vector<std::uint8_t> &occupied, const AnnualSettings &an) {
  const std::size_t np = ag.positions_m.size(), nh = ag.hours;
  if (ag.hourly_lx.size() != np * nh || ag.hourly_sun_lx.size() != np * nh || occupied.size() != nh)
    throw std::invalid_argument("annual_metrics: the hourly arrays do not match the grid's points and hours");
  // The blinds: closed in the hours when too many points get direct sun (counted with them open).
  ag.blinds_closed.assign(nh, 0);
  ag.blinds_closed_hours = 0;
  if (an.blind_transmittance < 1)
    for (std::size_t i = 0; i < nh; ++i) {
      std::size_t sunny = 0;
      for (std::size_t k = 0; k < np; ++k) sunny += ag.hourly_sun_lx[k * nh + i] > an.ase_threshold_lx;
      ag.blinds_closed[i] = double(sunny) > an.blind_trigger_share * double(np);
      ag.blinds_closed_hours += ag.blinds_closed[i] && occupied[i];
    }
  std::size_t n_occupied = 0;
  for (std::uint8_t o : occupied) n_occupied += o;
  const double n_occ = double(std::max<std::size_t>(1, n_occupied));
  ag.da.assign(np, 0.0);
  ag.cda.assign(np, 0.0);
  ag.sun_hours.assign(np, 0);
  lw::par::parallel_for(std::size_t(0), np, [&](std::size_t k) {
    double da = 0, cda = 0;
    int sun_hours = 0;
    for (std::size_t i = 0; i < nh; ++i) {
      if (!occupied[i]) continue;
      const double e = ag.hourly_lx[k * nh + i] * (ag.blinds_closed[i] ? an.blind_transmittance : 1.0);
      da += e >= an.da_threshold_lx;
      cda += std::min(1.0, e / an.da_threshold_lx);
      sun_hours += ag.hourly_sun_lx[k * nh + i] > an.ase_threshold_lx;
    }
    ag.da[k] = da / n_occ;
    ag.cda[k] = cda / n_occ;
    ag.sun_hours[k] = sun_hours;
  });
  std::size_t sda = 0, ase = 0;
  double sum = 0;
  for (std::size_t k = 0; k < np; ++k) {
    sda += ag.da[k] >= an.sda_time_fraction;
    ase += ag.sun_hours[k] > an.ase_hours;
    sum += ag.da[k];
  }
  const double n = double(std::max<std::size_t>(1, np));
  ag.sda = double(sda) / n;  // every cell of a rectangle has the same area
  ag.ase = double(ase) / n;
  ag.mean_da = sum / n;
}

}  // namespace lw
