// Geometry through Assimp: glTF 2.0, FBX, COLLADA, 3DS, STL and DXF.
//
// What Assimp 5.2 does with each format (Debian libassimp-dev 5.2.5~ds0; the library
// reports 5.2.4), checked on the fixtures in tests/meshing/assimp/ and on small
// hand-written files. Coordinates come out as below, then the geometry entry's transform
// (scale, rotate_deg, translate_m) applies.
//
// - glTF 2.0 (.gltf, .glb) is in metres and y up by its specification. Assimp converts
//   nothing, and neither does this reader. baseColorFactor and emissiveFactor are linear
//   RGB already (only textures are sRGB-encoded, and textures are not read), so they are
//   used as they are. metallicFactor is ignored: the base colour is the diffuse colour.
//   Assimp 5.2 reads KHR_materials_transmission but not KHR_materials_emissive_strength
//   (its strength is lost: scale "emission_scale_lm_m2" instead).
// - COLLADA (.dae): Assimp puts <unit meter="u"> and <up_axis> into the root node's
//   transformation, root = S(u) · R. For Z_UP, R maps (x, y, z) to (x, z, -y), a -90°
//   turn about x. So a COLLADA file comes out in metres and y up, whatever it declares,
//   and the reader keeps that. (A Z_UP point (x, y, z) in cm is (x, z, -y) / 100 in the
//   scene.) Assimp 5.2 cannot ignore the unit: AI_CONFIG_IMPORT_COLLADA_IGNORE_UNIT_SIZE
//   came later. It also holds u as a float, so centimetres scale by 0.0099999998, a
//   relative error of 2e-8. Meshes are named by the <geometry>'s name attribute
//   (AI_CONFIG_IMPORT_COLLADA_USE_COLLADA_NAMES). Without that option, Assimp uses its id.
// - FBX (.fbx): Assimp keeps the file's unit in the vertices and the node translations.
//   It writes UnitScaleFactor (cm per unit, as a float) into the scene's metadata, and
//   AI_CONFIG_FBX_CONVERT_TO_M changes nothing in this version. aiProcess_GlobalScale would
//   scale by UnitScaleFactor / 100, but it decomposes and rebuilds every node matrix in
//   floats, which loses shear. This reader instead scales the whole file by
//   UnitScaleFactor / 100 m per unit, in doubles. Without the key it takes 1 cm, FBX's
//   default. Assimp 5.2 does not apply FBX's axis settings (UpAxis and the rest are only
//   metadata), so a z-up FBX stays z up: give its geometry entry "rotate_deg": [-90, 0, 0].
// - STL (.stl), 3DS (.3ds) and DXF (.dxf) carry no unit. Their numbers are taken as metres;
//   the geometry entry's "scale" converts (0.001 for millimetres). Assimp turns 3DS and DXF
//   from z up to y up in the root node, (x, y, z) to (x, z, -y). STL comes in as written.
//
// Faces: there is no aiProcess_Triangulate. Each polygon goes to add_polygon, which clips
// ears in the polygon's plane and drops degenerate faces. Points and lines are skipped
// with one warning. Node transforms are accumulated in doubles, depth first: a node's
// meshes, then its children, in file order, so the face order is deterministic. The entry's
// transform comes after them. If the accumulated transform mirrors (negative determinant),
// the corners are reversed, so that the front stays the side the file means; glTF
// specifies this. aiProcess_PreTransformVertices is not used: it joins the meshes of one
// material into one, and their surface names with them (box.gltf with one material for
// both gives a single mesh "panel"). It also transforms in floats. aiProcess_
// JoinIdenticalVertices would only cost time, since positions are copied face by face.
//
// Materials: see file_material. Errors: a file Assimp cannot read gives Assimp's own
// message (e.g. "GLTF: Accessor with offset/length (0/3200) is out of range."); for a
// .gltf or .glb is checked first (check_gltf), so that Assimp reads it as glTF or not at
// all, and a malformed one gets the reason: a JSON syntax error with its line and column,
// or a binary header that does not match the file. A bad
// vertex is named as "mesh "NAME", vertex N", N counted from 0 in the mesh as Assimp holds it.
#include "assimp_io.h"

