// Daylight at points (daylight.h): an adaptive cubature of the sky over the hemisphere.
//
// The square [0, 1]² maps onto the unit disk by Shirley and Chiu's concentric map, and the
// disk onto the hemisphere about n by lifting (x, y) to z = √(1 − x² − y²). The map takes
// area to projected solid angle, so E = ∫ L cos θ V dω = π ∫∫ L(ω(u, v)) V(ω(u, v)) du dv.
// Each of base × base cells takes the 5-point rule (its corners and centre, weights 1/12
// and 2/3, exact for cubics); a cell whose five samples disagree in visibility (some blocked,
// some not, or transmittances apart by more than kVisSpread), or straddle the horizon (where
// the sky meets the ground), splits into four, down to max_depth. So does a base cell whose
// centre disagrees with a neighbouring cell's: an opening smaller than a cell that falls
// between its own samples is caught by its neighbours'.
#include "lightwell/daylight.h"

#include "direct_light.h"

#include "lightwell/sampling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace lw {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
// Samples of one cell whose transmittances differ by more than this disagree.
constexpr double kVisSpread = 0.05;
constexpr std::uint64_t kDaylightSalt = 0xda71c0ffee5ca1eull;

// Shirley–Chiu: the square [0, 1]² onto the unit disk, area-preserving up to a constant.
Eigen::Vector2d concentric(double u, double v) {
  const double a = 2 * u - 1, b = 2 * v - 1;
  if (a == 0 && b == 0) return {0, 0};
  double r, phi;
  if (std::abs(a) > std::abs(b)) {
    r = a;
    phi = (kPi / 4) * (b / a);
  } else {
    r = b;
    phi = kPi / 2 - (kPi / 4) * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

struct Sample {
  double lv = 0;     // L × V (cd/m²), or V where the integrator bins (L = 1)
  double vis = 0;    // V
  bool above = false;  // above the horizon (sky, not ground)
  int bin = 0;       // where it bins: its sky patch
  double ds = 0, dphi = 0;  // where in it: sin(altitude) and azimuth (rad) from the patch's centre
};

class Integrator {
public:
  // With `patches`, every direction casts its ray (L = 1) and each sample's weighted V goes to
  // its patch in *bins: daylight coefficients. Else ∫ L V.
  Integrator(const SkyDistribution &sky, const RayEngine &engine, const Vec3 &p, const Vec3 &n, int max_depth,
             const SkyPatches *patches = nullptr, std::vector<double> *bins = nullptr,
             std::vector<double> *moments = nullptr)
      : sky_(sky), engine_(engine), p_(p), n_(n), max_depth_(max_depth), patches_(patches), bins_(bins),
        moments_(moments) {
    detail::basis(n, &t_, &b_);
  }

  Sample eval(double u, double v) {
    const Eigen::Vector2d d = concentric(u, v);
    const double z = std::sqrt(std::max(0.0, 1 - d.squaredNorm()));
    const Vec3 w = (d.x() * t_ + d.y() * b_ + z * n_).normalized();
    Sample s;
    const double up = w.dot(sky_.up());
    s.above = up > 0;
    const double L = patches_ ? 1.0 : sky_.luminance_cd_m2(w);
    if (!(L > 0)) return s;  // nothing to see: no ray (V does not matter)
    ++rays;
    s.vis = engine_.visibility_towards(p_, n_, w);
    s.lv = L * s.vis;
    if (patches_ && s.vis > 0) {
      const double alt = std::asin(std::clamp(up, -1.0, 1.0)) / kDeg;
      const double az = std::atan2(w.dot(sky_.east()), w.dot(sky_.north())) / kDeg;
      s.bin = patches_->patch(alt, az);
      if (moments_ && s.bin > 0) {
        double lo, hi, half;
        patches_->bounds(s.bin, &lo, &hi, &half);
        s.ds = up - (std::sin(lo * kDeg) + std::sin(hi * kDeg)) / 2;
        if (half < 180) s.dphi = std::remainder((az - patches_->azimuth_deg(s.bin)) * kDeg, 2 * kPi);
      }
    }
    return s;
  }

  // Agreement: both pass or both are blocked, with transmittances within kVisSpread (glazing's
  // smooth angular law needs no splitting; the edge of a pane, or of a second one, does), on
  // one side of the horizon.
  static bool agree(const Sample &a, const Sample &b) {
    return (a.vis > 0) == (b.vis > 0) && std::abs(a.vis - b.vis) <= kVisSpread && a.above == b.above;
  }

  // Adds ∫∫ L V du dv over the cell at (u0, v0) of side h, given its corners (00, 10, 01, 11)
  // and centre m; `split` forces a split (a base cell whose neighbours disagree with it).
  void cell(double u0, double v0, double h, const std::array<Sample, 4> &c, const Sample &m, int depth, bool split) {
    bool uniform = !split;
    for (const Sample &s : c) uniform &= agree(s, m);
    if (uniform || depth >= max_depth_) {
      for (const Sample &s : c) emit(s, h * h / 12);
      emit(m, 2 * h * h / 3);
      return;
    }
    const double k = h / 2;
    const Sample e0 = eval(u0 + k, v0), e1 = eval(u0, v0 + k), e2 = eval(u0 + h, v0 + k), e3 = eval(u0 + k, v0 + h);
    const double q = k / 2;
    cell(u0, v0, k, {c[0], e0, e1, m}, eval(u0 + q, v0 + q), depth + 1, false);
    cell(u0 + k, v0, k, {e0, c[1], m, e2}, eval(u0 + k + q, v0 + q), depth + 1, false);
    cell(u0, v0 + k, k, {e1, m, c[2], e3}, eval(u0 + q, v0 + k + q), depth + 1, false);
    cell(u0 + k, v0 + k, k, {m, e2, e3, c[3]}, eval(u0 + k + q, v0 + k + q), depth + 1, false);
  }

  std::uint64_t rays = 0;
  double sum = 0;  // ∫∫ L V du dv so far

private:
  void emit(const Sample &s, double w) {
    if (!(s.lv > 0)) return;
    if (bins_) (*bins_)[std::size_t(s.bin)] += w * s.lv;
    else sum += w * s.lv;
    if (moments_) {
      (*moments_)[2 * std::size_t(s.bin)] += w * s.lv * s.ds;
      (*moments_)[2 * std::size_t(s.bin) + 1] += w * s.lv * s.dphi;
    }
  }

  const SkyDistribution &sky_;
  const RayEngine &engine_;
  Vec3 p_, n_, t_, b_;
  int max_depth_;
  const SkyPatches *patches_;
  std::vector<double> *bins_, *moments_;
};

// The adaptive cubature over the hemisphere about n (see the top of the file).
void integrate(Integrator &in, int nb) {
  const double h = 1.0 / nb;
  // The base grid's corners, shared by neighbouring cells.
  std::vector<Sample> corner(std::size_t(nb + 1) * std::size_t(nb + 1));
  for (int j = 0; j <= nb; ++j)
    for (int i = 0; i <= nb; ++i) corner[std::size_t(j) * std::size_t(nb + 1) + std::size_t(i)] = in.eval(i * h, j * h);
  auto at = [&](int i, int j) { return corner[std::size_t(j) * std::size_t(nb + 1) + std::size_t(i)]; };
  std::vector<Sample> centre(std::size_t(nb) * std::size_t(nb));
  for (int j = 0; j < nb; ++j)
    for (int i = 0; i < nb; ++i) centre[std::size_t(j) * std::size_t(nb) + std::size_t(i)] = in.eval((i + 0.5) * h, (j + 0.5) * h);
  auto mid = [&](int i, int j) -> const Sample & { return centre[std::size_t(j) * std::size_t(nb) + std::size_t(i)]; };
  for (int j = 0; j < nb; ++j)
    for (int i = 0; i < nb; ++i) {
      // A feature smaller than a cell can fall between its samples: a base cell also splits
      // where the samples of the cells around it (their centres and far corners) disagree with its own.
      bool split = false;
      for (int dj = -1; dj <= 1 && !split; ++dj)
        for (int di = -1; di <= 1 && !split; ++di) {
          const int ii = i + di, jj = j + dj;
          if (ii < 0 || jj < 0 || ii >= nb || jj >= nb || (di == 0 && dj == 0)) continue;
          split = !Integrator::agree(mid(ii, jj), mid(i, j));
        }
      in.cell(i * h, j * h, h, {at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)}, mid(i, j), 0, split);
    }
}

}  // namespace

