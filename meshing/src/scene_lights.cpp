// A scene's lights (docs/scene-format.md, docs/luminaires.md): point sources with an
// isotropic or Lambertian distribution, and photometric luminaires.
#include "scene_lights.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace lw {

namespace fs = std::filesystem;

double PointLight::flux_lm() const {
  switch (distribution) {
    case LightDistribution::Isotropic: return 4 * M_PI * intensity_cd;
    case LightDistribution::Lambertian: return M_PI * intensity_cd;
    case LightDistribution::Photometric:
      return photometry ? intensity_scale * photometry->integrated_flux(interpolation) : 0;
  }
  return 0;
}

double PointLight::intensity_towards_cd(const Vec3 &dir) const {
  switch (distribution) {
    case LightDistribution::Isotropic: return intensity_cd;
    case LightDistribution::Lambertian: return intensity_cd * std::max(0.0, dir.dot(axis));
    case LightDistribution::Photometric: {
      if (!photometry) return 0;
      const double gamma = std::acos(std::clamp(dir.dot(axis), -1.0, 1.0)) * (180 / M_PI);
      const double c = std::atan2(dir.dot(c90()), dir.dot(c0)) * (180 / M_PI);
      return intensity_scale * photometry->intensity_cd(c, gamma, interpolation);
    }
  }
  return 0;
}

const LuminousOpening &PointLight::opening() const {
  static const LuminousOpening point;
  return photometry ? photometry->opening : point;
}

namespace {

// The component of `v` perpendicular to unit `axis`, normalised; empty if v ∥ axis.
std::optional<Vec3> perpendicular(const Vec3 &v, const Vec3 &axis) {
  const Vec3 p = v - v.dot(axis) * axis;
  if (!(p.norm() > 1e-9)) return std::nullopt;
  return p.normalized();
}


// `down` is the scene's nadir (-up), the default axis, from which tilt is measured.
void read_photometric(const detail::JsonNode &n, const fs::path &scene_dir, detail::PhotometryCache &cache,
                      const Vec3 &down, PointLight &l) {
  if (n.has("distribution")) n.at("distribution").fail("a photometric luminaire's distribution is its file's");
  if (n.has("intensity_cd")) n.at("intensity_cd").fail("a photometric luminaire's intensities are its file's");
  const detail::JsonNode f = n.at("photometry");
  l.photometry_file = f.string();
  if (l.photometry_file.empty()) f.fail("an empty file name");
  const fs::path path = fs::path(l.photometry_file).is_absolute() ? fs::path(l.photometry_file)
                                                                   : scene_dir / l.photometry_file;
  auto &cached = cache[path.lexically_normal()];
  if (!cached) cached = std::make_shared<const Photometry>(read_photometry(path));
  l.photometry = cached;
  const Photometry &ph = *l.photometry;
  if (!(ph.integrated_flux_lm > 0)) f.fail("the file " + path.string() + " emits no light (every intensity is 0)");
  l.distribution = LightDistribution::Photometric;
  if (n.has("interpolation")) {
    const std::string m = n.at("interpolation").string();
    if (m == "cubic") l.interpolation = Interpolation::MonotoneCubic;
    else if (m == "linear") l.interpolation = Interpolation::Linear;
    else n.at("interpolation").fail("unknown interpolation \"" + m + "\" (cubic, linear)");
  }
  l.axis = n.has("axis") ? n.at("axis").unit_vec3() : down;
  if (n.has("c0")) {
    const auto c0 = perpendicular(n.at("c0").unit_vec3(), l.axis);
    if (!c0) n.at("c0").fail("c0 is parallel to the axis: it names no C0 half-plane");
    l.c0 = *c0;
  } else {
    // +x made perpendicular to the axis, or +z for an axis along x.
    l.c0 = perpendicular(Vec3::UnitX(), l.axis).value_or(*perpendicular(Vec3::UnitZ(), l.axis));
  }
  double scale = 1;
  if (n.has("flux_lm")) {
    const double phi = n.at("flux_lm").number();
    if (!(phi >= 0)) n.at("flux_lm").fail("flux cannot be negative");
    // Relative photometry is per the rated lamps' lumens; absolute photometry's lamp is
    // the luminaire itself (LM-79), so flux_lm is then the luminaire's flux.
    scale = ph.absolute || !(ph.lamp_flux_lm > 0) ? phi / ph.integrated_flux(l.interpolation) : phi / ph.lamp_flux_lm;
  }
  if (!ph.tilt_deg.empty()) {
    const double tilt = std::acos(std::clamp(l.axis.dot(down), -1.0, 1.0)) * (180 / M_PI);
    scale *= ph.tilt_multiplier(tilt);
  }
  l.intensity_scale = scale * l.maintenance_factor;
}

}  // namespace

