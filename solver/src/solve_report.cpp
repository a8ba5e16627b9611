// report.json: what a solve did and found (docs/cli.md), for write_solution; and the sampling
// settings read back from it, for rendering a solved folder.
#include "lightwell/solve_job.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace lw {

using nlohmann::json;

std::string solution_report_json(const SolvedScene &s) {
  const Scene &scene = s.scene;
  const SolveSettings &st = s.settings;
  const MeshingStats &ms = s.meshing;
  const RadiositySolution &sol = s.solution;
  const PatchMesh &patches = s.patches();
  const std::vector<GridResult> &result_grids = s.grids;
  std::vector<DaylightFactorSummary> df;
  if (daylight_factors_apply(scene))
    for (const auto &g : result_grids) df.push_back(daylight_factors(g, scene.sky->diffuse_horizontal_lx));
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
  for (std::size_t gi = 0; gi < result_grids.size(); ++gi) {
    const GridResult &g = result_grids[gi];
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
    for (const auto &g : result_grids)
      if (g.cell_area_m2 > 0 && l < g.light_flux_lm.size())
        shares[g.name] = pl.flux_lm() > 0 ? g.light_flux_lm[l] / pl.flux_lm() : 0.0;
    e["direct_share_on_grids"] = shares;
    lights.push_back(e);
  }
  report["lights"] = lights;
  return report.dump(2) + "\n";
}

SolvedFiles read_solved(const std::string &folder_or_lwb) {
  namespace fs = std::filesystem;
  SolvedFiles out;
  std::error_code ec;
  const bool folder = fs::is_directory(folder_or_lwb, ec);
  out.lwb = folder ? (fs::path(folder_or_lwb) / "solution.lwb").string() : folder_or_lwb;
  if (folder && !fs::exists(out.lwb, ec))
    throw InputError(folder_or_lwb, "", "no solution.lwb in this folder: run `lightwell solve SCENE -o " + folder_or_lwb +
                                            "` first");
  out.baked = read_baked(out.lwb);
  std::ifstream in(fs::path(out.lwb).parent_path() / "report.json");
  if (!in) return out;
  try {
    const json r = json::parse(in);
    const auto &s = r.at("solver");
    if (s.contains("rays_per_pair")) out.form_factors.rays_per_pair = s.at("rays_per_pair").get<int>();
    if (s.contains("seed")) out.form_factors.seed = s.at("seed").get<std::uint64_t>();
  } catch (const std::exception &) {
    // An unreadable report leaves the defaults, which are the solver's defaults too.
  }
  return out;
}

}  // namespace lw