#include "json_reader.h"

#include <assimp/GltfMaterial.h>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/metadata.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <utility>
#include <vector>

namespace lw {

namespace {

constexpr std::size_t kMaxFaces = 50'000'000;  // a file with more is refused, before any is added
constexpr double kMaxReflectance = 0.99;        // a colour channel >= 1 is clamped to this

std::string extension_of(const std::filesystem::path &p) {
  std::string e = p.extension().string();
  for (auto &c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e.empty() ? e : e.substr(1);
}

std::string quoted(const std::string &s) { return "\"" + s + "\""; }

std::string fmt(const Rgb &c) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g, %g]", c[0], c[1], c[2]);
  return buf;
}

// A binary glTF's container, checked before Assimp reads it: its header ("glTF", version 2,
// the total length, little-endian uint32s) and its chunks (length, type, then the bytes),
// the first of them JSON, each inside the length. Assimp 5.2 reads past its buffer on a
// header it does not check (SEGV, tests/fuzz/regressions/gltf/crash-0346…).
void check_glb(const std::string &file) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::uint64_t size = in ? std::uint64_t(in.tellg()) : 0;
  auto u32 = [&](std::uint64_t at) {
    unsigned char b[4] = {};
    in.seekg(std::streamoff(at));
    in.read(reinterpret_cast<char *>(b), 4);
    return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
  };
  if (size < 12 || u32(0) != 0x46546C67u)  // "glTF"
    throw InputError(file, "", "not a binary glTF file: it does not start with the 12-byte header \"glTF\"");
  const std::uint32_t version = u32(4), length = u32(8);
  if (version != 2)
    throw InputError(file, "", "binary glTF version " + std::to_string(version) + ": only glTF 2.0 is read");
  if (length > size)
    throw InputError(file, "", "truncated binary glTF: its header announces " + std::to_string(length) +
                                   " bytes, the file holds " + std::to_string(size));
  std::uint64_t at = 12;
  for (int chunk = 0; at < length; ++chunk) {
    const std::string where = "chunk " + std::to_string(chunk) + " at byte " + std::to_string(at);
    if (at + 8 > length) throw InputError(file, where, "a chunk header past the file's announced length");
    const std::uint32_t chunk_length = u32(at), type = u32(at + 4);
    if (chunk == 0 && type != 0x4E4F534Au)  // "JSON"
      throw InputError(file, where, "the first chunk is not JSON");
    if (at + 8 + chunk_length > length)
      throw InputError(file, where, std::to_string(chunk_length) + " bytes announced, past the file's length");
    at += 8 + std::uint64_t(chunk_length);
  }
  if (at == 12) throw InputError(file, "", "a binary glTF without chunks");
}

// A .gltf or .glb, checked before Assimp reads it. When its glTF importer declines a file,
// Assimp says only "No suitable reader found", or worse, it tries its other importers on
// the bytes, which they recognise by a word near the start: a .gltf that begins
// "quick3do" went to the Quick3D importer, which asked for 2 TB
// (tests/fuzz/regressions/gltf/crash-9c76…). So a .gltf must be JSON with an "asset", and
// a .glb a whole binary container; so must a .gltf that starts with the binary magic, since
// Assimp then reads it as binary.
void check_gltf(const std::string &file, const std::string &ext) {
  if (ext == "glb") return check_glb(file);
  const std::string bytes = detail::read_text(file);
  if (bytes.compare(0, 4, "glTF") == 0) return check_glb(file);
  // A syntax error (or a number too large for a double) names its line and column.
  const nlohmann::json doc = detail::parse_json(bytes, file);
  if (!doc.is_object() || !doc.contains("asset"))
    throw InputError(file, "", "not a glTF file: it has no \"asset\" (glTF 2.0 needs \"asset\": {\"version\": \"2.0\"})");
}

Rgb rgb_of(const aiColor4D &c) { return {double(c.r), double(c.g), double(c.b)}; }

