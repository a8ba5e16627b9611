// lightwell solve SCENE -o OUTDIR: the main job. Meshes, computes form factors, solves the
// radiosity system, and writes the solution, grids, baked file and report.
#include "commands.h"
#include "solve_job.h"

#include "lightwell/annual.h"
#include "lightwell/daylight.h"
#include "lightwell/progress.h"
#include "lightwell/radiosity.h"

#include <nlohmann/json.hpp>


#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace lw::app {

namespace fs = std::filesystem;
using nlohmann::json;

void apply_scene_solver_settings(const Scene &scene, SolveSettings &st) {
  st.method = parse_method(scene.solver.method);
  st.tolerance = scene.solver.tolerance;
  st.progressive_tolerance = scene.solver.progressive_tolerance;
  st.max_iterations = scene.solver.max_iterations;
  st.memory_budget_gib = scene.solver.memory_budget_gib;
  st.form_factors.rays_per_pair = scene.solver.rays_per_pair;
  st.form_factors.seed = scene.solver.seed;
  st.hierarchical.link_tolerance = scene.solver.link_tolerance;
  st.hierarchical.min_element_m = scene.solver.min_element_m;
}

// Daylight factors mean something for daylight alone, from a sky without sunlight.
bool daylight_factors_apply(const Scene &scene) {
  if (!scene.sky || scene.sky->direct_normal_lx > 0 || !(scene.sky->diffuse_horizontal_lx > 0)) return false;
  if (!scene.lights.empty()) return false;
  for (const Material &m : scene.materials)
    if (m.emissive()) return false;
  return true;
}

namespace {

// A grid's points; with daylight factors, a DF_percent column.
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

SolveJobResult run_solve_job(const Scene &scene, const SolveSettings &st, const std::string &outdir) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  SolveJobResult res;
  begin_outputs(outdir);
  fs::create_directories(fs::path(outdir) / "grids");

  auto t = Clock::now();
  MeshingStats ms;
  PatchMesh mesh;
  {
    Progress p("meshing", 1);
    mesh = mesh_scene(scene, &ms);
    p.add();
  }
  const double t_mesh = std::chrono::duration<double>(Clock::now() - t).count();
  t = Clock::now();
  RayEngine rays(mesh, scene.materials);
  const double t_bvh = std::chrono::duration<double>(Clock::now() - t).count();

