// Reading scene files: JSON scenes (docs/scene-format.md) and bare OBJ scenes.
#include "lightwell/scene.h"

#include "geometry_io.h"
#include "json_reader.h"
#include "scene_lights.h"
#include "scene_sky.h"

#include <Eigen/Geometry>

#include <cmath>
#include <algorithm>
#include <fstream>
#include <sstream>

namespace lw {

namespace fs = std::filesystem;
using detail::JsonNode;
using detail::parse_json;
using detail::read_text;

InputError::InputError(std::string file, std::string where, std::string what)
    : std::runtime_error(file + (where.empty() ? "" : ": " + where) + ": " + what),
      file_(std::move(file)), where_(std::move(where)), reason_(std::move(what)) {}

std::string text_position(const std::string &text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

int Scene::find_material(const std::string &name) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return int(i);
  return -1;
}

std::string detail::read_text(const fs::path &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {


void check_reflectance(const Rgb &r, const std::string &file, const std::string &where,
                       const char *what) {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(r[c]))
      throw InputError(file, where, std::string(what) + " is not a finite number");
    if (r[c] < 0 || r[c] >= 1) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s channel %d is %g; it must lie in [0, 1)", what, c, r[c]);
      throw InputError(file, where,
                       std::string(buf) + (r[c] >= 1 ? ": a surface that reflects all the light it "
                                                       "receives keeps the radiosity solve from "
                                                       "converging (the solve would not converge)"
                                                     : ": a reflectance cannot be negative"));
    }
  }
}

// Applies the fields of a JSON material object on top of `m`.
void apply_material_fields(Material &m, const JsonNode &n) {
  n.expect_keys({"diffuse", "emission_lm_m2", "emission_flux_lm", "emission_color", "specular",
                 "phong_exponent", "transmittance", "ior", "max_edge_m", "comment"});
  if (n.has("diffuse")) {
    m.diffuse = n.at("diffuse").rgb();
    check_reflectance(m.diffuse, n.file(), n.at("diffuse").path(), "diffuse reflectance");
  }
  if (n.has("emission_lm_m2")) {
    m.emission_lm_m2 = n.at("emission_lm_m2").rgb();
    if ((m.emission_lm_m2 < 0).any()) n.at("emission_lm_m2").fail("exitance cannot be negative");
  }
  if (n.has("emission_flux_lm")) {
    double phi = n.at("emission_flux_lm").number();
    if (phi < 0) n.at("emission_flux_lm").fail("flux cannot be negative");
    m.emission_flux_lm = phi;
  }
  if (n.has("emission_color")) m.emission_color = detail::normalise_to_y1(n.at("emission_color"));
  if (n.has("emission_lm_m2") && n.has("emission_flux_lm"))
    n.fail("give either emission_lm_m2 or emission_flux_lm, not both");
  if (n.has("specular")) {
    m.specular = n.at("specular").rgb();
    check_reflectance(m.specular, n.file(), n.at("specular").path(), "specular reflectance");
  }
  if (n.has("phong_exponent")) m.phong_exponent = n.at("phong_exponent").number_in(0, 1e6);
  if (n.has("transmittance")) {
    m.transmittance = n.at("transmittance").rgb();
    check_reflectance(m.transmittance, n.file(), n.at("transmittance").path(), "transmittance");
  }
  if (n.has("ior")) m.ior = n.at("ior").number_in(1.0, 5.0);
  if (n.has("max_edge_m")) m.max_edge_m = n.at("max_edge_m").positive("max_edge_m");
}

