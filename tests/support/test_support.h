// Shared by the meshing tests: temporary folders, running the lightwell binary, and the
// invariants every patch mesh must keep.
#pragma once

#include "keep_outputs.h"
#include "lightwell/meshing.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

namespace lwtest {

namespace fs = std::filesystem;

inline fs::path data_dir() { return fs::path(LIGHTWELL_DATA_DIR); }
inline fs::path cornell_scene() { return data_dir() / "cornell-box" / "scene.json"; }
inline fs::path office_scene() { return data_dir() / "office" / "scene.json"; }

// A fresh folder under the system's temporary directory, removed when the test ends.
class TempDir {
public:
  TempDir() {
    const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "-" + info->name() : "test";
    for (auto &c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("lightwell-" + name + "-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    keep_outputs(path_);  // for the suite's NaN/Inf scan
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir &) = delete;
  TempDir &operator=(const TempDir &) = delete;

  const fs::path &path() const { return path_; }
  fs::path operator/(const std::string &name) const { return path_ / name; }

  // Writes `text` to the file `name` in this folder and returns its path.
  fs::path write(const std::string &name, const std::string &text) const {
    const fs::path p = path_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p;
  }

  // The names of the files in this folder.
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto &e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

private:
  fs::path path_;
};

inline std::string read_file(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliResult {
  int status = -1;  // exit status; -1 if it did not exit normally
  std::string out, err;
};

// Runs the lightwell binary with `args` (already quoted as a shell needs), its standard
// output and error captured in files of `dir` that are removed again.
inline CliResult run_lightwell(const std::string &args, const TempDir &dir) {
  const fs::path out = dir / ".stdout", err = dir / ".stderr";
  const std::string cmd = "\"" + std::string(LIGHTWELL_BINARY) + "\" " + args + " >\"" + out.string() +
                          "\" 2>\"" + err.string() + "\"";
  const int rc = std::system(cmd.c_str());
  CliResult r;
  r.status = (rc != -1 && WIFEXITED(rc)) ? WEXITSTATUS(rc) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

inline std::string quoted(const fs::path &p) { return "\"" + p.string() + "\""; }

inline double longest_edge(const lw::Patch &p) {
  return std::max({(p.v[1] - p.v[0]).norm(), (p.v[2] - p.v[1]).norm(), (p.v[0] - p.v[2]).norm()});
}

// Patch area per surface name (m²).
inline std::map<std::string, double> area_by_surface(const lw::Scene &scene, const lw::PatchMesh &mesh) {
  std::map<std::string, double> a;
  for (const auto &p : mesh.patches()) a[scene.surfaces[p.surface].name] += p.area_m2;
  return a;
}

// Input-triangle area per surface name (m²), as loaded.
inline std::map<std::string, double> input_area_by_surface(const lw::Scene &scene) {
  std::map<std::string, double> a;
  for (const auto &t : scene.triangles)
    a[scene.surfaces[t.surface].name] += t.area_m2();
  return a;
}

// The invariants of a patch mesh: the flat patch list mirrors the OpenMesh faces and their
// properties, every vertex belongs to a patch, and a vertex is shared only by patches of one
// region (hence of one surface and one material): the check walks OpenMesh's vertex-face
// adjacency.
inline void expect_mesh_invariants(const lw::PatchMesh &pm) {
  const lw::OMesh &m = pm.mesh();
  const lw::PatchProperties &h = pm.properties();
  ASSERT_EQ(m.n_faces(), pm.size());
  for (auto f : m.faces()) {
    const lw::Patch &p = pm[std::size_t(f.idx())];
    int k = 0;
    for (auto v : m.fv_range(f)) {
      const auto &q = m.point(v);
      ASSERT_LT(k, 3);
      EXPECT_EQ(lw::Vec3(q[0], q[1], q[2]), p.v[k]) << "patch " << f.idx() << " corner " << k;
      EXPECT_EQ(v.idx(), p.vertex[k]) << "patch " << f.idx() << " corner " << k;
      ++k;
    }
    EXPECT_EQ(m.property(h.surface, f), p.surface);
    EXPECT_EQ(m.property(h.material, f), p.material);
    EXPECT_EQ(m.property(h.region, f), p.region);
    EXPECT_DOUBLE_EQ(m.property(h.area_m2, f), p.area_m2);
    EXPECT_GT(p.area_m2, 0);
    EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.area_m2, 0.5 * (p.v[1] - p.v[0]).cross(p.v[2] - p.v[0]).norm(), 1e-15);
  }
  std::size_t shared = 0;
  for (auto v : m.vertices()) {
    int region = -1, surface = -1, material = -1, faces = 0;
    for (auto f : m.vf_range(v)) {
      const int r = m.property(h.region, f), s = m.property(h.surface, f), mat = m.property(h.material, f);
      if (faces++ == 0) {
        region = r;
        surface = s;
        material = mat;
        continue;
      }
      EXPECT_EQ(r, region) << "vertex " << v.idx() << " is shared by two regions";
      EXPECT_EQ(s, surface) << "vertex " << v.idx() << " is shared by two surfaces";
      EXPECT_EQ(mat, material) << "vertex " << v.idx() << " is shared by two materials";
    }
    EXPECT_GT(faces, 0) << "vertex " << v.idx() << " belongs to no patch";
    if (faces > 1) ++shared;
  }
  // Within a region vertices are shared: the mesh is not a soup of loose triangles.
  if (pm.size() > 1) {
    EXPECT_GT(shared, 0u);
  }
}

}  // namespace lwtest
