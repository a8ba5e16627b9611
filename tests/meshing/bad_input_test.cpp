// Bad input: every case gives one clear error that names the file, the place in it (a line,
// or a JSON path) and what is wrong; through the library as lw::InputError, and through
// `lightwell mesh` as a non-zero exit, the message on standard error, and no output file.
#include "lightwell/meshing.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace {

using lwtest::TempDir;

struct BadCase {
  std::string name;
  std::vector<std::pair<std::string, std::string>> files;  // written into the test's folder
  std::string load;                 // the file given to load_scene and to `lightwell mesh`
  std::string error_file;           // the file the error names (file name only)
  std::string where;                // InputError::where(), exactly
  std::vector<std::string> reason;  // what InputError::reason() must say
};

std::ostream &operator<<(std::ostream &os, const BadCase &c) { return os << c.name; }

const char *kMtl = "newmtl white\nKd 0.7 0.7 0.7\n";
// A 1 m² wall of material "white" in group "wall"; its face is on line 7.
const char *kObj = "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng wall\nusemtl white\nf 1 2 3 4\n";

// A case whose scene.json holds `json`, beside good.obj and good.mtl.
BadCase json_case(std::string name, std::string json, std::string where, std::vector<std::string> reason) {
  return {std::move(name),
          {{"good.mtl", kMtl}, {"good.obj", kObj}, {"scene.json", std::move(json)}},
          "scene.json",
          "scene.json",
          std::move(where),
          std::move(reason)};
}
std::string geometry(const std::string &rest = "", const std::string &entry = R"("file": "good.obj")") {
  return R"({ "geometry": [ { )" + entry + R"( } ])" + (rest.empty() ? "" : ", " + rest) + " }";
}

// A case loading `obj` (as bad.obj, with good.mtl beside it) as a bare OBJ scene.
BadCase obj_case(std::string name, std::string obj, std::string where, std::vector<std::string> reason) {
  return {std::move(name), {{"good.mtl", kMtl}, {"bad.obj", std::move(obj)}}, "bad.obj", "bad.obj",
          std::move(where), std::move(reason)};
}

// A case whose MTL (bad.mtl) is at fault, through a bare OBJ.
BadCase mtl_case(std::string name, std::string mtl, std::string where, std::vector<std::string> reason) {
  std::string obj = kObj;
  obj.replace(obj.find("good.mtl"), 8, "bad.mtl");
  return {std::move(name), {{"bad.mtl", std::move(mtl)}, {"a.obj", obj}}, "a.obj", "bad.mtl",
          std::move(where), std::move(reason)};
}

