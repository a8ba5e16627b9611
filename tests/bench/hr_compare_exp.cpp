// Experiment: hierarchical against Gauss-Seidel, per surface mean radiosity and grids.
#include "hierarchical.h"
#include "lightwell/radiosity.h"
#include "lightwell/progress.h"
#include <chrono>
#include <cstdio>
#include <map>
using namespace lw;
int main(int argc, char **argv) {
  Progress::set_enabled(false);
  Scene s = load_scene(argv[1]);
  if (std::atof(argv[2]) > 0) s.meshing.max_edge_m = std::atof(argv[2]);
  const PatchMesh mesh = mesh_scene(s);
  const RayEngine rays(mesh);
  SolveSettings hs; hs.method = SolveMethod::Hierarchical; hs.form_factors.seed = s.solver.seed;
  if (argc > 3) hs.hierarchical.link_tolerance = std::atof(argv[3]);
  if (argc > 4) hs.hierarchical.min_element_m = std::atof(argv[4]);
  if (getenv("PASSES")) hs.hierarchical.max_passes = std::atoi(getenv("PASSES"));
  SolveSettings gs; gs.method = argc > 5 ? parse_method(argv[5]) : SolveMethod::GaussSeidel; gs.progressive_tolerance = 1e-4;
  if (getenv("DENSE_VS_DENSE")) { hs = gs; hs.form_factors.seed = 12345; }
  auto t0 = std::chrono::steady_clock::now();
  const RadiositySolution a = solve_radiosity(s, mesh, rays, hs);
  auto t1 = std::chrono::steady_clock::now();
  const RadiositySolution b = solve_radiosity(s, mesh, rays, gs);
  auto t2 = std::chrono::steady_clock::now();
  std::printf("patches %zu leaves %zu links %zu; hr %.2f s, %s %.2f s; absorbed %.5g vs %.5g, escaped %.5g vs %.5g\n", mesh.size(), a.patches(mesh).size(), a.hierarchy_stats.links,
    std::chrono::duration<double>(t1-t0).count(), method_name(b.method), std::chrono::duration<double>(t2-t1).count(), a.energy.absorbed_lm, b.energy.absorbed_lm, a.energy.escaped_lm, b.energy.escaped_lm);
  std::map<std::string, std::array<double,4>> by;
  const PatchMesh &la = a.patches(mesh);
  std::map<std::string, double> da, db;
  for (std::size_t f = 0; f < la.size(); ++f) { auto &x = by[s.surfaces[la[f].surface].name]; x[0] += la[f].area_m2 * luminance_y(a.radiosity[f]); x[1] += la[f].area_m2; x[3] += la[f].area_m2 * luminance_y(a.irradiance_lx[f]); da[s.surfaces[la[f].surface].name] += la[f].area_m2 * luminance_y(a.direct_points_lx[f]); }
  for (std::size_t f = 0; f < mesh.size(); ++f) db[s.surfaces[mesh[f].surface].name] += mesh[f].area_m2 * luminance_y(b.direct_points_lx[f]);
  if (getenv("DIRECT")) for (auto &[k, v] : da) if (std::abs(v / db[k] - 1) > 0.01) std::printf("  direct %-26s %.4g vs %.4g (%+.2f%%)\n", k.c_str(), v, db[k], 100 * (v / db[k] - 1));
  std::map<std::string, double> gb, gh;
  for (std::size_t f = 0; f < mesh.size(); ++f) { by[s.surfaces[mesh[f].surface].name][2] += mesh[f].area_m2 * luminance_y(b.radiosity[f]); gh[s.surfaces[mesh[f].surface].name] += mesh[f].area_m2 * luminance_y(b.irradiance_lx[f]); }
  for (auto &[k, v] : by) std::printf("  %-28s B %+.2f%%  H %+.2f%%\n", k.c_str(), 100 * (v[0] / v[2] - 1), 100 * (v[3] / gh[k] - 1));
  FormFactors ff(mesh, rays);
  if (getenv("TRANSPORT") && a.patches(mesh).size() == mesh.size()) {
    const auto F = ff.dense_matrix();
    const std::size_t n = mesh.size();
    std::map<std::string, std::array<double, 2>> t;
    for (std::size_t i = 0; i < n; ++i) {
      double h = 0;
      for (std::size_t j = 0; j < n; ++j) h += F[i * n + j] * luminance_y(a.radiosity[j]);
      auto &x = t[s.surfaces[mesh[i].surface].name];
      x[0] += mesh[i].area_m2 * luminance_y(a.irradiance_lx[i] - a.direct_points_lx[i]);
      x[1] += mesh[i].area_m2 * h;
    }
    {  // the dense matrix's reciprocity between room A and each class of B
      std::map<std::string, std::array<double, 2>> r;
      for (std::size_t i = 0; i < n; ++i) {
        const std::string &ni = s.surfaces[mesh[i].surface].name;
        if (ni.rfind("B_", 0) != 0) continue;
        for (std::size_t j = 0; j < n; ++j) {
          const std::string &nj = s.surfaces[mesh[j].surface].name;
          if (nj.rfind("A_", 0) != 0 && nj != "panel") continue;
          const double bj = luminance_y(a.radiosity[j]);
          r[ni][0] += mesh[i].area_m2 * F[i * n + j] * bj;   // B's rows: F_ij
          r[ni][1] += mesh[j].area_m2 * F[j * n + i] * bj;   // A's rows, by reciprocity
        }
      }
      for (auto &[k, v] : r) std::printf("  dense %-12s <- A: by its rows %.5g, by A's rows %.5g (%+.2f%%)\n", k.c_str(), v[0], v[1], 100 * (v[1] / v[0] - 1));
    }
    for (auto &[k, v] : t) std::printf("  transport %-24s HR %.5g dense(F B_hr) %.5g (%+.2f%%)\n", k.c_str(), v[0], v[1], 100 * (v[0] / v[1] - 1));
  }
  double worst = 0, worst_avg = 0;
  for (const auto &g : s.grids) {
    const GridResult ga = grid_illuminance(s, g, mesh, rays, ff, a), gb2 = grid_illuminance(s, g, mesh, rays, ff, b);
    double w = 0; std::size_t wk = 0;
    for (std::size_t k = 0; k < ga.points.size(); ++k) { const double e = std::abs(ga.points[k].total_lx() / gb2.points[k].total_lx() - 1); if (e > w) w = e, wk = k; }
    if (getenv("WORST") && w > 0.01) std::printf("  worst %s point %zu at (%.2f %.2f %.2f): direct %.4g vs %.4g, indirect %.4g vs %.4g\n", g.name.c_str(), wk, ga.points[wk].position_m.x(), ga.points[wk].position_m.y(), ga.points[wk].position_m.z(), ga.points[wk].direct_lx, gb2.points[wk].direct_lx, ga.points[wk].indirect_lx, gb2.points[wk].indirect_lx);
    worst = std::max(worst, w); worst_avg = std::max(worst_avg, std::abs(ga.e_avg_lx / gb2.e_avg_lx - 1));
    if (s.grids.size() < 8) std::printf("  grid %s: Eavg %.4g vs %.4g (%+.2f%%), worst point %.2f%%\n", g.name.c_str(), ga.e_avg_lx, gb2.e_avg_lx, 100 * (ga.e_avg_lx / gb2.e_avg_lx - 1), 100 * w);
  }
  std::printf("grids: worst Eavg %.2f%%, worst point %.2f%%\n", 100 * worst_avg, 100 * worst);
}