Eigen::Affine3d read_transform(const JsonNode &g) {
  double s = 1;
  Vec3 scale(1, 1, 1);
  if (g.has("scale")) {
    const JsonNode n = g.at("scale");
    if (n.raw().is_number()) {
      s = n.positive("scale");
      scale = Vec3(s, s, s);
    } else {
      scale = n.vec3();
      if (!(scale.array() > 0).all()) n.fail("every scale factor must be positive");
    }
  }
  Vec3 rot(0, 0, 0), tr(0, 0, 0);
  if (g.has("rotate_deg")) rot = g.at("rotate_deg").vec3();
  if (g.has("translate_m")) tr = g.at("translate_m").vec3();
  // Scale, then rotate about x, y, z in that order (fixed axes), then translate.
  const double d2r = M_PI / 180;
  Eigen::Affine3d t = Eigen::Translation3d(tr) * Eigen::AngleAxisd(rot[2] * d2r, Vec3::UnitZ()) *
                      Eigen::AngleAxisd(rot[1] * d2r, Vec3::UnitY()) *
                      Eigen::AngleAxisd(rot[0] * d2r, Vec3::UnitX()) * Eigen::Scaling(scale);
  return t;
}

Grid read_grid(const JsonNode &n, int index) {
  Grid grid;
  n.expect_keys({"name", "origin_m", "u_m", "v_m", "counts", "normal", "points", "comment"});
  grid.name = n.has("name") ? n.at("name").string() : "grid" + std::to_string(index);
  if (n.has("points")) {
    if (n.has("origin_m") || n.has("counts")) n.fail("give either points or a rectangle, not both");
    const JsonNode pts = n.at("points");
    if (!pts.is_array() || pts.size() == 0) pts.fail("expected a non-empty array of points");
    std::optional<Vec3> common;
    if (n.has("normal")) common = n.at("normal").unit_vec3();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const JsonNode p = pts.at(i);
      GridPoint gp;
      if (p.is_array()) {
        gp.position_m = p.vec3();
        if (!common) p.fail("a point without its own normal needs the grid's \"normal\"");
        gp.normal = *common;
      } else {
        p.expect_keys({"position_m", "normal"});
        gp.position_m = p.at("position_m").vec3();
        if (p.has("normal")) gp.normal = p.at("normal").unit_vec3();
        else if (common) gp.normal = *common;
        else p.fail("missing normal");
      }
      grid.points.push_back(gp);
    }
    return grid;
  }
  const Vec3 o = n.at("origin_m").vec3(), u = n.at("u_m").vec3(), v = n.at("v_m").vec3();
  const JsonNode counts = n.at("counts");
  if (!counts.is_array() || counts.size() != 2) counts.fail("expected [nu, nv]");
  grid.nu = int(counts.at(0).integer(1, 100000));
  grid.nv = int(counts.at(1).integer(1, 100000));
  if (std::size_t(grid.nu) * std::size_t(grid.nv) > 10'000'000) counts.fail("more than 10 million points");
  Vec3 normal = u.cross(v);
  if (n.has("normal")) normal = n.at("normal").unit_vec3();
  else if (!(normal.norm() > 1e-12)) n.fail("u_m and v_m are parallel: the grid has no normal");
  normal.normalize();
  grid.cell_area_m2 = u.cross(v).norm() / (double(grid.nu) * double(grid.nv));
  // Points sit at the centres of the nu × nv cells, as EN 12464-1 and CIE grids do.
  for (int j = 0; j < grid.nv; ++j)
    for (int i = 0; i < grid.nu; ++i)
      grid.points.push_back({o + (i + 0.5) / grid.nu * u + (j + 0.5) / grid.nv * v, normal});
  return grid;
}