// "line L, column C" of the first `needle` in `text`, counted independently of the loader.
std::string line_col_of(const std::string &text, const std::string &needle) {
  const std::size_t at = text.find(needle);
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

const std::string kMalformed = "{\n  \"geometry\": [\n    { \"file\": \"good.obj\" },\n  ]\n}\n";
const std::string kNanTransform =
    "{\n  \"geometry\": [\n    { \"file\": \"good.obj\", \"translate_m\": [0, NaN, 0] }\n  ]\n}\n";
const std::string kInfTransform = "{\n  \"geometry\": [\n    { \"file\": \"good.obj\", \"scale\": 1e999 }\n  ]\n}\n";

const std::vector<BadCase> &cases() {
  static const std::vector<BadCase> all = {
      // Missing files.
      {"MissingSceneFile", {}, "nothere.json", "nothere.json", "", {"cannot open file"}},
      {"MissingBareObj", {}, "nothere.obj", "nothere.obj", "", {"cannot open file"}},
      json_case("MissingGeometryFile", geometry("", R"("file": "gone.obj")"), "/geometry/0/file",
                {"cannot open geometry file", "gone.obj"}),
      {"MissingMtl", {{"bad.obj", "mtllib gone.mtl\nv 0 0 0\n"}}, "bad.obj", "bad.obj", "line 1",
       {"material library \"gone.mtl\" not found"}},
      // Malformed JSON, at its line and column.
      json_case("MalformedJson", kMalformed, line_col_of(kMalformed, "]\n}"), {"malformed JSON", "unexpected ']'"}),
      json_case("JsonNotAnObject", "[1, 2]", "/", {"must hold a JSON object"}),
      json_case("UnknownField", geometry(R"("meshng": {})"), "/meshng", {"unknown field \"meshng\""}),
      json_case("WrongType", geometry(R"("meshing": { "max_edge_m": "0.25" })"), "/meshing/max_edge_m",
                {"expected a number"}),
      json_case("EmptyGeometry", R"({ "geometry": [] })", "/geometry", {"non-empty array"}),
      // Non-finite numbers: an OBJ coordinate (its line), the JSON transform (JSON has no
      // NaN or infinity, so these are JSON errors at their line and column).
      obj_case("ObjNanCoordinate", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nusemtl white\nf 1 2 3\n", "line 3",
               {"non-finite coordinate"}),
      obj_case("ObjInfiniteCoordinate", "v 0 0 0\nv inf 0 0\nv 0 1 0\nusemtl white\nf 1 2 3\n", "line 2",
               {"non-finite coordinate"}),
      json_case("JsonNanInTransform", kNanTransform, line_col_of(kNanTransform, "NaN"), {"malformed JSON"}),
      json_case("JsonInfinityInTransform", kInfTransform, line_col_of(kInfTransform, "1e999"),
                {"malformed JSON", "1e999"}),
      json_case("ZeroScale", geometry("", R"("file": "good.obj", "scale": 0)"), "/geometry/0/scale",
                {"scale must be positive"}),
      json_case("NegativeScaleFactor", geometry("", R"("file": "good.obj", "scale": [1, -1, 1])"),
                "/geometry/0/scale", {"every scale factor must be positive"}),
      json_case("TransformNotThreeNumbers", geometry("", R"("file": "good.obj", "translate_m": [1, 2])"),
                "/geometry/0/translate_m", {"expected an array of 3 numbers"}),
      // OBJ lines that do not parse.
      obj_case("ObjBadNumber", "v 0 0 0\nv 1 0 0\nv 1 2 abc\n", "line 3", {"\"abc\" is not a number"}),
      obj_case("ObjUnknownStatement", "v 0 0 0\nvv 1 0 0\n", "line 2", {"unknown OBJ statement \"vv\""}),
      obj_case("ObjFaceIndexOutOfRange", "v 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl white\n\nf 1 2 7\n", "line 6",
               {"face index 7 refers to an element not yet defined"}),
      obj_case("ObjFaceTooShort", "v 0 0 0\nv 1 0 0\nf 1 2\n", "line 3", {"a face needs at least 3 vertices"}),
      obj_case("ObjMalformedFaceVertex", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 x/1\n", "line 4",
               {"malformed face vertex \"x/1\""}),
      obj_case("ObjFaceWithoutMaterial", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n", "line 4", {"face has no material"}),
      mtl_case("MtlNanValue", "newmtl white\nKd 0.5 nan 0.5\n", "line 2", {"non-finite value"}),
      mtl_case("MtlBadNumber", "newmtl white\nKd 0.5 0.5 0.5\nNs shiny\n", "line 3", {"\"shiny\" is not a number"}),
      mtl_case("MtlTwoNumberColour", "newmtl white\nKd 0.5 0.5\n", "line 2", {"expected 3 numbers"}),
      // Reflectances outside [0, 1): in the scene, and in the MTL.
      json_case("DiffuseOfOne", geometry(R"("materials": { "white": { "diffuse": [1.0, 0.5, 0.5] } })"),
                "/materials/white/diffuse", {"channel 0 is 1", "[0, 1)", "would not converge"}),
      json_case("GreyDiffuseAboveOne", geometry(R"("materials": { "white": { "diffuse": 1.2 } })"),
                "/materials/white/diffuse", {"is 1.2", "would not converge"}),
      json_case("NegativeDiffuse", geometry(R"("materials": { "white": { "diffuse": [0.5, -0.1, 0.5] } })"),
                "/materials/white/diffuse", {"channel 1 is -0.1", "cannot be negative"}),
      json_case("SpecularOfOne", geometry(R"("materials": { "white": { "specular": 1 } })"),
                "/materials/white/specular", {"would not converge"}),
      mtl_case("MtlDiffuseOfOne", "newmtl white\nKd 1 0.9 0.9\n", "line 2 (Kd of material \"white\")",
               {"diffuse reflectance (Kd) channel 0 is 1", "would not converge"}),
      mtl_case("MtlNegativeDiffuse", "newmtl white\n\nKd -0.2 0.5 0.5\n", "line 3 (Kd of material \"white\")",
               {"cannot be negative"}),
      mtl_case("MtlReflectancesSumToOne", "newmtl white\nKd 0.7 0.7 0.7\nKs 0.4 0.4 0.4\n",
               "line 1 (material \"white\")", {"conserve energy", "would not converge"}),
      // Edge lengths that are not positive.
      json_case("NegativeEdgeLength", geometry(R"("meshing": { "max_edge_m": -0.1 })"), "/meshing/max_edge_m",
                {"max_edge_m must be positive, got -0.1"}),
      json_case("ZeroEdgeLength", geometry(R"("meshing": { "max_edge_m": 0 })"), "/meshing/max_edge_m",
                {"must be positive"}),
      json_case("NegativeMaterialEdgeLength", geometry(R"("materials": { "white": { "max_edge_m": -1 } })"),
                "/materials/white/max_edge_m", {"must be positive"}),
      json_case("NegativePerMaterialEdgeLength", geometry(R"("meshing": { "per_material": { "white": -0.5 } })"),
                "/meshing/per_material/white", {"must be positive"}),
      json_case("NegativePerSurfaceEdgeLength", geometry(R"("meshing": { "per_surface": { "wall": -0.5 } })"),
                "/meshing/per_surface/wall", {"must be positive"}),
      // Unknown names.
      json_case("UnknownGeometryMaterial", geometry("", R"("file": "good.obj", "material": "nope")"),
                "/geometry/0/material", {"unknown material name \"nope\""}),
      obj_case("UnknownUsemtl", "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\ng wall\nusemtl nope\nf 1 2 3\n",
               "line 6", {"unknown material name \"nope\""}),
      json_case("UnknownPerMaterialName", geometry(R"("meshing": { "per_material": { "nope": 0.1 } })"),
                "/meshing/per_material/nope", {"unknown material name \"nope\""}),
      json_case("UnknownPerSurfaceName", geometry(R"("meshing": { "per_surface": { "nope": 0.1 } })"),
                "/meshing/per_surface/nope", {"unknown surface name \"nope\""}),
      // Honeybee models and glTF files at fault: a JSON path or the glTF's own complaint.
      {"HbjsonMissingGeometry",
       {{"model.hbjson", R"({"type": "Model", "units": "Meters", "rooms": [{"identifier": "r", "faces": [
           {"identifier": "f", "face_type": "Floor", "geometry": {"boundary": [[0, 0, 0], [1, 0, 0], [1, 1, 0]]}},
           {"identifier": "g", "face_type": "Wall"}]}]})"}},
       "model.hbjson", "model.hbjson", "/rooms/0/faces/1/geometry", {"missing required field"}},
      {"HbjsonBadCoordinate",
       {{"model.hbjson", R"({"type": "Model", "rooms": [{"identifier": "r", "faces": [
           {"identifier": "f", "face_type": "Floor", "geometry": {"boundary": [[0, 0, 0], [1, 0, 0], [1, "1", 0]]}}]}]})"}},
       "model.hbjson", "model.hbjson", "/rooms/0/faces/0/geometry/boundary/2/1", {"expected a number"}},
      {"GltfAccessorOutOfRange",
       {{"scene.json", R"({ "geometry": [ { "file": ")" LIGHTWELL_SOURCE_DIR R"(/tests/meshing/assimp/broken.gltf" } ] })"}},
       "scene.json", "broken.gltf", "", {"Assimp", "out of range"}},
      // Geometry entries that cannot be used.
      {"PlyWithoutMaterial",
       {{"floor.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
        {"scene.json", R"({ "geometry": [ { "file": "floor.ply" } ] })"}},
       "scene.json", "scene.json", "/geometry/0", {"PLY and OFF files carry no materials"}},
      {"UnsupportedFormat",
       {{"model.xyz", "0 0 0\n"}, {"scene.json", R"({ "geometry": [ { "file": "model.xyz" } ] })"}},
       "scene.json", "scene.json", "/geometry/0/file", {"unsupported geometry format \".xyz\""}},
      json_case("SurfaceForAnObj", geometry("", R"("file": "good.obj", "surface": "x")"), "/geometry/0/surface",
                {"OBJ files name their own surfaces"}),
      // Emission that cannot be used.
      json_case("FluxWithoutFaces", geometry(R"("materials": { "lamp": { "emission_flux_lm": 100 } })"),
                "/materials/lamp/emission_flux_lm", {"no face uses this material"}),
      json_case("ExitanceAndFlux",
                geometry(R"("materials": { "white": { "emission_lm_m2": 5, "emission_flux_lm": 100 } })"),
                "/materials/white", {"either emission_lm_m2 or emission_flux_lm"}),
      json_case("NegativeFlux", geometry(R"("materials": { "white": { "emission_flux_lm": -5 } })"),
                "/materials/white/emission_flux_lm", {"flux cannot be negative"}),
      json_case("LightWithFluxAndIntensity",
                geometry(R"("lights": [ { "position_m": [0, 1, 0], "flux_lm": 10, "intensity_cd": 1 } ])"),
                "/lights/0", {"exactly one of flux_lm and intensity_cd"}),
      json_case("GridWithParallelAxes",
                geometry(R"("grids": [ { "origin_m": [0, 0, 0], "u_m": [1, 0, 0], "v_m": [2, 0, 0], "counts": [2, 2] } ])"),
                "/grids/0", {"parallel"}),
      json_case("ViewLookingAtItsEye", geometry(R"("views": [ { "eye_m": [1, 1, 1], "look_at_m": [1, 1, 1] } ])"),
                "/views/0", {"coincide"}),
      json_case("UnknownSolverMethod", geometry(R"("solver": { "method": "magic" })"), "/solver/method",
                {"unknown method \"magic\""}),
      // Nothing left to mesh.
      obj_case("OnlyDegenerateFaces", "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 2 0 0\nusemtl white\nf 1 2 3\n", "",
               {"the scene has no faces", "1 degenerate faces were dropped"}),
      {"NoFaces",
       {{"flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nusemtl white\nf 1 2 3\n"},
        {"scene.json", R"({ "geometry": [ { "file": "flat.obj" } ], "materials": { "white": {} } })"}},
       "scene.json", "scene.json", "/geometry", {"the scene has no faces"}},
  };
  return all;
}

