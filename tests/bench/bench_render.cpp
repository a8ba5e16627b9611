// Render benchmark: the final ray-traced pass over the specular Cornell Box at 1024 × 1024,
// 4 spp, against the raw Embree rates measured in the same run on the same scene:
// closest-hit rays (rtcIntersect1 through RayEngine::intersect) and occlusion rays
// (rtcOccluded1 through RayEngine::cast_random_segments).
//
//   bench_render [--lwb SOLUTION.lwb] [--size N] [--spp N] [--threads N] [--raw-rays N]
//
// Without --lwb it solves data/cornell-box-specular/scene.json first (not timed).
#include "lightwell/render.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_reduce.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double uniform(std::uint64_t &s) { return double((s = mix(s)) >> 11) * 0x1.0p-53; }

// Closest-hit rays from random points on random patches into random directions of their
// front hemisphere (cosine-weighted, as a diffuse bounce would go). Returns hits.
std::uint64_t cast_random_closest(const lw::PatchMesh &mesh, const lw::RayEngine &engine, std::uint64_t n,
                                  std::uint64_t seed) {
  constexpr std::uint64_t kBlock = 4096;
  const double eps = engine.epsilon_m();
  return tbb::parallel_reduce(
      tbb::blocked_range<std::uint64_t>(0, (n + kBlock - 1) / kBlock), std::uint64_t(0),
      [&](const tbb::blocked_range<std::uint64_t> &r, std::uint64_t hits) {
        for (std::uint64_t b = r.begin(); b != r.end(); ++b) {
          std::uint64_t s = mix(seed ^ mix(b));
          for (std::uint64_t k = b * kBlock; k < std::min(n, (b + 1) * kBlock); ++k) {
            const lw::Patch &p = mesh[std::size_t((s = mix(s)) % mesh.size())];
            const double u = std::sqrt(uniform(s)), v = uniform(s);
            const lw::Vec3 o = (1 - u) * p.v[0] + u * (1 - v) * p.v[1] + u * v * p.v[2] + eps * p.normal;
            const lw::Vec3 t = p.normal.unitOrthogonal(), bt = p.normal.cross(t);
            const double r1 = uniform(s), phi = 2 * M_PI * uniform(s), sr = std::sqrt(r1);
            const lw::Vec3 d = sr * std::cos(phi) * t + sr * std::sin(phi) * bt + std::sqrt(1 - r1) * p.normal;
            hits += engine.intersect(o, d, 0.0, 1e30).hit ? 1 : 0;
          }
        }
        return hits;
      },
      [](std::uint64_t a, std::uint64_t c) { return a + c; });
}

}  // namespace

