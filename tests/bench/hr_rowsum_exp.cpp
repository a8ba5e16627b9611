// Experiment: hierarchical row sums against the dense matrix, per input patch.
#include "hierarchical.h"
#include "lightwell/radiosity.h"
#include "lightwell/progress.h"
#include <cstdio>
#include <algorithm>
#include <map>
using namespace lw;
int main(int argc, char **argv) {
  Progress::set_enabled(false);
  Scene s = load_scene(argv[1]);
  s.meshing.max_edge_m = std::atof(argv[2]);
  const PatchMesh mesh = mesh_scene(s);
  const RayEngine rays(mesh);
  SolveSettings st; st.method = SolveMethod::Hierarchical;
  if (argc > 3) st.hierarchical.link_tolerance = std::atof(argv[3]);
  if (argc > 4) st.hierarchical.min_element_m = std::atof(argv[4]);
  const RadiositySolution sol = solve_radiosity(s, mesh, rays, st);
  const PatchMesh &leaves = sol.patches(mesh);
  FormFactors ff(mesh, rays);
  auto F = ff.dense_matrix();
  const std::size_t n = mesh.size();
  // Aggregate leaves to patches: leaves lie inside patches; find by centroid containment via region+nearest centroid
  // Here: HR leaf faces carry surface/material; map each leaf face to the patch whose triangle contains its centroid.
  std::vector<double> hr(n, 0), area(n, 0);
  // brute force containment
  for (std::size_t f = 0; f < leaves.size(); ++f) {
    const Patch &L = leaves[f];
    int best = -1; double bd = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
      if (mesh[i].region != L.region && mesh[i].surface != L.surface) continue;
      const double d = (mesh[i].centroid_m - L.centroid_m).squaredNorm();
      // containment test via barycentric
      const Vec3 &a = mesh[i].v[0], &b = mesh[i].v[1], &c = mesh[i].v[2];
      const Vec3 p = L.centroid_m;
      const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
      const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
      const double den = d00 * d11 - d01 * d01;
      const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
      const double off = std::abs(mesh[i].normal.dot(p - a));
      if (v >= -1e-9 && w >= -1e-9 && v + w <= 1 + 1e-9 && off < 1e-6) { best = int(i); break; }
      if (d < bd) bd = d, best = int(i);
    }
    hr[best] += L.area_m2 * sol.hierarchy->row_sum[f];
    if (getenv("PATCH") && best == std::atoi(getenv("PATCH"))) std::printf("  leaf %zu of patch %d: area %.6f row sum %.4f centroid (%.4f %.4f %.4f)\n", f, best, L.area_m2, sol.hierarchy->row_sum[f], L.centroid_m.x(), L.centroid_m.y(), L.centroid_m.z());
    area[best] += L.area_m2;
  }
  double worst = 0, sum_abs = 0, sum = 0; int worst_i = -1;
  std::vector<std::pair<double,int>> errs;
  for (std::size_t i = 0; i < n; ++i) {
    double d = 0; for (std::size_t j = 0; j < n; ++j) d += F[i * n + j];
    const double h = hr[i] / area[i];
    errs.push_back({h - d, int(i)});
    sum_abs += std::abs(h - d) * mesh[i].area_m2; sum += d * mesh[i].area_m2;
    if (std::abs(h - d) > worst) worst = std::abs(h - d), worst_i = int(i);
  }
  std::sort(errs.begin(), errs.end());
  if (getenv("PATCH")) { int i = std::atoi(getenv("PATCH")); double d = 0; for (std::size_t j = 0; j < n; ++j) d += F[i*n+j]; std::printf("patch %d dense row sum %.4f, corners (%.3f %.3f %.3f) (%.3f %.3f %.3f) (%.3f %.3f %.3f)\n", i, d, mesh[i].v[0].x(), mesh[i].v[0].y(), mesh[i].v[0].z(), mesh[i].v[1].x(), mesh[i].v[1].y(), mesh[i].v[1].z(), mesh[i].v[2].x(), mesh[i].v[2].y(), mesh[i].v[2].z()); }
  std::printf("patches %zu leaves %zu links %zu  mean |dS| (area) %.5f of mean S %.4f; worst %.4f at %d (%s)\n", n, leaves.size(), sol.hierarchy_stats.links, sum_abs / mesh.total_area_m2(), sum / mesh.total_area_m2(), worst, worst_i, s.surfaces[mesh[worst_i].surface].name.c_str());
  for (int k = 0; k < 5; ++k) { auto e = errs[k]; std::printf("  low  %+.4f %s at (%.3f %.3f %.3f)\n", e.first, s.surfaces[mesh[e.second].surface].name.c_str(), mesh[e.second].centroid_m.x(), mesh[e.second].centroid_m.y(), mesh[e.second].centroid_m.z()); }
  for (int k = 0; k < 5; ++k) { auto e = errs[errs.size()-1-k]; std::printf("  high %+.4f %s at (%.3f %.3f %.3f)\n", e.first, s.surfaces[mesh[e.second].surface].name.c_str(), mesh[e.second].centroid_m.x(), mesh[e.second].centroid_m.y(), mesh[e.second].centroid_m.z()); }
  // per surface
  std::map<std::string, std::pair<double,double>> bys;
  for (std::size_t i = 0; i < n; ++i) { double d = 0; for (std::size_t j = 0; j < n; ++j) d += F[i*n+j]; auto &b = bys[s.surfaces[mesh[i].surface].name]; b.first += mesh[i].area_m2*(hr[i]/area[i]-d); b.second += mesh[i].area_m2*d; }
  for (auto &[k, v] : bys) std::printf("  surface %-20s dS/S %+.4f\n", k.c_str(), v.first / v.second);
}
// (debug) leaves of one patch: append after main via env