class BadInput : public ::testing::TestWithParam<BadCase> {
protected:
  void SetUp() override {
    for (const auto &[name, text] : GetParam().files) dir_.write(name, text);
  }
  TempDir dir_;
};

TEST_P(BadInput, LibraryThrowsInputErrorNamingFilePlaceAndProblem) {
  const BadCase &c = GetParam();
  try {
    lw::load_scene(dir_ / c.load);
    FAIL() << "no error for " << c.name;
  } catch (const lw::InputError &e) {
    EXPECT_EQ(lwtest::fs::path(e.file()).filename().string(), c.error_file) << e.what();
    EXPECT_EQ(e.where(), c.where) << e.what();
    for (const auto &r : c.reason) EXPECT_NE(e.reason().find(r), std::string::npos) << "want \"" << r << "\" in: " << e.what();
    // what() reads "file: where: reason".
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(e.file(), 0), 0u) << what;
    if (!c.where.empty()) {
      EXPECT_NE(what.find(": " + c.where + ": "), std::string::npos) << what;
    }
    EXPECT_NE(what.find(e.reason()), std::string::npos) << what;
  }
}

TEST_P(BadInput, CliFailsWithTheMessageAndWritesNothing) {
  const BadCase &c = GetParam();
  const auto before = dir_.files();
  const auto out = dir_ / "patches.vtp";
  const auto r = lwtest::run_lightwell("mesh " + lwtest::quoted(dir_ / c.load) + " -o " + lwtest::quoted(out), dir_);
  EXPECT_EQ(r.status, 2) << r.err;  // 2: bad input
  EXPECT_EQ(r.err.rfind("lightwell: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(c.error_file), std::string::npos) << r.err;
  if (!c.where.empty()) {
    EXPECT_NE(r.err.find(c.where), std::string::npos) << r.err;
  }
  for (const auto &reason : c.reason) EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(lwtest::fs::exists(out));
  EXPECT_EQ(dir_.files(), before) << "the command left files behind";
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<BadCase> &i) { return i.param.name; });

// Command-line mistakes are refused before any work, and write nothing either.
TEST(BadCommandLine, NonPositiveEdgeLength) {
  TempDir dir;
  const auto out = dir / "patches.vtp";
  for (const std::string bad : {"-0.5", "0", "abc"}) {
    const auto r = lwtest::run_lightwell("mesh " + lwtest::quoted(lwtest::cornell_scene()) + " --max-edge " + bad +
                                             " -o " + lwtest::quoted(out),
                                         dir);
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_NE(r.err.find("--max-edge"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
    EXPECT_FALSE(lwtest::fs::exists(out)) << bad;
  }
}

TEST(BadCommandLine, MissingSceneArgument) {
  TempDir dir;
  const auto r = lwtest::run_lightwell("mesh", dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("scene"), std::string::npos) << r.err;
  EXPECT_TRUE(dir.files().empty());
}

TEST(BadCommandLine, UnwritableOutput) {
  TempDir dir;
  dir.write("file.txt", "not a folder\n");
  const auto out = dir / "file.txt" / "patches.vtp";
  const auto r = lwtest::run_lightwell("mesh " + lwtest::quoted(lwtest::cornell_scene()) + " -o " + lwtest::quoted(out), dir);
  EXPECT_EQ(r.status, 1) << r.err;  // 1: not the input's fault
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  EXPECT_FALSE(lwtest::fs::exists(out));
}

}  // namespace