  RadiositySolution sol = solve_radiosity(scene, mesh, rays, st);
  sol.stages.insert(sol.stages.begin(), {{"meshing", t_mesh}, {"ray engine build", t_bvh}});
  for (const auto &w : ms.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  for (const auto &w : sol.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  const PatchMesh &patches = sol.patches(mesh);  // the leaves, for a hierarchical solve

  t = Clock::now();
  FormFactors ff(mesh, rays, st.form_factors);
  for (const auto &g : scene.grids) res.grids.push_back(grid_illuminance(scene, g, mesh, rays, ff, sol));
  sol.stages.push_back({"grids", std::chrono::duration<double>(Clock::now() - t).count()});

  t = Clock::now();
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
  write_patches_vtp((fs::path(outdir) / "solution.vtp").string(), scene, patches, cells, points);
  // Daylight factors, under a sky without sunlight: E / the sky's horizontal illuminance.
  std::vector<DaylightFactorSummary> df;
  if (daylight_factors_apply(scene))
    for (const auto &g : res.grids) df.push_back(daylight_factors(g, scene.sky->diffuse_horizontal_lx));
  for (std::size_t i = 0; i < res.grids.size(); ++i) {
    const GridResult &g = res.grids[i];
    write_file_atomic((fs::path(outdir) / "grids" / (g.name + ".csv")).string(), grid_csv(g, df.empty() ? nullptr : &df[i]));
    write_grid_vtp((fs::path(outdir) / "grids" / (g.name + ".vtp")).string(), g);
  }
  if (!df.empty()) write_file_atomic((fs::path(outdir) / "daylight_factors.csv").string(), daylight_factor_csv(res.grids, df));
  write_baked((fs::path(outdir) / "solution.lwb").string(), bake(scene, mesh, sol));
  sol.stages.push_back({"output", std::chrono::duration<double>(Clock::now() - t).count()});

  json report;
  report["scene"] = {{"name", scene.name}, {"file", scene.source.string()}};
  report["mesh"] = {{"patches", ms.patches},          {"vertices", ms.vertices},
                    {"surfaces", ms.surfaces},        {"regions", ms.regions},
                    {"area_m2", ms.patch_area_m2},    {"input_area_m2", ms.input_area_m2},
                    {"max_edge_m", ms.max_edge_m},    {"target_max_edge_m", scene.meshing.max_edge_m},
                    {"dropped_degenerate_faces", ms.dropped_degenerate}};
  report["solver"] = {{"method", method_name(sol.method)},
                      {"iterations", sol.iterations},
                      {"iterations_unit", sol.method == SolveMethod::Progressive    ? "shots"
                                          : sol.method == SolveMethod::Hierarchical ? "conjugate-gradient steps"
                                                                                    : "sweeps"},
                      {"residual", sol.residual},
                      {"tolerance", sol.method == SolveMethod::Progressive ? st.progressive_tolerance : st.tolerance},
                      {"converged", sol.converged},
                      {"unshot_fraction", sol.unshot_fraction},
                      {"rays", sol.rays},
                      {"rays_per_pair", st.form_factors.rays_per_pair},
                      {"seed", st.form_factors.seed},
                      {"matrix_bytes", sol.matrix_bytes},
                      {"memory_budget_gib", st.memory_budget_gib}};
  if (sol.method == SolveMethod::Hierarchical) {
    const HierarchyStats &h = sol.hierarchy_stats;
    report["hierarchy"] = {{"clusters", h.clusters},
                           {"elements", h.elements},
                           {"leaves", h.leaves},
                           {"leaf_faces", patches.size()},
                           {"links", h.links},
                           {"links_element_pairs", h.element_links},
                           {"links_with_clusters", h.kernel_links},
                           {"links_partly_hidden", h.partial_links},
                           {"pairs_found_hidden", h.hidden_pairs},
                           {"pairs_evaluated", h.pairs_evaluated},
                           {"link_bytes", h.link_bytes},
                           {"link_tolerance", h.link_tolerance},
                           {"epsilon_lm", h.epsilon_lm},
                           {"min_element_m", h.min_element_m},
                           {"passes", h.passes}};
  }
  // What loading noticed (welded corners, lights on faces) and what the solve did.
  std::vector<std::string> warnings = scene.warnings;
  warnings.insert(warnings.end(), ms.warnings.begin(), ms.warnings.end());
  warnings.insert(warnings.end(), sol.warnings.begin(), sol.warnings.end());
  if (!warnings.empty()) report["warnings"] = warnings;
  report["form_factors"] = {{"row_sum_mean", sol.form_factors.row_sum_mean},
                            {"row_sum_min", sol.form_factors.row_sum_min},
                            {"row_sum_max", sol.form_factors.row_sum_max},
                            {"reciprocity_error_mean", sol.form_factors.reciprocity_error_mean},
                            {"reciprocity_error_max", sol.form_factors.reciprocity_error_max},
                            {"pairs_evaluated", sol.form_factors.pairs_evaluated}};
  report["energy_lm"] = {{"emitted", sol.energy.emitted_lm},
                         {"absorbed", sol.energy.absorbed_lm},
                         {"escaped", sol.energy.escaped_lm},
                         {"balance_relative_error", sol.energy.relative_error()}};
  if (scene.sky) {
    const Sky &k = *scene.sky;
    report["sky"] = {{"name", k.name()},
                     {"diffuse_horizontal_lx", k.diffuse_horizontal_lx},
                     {"direct_normal_lx", k.direct_normal_lx},
                     {"ground_reflectance", k.ground_reflectance},
                     {"north_deg", k.north_deg}};
    if (k.sun) report["sky"]["sun"] = {{"altitude_deg", k.sun->altitude_deg}, {"azimuth_deg", k.sun->azimuth_deg}};
  }
  json grids = json::array();
  for (std::size_t gi = 0; gi < res.grids.size(); ++gi) {
    const GridResult &g = res.grids[gi];
    double d = 0, in = 0;
    for (const auto &p : g.points) {
      d += p.direct_lx;
      in += p.indirect_lx;
    }
    const double np = std::max<std::size_t>(1, g.points.size());
    grids.push_back({{"name", g.name},
                     {"points", g.points.size()},
                     {"E_avg_lx", g.e_avg_lx},
                     {"E_min_lx", g.e_min_lx},
                     {"E_max_lx", g.e_max_lx},
                     {"U0", g.uniformity_u0()},
                     {"E_min_over_E_max", g.min_over_max()},
                     {"E_direct_avg_lx", d / np},
                     {"E_indirect_avg_lx", in / np}});
    if (!df.empty())
      grids.back()["daylight_factor"] = {{"mean_percent", df[gi].mean_percent},
                                         {"median_percent", df[gi].median_percent},
                                         {"min_percent", df[gi].min_percent},
                                         {"max_percent", df[gi].max_percent},
                                         {"threshold_percent", df[gi].threshold_percent},
                                         {"share_at_or_above", df[gi].fraction_above},
                                         {"area_at_or_above_m2", df[gi].area_above_m2},
                                         {"area_m2", df[gi].area_m2}};
  }
  report["grids"] = grids;
  // Per light: what it is, where, its flux, and the share of that flux falling directly on
  // each rectangular grid's surface.
  json lights = json::array();
  for (std::size_t l = 0; l < scene.lights.size(); ++l) {
    const PointLight &pl = scene.lights[l];
    json e = {{"name", pl.name},
              {"position_m", {pl.position_m.x(), pl.position_m.y(), pl.position_m.z()}},
              {"flux_lm", pl.flux_lm()},
              {"maintenance_factor", pl.maintenance_factor}};
    if (pl.photometry) {
      const Photometry &ph = *pl.photometry;
      e["photometry"] = {{"file", pl.photometry_file},
                         {"format", ph.format},
                         {"symmetry", ph.symmetry},
                         {"absolute", ph.absolute},
                         {"file_lamp_flux_lm", ph.lamp_flux_lm},
                         {"file_luminaire_flux_lm", ph.declared_flux_lm},
                         {"integrated_flux_lm", ph.integrated_flux_lm},
                         {"intensity_scale", pl.intensity_scale},
                         {"opening_m", {ph.opening.length_m, ph.opening.width_m, ph.opening.height_m}}};
      json kw = json::object();
      for (const auto &[k, v] : ph.keywords)  // a repeated keyword keeps every value, a line each
        kw[k] = kw.contains(k) ? kw[k].get<std::string>() + "\n" + v : v;
      e["photometry"]["keywords"] = kw;
      e["axis"] = {pl.axis.x(), pl.axis.y(), pl.axis.z()};
      e["c0"] = {pl.c0.x(), pl.c0.y(), pl.c0.z()};
    }
    json shares = json::object();
    for (const auto &g : res.grids)
      if (g.cell_area_m2 > 0 && l < g.light_flux_lm.size())
        shares[g.name] = pl.flux_lm() > 0 ? g.light_flux_lm[l] / pl.flux_lm() : 0.0;
    e["direct_share_on_grids"] = shares;
    lights.push_back(e);
  }
  report["lights"] = lights;
  write_timings(outdir, sol.stages, std::chrono::duration<double>(Clock::now() - t0).count(),
                sol.method == SolveMethod::Hierarchical ? &sol.hierarchy_stats : nullptr);
  // The report goes last: its presence marks a complete result.
  write_file_atomic((fs::path(outdir) / "report.json").string(), report.dump(2) + "\n");
  res.report = report.dump();
  res.solution = std::move(sol);
  res.patches = ms.patches;
  return res;
}

namespace {

struct SolveOptions {
  std::string scene, outdir = "out";
  std::string method;
  double tolerance = 0, memory_budget_gib = 0, max_edge_m = 0, link_tolerance = 0;
  int rays = 0;
  long long seed = -1;
  bool ambient = false;
  // lightwell daylight: the sky to solve under, or a year of weather.
  std::string sky, epw;
  double sky_lx = 0, ground = -1;
  double blinds = -1;  // with --epw: the closed blinds' transmittance; < 0: no blinds
};

// The scene's solver settings with the command line's over them; `--method` only if
// `with_method` (its tolerance then goes to the method's own).
SolveSettings solve_settings(const SolveOptions &o, const Scene &scene, bool with_method) {
  SolveSettings st;
  apply_scene_solver_settings(scene, st);
  if (with_method && !o.method.empty()) st.method = parse_method(o.method);
  if (o.tolerance > 0) (st.method == SolveMethod::Progressive ? st.progressive_tolerance : st.tolerance) = o.tolerance;
  if (o.memory_budget_gib > 0) st.memory_budget_gib = o.memory_budget_gib;
  if (o.link_tolerance > 0) st.hierarchical.link_tolerance = o.link_tolerance;
  if (o.rays > 0) st.form_factors.rays_per_pair = o.rays;
  if (o.seed >= 0) st.form_factors.seed = std::uint64_t(o.seed);
  return st;
}

// lightwell daylight --epw: the year of the weather file at every grid.
int run_annual(const SolveOptions &o, Scene scene) {
  if (!o.sky.empty()) throw InputError("command line", "--epw", "give --sky or --epw, not both");
  if (o.sky_lx > 0) throw InputError("command line", "--sky-lx", "the weather file gives each hour's illuminance");
  if (scene.grids.empty()) throw InputError(o.scene, "grids", "annual daylight needs grids: the scene has none");
  const Weather weather = read_epw(o.epw);
  const auto [lights, emitters] = switch_off_electric_light(scene);
  if (lights || emitters)
    std::printf("daylight   electric light off: %zu lights, %zu emissive materials\n", lights, emitters);
  if (o.max_edge_m > 0) scene.meshing.max_edge_m = o.max_edge_m;
  const SolveSettings st = solve_settings(o, scene, false);  // the coefficients are hierarchical
  AnnualSettings an;
  if (scene.sky) an.ground_reflectance = scene.sky->ground_reflectance, an.north_deg = scene.sky->north_deg;
  if (o.ground >= 0) an.ground_reflectance = o.ground;
  if (o.blinds >= 0) an.blind_transmittance = o.blinds;
  const PatchMesh mesh = mesh_scene(scene);
  const RayEngine rays(mesh, scene.materials);
  std::printf("scene      %s: %zu patches\n", scene.name.c_str(), mesh.size());
  std::printf("weather    %s, %s: %.2f°, %.2f°, UTC%+.1f h, %zu hours\n", weather.city.c_str(), weather.country.c_str(),
              weather.latitude_deg, weather.longitude_deg, weather.utc_offset_h, weather.hours.size());
  const AnnualResult r = annual_daylight(scene, mesh, rays, weather, st, an);
  write_annual(r, scene, an, o.outdir);
  std::printf("annual     %zu sky and %zu sun right-hand sides through one hierarchy (%zu leaves), %zu occupied hours\n",
              r.stats.sky_patches, r.stats.sun_patches, r.reference.hierarchy_stats.leaves, r.stats.occupied_hours);
  for (const AnnualGrid &g : r.grids)
    std::printf("grid       %s: sDA(%.0f lx, %.0f %%) %.1f %%, ASE(%.0f lx, %.0f h) %.1f %%, mean DA %.1f %%%s\n",
                g.name.c_str(), an.da_threshold_lx, 100 * an.sda_time_fraction, 100 * g.sda, an.ase_threshold_lx,
                an.ase_hours, 100 * g.ase, 100 * g.mean_da,
                an.blind_transmittance < 1 ? (", blinds closed " + std::to_string(g.blinds_closed_hours) + " h").c_str() : "");
  std::printf("wrote      %s/{report.json, timings.json, annual/{summary.csv, <grid>.npy, <grid>_points.csv, <grid>.vtp, <grid>_da.svg}}\n",
              o.outdir.c_str());
  return 0;
}

int run_solve(const SolveOptions &o, bool daylight) {
  Scene scene = load_scene(o.scene);
  for (const auto &w : scene.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  if (daylight && !o.epw.empty()) return run_annual(o, scene);
  if (o.blinds >= 0) throw InputError("command line", "--blinds", "operable blinds need a year of weather (--epw)");
  if (daylight) {
    // The scene's own sky (its sun, north and ground) unless the options replace a part.
    Sky sky = scene.sky.value_or(Sky{});
    std::string why;
    if (!o.sky.empty() && !set_sky_type(sky, o.sky, &why)) throw InputError("command line", "--sky", why);
    if (sky.model == Sky::Model::Cie && cie_sky_type(sky.cie_type).needs_sun() && !sky.sun)
      throw InputError(o.scene, "--sky", sky.name() + " brightens towards the sun: give the scene a \"sky\" with a \"sun\"");
    if (o.sky_lx > 0) sky.diffuse_horizontal_lx = o.sky_lx;
    if (o.ground >= 0) sky.ground_reflectance = o.ground;
    scene.sky = sky;
    // Daylight alone: the electric light is off.
    const auto [lights, emitters] = switch_off_electric_light(scene);
    if (lights || emitters)
      std::printf("daylight   electric light off: %zu lights, %zu emissive materials\n", lights, emitters);
    if (scene.grids.empty()) std::fprintf(stderr, "lightwell: warning: the scene has no grids: no daylight factors\n");
  }
  if (o.max_edge_m > 0) scene.meshing.max_edge_m = o.max_edge_m;
  SolveSettings st = solve_settings(o, scene, true);
  st.ambient = o.ambient;

  const SolveJobResult r = run_solve_job(scene, st, o.outdir);
  const auto &sol = r.solution;
  std::printf("scene      %s: %zu patches\n", scene.name.c_str(), r.patches);
  std::printf("solver     %s, %d %s, residual %.3g, %llu rays\n", method_name(sol.method), sol.iterations,
              sol.method == SolveMethod::Progressive    ? "shots"
              : sol.method == SolveMethod::Hierarchical ? "steps"
                                                        : "sweeps",
              sol.residual, static_cast<unsigned long long>(sol.rays));
  if (sol.method == SolveMethod::Hierarchical) {
    const HierarchyStats &h = sol.hierarchy_stats;
    std::printf("hierarchy  %zu clusters, %zu leaves, %zu links (%.0f MiB), %d passes\n", h.clusters, h.leaves, h.links,
                h.link_bytes / double(1 << 20), h.passes);
  }
  std::printf("energy     emitted %.6g lm, absorbed %.6g lm, escaped %.6g lm (balance error %.3g%%)\n",
              sol.energy.emitted_lm, sol.energy.absorbed_lm, sol.energy.escaped_lm,
              100 * sol.energy.relative_error());
  for (const auto &g : r.grids)
    std::printf("grid       %s: Eavg %.4g lx, Emin %.4g lx, Emax %.4g lx, U0 %.3f\n", g.name.c_str(), g.e_avg_lx,
                g.e_min_lx, g.e_max_lx, g.uniformity_u0());
  if (scene.sky) std::printf("sky        %s, %.6g lx horizontal\n", scene.sky->name().c_str(), scene.sky->diffuse_horizontal_lx);
  if (daylight_factors_apply(scene))
    for (const auto &g : r.grids) {
      const DaylightFactorSummary d = daylight_factors(g, scene.sky->diffuse_horizontal_lx);
      std::printf("daylight   %s: DF mean %.3g %%, median %.3g %%, min %.3g %%, %.0f %% of it at 2 %% or more\n",
                  g.name.c_str(), d.mean_percent, d.median_percent, d.min_percent, 100 * d.fraction_above);
    }
  std::printf("wrote      %s/{solution.vtp, solution.lwb, report.json, timings.json, grids/%s}\n", o.outdir.c_str(),
              daylight_factors_apply(scene) ? ", daylight_factors.csv" : "");
  return 0;
}

}  // namespace

namespace {

// The options `solve` and `daylight` share.
void add_solve_options(CLI::App *cmd, SolveOptions *o) {
  cmd->add_option("scene", o->scene, "Scene file (.json), or a model file as a scene (.obj, .hbjson, .gltf, .glb, .fbx, .dae, .3ds, .stl, .dxf)")->required();
  cmd->add_option("-o,--output", o->outdir, "Output folder")->capture_default_str();
  cmd->add_option("--method", o->method,
                  "auto (hierarchical past 1000 patches, else Gauss-Seidel), hierarchical, "
                  "gauss-seidel, jacobi, progressive, direct (Eigen LU; small systems)")
      ->check(CLI::IsMember({"auto", "hierarchical", "gauss-seidel", "jacobi", "progressive", "direct"}));
  cmd->add_option("--tolerance", o->tolerance,
                  "Stopping tolerance: relative residual (gathering) or unshot flux fraction (progressive)")
      ->check(CLI::Range(1e-12, 0.5));
  cmd->add_option("--rays", o->rays, "Visibility rays per patch pair (4-32 classic; default: scene or 16)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--seed", o->seed, "Sampling seed (default: scene or 1)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--memory-budget", o->memory_budget_gib,
                  "Memory budget of the dense matrix or of the hierarchical links, in GiB (default 2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--link-tolerance", o->link_tolerance,
                  "Hierarchical: the flux a link may carry wrongly, as a share of a mean patch's flux (default 0.03)")
      ->check(CLI::Range(1e-6, 10.0));
  cmd->add_option("--max-edge", o->max_edge_m, "Override the scene's maximum patch edge length (m)")
      ->check(CLI::PositiveNumber);
}

}  // namespace

Action add_solve_command(CLI::App &app) {
  auto o = std::make_shared<SolveOptions>();
  CLI::App *cmd = app.add_subcommand("solve", "Solve a scene's radiosity and write the solution to OUTDIR");
  add_solve_options(cmd, o.get());
  cmd->add_flag("--ambient", o->ambient, "Progressive refinement: add the ambient term (for previews)");
  return [o] { return run_solve(*o, false); };
}

Action add_daylight_command(CLI::App &app) {
  auto o = std::make_shared<SolveOptions>();
  CLI::App *cmd = app.add_subcommand(
      "daylight", "Solve a scene under a sky (its own, or --sky's) and write the solution and daylight factors to OUTDIR; with --epw, a year of climate-based daylight");
  add_solve_options(cmd, o.get());
  cmd->add_option("--sky", o->sky,
                  "overcast (CIE 1, the default), uniform, clear, clear-turbid, moon-spencer or cie-1 ... cie-15; "
                  "default: the scene's sky, else overcast");
  cmd->add_option("--sky-lx", o->sky_lx, "The sky's unobstructed horizontal illuminance (lx; default: scene's or 10000)")
      ->check(CLI::Range(1e-6, 2e5));
  cmd->add_option("--ground", o->ground, "Reflectance of the ground beyond the scene (default: scene's or 0.2)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--epw", o->epw,
                  "A year of weather (EnergyPlus .epw): hourly illuminance at every grid point under its Perez skies, "
                  "daylight autonomy, sDA and ASE (IES LM-83), by daylight coefficients");
  cmd->add_option("--blinds", o->blinds,
                  "With --epw: LM-83's operable blinds, closed in the hours when more than 2 % of a grid's points "
                  "get over 1000 lx of direct sun, as a neutral screen of this transmittance (0…1)")
      ->check(CLI::Range(0.0, 1.0));
  return [o] { return run_solve(*o, true); };
}

}  // namespace lw::app
