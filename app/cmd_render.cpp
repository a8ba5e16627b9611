// lightwell render OUTDIR|SCENE -o IMAGE.exr|IMAGE.png: the final ray-traced pass over a
// baked solution (docs/render.md). Given a scene file it solves first.
#include "commands.h"

#include "lightwell/render.h"
#include "lightwell/solve_job.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>

namespace lw::app {

namespace fs = std::filesystem;

namespace {

struct RenderOptions {
  std::string input, view, solve_dir;
  std::vector<std::string> outputs;
  int spp = 0, max_depth = 5, adaptive_depth = 3;
  bool adaptive = false, final_gather = false;
  double adaptive_threshold = 0.1;
  std::string exposure = "auto", false_color;
  std::vector<int> size;
};

std::string lower_ext(const std::string &path) {
  std::string e = fs::path(path).extension().string();
  for (char &c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

fs::path make_temp_dir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path p = fs::temp_directory_path() /
                       ("lightwell-render-" + std::to_string(getpid()) + "-" + std::to_string(rd() % 1000000));
    if (fs::create_directory(p)) return p;
  }
  throw std::runtime_error("cannot create a temporary folder for the solve");
}

int run_render(const RenderOptions &o) {
  // Where the baked solution comes from: OUTDIR, a .lwb file, or a scene to solve first.
  BakedSolution baked;
  FormFactorSettings solve_ff;
  std::string source;
  if (fs::is_directory(o.input) || lower_ext(o.input) == ".lwb") {
    SolvedFiles solved = read_solved(o.input);
    source = solved.lwb;
    baked = std::move(solved.baked);
    solve_ff = solved.form_factors;
  } else {
    Scene scene = load_scene(o.input);
    for (const auto &w : scene.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
    const SolveSettings st = solve_settings_of(scene);
    const bool temp = o.solve_dir.empty();
    const fs::path dir = temp ? make_temp_dir() : fs::path(o.solve_dir);
    try {
      const SolvedScene r = solve_to(scene, st, dir.string());
      std::printf("solved     %s: %zu patches, %s, %d %s, residual %.3g%s%s\n", scene.name.c_str(), r.meshing.patches,
                  method_name(r.solution.method), r.solution.iterations,
                  r.solution.method == SolveMethod::Progressive ? "shots" : "sweeps", r.solution.residual,
                  temp ? "" : " -> ", temp ? "" : dir.string().c_str());
      baked = read_baked((dir / "solution.lwb").string());
    } catch (...) {
      if (temp) fs::remove_all(dir);
      throw;
    }
    if (temp) fs::remove_all(dir);
    source = o.input;
    solve_ff = st.form_factors;
  }

  const Renderer renderer(std::move(baked), solve_ff);
  const View &view = renderer.view(o.view);
  RenderSettings rs;
  if (o.size.size() == 2) {
    rs.width = o.size[0];
    rs.height = o.size[1];
  }
  rs.spp = o.spp;
  rs.adaptive = o.adaptive;
  rs.adaptive_depth = o.adaptive_depth;
  rs.adaptive_threshold = o.adaptive_threshold;
  rs.max_depth = o.max_depth;
  rs.diffuse = o.final_gather ? DiffuseMode::FinalGather : DiffuseMode::Interpolated;
  rs.illuminance = o.false_color == "lux";

  const RenderResult res = renderer.render(view, rs);
  const char *mode_text = o.final_gather
                              ? "final gather: direct light recomputed per sample with shadow rays, plus the baked indirect part"
                              : "interpolated: the baked vertex radiosities, B/pi";
  char sampling[96];
  if (o.adaptive)
    std::snprintf(sampling, sizeof sampling, "adaptive subsampling (depth %d, threshold %g)", o.adaptive_depth,
                  o.adaptive_threshold);
  else
    std::snprintf(sampling, sizeof sampling, "stratified, %d spp", res.spp);
  std::printf("scene      %s: %zu patches, %zu emitter patches, %zu point sources (%s)\n",
              renderer.baked().scene_name.c_str(), renderer.baked().faces.size(),
              std::size_t(std::count_if(renderer.baked().face_emission.begin(), renderer.baked().face_emission.end(),
                                        [](const Rgb &e) { return e.maxCoeff() > 0; })),
              renderer.baked().lights.size(), source.c_str());
  std::printf("view       %s: %d x %d, %s, max depth %d\n", view.name.c_str(), res.width, res.height, sampling,
              o.max_depth);
  std::printf("mode       %s\n", mode_text);
  const RenderStats &st = res.stats;
  std::printf("rays       %llu primary, %llu secondary, %llu shadow in %.2f s: %.2f M rays/s%s\n",
              (unsigned long long)st.samples, (unsigned long long)st.secondary_rays, (unsigned long long)st.shadow_rays,
              st.seconds, st.seconds > 0 ? 1e-6 * double(st.rays()) / st.seconds : 0.0,
              st.prepare_seconds > 0.05 ? (" (+" + std::to_string(st.prepare_seconds).substr(0, 4) + " s set-up)").c_str()
                                        : "");

  ImageAttributes common = {{"lightwell:scene", renderer.baked().scene_name},
                            {"lightwell:view", view.name},
                            {"lightwell:mode", diffuse_mode_name(rs.diffuse)},
                            {"lightwell:sampling", sampling},
                            {"lightwell:max_depth", std::to_string(o.max_depth)},
                            {"lightwell:source", source}};
  // Display: exposure (EV100) from the option or the log-average luminance.
  const double log_avg = log_average_luminance(res.radiance);
  double ev = 0;
  const bool auto_ev = o.exposure == "auto";
  ev = auto_ev ? ev100_for_luminance(log_avg) : std::stod(o.exposure);
  Image values;
  FalseColorScale scale;
  if (!o.false_color.empty()) {
    if (o.false_color == "lux") {
      values = res.illuminance;
    } else {
      values = Image(res.width, res.height, 1);
      for (int y = 0; y < res.height; ++y)
        for (int x = 0; x < res.width; ++x)
          values.at(x, y, 0) = float(luminance_y(
              Rgb(res.radiance.at(x, y, 0), res.radiance.at(x, y, 1), res.radiance.at(x, y, 2))));
    }
    scale = false_color_scale(values, o.false_color == "lux" ? "lx" : "cd/m2");
  }
  bool any_display = false;
  for (const std::string &out : o.outputs) any_display |= lower_ext(out) != ".exr";
  if (any_display && o.false_color.empty())
    std::printf("exposure   EV100 %.2f%s\n", ev,
                auto_ev ? (" (auto: log-average luminance " + std::to_string(log_avg) + " cd/m2)").c_str() : "");
  if (!o.false_color.empty())
    std::printf("false      %s %s: %g .. %g, %zu bands, log scale (steps 1, 1.5, 2, 3, 5, 7)\n",
                o.false_color == "lux" ? "illuminance at the first diffuse hit," : "luminance,", scale.unit.c_str(),
                scale.bounds.front(), scale.bounds.back(), scale.bounds.size() - 1);

  for (const std::string &out : o.outputs) {
    ImageAttributes attrs = common;
    if (lower_ext(out) == ".exr") {
      attrs["lightwell:units"] = "cd/m2 per channel: linear Rec.709 radiance (Y = 0.2126 R + 0.7152 G + 0.0722 B)";
      Image img = res.radiance;
      if (o.false_color == "lux") {  // the illuminance goes along as a fourth channel
        img = Image(res.width, res.height, 4);
        img.channel_names = {"R", "G", "B", "E_lx"};
        for (int y = 0; y < res.height; ++y)
          for (int x = 0; x < res.width; ++x) {
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = res.radiance.at(x, y, c);
            img.at(x, y, 3) = res.illuminance.at(x, y, 0);
          }
        attrs["lightwell:E_lx"] = "illuminance at the first diffuse hit (lx)";
      }
      write_exr(out, img, attrs);
      std::printf("wrote      %s (linear radiance, cd/m2 per channel; %s)\n", out.c_str(), diffuse_mode_name(rs.diffuse));
    } else if (!o.false_color.empty()) {
      attrs["lightwell:false_color"] = scale.unit + ", log scale, " + std::to_string(scale.bounds.front()) + " to " +
                                       std::to_string(scale.bounds.back());
      write_display_image(out, false_color(values, scale), attrs);
      std::printf("wrote      %s (false colour, %s; %s)\n", out.c_str(), scale.unit.c_str(), diffuse_mode_name(rs.diffuse));
    } else {
      attrs["lightwell:exposure_ev100"] = std::to_string(ev);
      attrs["lightwell:tone_map"] = "saturation-based exposure (1.2 * 2^EV100 cd/m2 is white), clipped, sRGB";
      write_display_image(out, tone_map(res.radiance, ev), attrs);
      std::printf("wrote      %s (sRGB, EV100 %.2f; %s)\n", out.c_str(), ev, diffuse_mode_name(rs.diffuse));
    }
  }
  return 0;
}

}  // namespace

Action add_render_command(CLI::App &app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App *cmd = app.add_subcommand(
      "render", "Ray-trace a view over a baked solution (OUTDIR of `solve`), or solve a scene first, to EXR/PNG");
  cmd->add_option("input", o->input, "OUTDIR with solution.lwb, a .lwb file, or a scene file (solved first)")
      ->required();
  cmd->add_option("-o,--output", o->outputs,
                  "Output image(s): .exr (linear radiance, cd/m2 per channel) or .png (tone-mapped sRGB, or false "
                  "colour); may be given more than once")
      ->required()
      ->check([](const std::string &p) {
        const std::string e = lower_ext(p);
        return e == ".exr" || e == ".png" ? std::string() : "output must end in .exr or .png: " + p;
      });
  cmd->add_option("--view", o->view, "The scene view to render (default: the first)");
  cmd->add_option("--spp", o->spp, "Samples per pixel, stratified (default: the view's)")->check(CLI::Range(1, 65536));
  cmd->add_flag("--adaptive", o->adaptive,
                "Adaptive subsampling: trace pixel corners, subdivide where they differ (instead of --spp)");
  cmd->add_option("--adaptive-depth", o->adaptive_depth, "Adaptive: most subdivisions of a pixel")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  cmd->add_option("--adaptive-threshold", o->adaptive_threshold,
                  "Adaptive: corner contrast |a-b|/(a+b) above which a square is split")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  cmd->add_flag("--final-gather", o->final_gather,
                "Recompute direct light per sample (shadow rays) instead of reading it from the mesh");
  cmd->add_option("--exposure", o->exposure, "PNG exposure: EV100, or auto (from the log-average luminance)")
      ->check([](const std::string &s) {
        if (s == "auto") return std::string();
        try {
          std::size_t used = 0;
          const double v = std::stod(s, &used);
          if (used == s.size() && std::isfinite(v)) return std::string();
        } catch (const std::exception &) {
        }
        return "--exposure must be a number (EV100) or auto: " + s;
      })
      ->capture_default_str();
  cmd->add_option("--false-color", o->false_color,
                  "PNG as false colour with a legend: cd (luminance, cd/m2) or lux (illuminance, lx)")
      ->check(CLI::IsMember({"lux", "cd"}));
  cmd->add_option("--max-depth", o->max_depth, "Ray-tree depth (the primary ray is 1)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--size", o->size, "Image size W H (default: the view's)")->expected(2)->check(CLI::Range(1, 16384));
  cmd->add_option("--solve-dir", o->solve_dir, "Given a scene: keep the solve's outputs in this folder");
  return [o] { return run_render(*o); };
}

}  // namespace lw::app
