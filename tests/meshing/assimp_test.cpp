// Geometry read through Assimp (meshing/src/assimp_io.cpp), loaded through lw::load_scene.
// The fixtures are in tests/meshing/assimp/. make_fixtures.py writes them, and its
// docstring gives their geometry. box.gltf, box.glb and box.dae hold the same 2 × 3 × 4 m
// room and 0.5 × 0.5 m ceiling panel as box.obj, under nested node transforms; box.dae is
// in centimetres and z up. Each must load to the OBJ's surfaces, areas and bounds.
// quad_cm.fbx checks FBX's unit.
#include "lightwell/scene.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#ifndef LIGHTWELL_ASSIMP_FIXTURES
#error "LIGHTWELL_ASSIMP_FIXTURES must name the folder tests/meshing/assimp"
#endif

namespace {

namespace fs = std::filesystem;
using lw::Vec3;
using lwtest::TempDir;

fs::path fixture(const std::string &name) { return fs::path(LIGHTWELL_ASSIMP_FIXTURES) / name; }

// A scene of one geometry entry: {"file": <absolute path>, <entry fields>}, plus <top>.
lw::Scene load(const TempDir &dir, const fs::path &file, const std::string &entry = "",
               const std::string &top = "") {
  const std::string json = R"({ "geometry": [ { "file": )" + lwtest::quoted(file) +
                           (entry.empty() ? "" : ", " + entry) + " } ]" + (top.empty() ? "" : ", " + top) + " }";
  return lw::load_scene(dir.write("scene.json", json));
}

struct Summary {
  double area_m2 = 0;                       // sum of the triangles' areas (m²)
  std::map<std::string, double> by_surface;  // m² per surface name
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);  // bounds of all corners (m)
};

Summary summarise(const lw::Scene &s) {
  Summary out;
  out.by_surface = lwtest::input_area_by_surface(s);
  for (const auto &[name, a] : out.by_surface) out.area_m2 += a;
  for (const auto &t : s.triangles)
    for (const Vec3 &p : t.p) {
      out.lo = out.lo.cwiseMin(p);
      out.hi = out.hi.cwiseMax(p);
    }
  return out;
}

// `got` against the OBJ's `want`: areas to `rel` (relative), bounds to `abs_m` (m).
void expect_same_geometry(const Summary &got, const Summary &want, double rel, double abs_m) {
  EXPECT_NEAR(got.area_m2, want.area_m2, rel * want.area_m2);
  ASSERT_EQ(got.by_surface.size(), want.by_surface.size());
  for (const auto &[name, a] : want.by_surface) {
    ASSERT_TRUE(got.by_surface.count(name)) << "no surface " << name;
    EXPECT_NEAR(got.by_surface.at(name), a, rel * a) << name;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(got.lo[k], want.lo[k], abs_m) << "min, axis " << k;
    EXPECT_NEAR(got.hi[k], want.hi[k], abs_m) << "max, axis " << k;
  }
}

const lw::Material &material(const lw::Scene &s, const std::string &name) {
  const int id = s.find_material(name);
  EXPECT_GE(id, 0) << "no material " << name;
  return s.materials.at(std::max(id, 0));
}

// Every face's front faces into the room (centre (12, 1.5, -6) m), and the panel's faces
// down: the node transforms, the unit and the up axis keep the file's winding.
void expect_fronts_inward(const lw::Scene &s) {
  const Vec3 centre(12, 1.5, -6);
  for (const auto &t : s.triangles) {
    const Vec3 n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
    const Vec3 mid = (t.p[0] + t.p[1] + t.p[2]) / 3;
    if (s.surfaces[t.surface].name == "panel") {
      EXPECT_NEAR(n.y(), -1, 1e-6);
    } else {
      EXPECT_GT(n.dot(centre - mid), 0) << "a room face at " << mid.transpose() << " faces out";
    }
  }
}

// The known answer, independent of the OBJ reader (make_fixtures.py's docstring).
TEST(AssimpFixtures, ObjHoldsTheDocumentedGeometry) {
  const Summary obj = summarise(lw::load_scene(fixture("box.obj")));
  EXPECT_NEAR(obj.area_m2, 52.25, 1e-12);
  EXPECT_NEAR(obj.by_surface.at("room"), 52, 1e-12);
  EXPECT_NEAR(obj.by_surface.at("panel"), 0.25, 1e-12);
  EXPECT_EQ(obj.lo, Vec3(10, 0, -7));
  EXPECT_EQ(obj.hi, Vec3(14, 3, -5));
}