View read_view(const JsonNode &n, int index, const Vec3 &scene_up) {
  View v;
  v.up = scene_up;
  n.expect_keys({"name", "eye_m", "look_at_m", "up", "vfov_deg", "size", "spp", "comment"});
  v.name = n.has("name") ? n.at("name").string() : "view" + std::to_string(index);
  v.eye_m = n.at("eye_m").vec3();
  v.look_at_m = n.at("look_at_m").vec3();
  if (n.has("up")) v.up = n.at("up").unit_vec3();
  if (!((v.look_at_m - v.eye_m).norm() > 1e-9)) n.fail("eye_m and look_at_m coincide");
  if ((v.look_at_m - v.eye_m).normalized().cross(v.up).norm() < 1e-6)
    n.fail("up is parallel to the viewing direction");
  if (n.has("vfov_deg")) v.vfov_deg = n.at("vfov_deg").number_in(0.1, 179);
  if (n.has("size")) {
    const JsonNode s = n.at("size");
    if (!s.is_array() || s.size() != 2) s.fail("expected [width, height]");
    v.width = int(s.at(0).integer(1, 16384));
    v.height = int(s.at(1).integer(1, 16384));
  }
  if (n.has("spp")) v.spp = int(n.at("spp").integer(1, 65536));
  return v;
}

void read_solver(SolverSettings &s, const JsonNode &n) {
  n.expect_keys({"method", "tolerance", "progressive_tolerance", "rays_per_pair", "seed",
                 "memory_budget_gib", "max_iterations", "link_tolerance", "min_element_m", "comment"});
  if (n.has("method")) {
    s.method = n.at("method").string();
    if (s.method != "auto" && s.method != "hierarchical" && s.method != "gauss-seidel" && s.method != "jacobi" &&
        s.method != "progressive" && s.method != "direct")
      n.at("method").fail("unknown method \"" + s.method +
                          "\" (auto, hierarchical, gauss-seidel, jacobi, progressive, direct)");
  }
  if (n.has("link_tolerance")) s.link_tolerance = n.at("link_tolerance").number_in(1e-6, 10);
  if (n.has("min_element_m")) s.min_element_m = n.at("min_element_m").number_in(0, 1e6);
  if (n.has("tolerance")) s.tolerance = n.at("tolerance").number_in(1e-12, 0.5);
  if (n.has("progressive_tolerance"))
    s.progressive_tolerance = n.at("progressive_tolerance").number_in(1e-9, 0.5);
  if (n.has("rays_per_pair")) s.rays_per_pair = int(n.at("rays_per_pair").integer(1, 1024));
  if (n.has("seed")) s.seed = std::uint64_t(n.at("seed").integer(0, (1LL << 62)));
  if (n.has("memory_budget_gib")) s.memory_budget_gib = n.at("memory_budget_gib").number_in(0, 1024);
  if (n.has("max_iterations")) s.max_iterations = int(n.at("max_iterations").integer(1, 100000000));
}