Eigen::Affine3d affine_of(const aiMatrix4x4 &m) {
  // Assimp's matrices are row-major, for column vectors; the last row is (0, 0, 0, 1).
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.linear() << m.a1, m.a2, m.a3, m.b1, m.b2, m.b3, m.c1, m.c2, m.c3;
  t.translation() << m.a4, m.b4, m.c4;
  return t;
}

// A material of the file as a lightwell Material, with its warnings (channels clamped,
// diffuse scaled) added to scene.warnings:
//
// - diffuse: the base colour (AI_MATKEY_BASE_COLOR, glTF's baseColorFactor), else the
//   diffuse colour, else 0.5. A channel >= 1 is clamped to 0.99 with a warning; the scene
//   loader checks all reflectances again later.
// - transmittance (grey): KHR_materials_transmission's factor, else 1 - opacity, like an
//   MTL's d. A glTF material's opacity is its base colour's alpha, which means coverage
//   unless its alphaMode is BLEND, so it is used only then. A channel >= 1 is clamped to
//   0.99. Then, if diffuse + specular + transmittance reaches 1 in a channel, the diffuse
//   colour is scaled down, keeping its hue, with a warning. Specular stays 0 and the rest
//   keeps lightwell's defaults.
// - emission_lm_m2: the emissive colour (× AI_MATKEY_EMISSIVE_INTENSITY if given; FBX's
//   EmissiveFactor is in it already) × the entry's emission_scale_lm_m2. Without that
//   scale the colour has no photometric unit and is ignored: an emissive material's name
//   is added to `emissive_ignored`.
Material file_material(const aiMaterial &am, const std::string &name, const GeometryRequest &req,
                       const std::string &file, Scene &scene, std::vector<std::string> &emissive_ignored) {
  Material m;
  m.name = name;
  const std::string label = "material " + quoted(name);
  auto check_finite = [&](const Rgb &c, const std::string &what) {
    if (!c.isFinite().all()) throw InputError(file, label, what + " is not a finite number");
  };
  aiColor4D c;
  if (am.Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS || am.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) {
    m.diffuse = rgb_of(c);
    check_finite(m.diffuse, "the diffuse (base) colour");
  }
  float factor = 0;
  aiString alpha_mode;
  const bool coverage_alpha =
      am.Get(AI_MATKEY_GLTF_ALPHAMODE, alpha_mode) == AI_SUCCESS && std::string(alpha_mode.C_Str()) != "BLEND";
  if (am.Get(AI_MATKEY_TRANSMISSION_FACTOR, factor) == AI_SUCCESS)
    m.transmittance = Rgb::Constant(factor);
  else if (!coverage_alpha && am.Get(AI_MATKEY_OPACITY, factor) == AI_SUCCESS && factor < 1)
    m.transmittance = Rgb::Constant(1.0 - factor);
  check_finite(m.transmittance, "the transmission (or opacity)");
  auto clamp = [&](Rgb &v, const char *what) {
    if ((v < 1).all()) return;
    scene.warnings.push_back(file + ": " + label + ": " + what + " " + fmt(v) +
                             " reaches 1 in a channel; clamped to 0.99 (a surface that passes on all the "
                             "light it receives keeps the radiosity solve from converging; give the geometry "
                             "entry a \"material\" to choose another)");
    v = v.min(kMaxReflectance);
  };
  clamp(m.diffuse, "diffuse colour");
  clamp(m.transmittance, "transmittance");
  const Rgb room = kMaxReflectance - m.specular - m.transmittance;  // what diffuse may take
  if ((m.diffuse + m.specular + m.transmittance >= 1).any()) {
    double k = 1;
    for (int i = 0; i < 3; ++i)
      if (m.diffuse[i] > room[i]) k = std::min(k, std::max(0.0, room[i]) / m.diffuse[i]);
    m.diffuse *= k;
    scene.warnings.push_back(file + ": " + label + ": diffuse colour scaled by " + std::to_string(k) +
                             " to " + fmt(m.diffuse) +
                             " so that diffuse + specular + transmittance stays below 1 (energy conservation)");
  }
  if (am.Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS) {
    Rgb emissive = rgb_of(c);  // no unit
    float intensity = 1;
    if (am.Get(AI_MATKEY_EMISSIVE_INTENSITY, intensity) == AI_SUCCESS) emissive *= double(intensity);
    check_finite(emissive, "the emissive colour");
    if (req.emission_scale_lm_m2)
      m.emission_lm_m2 = emissive * *req.emission_scale_lm_m2;
    else if (emissive.maxCoeff() > 0)
      emissive_ignored.push_back(name);
  }
  return m;
}