// glTF and binary glTF are metres, y up: the node tree (a translation, a rotation matrix, a
// translation with scale 2) gives box.obj's coordinates exactly (every number of the
// fixture is exact in float).
TEST(AssimpGeometry, GltfAndGlbMatchTheObj) {
  TempDir dir;
  const Summary obj = summarise(lw::load_scene(fixture("box.obj")));
  for (const char *name : {"box.gltf", "box.glb"}) {
    SCOPED_TRACE(name);
    const lw::Scene s = load(dir, fixture(name));
    EXPECT_EQ(s.triangles.size(), 14u);
    EXPECT_EQ(s.dropped_degenerate, 0u);
    expect_same_geometry(summarise(s), obj, 1e-9, 1e-9);
    expect_fronts_inward(s);
    for (const auto &surf : s.surfaces) EXPECT_EQ(fs::path(surf.file), fixture(name));
  }
}

// COLLADA in centimetres (<unit meter="0.01">), z up: Assimp scales it to metres and turns
// it to y up, (x, y, z)_file -> (x, z, -y) / 100, so it matches box.obj with no further
// rotation. Its quads go through the polygon path. Assimp holds 0.01 as a float
// (0.0099999998), hence the tolerance: 2e-8 relative, so under 1e-6 m at 14 m.
TEST(AssimpGeometry, ColladaInCentimetresZUpComesInMetresYUp) {
  TempDir dir;
  const Summary obj = summarise(lw::load_scene(fixture("box.obj")));
  const lw::Scene s = load(dir, fixture("box.dae"));
  EXPECT_EQ(s.triangles.size(), 14u);
  expect_same_geometry(summarise(s), obj, 1e-7, 1e-6);
  expect_fronts_inward(s);
  // The panel's plane: 287.5 cm on the file's z axis is 2.875 m on the scene's y.
  for (const auto &t : s.triangles) {
    if (s.surfaces[t.surface].name != "panel") continue;
    for (const Vec3 &p : t.p) EXPECT_NEAR(p.y(), 2.875, 1e-6);
  }
}