int main(int argc, char **argv) {
  std::string lwb;
  int size = 1024, spp = 4, threads = 0;
  std::uint64_t raw_rays = 8000000;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--lwb") lwb = argv[a + 1];
    else if (k == "--size") size = std::atoi(argv[a + 1]);
    else if (k == "--spp") spp = std::atoi(argv[a + 1]);
    else if (k == "--threads") threads = std::atoi(argv[a + 1]);
    else if (k == "--raw-rays") raw_rays = std::uint64_t(std::atof(argv[a + 1]));
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  std::printf("threads: %d (of %d cores)\n", threads > 0 ? threads : tbb::info::default_concurrency(),
              tbb::info::default_concurrency());

  lw::BakedSolution baked;
  if (!lwb.empty()) {
    baked = lw::read_baked(lwb);
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    const lw::Scene scene = lw::load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box-specular/scene.json");
    const lw::PatchMesh mesh = lw::mesh_scene(scene);
    const lw::RayEngine engine(mesh);
    lw::SolveSettings st;
    st.form_factors.rays_per_pair = scene.solver.rays_per_pair;
    baked = lw::bake(scene, mesh, lw::solve_radiosity(scene, mesh, engine, st));
    std::printf("solved %s: %zu patches in %.1f s (not timed below)\n", scene.name.c_str(), mesh.size(),
                seconds_since(t0));
  }

  // Raw rates on the very scene the renderer traces (its own patch mesh and ray engine).
  const lw::PatchMesh mesh = lw::patch_mesh_of(baked);
  const lw::RayEngine engine(mesh);
  cast_random_closest(mesh, engine, raw_rays / 10, 99);  // warm up
  auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t hits = cast_random_closest(mesh, engine, raw_rays, 7);
  const double t_isect = seconds_since(t0);
  const double raw_isect = double(raw_rays) / t_isect;
  t0 = std::chrono::steady_clock::now();
  const std::uint64_t unocc = engine.cast_random_segments(raw_rays, 7);
  const double t_occl = seconds_since(t0);
  const double raw_occl = double(raw_rays) / t_occl;
  std::printf("\n== %s: %zu patches\n", baked.scene_name.c_str(), mesh.size());
  std::printf("raw rtcIntersect1 (RayEngine::intersect):         %10llu rays %7.3f s %7.2f M rays/s (%.1f%% hit)\n",
              (unsigned long long)raw_rays, t_isect, 1e-6 * raw_isect, 100.0 * double(hits) / double(raw_rays));
  std::printf("raw rtcOccluded1 (RayEngine::cast_random_segments): %8llu rays %7.3f s %7.2f M rays/s (%.1f%% unoccluded)\n",
              (unsigned long long)raw_rays, t_occl, 1e-6 * raw_occl, 100.0 * double(unocc) / double(raw_rays));

  // The render's own primary rays alone (stratum centres, no shading): the coherent rate.
  const lw::View view0 = baked.views.at(0);
  const lw::Camera cam = lw::Camera::from_view(view0, size, size);
  const int m = std::max(1, int(std::lround(std::sqrt(double(spp)))));
  t0 = std::chrono::steady_clock::now();
  const std::uint64_t cam_hits = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, size), std::uint64_t(0),
      [&](const tbb::blocked_range<int> &r, std::uint64_t h) {
        for (int y = r.begin(); y != r.end(); ++y)
          for (int x = 0; x < size; ++x)
            for (int k = 0; k < spp; ++k) {
              const lw::Vec3 d = cam.direction(x + ((k % m) + 0.5) / m, y + ((k / m % m) + 0.5) / m);
              h += engine.intersect(cam.eye, d, 0.0, 1e30).hit ? 1 : 0;
            }
        return h;
      },
      [](std::uint64_t a, std::uint64_t c) { return a + c; });
  const double t_cam = seconds_since(t0);
  const double raw_cam = double(size) * size * spp / t_cam;
  std::printf("raw camera rays (RayEngine::intersect, no shading):  %8llu rays %7.3f s %7.2f M rays/s (%.1f%% hit)\n",
              (unsigned long long)(std::uint64_t(size) * size * spp), t_cam, 1e-6 * raw_cam,
              100.0 * double(cam_hits) / (double(size) * size * spp));

  const lw::Renderer renderer(std::move(baked));
  lw::RenderSettings rs;
  rs.width = rs.height = size;
  rs.spp = spp;
  renderer.render(renderer.view(""), [&] {  // warm up
    lw::RenderSettings w = rs;
    w.width = w.height = 64;
    return w;
  }());
  const lw::RenderResult res = renderer.render(renderer.view(""), rs);
  const lw::RenderStats &s = res.stats;
  const double rate = double(s.rays()) / s.seconds;
  std::printf("render %d x %d, %d spp (%s): %.3f s\n", size, size, spp, lw::diffuse_mode_name(res.mode), s.seconds);
  std::printf("  rays: %llu primary + %llu secondary + %llu shadow = %llu\n", (unsigned long long)s.samples,
              (unsigned long long)s.secondary_rays, (unsigned long long)s.shadow_rays, (unsigned long long)s.rays());
  std::printf("  %.2f M rays/s; ratio to raw random rtcIntersect1 %.2f, to raw camera rays %.2f;\n"
              "  ratio to the raw mix (the same rays at the raw rates: primary at the camera rate,\n"
              "  secondary at the random closest-hit rate, shadow at the occlusion rate) %.2f\n",
              1e-6 * rate, rate / raw_isect, rate / raw_cam,
              (double(s.samples) / raw_cam + double(s.secondary_rays) / raw_isect + double(s.shadow_rays) / raw_occl) /
                  s.seconds);
  return 0;
}