double sky_illuminance_lx(const SkyDistribution &sky, const RayEngine &engine, const Vec3 &p, const Vec3 &n,
                          const SkySampling &sampling, std::uint64_t *rays) {
  Integrator in(sky, engine, p, n, std::max(0, sampling.max_depth));
  integrate(in, std::max(1, sampling.base_cells));
  if (rays) *rays += in.rays;
  return kPi * in.sum;
}

void sky_coefficients(const SkyDistribution &frame, const SkyPatches &patches, const RayEngine &engine, const Vec3 &p,
                      const Vec3 &n, std::vector<double> &coef, const SkySampling &sampling, std::uint64_t *rays,
                      std::vector<double> *moments) {
  std::vector<double> bins(std::size_t(patches.size()), 0.0);
  if (moments) moments->assign(2 * bins.size(), 0.0);
  Integrator in(frame, engine, p, n, std::max(0, sampling.max_depth), &patches, &bins, moments);
  integrate(in, std::max(1, sampling.base_cells));
  coef.resize(bins.size());
  for (std::size_t k = 0; k < bins.size(); ++k) coef[k] = kPi * bins[k];
  if (moments)
    for (double &m : *moments) m *= kPi;
  if (rays) *rays += in.rays;
}

std::optional<SkyDistribution> direct::sky_of(const Scene &scene) {
  if (!scene.sky) return std::nullopt;
  return SkyDistribution(*scene.sky, scene.up);
}

