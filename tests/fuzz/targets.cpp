// The fuzz targets, one per reader of outside bytes. Each writes the bytes where lightwell
// would find them and reads them through the public entry point a user's file goes through.
#include "fuzz_target.h"

#include "../../app/batch.h"
#include "lightwell/meshing.h"
#include "lightwell/photometry.h"
#include "lightwell/radiosity.h"
#include "lightwell/scene.h"
#include "lightwell/weather.h"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read_data(const std::string &rel) {
  std::ifstream in(fs::path(LIGHTWELL_DATA_DIR) / rel, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The bundled scenes' geometry and luminaires beside the fuzzed file, so that a fuzzed scene
// or manifest that names them reaches past its first reference (the seeds do: the bundled
// scene.json files, and manifests of them).
void write_companions() {
  static const bool done = [] {
    fs::create_directories(lwfuzz::scratch() / "luminaires");
    for (const char *f : {"office/office.obj", "office/office.mtl", "cornell-box/cornell_box.obj",
                          "cornell-box/cornell_box.mtl", "cie171-tc58/cube.obj", "cie171-tc58/cube.mtl",
                          "cornell-box-specular/cornell_box_specular.mtl", "single-family-home/model.mtl"})
      lwfuzz::write(fs::path(f).filename().string(), read_data(f));
    lwfuzz::write("luminaires/panel.ldt", read_data("office/luminaires/panel.ldt"));
    lwfuzz::write("office.json", read_data("office/scene.json"));
    lwfuzz::write("cornell.json", read_data("cornell-box/scene.json"));
    return true;
  }();
  (void)done;
}

// Loads a scene, and meshes it when it is small: the meshing of whatever geometry a file can
// describe (slivers, fans, huge and tiny faces) is part of reading it.
void load_and_mesh(const fs::path &path) {
  const lw::Scene scene = lw::load_scene(path);
  if (lw::estimate_patches(scene) < 2000) (void)lw::mesh_scene(scene);
}

}  // namespace

// An OBJ beside the bundled scenes' MTL files, which the seeds name.
LW_FUZZ_TARGET(obj) {
  write_companions();
  load_and_mesh(lwfuzz::write("model.obj", bytes));
}

// An MTL behind a fixed OBJ (a pyramid) whose five faces use the first five materials the
// bytes define (or fewer, repeated), so that every material read is also used.
LW_FUZZ_TARGET(mtl) {
  lwfuzz::write("fuzz.mtl", bytes);
  std::vector<std::string> names;
  std::istringstream lines{std::string(bytes)};
  for (std::string line; names.size() < 5 && std::getline(lines, line);) {
    std::istringstream words(line);
    std::string key, name;
    if (words >> key >> name && key == "newmtl") names.push_back(name);
  }
  std::string obj = "mtllib fuzz.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n";
  const char *faces[] = {"1 4 3 2", "1 2 5", "2 3 5", "3 4 5", "4 1 5"};
  for (std::size_t i = 0; i < 5; ++i)
    obj += (names.empty() ? "" : "usemtl " + names[i % names.size()] + "\n") + "f " + faces[i] + "\n";
  load_and_mesh(lwfuzz::write("model.obj", obj));
}

// PLY and OFF come through a scene, which gives them their material (OpenMesh reads them).
void polygon_file(const std::string &name, std::string_view bytes) {
  lwfuzz::write(name, bytes);
  load_and_mesh(lwfuzz::write(
      "scene.json", R"({"geometry": [{"file": ")" + name + R"(", "material": "white"}],
                       "materials": {"white": {"diffuse": 0.5}, "lamp": {"emission_lm_m2": 100}},
                       "meshing": {"max_edge_m": 0.5}})"));
}
LW_FUZZ_TARGET(ply) { polygon_file("model.ply", bytes); }
LW_FUZZ_TARGET(off) { polygon_file("model.off", bytes); }

LW_FUZZ_TARGET(hbjson) { load_and_mesh(lwfuzz::write("model.hbjson", bytes)); }

// glTF as text, or as a binary .glb when the bytes start with its magic.
LW_FUZZ_TARGET(gltf) {
  const bool glb = bytes.substr(0, 4) == "glTF";
  load_and_mesh(lwfuzz::write(glb ? "model.glb" : "model.gltf", bytes));
}

LW_FUZZ_TARGET(scene) {
  write_companions();
  load_and_mesh(lwfuzz::write("scene.json", bytes));
}

// A batch manifest: its jobs, each resolved (the scene read, its overrides applied, every
// file hashed), as `lightwell batch` does before it solves anything.
LW_FUZZ_TARGET(manifest) {
  write_companions();
  const fs::path file = lwfuzz::write("manifest.json", bytes);
  for (const auto &job : lw::app::batch::expand_inputs({file.string()}, false)) {
    try {
      (void)lw::app::batch::resolve(job);
    } catch (const lw::InputError &) {
      // One job's fault fails that job alone; the batch goes on with the others.
    }
  }
}

LW_FUZZ_TARGET(lwb) { (void)lw::read_baked(lwfuzz::write("solution.lwb", bytes).string()); }

// An IES file, beside the tilt file that a seed names (TILT=lamb.tilt).
LW_FUZZ_TARGET(ies) {
  static const bool tilt = [] {
    std::ifstream in(fs::path(LIGHTWELL_SOURCE_DIR) / "tests/reference/photometry/analytic/lamb.tilt");
    std::ostringstream ss;
    ss << in.rdbuf();
    lwfuzz::write("lamb.tilt", ss.str());
    return true;
  }();
  (void)tilt;
  (void)lw::read_ies(std::string(bytes), "fuzz.ies", lwfuzz::scratch());
}
LW_FUZZ_TARGET(ldt) { (void)lw::read_ldt(std::string(bytes), "fuzz.ldt"); }

LW_FUZZ_TARGET(epw) { (void)lw::read_epw(lwfuzz::write("weather.epw", bytes).string()); }
