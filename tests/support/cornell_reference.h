// The Cornell Box against Mitsuba 3's reference (tests/reference/cornell): loading the
// reference, solving and rendering lightwell's box, and the comparisons. Shared by the
// comparison tests and the validation report.
#pragma once

#include "lightwell/render.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace lwtest {

using namespace lw;

inline const std::string kRef = std::string(LIGHTWELL_SOURCE_DIR) + "/tests/reference/cornell";

struct Reference {
  std::vector<std::string> names;
  std::vector<Rgb> mean;  // cd/m² per channel
  std::vector<int> pixels;
  Image mask, radiance64;
};

inline const Reference &reference() {
  static const Reference r = [] {
    Reference r;
    std::ifstream in(kRef + "/reference.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto &s : j["surfaces"]) {
      r.names.push_back(s["name"]);
      r.pixels.push_back(s["pixels"]);
      if (s.contains("mean_radiance_cd_m2")) {
        const auto &m = s["mean_radiance_cd_m2"];
        r.mean.emplace_back(m[0].get<double>(), m[1].get<double>(), m[2].get<double>());
      } else {
        r.mean.emplace_back(0, 0, 0);
      }
    }
    r.mask = read_image(kRef + "/mask.exr");
    r.radiance64 = read_image(kRef + "/radiance64.exr");
    return r;
  }();
  return r;
}

inline bool is_block_face(const std::string &name) { return name.find("_block_") != std::string::npos; }

struct Solved {
  std::size_t patches = 0;
  std::unique_ptr<Renderer> renderer;
};

inline Solved solve_cornell(double max_edge_m, SolveMethod method = SolveMethod::GaussSeidel) {
  Scene scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
  scene.meshing.max_edge_m = max_edge_m;
  const PatchMesh mesh = mesh_scene(scene);
  const RayEngine rays(mesh);
  SolveSettings st;
  st.method = method;
  st.tolerance = 1e-6;
  const RadiositySolution sol = solve_radiosity(scene, mesh, rays, st);
  Solved s;
  s.patches = mesh.size();
  s.renderer = std::make_unique<Renderer>(bake(scene, mesh, sol), st.form_factors);
  return s;
}

inline Image render(const Renderer &r, int size, int spp, DiffuseMode mode) {
  RenderSettings rs;
  rs.width = rs.height = size;
  rs.spp = spp;
  rs.diffuse = mode;
  return r.render(r.view("camera"), rs).radiance;
}

// Mean radiance per reference surface over the reference's mask pixels.
inline std::vector<Rgb> surface_means(const Image &img) {
  const Reference &ref = reference();
  if (img.width != ref.mask.width) throw std::runtime_error("surface_means: image and mask sizes differ");
  std::vector<Rgb> sum(ref.names.size(), Rgb::Zero());
  std::vector<int> count(ref.names.size(), 0);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const int s = int(std::lround(ref.mask.at(x, y, 0)));
      if (s < 0) continue;
      for (int c = 0; c < 3; ++c) sum[s][c] += img.at(x, y, c);
      ++count[s];
    }
  for (std::size_t s = 0; s < sum.size(); ++s)
    if (count[s]) sum[s] /= count[s];
  return sum;
}

// Relative error of a surface's mean luminance (Y).
inline double luminance_error(const Rgb &lw, const Rgb &ref) { return luminance_y(lw) / luminance_y(ref) - 1; }

// The worst per-surface error of one solve, large surfaces and block faces apart.
struct SurfaceErrors {
  double large = 0, blocks = 0, mean_abs = 0;
};

inline SurfaceErrors compare_surfaces(const Image &img, bool print, std::size_t patches) {
  const Reference &ref = reference();
  const auto means = surface_means(img);
  SurfaceErrors e;
  int n = 0;
  for (std::size_t s = 0; s < ref.names.size(); ++s) {
    if (ref.pixels[s] < 100) continue;  // too few pixels to compare (faces seen edge-on)
    const double err = luminance_error(means[s], ref.mean[s]);
    (is_block_face(ref.names[s]) ? e.blocks : e.large) =
        std::max(is_block_face(ref.names[s]) ? e.blocks : e.large, std::abs(err));
    e.mean_abs += std::abs(err);
    ++n;
    if (print)
      std::printf("  %6zu patches  %-18s ref %.5f  lightwell %.5f cd/m²  error %+.2f%%\n", patches,
                  ref.names[s].c_str(), luminance_y(ref.mean[s]), luminance_y(means[s]), 100 * err);
  }
  e.mean_abs /= std::max(n, 1);
  return e;
}

// Relative RMS difference of two 64 × 64 radiance images' luminance, √(mean (ΔY)²) / mean
// Y_ref, over the pixels that lie wholly on one surface other than the light (by the
// reference's 256 × 256 mask): the light is a hundred times brighter than the walls, and
// the two renderers antialias its edge, and every silhouette, differently.
inline double relative_rms(const Image &a, const Image &b) {
  const Image &mask = reference().mask;
  const int step = mask.width / a.width;
  int light = -1;
  for (std::size_t k = 0; k < reference().names.size(); ++k)
    if (reference().names[k] == "light") light = int(k);
  double se = 0, sum = 0;
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const int s0 = int(std::lround(mask.at(x * step, y * step, 0)));
      bool whole = s0 >= 0 && s0 != light;
      for (int v = 0; v < step && whole; ++v)
        for (int u = 0; u < step && whole; ++u) whole = int(std::lround(mask.at(x * step + u, y * step + v, 0))) == s0;
      if (!whole) continue;
      const Rgb pa(a.at(x, y, 0), a.at(x, y, 1), a.at(x, y, 2)), pb(b.at(x, y, 0), b.at(x, y, 1), b.at(x, y, 2));
      const double d = luminance_y(pa) - luminance_y(pb);
      se += d * d;
      sum += luminance_y(pb);
      ++n;
    }
  if (n < 1000) throw std::runtime_error("relative_rms: too few whole-surface pixels");
  return std::sqrt(se / n) / (sum / n);
}

}  // namespace lwtest
