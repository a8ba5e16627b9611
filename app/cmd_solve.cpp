// lightwell solve SCENE -o OUTDIR: the main job (lightwell/solve_job.h), and lightwell
// daylight, which solves under a sky or through a year of weather: options and messages.
#include "commands.h"

#include "lightwell/plan.h"

#include "lightwell/annual.h"
#include "lightwell/daylight.h"
#include "lightwell/radiosity.h"
#include "lightwell/solve_job.h"

#include <cstdio>
#include <memory>

namespace lw::app {

namespace {

struct SolveOptions {
  std::string scene, outdir = "out";
  std::string method;
  double tolerance = 0, memory_budget_gib = 0, max_edge_m = 0, link_tolerance = 0;
  int rays = 0;
  long long seed = -1;
  bool ambient = false;
  bool plot = false;  // isolux plans of every grid (plan.h) beside the grids' CSV
  // lightwell daylight: the sky to solve under, or a year of weather.
  std::string sky, epw;
  double sky_lx = 0, ground = -1;
  double blinds = -1;  // with --epw: the closed blinds' transmittance; < 0: no blinds
};

// The scene's solver settings with the command line's over them; `--method` only if
// `with_method` (its tolerance then goes to the method's own).
SolveSettings solve_settings(const SolveOptions &o, const Scene &scene, bool with_method) {
  SolveOverrides v;
  if (with_method && !o.method.empty()) v.method = o.method;
  if (o.tolerance > 0) v.tolerance = o.tolerance;
  if (o.memory_budget_gib > 0) v.memory_budget_gib = o.memory_budget_gib;
  if (o.link_tolerance > 0) v.link_tolerance = o.link_tolerance;
  if (o.rays > 0) v.rays_per_pair = o.rays;
  if (o.seed >= 0) v.seed = std::uint64_t(o.seed);
  v.ambient = o.ambient;
  return solve_settings_of(scene, v);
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
  const SolveSettings st = solve_settings(o, scene, true);

  const SolvedScene r = solve_to(scene, st, o.outdir);
  const auto &sol = r.solution;
  for (const auto &w : r.meshing.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  for (const auto &w : sol.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  std::printf("scene      %s: %zu patches\n", scene.name.c_str(), r.meshing.patches);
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
  if (o.plot && !r.grids.empty())
    for (const std::string &f : plot_solved(o.outdir, "", "")) std::printf("wrote      %s\n", f.c_str());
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
  cmd->add_flag("--plot", o->plot,
                "Also draw each grid's isolux plan, OUTDIR/grids/NAME.plan.png and .svg (as `lightwell plot`)");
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
