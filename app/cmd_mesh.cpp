// lightwell mesh SCENE -o patches.vtp: subdivide a scene into radiosity patches.
#include "commands.h"

#include "lightwell/meshing.h"
#include "lightwell/progress.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <memory>

namespace lw::app {

namespace {

struct MeshOptions {
  std::string scene, output = "patches.vtp";
  double max_edge_m = 0;
};

int run_mesh(const MeshOptions &o) {
  Scene scene = load_scene(o.scene);
  if (o.max_edge_m > 0) scene.meshing.max_edge_m = o.max_edge_m;
  for (const auto &w : scene.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  MeshingStats st;
  PatchMesh mesh;
  {
    Progress p("meshing", 1);
    mesh = mesh_scene(scene, &st);
    p.add();
  }
  for (const auto &w : st.warnings) std::fprintf(stderr, "lightwell: warning: %s\n", w.c_str());
  // Patches tile the input exactly; less area means input faces of one surface and material
  // that overlap in one plane, which the mesher covers once.
  if (st.patch_area_m2 < st.input_area_m2 * (1 - 1e-6))
    std::fprintf(stderr,
                 "lightwell: warning: the patches cover %.6g m² of the input faces' %.6g m²: faces of one "
                 "surface and material overlap, and are meshed once\n",
                 st.patch_area_m2, st.input_area_m2);
  // The output's folder is made only now, so that bad input leaves nothing behind.
  const std::filesystem::path folder = std::filesystem::path(o.output).parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder) &&
      !std::filesystem::create_directories(folder, ec))
    throw std::runtime_error("cannot write " + o.output + ": cannot create folder " + folder.string() +
                             (ec ? " (" + ec.message() + ")" : ""));
  write_patches_vtp(o.output, scene, mesh);
  std::printf("scene        %s\n", scene.name.c_str());
  std::printf("surfaces     %zu (%zu planar regions, %zu materials)\n", st.surfaces, st.regions,
              scene.materials.size());
  std::printf("patches      %zu (%zu vertices)\n", st.patches, st.vertices);
  std::printf("area         %.6g m² (input %.6g m²)\n", st.patch_area_m2, st.input_area_m2);
  std::printf("patch area   smallest %.4g m², largest %.4g m²\n", st.min_patch_area_m2, st.max_patch_area_m2);
  std::printf("longest edge %.4g m (target %.4g m)\n", st.max_edge_m, scene.meshing.max_edge_m);
  if (st.dropped_degenerate)
    std::printf("dropped      %zu degenerate input faces\n", st.dropped_degenerate);
  std::printf("wrote        %s\n", o.output.c_str());
  return 0;
}

}  // namespace

Action add_mesh_command(CLI::App &app) {
  auto o = std::make_shared<MeshOptions>();
  CLI::App *cmd = app.add_subcommand("mesh", "Subdivide a scene into radiosity patches and write them as VTK PolyData");
  cmd->add_option("scene", o->scene, "Scene file (.json), or a model file as a scene (.obj, .hbjson, .gltf, .glb, .fbx, .dae, .3ds, .stl, .dxf)")->required();
  cmd->add_option("-o,--output", o->output, "Output .vtp file (VTK XML PolyData, opens in ParaView)")
      ->capture_default_str();
  cmd->add_option("--max-edge", o->max_edge_m, "Override the scene's maximum patch edge length (m)")
      ->check(CLI::Validator(
          [](std::string &v) -> std::string {
            double x = 0;
            try {
              std::size_t used = 0;
              x = std::stod(v, &used);
              if (used != v.size()) return "expected a length in metres, got \"" + v + "\"";
            } catch (const std::exception &) {
              return "expected a length in metres, got \"" + v + "\"";
            }
            if (!(x > 0) || !std::isfinite(x)) return "the edge length must be positive and finite (m), got " + v;
            return "";
          },
          "LENGTH_M"));
  return [o] { return run_mesh(*o); };
}

}  // namespace lw::app