// Sets emission_lm_m2 of flux-specified materials from the area that uses them, and checks
// the scene for what cannot be solved.
void finish_scene(Scene &scene) {
  if (const std::size_t moved = weld_corners(scene, scene.meshing.weld_m))
    scene.warnings.push_back(scene.source.string() + ": " + std::to_string(moved) +
                             " face corners lay within " + detail::JsonNode::fmt(scene.meshing.weld_m) +
                             " m of others and were welded to them (meshing.weld_m)");
  if (!scene.triangles.empty()) {
    Eigen::AlignedBox3d box;
    for (const auto &t : scene.triangles)
      for (const auto &p : t.p) box.extend(p);
    // Coplanar within rounding: 10⁻⁶ of the scene's size, but never over 1 mm, so that a floor
    // 1 cm above a ground plane 10 km across is not taken for a face drawn on the ground.
    const std::size_t cut = cut_coplanar_overlaps(scene, std::clamp(1e-6 * box.diagonal().norm(), 1e-9, 1e-3));
    if (cut)
      scene.warnings.push_back(scene.source.string() + ": " + std::to_string(cut) +
                               " faces lay under later coplanar faces (a window drawn on its wall, a face drawn "
                               "twice) and were cut: the later face wins");
  }
  std::vector<double> area(scene.materials.size(), 0.0);
  for (const auto &t : scene.triangles) area[t.material] += t.area_m2();
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    Material &m = scene.materials[i];
    if (m.emission_flux_lm) {
      if (area[i] <= 0) {
        if (*m.emission_flux_lm > 0)
          throw InputError(scene.source.string(), "/materials/" + m.name + "/emission_flux_lm",
                           "no face uses this material, so its flux has nowhere to go" +
                               (scene.dropped_degenerate == 1 ? std::string(" (1 degenerate face, with no area, was dropped on loading: "
                                                                            "this material's may be it)")
                                : scene.dropped_degenerate > 1
                                    ? " (" + std::to_string(scene.dropped_degenerate) +
                                          " degenerate faces, with no area, were dropped on loading: this material's may be among them)"
                                    : std::string()));
        continue;
      }
      m.emission_lm_m2 = m.emission_color * (*m.emission_flux_lm / area[i]);
    }
  }
  // A bare OBJ has no JSON path to name.
  std::string ext = scene.source.extension().string();
  for (auto &c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const bool json = !bare_model_format(ext);
  if (scene.triangles.empty())
    throw InputError(scene.source.string(), json ? "/geometry" : "",
                     "the scene has no faces" +
                         (scene.dropped_degenerate ? " (" + std::to_string(scene.dropped_degenerate) +
                                                         " degenerate faces were dropped)"
                                                   : std::string()));
  Eigen::AlignedBox3d box;
  for (const auto &t : scene.triangles) {
    for (const auto &p : t.p) {
      if (p.cwiseAbs().maxCoeff() > 1e7)
        throw InputError(scene.source.string(), json ? "/geometry" : "",
                         "a vertex lies more than 10,000 km from the origin: check the scale "
                         "(lengths are in metres)");
      box.extend(p);
    }
  }
  // The ray engine works in single precision about the scene's centre. Across 1,000 km a
  // room on a ground plane solves as alone; across 4,000 km 7 % of its light leaked past a
  // ground 1 cm below its floor, across 14,000 km a third: Embree's float ray tests near
  // vertices millions of metres away err by decimetres.
  if (const double across_m = box.diagonal().norm(); across_m > 2e6)
    throw InputError(scene.source.string(), json ? "/geometry" : "",
                     "the scene is " + std::to_string(long(across_m / 1000)) +
                         " km across (its bounds' diagonal), over the 2,000 km that single-precision ray tests "
                         "resolve to the centimetre: a site of a few kilometres around the buildings is plenty");
  for (std::string &w : detail::lights_on_surfaces(scene)) scene.warnings.push_back(std::move(w));
}

// MTL-sourced values are checked once the scene's overrides are applied, so that a scene
// can correct an MTL's reflectance of 1. Errors name the MTL and its newmtl line.
void validate_materials(Scene &scene, const LoadContext &ctx) {
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const Material &m = scene.materials[i];
    const auto &[f, origin] = ctx.material_origin[i];
    // An MTL value is named by its own line; anything else by the material's definition.
    auto where = [&, &origin = origin](std::initializer_list<const char *> keys) {
      if (i < ctx.material_key_where.size())
        for (const char *k : keys) {
          auto it = ctx.material_key_where[i].find(k);
          if (it != ctx.material_key_where[i].end()) return it->second;
        }
      return origin;
    };
    check_reflectance(m.diffuse, f, where({"Kd"}), "diffuse reflectance (Kd)");
    check_reflectance(m.specular, f, where({"Ks"}), "specular reflectance (Ks)");
    check_reflectance(m.transmittance, f, where({"d", "Tr"}), "transmittance (1 - d, or Tr)");
    if ((m.emission_lm_m2 < 0).any() || !m.emission_lm_m2.isFinite().all())
      throw InputError(f, where({"Ke"}), "emission (Ke) must be finite and non-negative");
    const Rgb sum = m.diffuse + m.specular + m.transmittance;
    if (sum.maxCoeff() >= 1)
      throw InputError(f, origin, "diffuse + specular reflectance + transmittance reach " +
                                      JsonNode::fmt(sum.maxCoeff()) +
                                      " in one channel; the sum must stay below 1 to conserve energy "
                                      "(the radiosity solve would not converge)");
  }
}

