// Form-factor benchmark: raw Embree occlusion throughput (random segments) against the
// form-factor computation's ray throughput, on the same scene in one run.
//
//   bench_form_factors [--cornell-edge M] [--big-triangles N] [--big-rows R] [--raw-rays N]
//
// Scenes: the Cornell Box meshed to ~5,000 patches (max edge 0.044 m), and a generated room
// with a finely tessellated bumpy floor (~300,000 triangles), where only a subset of rows is
// computed. Prints rays/s, the ratio FF/raw, and the dense-matrix wall time.
#include "lightwell/form_factors.h"
#include "lightwell/meshing.h"
#include "lightwell/scene.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <sys/resource.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

// CPU seconds of this process so far (user + system): on a shared machine, CPU / threads
// tells what the wall time would be with the cores to itself.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Raw {
  double rays_per_s = 0, seconds = 0, cpu = 0;
  std::uint64_t rays = 0, unoccluded = 0;
};

Raw raw_rate(const lw::RayEngine &engine, std::uint64_t rays) {
  engine.cast_random_segments(rays / 10, 99);  // warm up threads and caches
  const auto t0 = std::chrono::steady_clock::now();
  Raw r;
  const double c0 = cpu_seconds();
  r.unoccluded = engine.cast_random_segments(rays, 7);
  r.seconds = seconds_since(t0);
  r.cpu = cpu_seconds() - c0;
  r.rays = rays;
  r.rays_per_s = double(rays) / r.seconds;
  return r;
}

void add_quad(std::vector<lw::InputTriangle> &t, const lw::Vec3 &a, const lw::Vec3 &b, const lw::Vec3 &c,
              const lw::Vec3 &d) {
  t.push_back({{a, b, c}, 0, 0});
  t.push_back({{a, c, d}, 0, 0});
}

// A 4 × 3 × 4 m room, walls and ceiling facing in, whose floor is a bumpy height field of
// about `triangles` triangles; a few boxes stand on it as occluders.
std::vector<lw::InputTriangle> bumpy_room(std::size_t triangles) {
  using lw::Vec3;
  std::vector<lw::InputTriangle> t;
  const double W = 4, H = 3, D = 4;
  const int g = std::max(2, int(std::sqrt(double(triangles) / 2.0)));
  auto height = [&](int a, int b) {
    const double x = W * a / g, z = D * b / g;
    return 0.02 * std::sin(7.0 * x) * std::cos(5.0 * z) + 0.01 * std::sin(23.0 * x + 11.0 * z);
  };
  for (int a = 0; a < g; ++a)
    for (int b = 0; b < g; ++b) {
      const Vec3 p00(W * a / g, height(a, b), D * b / g), p10(W * (a + 1) / g, height(a + 1, b), D * b / g);
      const Vec3 p01(W * a / g, height(a, b + 1), D * (b + 1) / g),
          p11(W * (a + 1) / g, height(a + 1, b + 1), D * (b + 1) / g);
      add_quad(t, p00, p01, p11, p10);  // normal +y
    }
  add_quad(t, {0, H, 0}, {W, H, 0}, {W, H, D}, {0, H, D});  // ceiling, normal −y
  add_quad(t, {0, 0, 0}, {0, H, 0}, {0, H, D}, {0, 0, D});  // x = 0, normal +x
  add_quad(t, {W, 0, 0}, {W, 0, D}, {W, H, D}, {W, H, 0});  // x = W, normal −x
  add_quad(t, {0, 0, 0}, {W, 0, 0}, {W, H, 0}, {0, H, 0});  // z = 0, normal +z
  add_quad(t, {0, 0, D}, {0, H, D}, {W, H, D}, {W, 0, D});  // z = D, normal −z
  // Boxes (outward faces, open bottoms).
  for (const auto &[cx, cz, s, h] : std::vector<std::array<double, 4>>{{1.0, 1.2, 0.6, 1.0}, {2.8, 2.6, 0.8, 1.8}}) {
    const double x0 = cx - s / 2, x1 = cx + s / 2, z0 = cz - s / 2, z1 = cz + s / 2, y0 = -0.05;
    add_quad(t, {x0, h, z0}, {x0, h, z1}, {x1, h, z1}, {x1, h, z0});  // top +y
    add_quad(t, {x0, y0, z0}, {x0, h, z0}, {x1, h, z0}, {x1, y0, z0});  // −z
    add_quad(t, {x0, y0, z1}, {x1, y0, z1}, {x1, h, z1}, {x0, h, z1});  // +z
    add_quad(t, {x0, y0, z0}, {x0, y0, z1}, {x0, h, z1}, {x0, h, z0});  // −x
    add_quad(t, {x1, y0, z0}, {x1, h, z0}, {x1, h, z1}, {x1, y0, z1});  // +x
  }
  return t;
}

}  // namespace

