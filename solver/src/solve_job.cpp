// The solve job: a scene meshed, solved and measured (solve_scene), and the files of its
// solution (write_solution); report.json's text is in solve_report.cpp.
#include "lightwell/solve_job.h"

#include <chrono>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace lw {

namespace fs = std::filesystem;

SolveSettings solve_settings_of(const Scene &scene, const SolveOverrides &o) {
  SolveSettings st;
  st.method = parse_method(scene.solver.method);
  st.tolerance = scene.solver.tolerance;
  st.progressive_tolerance = scene.solver.progressive_tolerance;
  st.max_iterations = scene.solver.max_iterations;
  st.memory_budget_gib = scene.solver.memory_budget_gib;
  st.form_factors.rays_per_pair = scene.solver.rays_per_pair;
  st.form_factors.seed = scene.solver.seed;
  st.hierarchical.link_tolerance = scene.solver.link_tolerance;
  st.hierarchical.min_element_m = scene.solver.min_element_m;
  // The command line's ranges (app/cmd_solve.cpp checks them as it parses, for its --help).
  const auto in = [](const std::optional<double> &v, double lo, double hi, const char *what) {
    if (v && !(*v >= lo && *v <= hi)) {
      std::ostringstream msg;
      msg << what << " must lie in [" << lo << ", " << hi << "]";
      throw std::invalid_argument(msg.str());
    }
    return bool(v);
  };
  if (o.method) st.method = parse_method(*o.method);
  if (in(o.tolerance, 1e-12, 0.5, "tolerance"))
    (st.method == SolveMethod::Progressive ? st.progressive_tolerance : st.tolerance) = *o.tolerance;
  if (o.rays_per_pair) {
    if (*o.rays_per_pair < 1 || *o.rays_per_pair > 1024) throw std::invalid_argument("rays must lie in [1, 1024] per patch pair");
    st.form_factors.rays_per_pair = *o.rays_per_pair;
  }
  if (o.seed) st.form_factors.seed = *o.seed;
  if (o.memory_budget_gib) {
    if (!(*o.memory_budget_gib > 0)) throw std::invalid_argument("memory_budget_gib must be positive (GiB)");
    st.memory_budget_gib = *o.memory_budget_gib;
  }
  if (in(o.link_tolerance, 1e-6, 10, "link_tolerance")) st.hierarchical.link_tolerance = *o.link_tolerance;
  st.ambient = o.ambient;
  return st;
}

// Daylight factors mean something for daylight alone, from a sky without sunlight.
bool daylight_factors_apply(const Scene &scene) {
  if (!scene.sky || scene.sky->direct_normal_lx > 0 || !(scene.sky->diffuse_horizontal_lx > 0)) return false;
  if (!scene.lights.empty()) return false;
  for (const Material &m : scene.materials)
    if (m.emissive()) return false;
  return true;
}


std::string grid_csv(const GridResult &g, const DaylightFactorSummary *df) {
  std::ostringstream out;
  out.precision(9);
  out << "x,y,z,nx,ny,nz,E_lx,E_direct_lx,E_indirect_lx" << (df ? ",DF_percent" : "") << "\n";
  for (std::size_t k = 0; k < g.points.size(); ++k) {
    const PointIlluminance &p = g.points[k];
    out << p.position_m.x() << ',' << p.position_m.y() << ',' << p.position_m.z() << ',' << p.normal.x() << ','
        << p.normal.y() << ',' << p.normal.z() << ',' << p.total_lx() << ',' << p.direct_lx << ',' << p.indirect_lx;
    if (df) out << ',' << df->df_percent[k];
    out << '\n';
  }
  return out.str();
}

namespace {

// The daylight factor summary of every grid, a line each.
std::string daylight_factor_csv(const std::vector<GridResult> &grids, const std::vector<DaylightFactorSummary> &df) {
  std::ostringstream out;
  out.precision(6);
  out << "grid,points,area_m2,DF_mean_percent,DF_median_percent,DF_min_percent,DF_max_percent,"
         "share_at_or_above_2_percent,area_at_or_above_2_percent_m2\n";
  for (std::size_t i = 0; i < grids.size(); ++i) {
    const DaylightFactorSummary &d = df[i];
    out << grids[i].name << ',' << grids[i].points.size() << ',' << d.area_m2 << ',' << d.mean_percent << ','
        << d.median_percent << ',' << d.min_percent << ',' << d.max_percent << ',' << d.fraction_above << ','
        << d.area_above_m2 << '\n';
  }
  return out.str();
}

void write_grid_vtp(const std::string &path, const GridResult &g) {
  std::vector<Vec3> pts, nrm;
  VtkArray e{"E_lx", 1, {}}, ed{"E_direct_lx", 1, {}}, ei{"E_indirect_lx", 1, {}};
  for (const auto &p : g.points) {
    pts.push_back(p.position_m);
    nrm.push_back(p.normal);
    e.values.push_back(p.total_lx());
    ed.values.push_back(p.direct_lx);
    ei.values.push_back(p.indirect_lx);
  }
  write_points_vtp(path, pts, nrm, {e, ed, ei});
}

VtkArray rgb_array(const std::string &name, const std::vector<Rgb> &v, double scale = 1) {
  VtkArray a{name, 3, {}};
  a.values.reserve(v.size() * 3);
  for (const auto &c : v) a.values.insert(a.values.end(), {c[0] * scale, c[1] * scale, c[2] * scale});
  return a;
}

VtkArray y_array(const std::string &name, const std::vector<Rgb> &v, double scale = 1) {
  VtkArray a{name, 1, {}};
  for (const auto &c : v) a.values.push_back(luminance_y(c) * scale);
  return a;
}

}  // namespace