// A geometry entry's in-memory mesh: each face checked, transformed and added like a file's.
void add_mesh_arrays(const MeshArrays &m, const JsonNode &g, const Eigen::Affine3d &transform, Scene &scene,
                     LoadContext &ctx) {
  const std::string &file = ctx.scene_file;
  const std::string where = g.path() + "/mesh";
  if (m.faces.empty()) throw InputError(file, where, "the mesh has no faces");
  if (!m.face_material.empty() && m.face_material.size() != m.faces.size())
    throw InputError(file, where, std::to_string(m.face_material.size()) + " face materials for " +
                                      std::to_string(m.faces.size()) + " faces");
  for (std::size_t i = 0; i < m.vertices_m.size(); ++i)
    if (!m.vertices_m[i].allFinite()) throw InputError(file, where, "vertex " + std::to_string(i) + " is not finite");
  std::vector<int> materials;  // the scene's index of each of material_names
  if (m.face_material.empty()) {
    if (!g.has("material")) g.fail("a mesh without face materials needs a \"material\"");
    materials.push_back(scene_material(scene, ctx, g.at("material").string(), file, g.at("material").path()));
  } else {
    if (g.has("material")) g.fail("give the mesh's face materials or a \"material\", not both");
    for (const std::string &name : m.material_names) materials.push_back(scene_material(scene, ctx, name, file, where));
  }
  const std::string surface_name = g.has("surface") ? g.at("surface").string() : "mesh " + g.at("mesh").raw().dump();
  const int surface = resolve_surface(scene, surface_name, file);
  const auto nv = std::int64_t(m.vertices_m.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    std::vector<Vec3> poly;
    for (const std::int64_t v : m.faces[f]) {
      if (v < 0 || v >= nv)
        throw InputError(file, where, "face " + std::to_string(f) + " names vertex " + std::to_string(v) + " of " +
                                          std::to_string(nv));
      poly.push_back(transform * m.vertices_m[std::size_t(v)]);
    }
    int material = materials[0];
    if (!m.face_material.empty()) {
      const std::int64_t k = m.face_material[f];
      if (k < 0 || k >= std::int64_t(materials.size()))
        throw InputError(file, where, "face " + std::to_string(f) + " has material " + std::to_string(k) + " of " +
                                          std::to_string(materials.size()));
      material = materials[std::size_t(k)];
    }
    add_polygon(scene, std::move(poly), surface, material);
  }
}

}  // namespace

// Parses a JSON document; a syntax error names its line and column.
nlohmann::json detail::parse_json(const std::string &text, const std::string &file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error &e) {
    // nlohmann's message reads "[json.exception.parse_error.101] parse error at line L,
    // column C: what"; the place goes into where(), the rest into reason().
    std::string msg = e.what();
    const auto colon = msg.find(": ", msg.find("parse error"));
    const std::string what = colon == std::string::npos ? msg : msg.substr(colon + 2);
    throw InputError(file, text_position(text, e.byte > 0 ? e.byte - 1 : 0), "malformed JSON: " + what);
  } catch (const nlohmann::json::exception &e) {
    // A number too large for a double (1e999) is out_of_range.406, which carries no offset:
    // find the literal it quotes.
    std::string msg = e.what(), where;
    const auto q0 = msg.find('\''), q1 = q0 == std::string::npos ? q0 : msg.find('\'', q0 + 1);
    if (q1 != std::string::npos) {
      const auto at = text.find(msg.substr(q0 + 1, q1 - q0 - 1));
      if (at != std::string::npos) where = text_position(text, at);
    }
    const auto b = msg.find("] ");
    throw InputError(file, where,
                     "malformed JSON: " + (b == std::string::npos ? msg : msg.substr(b + 2)) +
                         " (numbers must be finite doubles)");
  }
}