void detail::read_light(const JsonNode &n, int index, const fs::path &scene_dir, PhotometryCache &cache,
                        const Vec3 &scene_up, std::vector<PointLight> &out) {
  PointLight l;
  l.axis = -scene_up;
  n.expect_keys({"name", "type", "position_m", "flux_lm", "intensity_cd", "color", "distribution", "axis",
                 "photometry", "c0", "rotate_deg", "maintenance_factor", "interpolation", "count", "spacing_m", "comment"});
  l.name = n.has("name") ? n.at("name").string() : "light" + std::to_string(index);
  if (n.has("type") && n.at("type").string() != "point")
    n.at("type").fail("only \"point\" lights are supported; area sources are emissive materials");
  l.position_m = n.at("position_m").vec3();
  if (n.has("color")) l.color = normalise_to_y1(n.at("color"));
  if (n.has("maintenance_factor")) l.maintenance_factor = n.at("maintenance_factor").number_in(1e-6, 1);
  if (n.has("photometry")) {
    read_photometric(n, scene_dir, cache, -scene_up, l);
  } else {
    for (const char *key : {"c0", "rotate_deg", "interpolation"})
      if (n.has(key)) n.at(key).fail("only a photometric luminaire (with \"photometry\") has " + std::string(key));
    if (n.has("distribution")) {
      const std::string d = n.at("distribution").string();
      if (d == "isotropic") l.distribution = LightDistribution::Isotropic;
      else if (d == "lambertian") l.distribution = LightDistribution::Lambertian;
      else n.at("distribution").fail("unknown distribution \"" + d + "\" (isotropic, lambertian; or a \"photometry\" file)");
    }
    if (n.has("axis")) l.axis = n.at("axis").unit_vec3();
    if (n.has("flux_lm") == n.has("intensity_cd")) n.fail("give exactly one of flux_lm and intensity_cd");
    if (n.has("intensity_cd")) {
      l.intensity_cd = n.at("intensity_cd").number();
      if (l.intensity_cd < 0) n.at("intensity_cd").fail("intensity cannot be negative");
    } else {
      const double phi = n.at("flux_lm").number();
      if (phi < 0) n.at("flux_lm").fail("flux cannot be negative");
      l.intensity_cd = phi / (l.distribution == LightDistribution::Isotropic ? 4 * M_PI : M_PI);
    }
    l.intensity_cd *= l.maintenance_factor;
  }
  // An array of the same luminaire: rows along c0 and c90 as given (before rotate_deg),
  // from position_m.
  const Vec3 row_u = l.c0, row_v = l.c90();
  if (n.has("rotate_deg")) {
    const double a = n.at("rotate_deg").number_in(-3600, 3600) * (M_PI / 180);
    l.c0 = (std::cos(a) * row_u + std::sin(a) * row_v).normalized();
  }
  long long nu = 1, nv = 1;
  if (n.has("count")) {
    const JsonNode c = n.at("count");
    if (c.is_array()) {
      if (c.size() != 2) c.fail("expected [n1, n2]");
      nu = c.at(0).integer(1, 10000), nv = c.at(1).integer(1, 10000);
    } else {
      nu = c.integer(1, 10000);
    }
    if (nu * nv > 100000) c.fail("over 100,000 luminaires in one array");
  }
  Vec3 spacing(0, 0, 0);
  if (n.has("spacing_m")) {
    const JsonNode s = n.at("spacing_m");
    if (!s.is_array() || s.size() != 2) s.fail("expected [s1, s2] (m): along c0, then c90");
    spacing = Vec3(s.at(0).number_in(-1e4, 1e4), s.at(1).number_in(-1e4, 1e4), 0);
  } else if (nu * nv > 1) {
    n.fail("an array (count) needs its spacing_m");
  }
  for (long long j = 0; j < nv; ++j)
    for (long long i = 0; i < nu; ++i) {
      PointLight e = l;
      e.position_m = l.position_m + double(i) * spacing[0] * row_u + double(j) * spacing[1] * row_v;
      if (nu * nv > 1) e.name = l.name + "[" + std::to_string(i) + "," + std::to_string(j) + "]";
      out.push_back(std::move(e));
    }
}

namespace detail {

namespace {

// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_on_triangle(const Vec3 &p, const Vec3 &a, const Vec3 &b, const Vec3 &c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

std::vector<std::string> lights_on_surfaces(const Scene &scene) {
  constexpr double kOnSurface_m = 1e-4;
  // Directions spread evenly over the sphere (a Fibonacci lattice), to weigh intensities.
  constexpr int kDirections = 4096;
  std::vector<Vec3> dirs(kDirections);
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1 - (2 * k + 1) / double(kDirections), r = std::sqrt(std::max(0.0, 1 - z * z));
    const double phi = k * 2.399963229728653;  // the golden angle (rad)
    dirs[std::size_t(k)] = Vec3(r * std::cos(phi), r * std::sin(phi), z);
  }
  std::vector<std::string> out;
  for (const PointLight &l : scene.lights) {
    for (const InputTriangle &t : scene.triangles) {
      if ((closest_on_triangle(l.position_m, t.p[0], t.p[1], t.p[2]) - l.position_m).norm() > kOnSurface_m) continue;
      const Vec3 n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
      // The face is one-sided for light only in that nothing stops a ray leaving its plane
      // from the light: whichever side gets less is the side lost, behind the face.
      double front = 0, back = 0;
      for (const Vec3 &d : dirs) (d.dot(n) >= 0 ? front : back) += l.intensity_towards_cd(d);
      const double lost = std::min(front, back) / std::max(front + back, 1e-300);
      if (lost > 1e-3) {
        char share[32];
        std::snprintf(share, sizeof share, "%.1f", 100 * lost);
        out.push_back(scene.source.string() + ": light \"" + l.name + "\" lies on surface \"" +
                      scene.surfaces[std::size_t(t.surface)].name + "\" (within 0.1 mm): the " + share +
                      " % of its flux aimed into that face goes through it and lights nothing; move the light "
                      "off the face, into the room");
      }
      break;
    }
  }
  return out;
}

}  // namespace detail

}  // namespace lw