std::string mesh_label(const aiMesh &mesh, unsigned index) {
  return mesh.mName.length ? "mesh " + quoted(mesh.mName.C_Str()) : "mesh " + std::to_string(index);
}

}  // namespace

bool assimp_format(const std::string &lower_ext) {
  const std::string e = !lower_ext.empty() && lower_ext[0] == '.' ? lower_ext.substr(1) : lower_ext;
  return e == "gltf" || e == "glb" || e == "fbx" || e == "dae" || e == "3ds" || e == "stl" || e == "dxf";
}

void load_assimp(const GeometryRequest &req, Scene &scene, LoadContext &ctx) {
  const std::string file = req.path.string();
  const std::string stem = req.path.stem().string();
  const std::string ext = extension_of(req.path);

  // One importer per call: the aiScene is owned by it and freed with it, and nothing is
  // shared between threads that load files at once.
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_USE_COLLADA_NAMES, true);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_ANIMATIONS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_CAMERAS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_LIGHTS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_TEXTURES, false);
  if (ext == "glb" || ext == "gltf") check_gltf(file, ext);
  const aiScene *as = importer.ReadFile(file, aiProcess_ValidateDataStructure);
  if (!as) throw InputError(file, "", std::string("could not be read by Assimp: ") + importer.GetErrorString());
  if (as->mNumMeshes == 0 || !as->mRootNode) throw InputError(file, "", "no meshes");

  // File space to scene space (m): the FBX unit, then the entry's transform.
  Eigen::Affine3d file_to_scene = req.transform;
  if (ext == "fbx") {
    double cm_per_unit = 1;  // FBX's default unit: the centimetre
    float f = 0;
    double d = 0;
    if (as->mMetaData && as->mMetaData->Get(std::string("UnitScaleFactor"), f)) cm_per_unit = f;
    else if (as->mMetaData && as->mMetaData->Get(std::string("UnitScaleFactor"), d)) cm_per_unit = d;
    if (!(cm_per_unit > 0) || !std::isfinite(cm_per_unit))
      throw InputError(file, "", "FBX UnitScaleFactor is " + std::to_string(cm_per_unit) +
                                     "; it must be a positive number of centimetres per unit");
    file_to_scene = file_to_scene * Eigen::Scaling(cm_per_unit * 0.01);
  }

  for (unsigned i = 0; i < as->mNumMeshes; ++i) {
    const aiMesh &mesh = *as->mMeshes[i];
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D &p = mesh.mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw InputError(file, mesh_label(mesh, i) + ", vertex " + std::to_string(v),
                         "non-finite coordinate (NaN or infinity)");
    }
  }

  // Every node with meshes, depth first (a node before its children, children in order),
  // with its accumulated transform to the file's root (file units); an explicit stack, so
  // that a deep tree cannot overflow the call stack.
  struct Instance {
    const aiNode *node;
    Eigen::Affine3d to_root;
  };
  std::vector<Instance> instances;
  std::vector<Instance> stack{{as->mRootNode, affine_of(as->mRootNode->mTransformation)}};
  std::size_t total_faces = 0;
  while (!stack.empty()) {
    const Instance it = stack.back();
    stack.pop_back();
    if (!it.to_root.matrix().allFinite())
      throw InputError(file, "node " + quoted(it.node->mName.C_Str()), "non-finite transformation");
    if (it.node->mNumMeshes) instances.push_back(it);
    for (unsigned k = 0; k < it.node->mNumMeshes; ++k) total_faces += as->mMeshes[it.node->mMeshes[k]]->mNumFaces;
    if (total_faces > kMaxFaces)
      throw InputError(file, "", "more than " + std::to_string(kMaxFaces / 1000000) +
                                     " million faces: too large to mesh (split the model, or simplify it)");
    for (unsigned k = it.node->mNumChildren; k-- > 0;) {
      const aiNode *child = it.node->mChildren[k];
      stack.push_back({child, it.to_root * affine_of(child->mTransformation)});
    }
  }

  std::optional<int> forced_material, forced_surface;
  if (req.material)
    forced_material = scene_material(scene, ctx, *req.material, req.scene_file, req.where + "/material");
  if (req.surface) forced_surface = resolve_surface(scene, *req.surface, file);
  std::map<unsigned, int> material_of;  // the file's material index -> scene material
  std::vector<std::string> emissive_ignored;
  auto material_for = [&](unsigned index) {
    if (forced_material) return *forced_material;
    auto found = material_of.find(index);
    if (found != material_of.end()) return found->second;
    const aiMaterial &am = *as->mMaterials[index];
    aiString n;
    const std::string name = am.Get(AI_MATKEY_NAME, n) == AI_SUCCESS && n.length
                                 ? std::string(n.C_Str())
                                 : stem + "_material" + std::to_string(index);
    // Materials are global by name: the first definition wins, so an existing one is not
    // read again (nor warned about).
    int id = scene.find_material(name);
    if (id < 0)
      id = define_material(scene, ctx, file_material(am, name, req, file, scene, emissive_ignored), file,
                           "material " + quoted(name));
    material_of.emplace(index, id);
    return id;
  };

  std::size_t skipped = 0, polygons = 0;  // points and lines; faces of 3 or more corners
  for (const Instance &inst : instances) {
    const Eigen::Affine3d to_scene = file_to_scene * inst.to_root;
    const bool mirrored = to_scene.linear().determinant() < 0;
    for (unsigned k = 0; k < inst.node->mNumMeshes; ++k) {
      const unsigned mi = inst.node->mMeshes[k];
      const aiMesh &mesh = *as->mMeshes[mi];
      const std::string name = mesh.mName.length        ? mesh.mName.C_Str()
                               : inst.node->mName.length ? inst.node->mName.C_Str()
                                                         : stem + "_mesh" + std::to_string(mi);
      const int surface = forced_surface ? *forced_surface : resolve_surface(scene, name, file);
      const int material = material_for(mesh.mMaterialIndex);
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace &face = mesh.mFaces[f];
        if (face.mNumIndices < 3) {
          ++skipped;
          continue;
        }
        std::vector<Vec3> poly(face.mNumIndices);
        for (unsigned c = 0; c < face.mNumIndices; ++c) {
          const unsigned v = face.mIndices[c];
          const aiVector3D &p = mesh.mVertices[v];
          poly[c] = to_scene * Vec3(p.x, p.y, p.z);
          if (!poly[c].allFinite())
            throw InputError(file, mesh_label(mesh, mi) + ", vertex " + std::to_string(v),
                             "non-finite coordinate after the node transforms (node " +
                                 quoted(inst.node->mName.C_Str()) + ")");
        }
        if (mirrored) std::reverse(poly.begin(), poly.end());
        ++polygons;
        add_polygon(scene, std::move(poly), surface, material);
      }
    }
  }

  if (skipped && polygons == 0)
    throw InputError(file, "", "no faces: its " + std::to_string(skipped) + " primitives are all points or lines");
  if (skipped)
    scene.warnings.push_back(file + ": skipped " + std::to_string(skipped) +
                             " points and lines (primitives of 1 or 2 corners bound no area)");
  if (!emissive_ignored.empty()) {
    std::string names;
    for (const auto &n : emissive_ignored) names += (names.empty() ? "" : ", ") + quoted(n);
    scene.warnings.push_back(file + ": the emissive colours of material" + (emissive_ignored.size() > 1 ? "s " : " ") +
                             names + " were ignored: the geometry entry gives no \"emission_scale_lm_m2\" "
                             "(the exitance in lm/m² of an emissive colour of 1)");
  }
}

}  // namespace lw