Rgb direct::daylight_on_triangle(const SkyDistribution &sky, const Vec3 *tri, const Vec3 &normal, std::uint64_t key,
                                 std::uint64_t seed, int samples, const RayEngine &rays, std::uint64_t *rays_cast,
                                 bool *partial) {
  *partial = false;
  detail::Rng rng(detail::hash3(seed, kDaylightSalt, key));
  const double ru = rng.uniform(), rv = rng.uniform();
  double e = 0;
  for (int s = 0; s < kSkyPoints; ++s)
    e += sky_illuminance_lx(sky, rays, detail::hammersley_on_triangle(tri, s, kSkyPoints, ru, rv), normal, kPatchSky,
                            rays_cast) /
         kSkyPoints;
  if (sky.has_sun() && normal.dot(sky.sun_direction()) > 0) {
    const double su = rng.uniform(), sv = rng.uniform();
    double vis = 0;
    int seen = 0;
    for (int s = 0; s < samples; ++s) {
      const double v = rays.visibility_towards(detail::hammersley_on_triangle(tri, s, samples, su, sv), normal,
                                               sky.sun_direction());
      vis += v;
      seen += v > 0;
    }
    *rays_cast += std::uint64_t(samples);
    *partial = seen > 0 && seen < samples;
    e += sky.sun_normal_lx() * normal.dot(sky.sun_direction()) * vis / samples;
  }
  return Rgb::Constant(e);
}

double sun_illuminance_lx(const SkyDistribution &sky, const RayEngine &engine, const Vec3 &p, const Vec3 &n) {
  if (!sky.has_sun()) return 0.0;
  const double c = n.dot(sky.sun_direction());
  if (!(c > 0)) return 0.0;
  return sky.sun_normal_lx() * c * engine.visibility_towards(p, n, sky.sun_direction());
}

DaylightFactorSummary daylight_factors(const GridResult &grid, double outside_lx, double threshold_percent) {
  if (!(outside_lx > 0)) throw std::invalid_argument("daylight factors need a positive outside illuminance");
  DaylightFactorSummary s;
  s.threshold_percent = threshold_percent;
  const std::size_t n = grid.points.size();
  if (n == 0) return s;
  for (const PointIlluminance &p : grid.points) s.df_percent.push_back(100 * p.total_lx() / outside_lx);
  std::vector<double> sorted = s.df_percent;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  std::size_t above = 0;
  for (double d : sorted) sum += d, above += d >= threshold_percent;
  s.mean_percent = sum / double(n);
  s.median_percent = n % 2 ? sorted[n / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2;
  s.min_percent = sorted.front();
  s.max_percent = sorted.back();
  s.fraction_above = double(above) / double(n);
  if (grid.cell_area_m2 > 0) {
    s.area_m2 = grid.cell_area_m2 * double(n);
    s.area_above_m2 = grid.cell_area_m2 * double(above);
  }
  return s;
}

}  // namespace lw