SolvedScene solve_scene(const Scene &scene, const SolveSettings &settings) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  SolvedScene s;
  s.scene = scene;
  s.settings = settings;
  auto t = Clock::now();
  s.mesh = std::make_shared<const PatchMesh>(mesh_scene(s.scene, &s.meshing));
  const double t_mesh = std::chrono::duration<double>(Clock::now() - t).count();
  const PatchMesh &mesh = *s.mesh;
  t = Clock::now();
  const RayEngine rays(mesh, s.scene.materials);
  const double t_bvh = std::chrono::duration<double>(Clock::now() - t).count();

  s.solution = solve_radiosity(s.scene, mesh, rays, settings);
  s.solution.stages.insert(s.solution.stages.begin(), {{"meshing", t_mesh}, {"ray engine build", t_bvh}});

  t = Clock::now();
  const FormFactors ff(mesh, rays, settings.form_factors);
  for (const auto &g : s.scene.grids) s.grids.push_back(grid_illuminance(s.scene, g, mesh, rays, ff, s.solution));
  s.solution.stages.push_back({"grids", std::chrono::duration<double>(Clock::now() - t).count()});
  s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return s;
}

void write_solution(const SolvedScene &s, const std::string &outdir) {
  using Clock = std::chrono::steady_clock;
  const auto t = Clock::now();
  begin_outputs(outdir);
  fs::create_directories(fs::path(outdir) / "grids");
  const Scene &scene = s.scene;
  const RadiositySolution &sol = s.solution;
  const std::vector<VtkArray> cells = {
      rgb_array("radiosity_lm_m2", sol.radiosity),
      y_array("luminance_cd_m2", sol.radiosity, 1 / M_PI),
      y_array("illuminance_lx", sol.irradiance_lx),
      rgb_array("illuminance_rgb_lx", sol.irradiance_lx),
  };
  const std::vector<VtkArray> points = {
      rgb_array("vertex_radiosity_lm_m2", sol.vertex_radiosity),
      y_array("vertex_luminance_cd_m2", sol.vertex_radiosity, 1 / M_PI),
  };
  write_patches_vtp((fs::path(outdir) / "solution.vtp").string(), scene, s.patches(), cells, points);
  // Daylight factors, under a sky without sunlight: E / the sky's horizontal illuminance.
  std::vector<DaylightFactorSummary> df;
  if (daylight_factors_apply(scene))
    for (const auto &g : s.grids) df.push_back(daylight_factors(g, scene.sky->diffuse_horizontal_lx));
  for (std::size_t i = 0; i < s.grids.size(); ++i) {
    const GridResult &g = s.grids[i];
    write_file_atomic((fs::path(outdir) / "grids" / (g.name + ".csv")).string(), grid_csv(g, df.empty() ? nullptr : &df[i]));
    write_grid_vtp((fs::path(outdir) / "grids" / (g.name + ".vtp")).string(), g);
  }
  if (!df.empty()) write_file_atomic((fs::path(outdir) / "daylight_factors.csv").string(), daylight_factor_csv(s.grids, df));
  write_baked((fs::path(outdir) / "solution.lwb").string(), bake(scene, *s.mesh, sol));
  std::vector<StageTime> stages = sol.stages;
  const double t_out = std::chrono::duration<double>(Clock::now() - t).count();
  stages.push_back({"output", t_out});
  write_timings(outdir, stages, s.seconds + t_out, sol.method == SolveMethod::Hierarchical ? &sol.hierarchy_stats : nullptr);
  // The report goes last: its presence marks a complete result.
  write_file_atomic((fs::path(outdir) / "report.json").string(), solution_report_json(s));
}

SolvedScene solve_to(const Scene &scene, const SolveSettings &settings, const std::string &outdir) {
  begin_outputs(outdir);  // before the solve: a run killed in it leaves no old report behind
  SolvedScene s = solve_scene(scene, settings);
  write_solution(s, outdir);
  return s;
}

}  // namespace lw