// FBX: Assimp 5.2 leaves the vertices in the file's unit (here UnitScaleFactor 1, cm) and
// the reader scales by UnitScaleFactor / 100 m per unit.
TEST(AssimpGeometry, FbxUnitScaleFactorGivesMetres) {
  TempDir dir;
  const lw::Scene s = load(dir, fixture("quad_cm.fbx"), R"("emission_scale_lm_m2": 50)");
  const Summary sum = summarise(s);
  EXPECT_NEAR(sum.area_m2, 2, 1e-12);
  EXPECT_NEAR((sum.lo - Vec3(3, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((sum.hi - Vec3(4, 2, 0)).norm(), 0, 1e-12);
  ASSERT_EQ(s.surfaces.size(), 1u);
  EXPECT_EQ(s.surfaces[0].name, "quad");
  const lw::Material &m = material(s, "fbxmat");
  EXPECT_NEAR(m.diffuse[0], 0.6, 1e-6);
  EXPECT_NEAR(m.diffuse[1], 0.5, 1e-6);
  EXPECT_NEAR(m.diffuse[2], 0.4, 1e-6);
  // EmissiveColor 1 × EmissiveFactor 2 × 50 lm/m².
  EXPECT_DOUBLE_EQ(m.emission_lm_m2[1], 100);
  for (const auto &t : s.triangles) EXPECT_GT((t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).z(), 0);
}

TEST(AssimpGeometry, EntryTransformAppliesAfterTheFileNodes) {
  TempDir dir;
  const Summary s = summarise(load(dir, fixture("box.gltf"), R"("scale": 2, "translate_m": [-20, 1, 0])"));
  EXPECT_NEAR(s.area_m2, 4 * 52.25, 1e-9);
  EXPECT_NEAR((s.lo - Vec3(0, 1, -14)).norm(), 0, 1e-9);
  EXPECT_NEAR((s.hi - Vec3(8, 7, -10)).norm(), 0, 1e-9);
}

TEST(AssimpMaterials, BaseAndDiffuseColours) {
  TempDir dir;
  for (const char *name : {"box.gltf", "box.glb", "box.dae"}) {
    SCOPED_TRACE(name);
    const lw::Scene s = load(dir, fixture(name));
    // Only the materials faces use (not Assimp's default material).
    EXPECT_EQ(s.materials.size(), 2u);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(material(s, "white").diffuse[c], 0.7, 1e-6);  // floats in Assimp
      EXPECT_NEAR(material(s, "lamp").diffuse[c], 0.8, 1e-6);
    }
    for (const auto &t : s.triangles)
      EXPECT_EQ(s.materials[t.material].name, s.surfaces[t.surface].name == "room" ? "white" : "lamp");
  }
}

// An emissive colour has no photometric unit: without "emission_scale_lm_m2" it is ignored
// with a warning; with it, the exitance is colour × scale (lm/m²).
TEST(AssimpMaterials, EmissionNeedsAScale) {
  TempDir dir;
  for (const char *name : {"box.gltf", "box.dae"}) {
    SCOPED_TRACE(name);
    const lw::Scene plain = load(dir, fixture(name));
    EXPECT_FALSE(material(plain, "lamp").emissive());
    const bool warned = std::any_of(plain.warnings.begin(), plain.warnings.end(), [](const std::string &w) {
      return w.find("emission_scale_lm_m2") != std::string::npos && w.find("\"lamp\"") != std::string::npos;
    });
    EXPECT_TRUE(warned) << "no warning that the emissive colours were ignored";

    const lw::Scene lit = load(dir, fixture(name), R"("emission_scale_lm_m2": 100)");
    for (int c = 0; c < 3; ++c) {
      EXPECT_DOUBLE_EQ(material(lit, "lamp").emission_lm_m2[c], 100);
      EXPECT_EQ(material(lit, "white").emission_lm_m2[c], 0);
    }
    for (const auto &w : lit.warnings) EXPECT_EQ(w.find("emission_scale_lm_m2"), std::string::npos) << w;
  }
}

TEST(AssimpMaterials, EntryMaterialAndSurfaceApplyToEveryFace) {
  TempDir dir;
  const lw::Scene s =
      load(dir, fixture("box.glb"), R"("material": "grey", "surface": "model")", R"("materials": {"grey": {}})");
  ASSERT_EQ(s.triangles.size(), 14u);
  for (const auto &t : s.triangles) {
    EXPECT_EQ(s.materials[t.material].name, "grey");
    EXPECT_EQ(s.surfaces[t.surface].name, "model");
  }
  EXPECT_LT(s.find_material("white"), 0);  // the file's own materials are not defined
}

// Bad files: one lw::InputError naming the fixture, with a readable reason.
struct BadFile {
  const char *file;
  const char *where;   // InputError::where(), exactly
  const char *reason;  // a part of InputError::reason()
};

void PrintTo(const BadFile &c, std::ostream *os) { *os << c.file; }

class AssimpBadInput : public ::testing::TestWithParam<BadFile> {};

TEST_P(AssimpBadInput, IsAnInputErrorNamingTheFile) {
  TempDir dir;
  const BadFile c = GetParam();
  try {
    load(dir, fixture(c.file));
    ADD_FAILURE() << "no error for " << c.file;
  } catch (const lw::InputError &e) {
    EXPECT_EQ(fs::path(e.file()), fixture(c.file));
    EXPECT_EQ(e.where(), c.where);
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.file), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, AssimpBadInput,
    ::testing::Values(
        // Assimp's glTF importer: "GLTF: Accessor with offset/length (0/3200) is out of range."
        BadFile{"broken.gltf", "", "out of range"},
        // Assimp declines it ("No suitable reader"); the reader finds the JSON error: the
        // comma after "asset" is missing, so the parser stops at the end of "scene" (line 6).
        BadFile{"malformed.gltf", "line 6, column 8", "malformed JSON"},
        BadFile{"truncated.glb", "", "truncated binary glTF"}),
    [](const ::testing::TestParamInfo<BadFile> &info) {
      std::string n = info.param.file;
      std::replace(n.begin(), n.end(), '.', '_');
      return n;
    });

}  // namespace