int main(int argc, char **argv) {
  double cornell_edge = 0.044;  // 5,024 patches (0.04 gives 6,046)
  std::size_t big_triangles = 300000, big_rows = 64;
  std::uint64_t raw_rays = 20000000;
  int rays_per_pair = 16;
  int cull = 1;
  lw::FormFactorSettings defaults;
  double full_ff = defaults.full_rays_form_factor, penumbra_ff = defaults.penumbra_rays_form_factor;
  int min_rays = defaults.min_rays_per_pair;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--cornell-edge") cornell_edge = std::atof(argv[a + 1]);
    else if (k == "--big-triangles") big_triangles = std::size_t(std::atof(argv[a + 1]));
    else if (k == "--big-rows") big_rows = std::size_t(std::atof(argv[a + 1]));
    else if (k == "--raw-rays") raw_rays = std::uint64_t(std::atof(argv[a + 1]));
    else if (k == "--rays-per-pair") rays_per_pair = std::atoi(argv[a + 1]);
    else if (k == "--cull") cull = std::atoi(argv[a + 1]);
    else if (k == "--full-ff") full_ff = std::atof(argv[a + 1]);
    else if (k == "--penumbra-ff") penumbra_ff = std::atof(argv[a + 1]);
    else if (k == "--min-rays") min_rays = std::atoi(argv[a + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  std::printf("threads: %d, Embree %s\n", tbb::info::default_concurrency(), "3");

  // --- Cornell Box -------------------------------------------------------------------
  {
    lw::Scene scene = lw::load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
    scene.meshing.max_edge_m = cornell_edge;
    auto t0 = std::chrono::steady_clock::now();
    const lw::PatchMesh mesh = lw::mesh_scene(scene);
    const double t_mesh = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const lw::RayEngine engine(mesh);
    const double t_bvh = seconds_since(t0);
    const Raw raw = raw_rate(engine, raw_rays);

    lw::FormFactorSettings fs;
    fs.rays_per_pair = rays_per_pair;
    fs.seed = scene.solver.seed;
    fs.cull_unoccludable = cull != 0;
    fs.full_rays_form_factor = full_ff;
    fs.penumbra_rays_form_factor = penumbra_ff;
    fs.min_rays_per_pair = min_rays;
    const lw::FormFactors ff(mesh, engine, fs);
    lw::FormFactorDiagnostics d;
    t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    const std::vector<float> F = ff.dense_matrix(&d);
    const double t_ff = seconds_since(t0), cpu_ff = cpu_seconds() - c0;
    const double ff_rate = double(d.rays) / t_ff;
    std::printf("\n== Cornell Box, max edge %.3f m: %zu patches (meshing %.2f s, BVH %.3f s, eps %.2e m)\n",
                cornell_edge, mesh.size(), t_mesh, t_bvh, engine.epsilon_m());
    std::printf("raw rtcOccluded1:  %12llu rays  %8.3f s  %7.2f M rays/s  (%.1f%% unoccluded)\n",
                (unsigned long long)raw.rays, raw.seconds, raw.rays_per_s * 1e-6, 100.0 * raw.unoccluded / raw.rays);
    std::printf("form factors:      %12llu rays  %8.3f s  %7.2f M rays/s  ratio FF/raw %.2f\n",
                (unsigned long long)d.rays, t_ff, ff_rate * 1e-6, ff_rate / raw.rays_per_s);
    std::printf("dense_matrix wall time: %.3f s for %zu x %zu (%.1f M pairs); CPU %.3f s\n", t_ff, mesh.size(),
                mesh.size(), 1e-6 * double(mesh.size()) * double(mesh.size()), cpu_ff);
    std::printf("per CPU second: raw %.2f M rays/s, form factors %.2f M rays/s, ratio %.2f\n",
                1e-6 * double(raw.rays) / raw.cpu, 1e-6 * double(d.rays) / cpu_ff,
                (double(d.rays) / cpu_ff) / (double(raw.rays) / raw.cpu));
    std::printf("pairs: %llu front-facing (%llu far kernel, %llu contour, %llu unoccludable, %llu penumbra); %.2f rays/pair\n",
                (unsigned long long)d.pairs_evaluated, (unsigned long long)d.pairs_far,
                (unsigned long long)d.pairs_analytic, (unsigned long long)d.pairs_unoccludable,
                (unsigned long long)d.pairs_penumbra,
                double(d.rays) / std::max<double>(1, double(d.pairs_evaluated)));
    std::printf("row sums: mean %.5f min %.5f max %.5f (open box: < 1); reciprocity error mean %.4f max %.3f over %llu pairs\n",
                d.row_sum_mean, d.row_sum_min, d.row_sum_max, d.reciprocity_error_mean, d.reciprocity_error_max,
                (unsigned long long)d.reciprocity_pairs);
    if (std::getenv("LW_BENCH_DEBUG")) {
      const std::size_t n = mesh.size();
      for (std::size_t i = 0; i < n; ++i) {
        double s = 0;
        for (std::size_t j = 0; j < n; ++j) s += F[i * n + j];
        if (s < 0.05)
          std::printf("row %zu sum %.4f surface %d material %d normal %.3f %.3f %.3f centroid %.3f %.3f %.3f\n", i, s,
                      mesh[i].surface, mesh[i].material, mesh[i].normal.x(), mesh[i].normal.y(), mesh[i].normal.z(),
                      mesh[i].centroid_m.x(), mesh[i].centroid_m.y(), mesh[i].centroid_m.z());
      }
    }
    std::fflush(stdout);
  }

  // --- ~300k-triangle room -----------------------------------------------------------
  if (big_triangles > 0) {
    auto t0 = std::chrono::steady_clock::now();
    const lw::PatchMesh mesh = lw::PatchMesh::from_triangles(bumpy_room(big_triangles));
    const double t_mesh = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const lw::RayEngine engine(mesh);
    const double t_bvh = seconds_since(t0);
    const Raw raw = raw_rate(engine, raw_rays);
    lw::FormFactorSettings fs;
    fs.rays_per_pair = rays_per_pair;
    fs.cull_unoccludable = cull != 0;
    fs.full_rays_form_factor = full_ff;
    fs.penumbra_rays_form_factor = penumbra_ff;
    fs.min_rays_per_pair = min_rays;
    const lw::FormFactors ff(mesh, engine, fs);
    const std::size_t rows = std::min(big_rows, mesh.size());
    const std::uint64_t before = ff.rays_cast();
    t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(std::size_t(0), rows, [&](std::size_t r) {
      std::vector<float> out;
      ff.row(int((r * 7919u) % mesh.size()), out);
    });
    const double t_ff = seconds_since(t0);
    const std::uint64_t rays = ff.rays_cast() - before;
    const double ff_rate = double(rays) / t_ff;
    std::printf("\n== bumpy room: %zu triangles (build %.2f s, BVH %.3f s, eps %.2e m)\n", mesh.size(), t_mesh, t_bvh,
                engine.epsilon_m());
    std::printf("raw rtcOccluded1:  %12llu rays  %8.3f s  %7.2f M rays/s  (%.1f%% unoccluded)\n",
                (unsigned long long)raw.rays, raw.seconds, raw.rays_per_s * 1e-6, 100.0 * raw.unoccluded / raw.rays);
    std::printf("form factors, %zu rows: %9llu rays  %8.3f s  %7.2f M rays/s  ratio FF/raw %.2f\n", rows,
                (unsigned long long)rays, t_ff, ff_rate * 1e-6, ff_rate / raw.rays_per_s);
  }
  return 0;
}