Scene load_scene(const fs::path &path) {
  Scene scene;
  scene.source = path;
  const std::string file = path.string();
  std::string ext = path.extension().string();
  for (auto &c : ext) c = char(std::tolower(c));

  if (bare_model_format(ext)) {
    scene.name = path.stem().string();
    scene.up = format_up(ext);
    GeometryRequest req;
    req.path = path;
    req.scene_file = file;
    LoadContext ctx;
    ctx.scene_file = file;
    load_geometry(req, scene, ctx);
    validate_materials(scene, ctx);
    finish_scene(scene);
    return scene;
  }

  return parse_scene(read_text(path), path);
}

Scene parse_scene(const std::string &text, const fs::path &path, const std::vector<MeshArrays> &meshes) {
  Scene scene;
  scene.source = path;
  const std::string file = path.string();
  const nlohmann::json doc = parse_json(text, file);
  const JsonNode root(doc, file, "");
  if (!root.is_object()) root.fail("a scene file must hold a JSON object");
  root.expect_keys({"name", "up", "geometry", "materials", "lights", "grids", "views", "sky", "meshing", "solver",
                    "comment", "expected"});
  scene.name = root.has("name") ? root.at("name").string() : path.stem().string();
  if (root.has("up")) {
    const std::string up = root.at("up").string();
    if (up == "z") scene.up = Vec3::UnitZ();
    else if (up != "y") root.at("up").fail("unknown up axis \"" + up + "\" (\"y\" or \"z\")");
  }

  // Scene materials: overrides (by name) of MTL materials, or new ones.
  std::map<std::string, JsonNode> overrides;
  LoadContext ctx;
  ctx.scene_file = file;
  if (root.has("materials")) {
    const JsonNode mats = root.at("materials");
    if (!mats.is_object()) mats.fail("expected an object of materials keyed by name");
    for (auto it = mats.raw().begin(); it != mats.raw().end(); ++it) {
      overrides.emplace(it.key(), JsonNode(*it, file, "/materials/" + it.key()));
      ctx.scene_materials.insert(it.key());
    }
  }

  const JsonNode geo = root.at("geometry");
  if (!geo.is_array() || geo.size() == 0) geo.fail("expected a non-empty array of geometry files");
  for (std::size_t gi = 0; gi < geo.size(); ++gi) {
    const JsonNode g = geo.at(gi);
    g.expect_keys({"file", "mesh", "scale", "rotate_deg", "translate_m", "material", "surface", "apertures",
                   "emission_scale_lm_m2", "comment"});
    if (g.has("mesh")) {
      if (g.has("file")) g.fail("give \"file\" or \"mesh\", not both");
      const int index = int(g.at("mesh").integer(0, 1 << 30));
      if (std::size_t(index) >= meshes.size())
        g.at("mesh").fail("names mesh " + std::to_string(index) + ", but " + std::to_string(meshes.size()) +
                          (meshes.size() == 1 ? " mesh was" : " meshes were") + " given with the document");
      add_mesh_arrays(meshes[std::size_t(index)], g, read_transform(g), scene, ctx);
      continue;
    }
    GeometryRequest req;
    const fs::path rel = g.at("file").string();
    req.path = rel.is_absolute() ? rel : path.parent_path() / rel;
    std::error_code ec;
    if (!fs::is_regular_file(req.path, ec))
      g.at("file").fail("cannot open geometry file \"" + req.path.string() + "\" (missing or not a file)");
    req.where = g.path();
    req.scene_file = file;
    req.transform = read_transform(g);
    if (g.has("material")) req.material = g.at("material").string();
    if (g.has("surface")) req.surface = g.at("surface").string();
    if (g.has("apertures")) {
      const std::string a = g.at("apertures").string();
      using A = GeometryRequest::Apertures;
      if (a != "glazed" && a != "open" && a != "closed")
        g.at("apertures").fail("unknown apertures \"" + a + "\" (glazed, open, closed)");
      req.apertures = a == "glazed" ? A::Glazed : a == "open" ? A::Open : A::Closed;
    }
    if (g.has("emission_scale_lm_m2"))
      req.emission_scale_lm_m2 = g.at("emission_scale_lm_m2").number_in(0, 1e9, " (lm/m²)");
    load_geometry(req, scene, ctx);
  }
  // Scene materials that no geometry used are still defined (and may be referenced later).
  for (auto &[name, node] : overrides) {
    int id = scene.find_material(name);
    if (id < 0) {
      Material m;
      m.name = name;
      scene.materials.push_back(m);
      ctx.material_origin.push_back({file, node.path()});
      ctx.material_key_where.emplace_back();
      id = int(scene.materials.size()) - 1;
    }
    apply_material_fields(scene.materials[id], node);
  }
  validate_materials(scene, ctx);

  if (root.has("lights")) {
    const JsonNode ls = root.at("lights");
    if (!ls.is_array()) ls.fail("expected an array of lights");
    detail::PhotometryCache photometries;
    for (std::size_t i = 0; i < ls.size(); ++i)
      detail::read_light(ls.at(i), int(i), path.parent_path(), photometries, scene.up, scene.lights);
  }
  if (root.has("sky")) scene.sky = detail::read_sky(root.at("sky"));
  if (root.has("grids")) {
    const JsonNode gs = root.at("grids");
    if (!gs.is_array()) gs.fail("expected an array of grids");
    for (std::size_t i = 0; i < gs.size(); ++i) scene.grids.push_back(read_grid(gs.at(i), int(i)));
  }
  if (root.has("views")) {
    const JsonNode vs = root.at("views");
    if (!vs.is_array()) vs.fail("expected an array of views");
    for (std::size_t i = 0; i < vs.size(); ++i) scene.views.push_back(read_view(vs.at(i), int(i), scene.up));
  }
  if (root.has("meshing")) {
    const JsonNode m = root.at("meshing");
    m.expect_keys({"max_edge_m", "max_patches", "weld_m", "per_surface", "per_material", "comment"});
    if (m.has("weld_m")) scene.meshing.weld_m = m.at("weld_m").number_in(0, 1, " (m)");
    if (m.has("max_patches")) scene.meshing.max_patches = std::size_t(m.at("max_patches").integer(1, 1000000000));
    if (m.has("max_edge_m")) scene.meshing.max_edge_m = m.at("max_edge_m").positive("max_edge_m");
    if (m.has("per_material")) {
      const JsonNode pm = m.at("per_material");
      if (!pm.is_object()) pm.fail("expected an object keyed by material name");
      for (auto it = pm.raw().begin(); it != pm.raw().end(); ++it) {
        const JsonNode e(*it, file, pm.path() + "/" + it.key());
        int id = scene.find_material(it.key());
        if (id < 0) e.fail("unknown material name \"" + it.key() + "\"");
        scene.materials[id].max_edge_m = e.positive("max_edge_m");
      }
    }
    if (m.has("per_surface")) {
      const JsonNode ps = m.at("per_surface");
      if (!ps.is_object()) ps.fail("expected an object keyed by surface name");
      for (auto it = ps.raw().begin(); it != ps.raw().end(); ++it) {
        const JsonNode e(*it, file, ps.path() + "/" + it.key());
        bool found = false;
        for (auto &s : scene.surfaces)
          if (s.name == it.key()) {
            s.max_edge_m = e.positive("max_edge_m");
            found = true;
          }
        if (!found) e.fail("unknown surface name \"" + it.key() + "\"");
      }
    }
  }
  if (root.has("solver")) read_solver(scene.solver, root.at("solver"));
  finish_scene(scene);
  return scene;
}

}  // namespace lw
