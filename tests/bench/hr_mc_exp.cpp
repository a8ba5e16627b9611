// Experiment: Monte Carlo row sum of one patch (first hits on a patch's front side).
#include "lightwell/radiosity.h"
#include "lightwell/sampling.h"
#include "lightwell/progress.h"
#include <cstdio>
using namespace lw;
int main(int argc, char **argv) {
  Progress::set_enabled(false);
  Scene s = load_scene(argv[1]);
  s.meshing.max_edge_m = std::atof(argv[2]);
  const PatchMesh mesh = mesh_scene(s);
  const RayEngine rays(mesh);
  const int i = std::atoi(argv[3]);
  const Patch &p = mesh[i];
  detail::Rng rng(5);
  Vec3 t, b; detail::basis(p.normal, &t, &b);
  long n = 2000000, front = 0, back = 0;
  FormFactors ff(mesh, rays);
  std::vector<float> row; ff.row(i, row);
  double dense = 0; for (float f : row) dense += f;
  std::vector<double> byj(mesh.size(), 0);
  for (long k = 0; k < n; ++k) {
    const Vec3 x = detail::square_to_triangle(p.v[0], p.v[1], p.v[2], rng.uniform(), rng.uniform());
    const double u = rng.uniform(), v = rng.uniform();
    const double r = std::sqrt(u), phi = 2 * M_PI * v;
    const Vec3 d = r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1 - u) * p.normal;
    const auto hit = rays.intersect(x + rays.epsilon_m() * p.normal, d, 0, 1e30);
    if (!hit.hit) continue;
    if (mesh[hit.patch].normal.dot(d) < 0) ++front, byj[hit.patch] += 1; else ++back;
  }
  std::printf("patch %d: MC row sum %.4f (back hits %.4f), dense row %.4f\n", i, double(front) / n, double(back) / n, dense);
  // biggest differences per source
  std::vector<std::pair<double,int>> diff;
  for (std::size_t j = 0; j < mesh.size(); ++j) diff.push_back({row[j] - byj[j] / n, int(j)});
  std::sort(diff.begin(), diff.end());
  for (int k = 0; k < 4; ++k) std::printf("  dense-MC %+.4f j=%d %s\n", diff[k].first, diff[k].second, s.surfaces[mesh[diff[k].second].surface].name.c_str());
  for (int k = 0; k < 4; ++k) std::printf("  dense-MC %+.4f j=%d %s\n", diff[diff.size()-1-k].first, diff[diff.size()-1-k].second, s.surfaces[mesh[diff[diff.size()-1-k].second].surface].name.c_str());
}
