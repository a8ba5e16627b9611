// Geometry readers: OBJ + MTL through tinyobjloader (groups and materials survive), PLY and
// OFF through OpenMesh. A validating pass over OBJ text gives line numbers to errors.
#include "geometry_io.h"

#include "assimp_io.h"
#include "hbjson_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <vector>

namespace lw {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  for (auto &c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string at_line(std::size_t line) { return "line " + std::to_string(line); }

// What the validating pass over an MTL file learns about one material: where it is defined,
// and the value and line of each statement lightwell uses. lightwell takes these values
// from here rather than from tinyobjloader, which reads a one-number colour as (r, 0, 0)
// (MTL means grey), "d -halo v" as d = 0, and fills absent statements with its own defaults.
struct MtlInfo {
  std::string file;
  std::size_t newmtl_line = 0;
  std::map<std::string, std::size_t> key_line;  // "Kd" -> line
  std::map<std::string, Rgb> value;             // "Kd" -> colour; a scalar as (v, v, v)
};

// What the validating pass over an OBJ file learns: the line and material name of every
// face, in file order (the order tinyobjloader's shapes concatenate to).
struct ObjScan {
  std::vector<std::size_t> face_line;
  std::vector<std::string> face_material;  // "" before any usemtl
  std::vector<std::size_t> face_usemtl_line;  // the line of that usemtl (0 before any)
  std::vector<std::size_t> vertex_line;
  std::map<std::string, MtlInfo> mtl;      // from the MTL files, by material name
};

bool parse_double(const std::string &tok, double &out) {
  const char *s = tok.c_str();
  char *end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0';
}

bool parse_index(const std::string &tok, long &out) {
  if (tok.empty()) return false;
  const char *s = tok.c_str();
  char *end = nullptr;
  out = std::strtol(s, &end, 10);
  return end != s && *end == '\0' && out != 0;
}

std::vector<std::string> split(const std::string &s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// Checks the numeric statements of an MTL file (a bad number is an error with its line) and
// records what ObjScan::mtl describes. Statements lightwell does not use are ignored.
void scan_mtl(const fs::path &mtl, ObjScan &scan) {
  std::ifstream in(mtl);
  if (!in) throw InputError(mtl.string(), "", "cannot open material library (missing or unreadable)");
  const std::string file = mtl.string();
  std::string line;
  MtlInfo *cur = nullptr;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string kw;
    if (!(ls >> kw) || kw[0] == '#') continue;
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    auto bad = [&](const std::string &what) {
      throw InputError(file, at_line(n), what + ": \"" + line + "\"");
    };
    if (kw == "newmtl") {
      std::string name;
      std::getline(std::istringstream(line.substr(line.find("newmtl") + 6)) >> std::ws, name);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
      if (name.empty()) bad("newmtl needs a material name");
      cur = &scan.mtl[name];
      *cur = MtlInfo{};
      cur->file = file;
      cur->newmtl_line = n;
      continue;
    }
    const bool colour = kw == "Kd" || kw == "Ka" || kw == "Ks" || kw == "Ke" || kw == "Tf";
    const bool scalar = kw == "Ns" || kw == "Ni" || kw == "d" || kw == "Tr" || kw == "illum";
    if (!colour && !scalar) continue;
    if (!cur) bad("\"" + kw + "\" before any newmtl");
    if (kw == "d" && !tok.empty() && tok[0] == "-halo") tok.erase(tok.begin());
    if (colour && !tok.empty() && (tok[0] == "spectral" || tok[0] == "xyz"))
      bad("spectral and CIE XYZ colours are not supported: give r g b");
    if (colour ? (tok.size() != 1 && tok.size() != 3) : tok.size() != 1)
      bad(colour ? "expected 3 numbers (r g b) or 1 (grey)" : "expected 1 number");
    double v[3];
    for (std::size_t i = 0; i < tok.size(); ++i) {
      if (!parse_double(tok[i], v[i])) bad("\"" + tok[i] + "\" is not a number");
      if (!std::isfinite(v[i])) bad("non-finite value (NaN or infinity)");
    }
    cur->key_line[kw] = n;
    cur->value[kw] = tok.size() == 1 ? Rgb(v[0], v[0], v[0]) : Rgb(v[0], v[1], v[2]);
  }
}

ObjScan scan_obj(const fs::path &path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "cannot open file (missing or unreadable)");
  static const char *ignored[] = {"vp", "s", "l", "p", "cstype", "deg", "bmat", "step", "curv",
                                  "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end",
                                  "con", "mg", "bevel", "c_interp", "d_interp", "lod", "usemap",
                                  "maplib", "shadow_obj", "trace_obj", "ctech", "stech"};
  ObjScan scan;
  std::string line, material;
  std::size_t nv = 0, nvt = 0, nvn = 0, usemtl_line = 0;
  const std::string file = path.string();
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string kw;
    if (!(ls >> kw) || kw[0] == '#') continue;
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    auto bad = [&](const std::string &what) {
      throw InputError(file, at_line(n), what + ": \"" + line + "\"");
    };
    if (kw == "v" || kw == "vn" || kw == "vt") {
      const std::size_t lo = kw == "vt" ? 1 : 3, hi = kw == "v" ? 7 : 3;
      if (tok.size() < lo || tok.size() > hi) bad("wrong number of coordinates");
      for (std::size_t i = 0; i < tok.size(); ++i) {
        double x;
        if (!parse_double(tok[i], x)) bad("\"" + tok[i] + "\" is not a number");
        if (!std::isfinite(x)) bad("non-finite coordinate (NaN or infinity)");
      }
      if (kw == "v") {
        ++nv;
        scan.vertex_line.push_back(n);
      } else if (kw == "vt") {
        ++nvt;
      } else {
        ++nvn;
      }
    } else if (kw == "f") {
      if (tok.size() < 3) bad("a face needs at least 3 vertices");
      for (const auto &t : tok) {
        auto parts = split(t, '/');
        if (parts.size() > 3) bad("malformed face vertex \"" + t + "\"");
        const std::size_t counts[3] = {nv, nvt, nvn};
        for (std::size_t k = 0; k < parts.size(); ++k) {
          if (k > 0 && parts[k].empty()) continue;
          long idx;
          if (!parse_index(parts[k], idx)) bad("malformed face vertex \"" + t + "\"");
          const long count = long(counts[k]);
          if ((idx > 0 && idx > count) || (idx < 0 && -idx > count))
            bad("face index " + std::to_string(idx) + " refers to an element not yet defined");
        }
      }
      scan.face_line.push_back(n);
      scan.face_material.push_back(material);
      scan.face_usemtl_line.push_back(usemtl_line);
    } else if (kw == "usemtl") {
      if (tok.empty()) bad("usemtl needs a material name");
      std::getline(std::istringstream(line.substr(line.find("usemtl") + 6)) >> std::ws, material);
      while (!material.empty() && material.back() == ' ') material.pop_back();
      usemtl_line = n;
    } else if (kw == "mtllib") {
      if (tok.empty()) bad("mtllib needs a file name");
      for (const auto &t : tok) {
        fs::path mtl = path.parent_path() / t;
        if (std::error_code ec; !fs::exists(mtl, ec)) bad("material library \"" + t + "\" not found next to the OBJ");
        scan_mtl(mtl, scan);
      }
    } else if (kw == "g" || kw == "o") {
      // group / object names: handled by tinyobjloader
    } else {
      bool known = false;
      for (const char *k : ignored) known = known || kw == k;
      if (!known) bad("unknown OBJ statement \"" + kw + "\"");
    }
  }
  return scan;
}

Rgb rgb_of(const tinyobj::real_t v[3]) { return {double(v[0]), double(v[1]), double(v[2])}; }

// Finds or creates the scene's material `name`. MTL materials come from `mtl` (with what
// the scan learnt of it in `info`); a name that neither the MTL nor the scene file defines
// is an error at `file`/`where`.
int resolve_material(Scene &scene, LoadContext &ctx, const std::string &name,
                     const tinyobj::material_t *mtl, const MtlInfo *info, const std::string &file,
                     const std::string &where) {
  int id = scene.find_material(name);
  if (id >= 0) return id;
  Material m;
  m.name = name;
  std::pair<std::string, std::string> origin;
  std::map<std::string, std::string> key_where;
  if (mtl) {
    // The scan's values (see MtlInfo); tinyobjloader's only if there was no scan. An absent
    // statement keeps lightwell's default (Material's initialisers).
    auto get = [&](const char *k, std::optional<Rgb> fallback) -> std::optional<Rgb> {
      if (!info) return fallback;
      auto it = info->value.find(k);
      return it == info->value.end() ? std::nullopt : std::optional<Rgb>(it->second);
    };
    const Rgb zero(0, 0, 0);
    m.diffuse = get("Kd", rgb_of(mtl->diffuse)).value_or(m.diffuse);
    m.emission_lm_m2 = get("Ke", rgb_of(mtl->emission)).value_or(zero);
    m.specular = get("Ks", rgb_of(mtl->specular)).value_or(zero);
    if (auto ns = get("Ns", std::nullopt)) m.phong_exponent = std::max(0.0, (*ns)[0]);
    if (auto ni = get("Ni", std::nullopt); ni && (*ni)[0] >= 1) m.ior = (*ni)[0];
    // Transmittance: 1 - d (dissolve), else Tr; d wins when both are given, as in tinyobjloader.
    if (auto d = get("d", Rgb::Constant(double(mtl->dissolve)))) m.transmittance = Rgb::Constant(1.0) - *d;
    else if (auto tr = get("Tr", std::nullopt)) m.transmittance = *tr;
    else m.transmittance = zero;
    const std::string mfile = info ? info->file : file;
    const std::string label = "material \"" + name + "\"";
    origin = {mfile, info && info->newmtl_line ? at_line(info->newmtl_line) + " (" + label + ")" : label};
    if (info)
      for (const auto &[k, line] : info->key_line) key_where[k] = at_line(line) + " (" + k + " of " + label + ")";
  } else if (ctx.scene_materials.count(name)) {
    origin = {ctx.scene_file, "/materials/" + name};
  } else {
    throw InputError(file, where, "unknown material name \"" + name + "\": neither the MTL nor the scene's \"materials\" defines it");
  }
  scene.materials.push_back(m);
  ctx.material_origin.push_back(origin);
  ctx.material_key_where.push_back(std::move(key_where));
  return int(scene.materials.size()) - 1;
}

}  // namespace

bool bounds_area(const InputTriangle &t) {
  const double l = std::max({(t.p[1] - t.p[0]).squaredNorm(), (t.p[2] - t.p[1]).squaredNorm(),
                             (t.p[0] - t.p[2]).squaredNorm()});
  return l > 0 && t.area_m2() > 1e-12 * l;
}

int resolve_surface(Scene &scene, const std::string &name, const std::string &file) {
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i)
    if (scene.surfaces[i].name == name && scene.surfaces[i].file == file) return int(i);
  scene.surfaces.push_back({name, file, std::nullopt});
  return int(scene.surfaces.size()) - 1;
}

// Adds one polygon (scene-space corners) to the scene, triangulated. A face that keeps no
// area (fewer than 3 distinct corners, or all of them collinear) is dropped and counted;
// zero-area slivers of a kept face are left out silently (they carry no area).
void add_polygon(Scene &scene, std::vector<Vec3> poly, int surface, int material) {
  // Repeated corners in a row ("f 1 2 2 3", or equal positions) carry no edge.
  std::vector<Vec3> clean;
  for (const Vec3 &p : poly)
    if (clean.empty() || p != clean.back()) clean.push_back(p);
  while (clean.size() > 1 && clean.front() == clean.back()) clean.pop_back();
  std::size_t kept = 0;
  for (const auto &t : triangulate_polygon(clean)) {
    InputTriangle tri{{clean[t[0]], clean[t[1]], clean[t[2]]}, surface, material};
    if (!bounds_area(tri)) continue;
    scene.input_area_m2 += tri.area_m2();
    scene.triangles.push_back(tri);
    ++kept;
  }
  if (kept == 0) ++scene.dropped_degenerate;
}

int define_material(Scene &scene, LoadContext &ctx, const Material &m, const std::string &file,
                    const std::string &where) {
  const int id = scene.find_material(m.name);
  if (id >= 0) return id;
  scene.materials.push_back(m);
  ctx.material_origin.push_back({file, where});
  ctx.material_key_where.emplace_back();
  return int(scene.materials.size()) - 1;
}

int scene_material(Scene &scene, LoadContext &ctx, const std::string &name, const std::string &file,
                   const std::string &where) {
  return resolve_material(scene, ctx, name, nullptr, nullptr, file, where);
}

namespace {

void load_obj(const GeometryRequest &req, Scene &scene, LoadContext &ctx) {
  const std::string file = req.path.string();
  ObjScan scan = scan_obj(req.path);

  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = false;
  cfg.vertex_color = false;
  cfg.mtl_search_path = req.path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(file, cfg))
    throw InputError(file, "", "OBJ could not be read: " + reader.Error());
  const auto &attrib = reader.GetAttrib();
  const auto &shapes = reader.GetShapes();
  const auto &mtls = reader.GetMaterials();

  std::vector<Vec3> verts(attrib.vertices.size() / 3);
  for (std::size_t i = 0; i < verts.size(); ++i) {
    Vec3 p(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
    verts[i] = req.transform * p;
  }
  std::size_t nfaces = 0;
  for (const auto &s : shapes) nfaces += s.mesh.num_face_vertices.size();
  const bool lines_known = nfaces == scan.face_line.size();
  auto mtl_info = [&](const std::string &name) -> const MtlInfo * {
    auto it = scan.mtl.find(name);
    return it == scan.mtl.end() ? nullptr : &it->second;
  };

  std::optional<int> forced_material;
  if (req.material) {
    // The entry's "material" may name a material of this OBJ's own MTL, or one of the scene's.
    const tinyobj::material_t *own = nullptr;
    for (const auto &m : mtls)
      if (m.name == *req.material) own = &m;
    forced_material = resolve_material(scene, ctx, *req.material, own, own ? mtl_info(own->name) : nullptr,
                                       req.scene_file, req.where + "/material");
  }
  std::map<int, int> mtl_to_scene;  // tinyobj material id -> scene material
  std::size_t face = 0;
  for (const auto &shape : shapes) {
    const std::string sname = shape.name.empty() ? req.path.stem().string() : shape.name;
    const int surface = resolve_surface(scene, sname, file);
    std::size_t offset = 0;
    for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++face) {
      const std::size_t nv = shape.mesh.num_face_vertices[f];
      const std::string where = lines_known ? at_line(scan.face_line[face]) : "face " + std::to_string(face + 1);
      int material;
      if (forced_material) {
        material = *forced_material;
      } else {
        const int mid = shape.mesh.material_ids[f];
        if (mid >= 0 && mid < int(mtls.size())) {
          auto it = mtl_to_scene.find(mid);
          if (it == mtl_to_scene.end()) {
            const auto &m = mtls[mid];
            const int id = resolve_material(scene, ctx, m.name, &m, mtl_info(m.name), file, where);
            it = mtl_to_scene.emplace(mid, id).first;
          }
          material = it->second;
        } else {
          const std::string name = lines_known ? scan.face_material[face] : "";
          if (name.empty())
            throw InputError(file, where, "face has no material: no usemtl before it, and the scene "
                                          "gives no \"material\" for this file");
          const std::size_t at = scan.face_usemtl_line[face];  // name the usemtl line
          material = resolve_material(scene, ctx, name, nullptr, nullptr, file, at ? at_line(at) : where);
        }
      }
      std::vector<Vec3> poly;
      for (std::size_t k = 0; k < nv; ++k) {
        const int vi = shape.mesh.indices[offset + k].vertex_index;
        if (vi < 0 || std::size_t(vi) >= verts.size())
          throw InputError(file, where, "face refers to a vertex that does not exist");
        poly.push_back(verts[vi]);
      }
      offset += nv;
      add_polygon(scene, std::move(poly), surface, material);
    }
  }
}

// The face count a PLY or OFF header announces, to detect faces OpenMesh's reader drops.
long header_face_count(const fs::path &path, const std::string &ext) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (ext == ".ply") {
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string a, b;
      long n;
      if (ls >> a >> b >> n && a == "element" && b == "face") return n;
      if (line.rfind("end_header", 0) == 0) break;
    }
  } else {
    bool magic = false;
    while (std::getline(in, line)) {
      auto h = line.find('#');
      if (h != std::string::npos) line.resize(h);
      std::istringstream ls(line);
      std::string first;
      if (!(ls >> first)) continue;
      if (!magic && first.find("OFF") != std::string::npos) {
        magic = true;
        std::string rest;
        if (!(ls >> rest)) continue;
        first = rest;
      }
      long nv, nf;
      std::istringstream ls2(first + " " + std::string(std::istreambuf_iterator<char>(ls), {}));
      if (ls2 >> nv >> nf) return nf;
      return -1;
    }
  }
  return -1;
}

// A count read as a double, for an error message: exact while it is an integer below 2^53,
// else "2.4e+45" (a cast to an integer would be undefined past its range).
std::string count_text(double n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, n < 9007199254740992.0 ? "%.0f" : "%.3g", n);
  return buf;
}

// Checks a PLY or OFF header before OpenMesh reads the file, which loops forever on some
// malformed PLY headers and allocates whatever counts a header announces: the keywords must
// be PLY's, the header must end, and the counts must fit the file's size.
void check_openmesh_header(const fs::path &path, const std::string &ext) {
  const std::string file = path.string();
  std::error_code ec;
  const double size = double(fs::file_size(path, ec));
  if (ec || size == 0) throw InputError(file, "", "empty file");
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int line_no = 0;
  auto too_many = [&](double need, const std::string &what) {
    if (need > size)
      throw InputError(file, "header", "it announces " + what + ", more than a file of " +
                                           count_text(size) + " bytes can hold");
  };
  if (ext == ".ply") {
    std::getline(in, line);
    ++line_no;
    if (line.substr(0, 3) != "ply") throw InputError(file, "line 1", "not a PLY file (no \"ply\" magic)");
    bool binary = false, ended = false, has_element = false;
    double need = 0, element_bytes = 0, count = 0;  // bytes the body needs at least
    std::streamoff header_bytes = 0;
    while (std::getline(in, line)) {
      ++line_no;
      header_bytes = in.tellg();
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream ls(line);
      std::string key;
      ls >> key;
      const std::string where = "line " + std::to_string(line_no);
      if (key == "end_header") {
        ended = true;
        break;
      }
      if (key == "comment" || key == "obj_info" || key.empty()) continue;
      // A NUL byte ends a word for strtod but not for OpenMesh's stream, which then loops.
      if (line.find('\0') != std::string::npos) throw InputError(file, where, "a NUL byte in the PLY header");
      // Every other line exactly as the format has it: OpenMesh's header parser reads past
      // its buffers on anything else.
      std::vector<std::string> w{key};
      for (std::string x; ls >> x;) w.push_back(x);
      static const std::map<std::string, int> kBytes = {
          {"char", 1},  {"uchar", 1},  {"int8", 1},  {"uint8", 1},   {"short", 2},   {"ushort", 2},
          {"int16", 2}, {"uint16", 2}, {"int", 4},   {"uint", 4},    {"int32", 4},   {"uint32", 4},
          {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
      auto bad = [&](const std::string &why) { throw InputError(file, where, why + ": \"" + line.substr(0, 80) + "\""); };
      if (key == "format") {
        if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian") ||
            w[2] != "1.0")
          bad("expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
        binary = w[1] != "ascii";
      } else if (key == "element") {
        char *end = nullptr;
        const double n = w.size() == 3 ? std::strtod(w[2].c_str(), &end) : -1;
        if (w.size() != 3 || end == w[2].c_str() || *end || n < 0 || n != std::floor(n))
          bad("expected \"element NAME COUNT\"");
        need += count * std::max(element_bytes, 1.0);
        count = n, element_bytes = 0, has_element = true;
      } else if (key == "property") {
        if (!has_element) bad("a property before any element");
        if (w.size() == 5 && w[1] == "list") {
          if (!kBytes.count(w[2]) || !kBytes.count(w[3])) bad("unknown PLY list types");
          element_bytes += binary ? kBytes.at(w[2]) : 2;
        } else if (w.size() == 3 && kBytes.count(w[1])) {
          element_bytes += binary ? kBytes.at(w[1]) : 2;  // ASCII: a digit and a separator at least
        } else {
          bad("expected \"property TYPE NAME\" or \"property list COUNT_TYPE TYPE NAME\"");
        }
      } else {
        throw InputError(file, where, "unknown PLY header keyword \"" + key + "\"");
      }
      if (line_no > 10000) break;
    }
    if (!ended) throw InputError(file, "header", "the PLY header has no end_header");
    need += count * std::max(element_bytes, 1.0);
    too_many(double(header_bytes) + need, "elements that need at least " + count_text(need) + " bytes");
    return;
  }
  // OFF: [ST][C][N][4][n]OFF, then (possibly on the same line) the vertex, face and edge counts.
  std::string rest;
  bool binary = false;
  while (std::getline(in, line)) {
    ++line_no;
    line.resize(std::min(line.find('#'), line.size()));
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (rest.empty()) {
      // The keyword, whole: [ST][C][N]OFF[ BINARY] (OpenMesh's reader loops forever on "OFF2").
      std::istringstream words(line);
      std::string magic;
      words >> magic;
      static const std::regex kMagic("(ST)?C?N?OFF(BINARY)?");
      if (!std::regex_match(magic, kMagic))
        throw InputError(file, "line " + std::to_string(line_no),
                         "not an OFF header: \"" + magic.substr(0, 40) + "\" (expected OFF, COFF, NOFF, STOFF…)");
      binary = magic.find("BINARY") != std::string::npos;
      std::string after;
      words >> std::ws;
      std::getline(words, after);
      if (after.rfind("BINARY", 0) == 0) binary = true, after = after.substr(6);
      rest = " " + after + " ";
      if (rest.find_first_not_of(" \t\r") == std::string::npos || binary) continue;
    } else {
      rest += line + " ";
    }
    break;
  }
  if (binary) return;  // counts are binary too: OpenMesh's reader is given the bytes as they are
  std::istringstream ls(rest);
  double nv = -1, nf = -1;
  if (!(ls >> nv >> nf) || nv < 0 || nf < 0)
    throw InputError(file, "line " + std::to_string(line_no), "the OFF header needs vertex and face counts");
  too_many(nv * 6 + nf * 8, count_text(nv) + " vertices and " + count_text(nf) + " faces");
}

// Whether an OFF file's header says BINARY (its body is then not text).
bool off_is_binary(const fs::path &path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    line.resize(std::min(line.find('#'), line.size()));
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    return line.find("BINARY") != std::string::npos;
  }
  return false;
}

// An ASCII OFF file without its comments and blank lines.
std::string strip_off_comments(const fs::path &path) {
  std::ifstream in(path, std::ios::binary);
  std::string line, out;
  while (std::getline(in, line)) {
    line.resize(std::min(line.find('#'), line.size()));
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    out += line + "\n";
  }
  return out;
}

void load_openmesh(const GeometryRequest &req, Scene &scene, LoadContext &ctx, const std::string &ext) {
  const std::string file = req.path.string();
  if (std::error_code ec; !fs::exists(req.path, ec)) throw InputError(file, "", "cannot open file (missing or unreadable)");
  if (!req.material)
    throw InputError(req.scene_file, req.where,
                     "PLY and OFF files carry no materials: give this geometry entry a \"material\"");
  const int material =
      resolve_material(scene, ctx, *req.material, nullptr, nullptr, req.scene_file, req.where + "/material");
  const int surface = resolve_surface(scene, req.surface.value_or(req.path.stem().string()), file);
  check_openmesh_header(req.path, ext);
  OpenMesh::PolyMesh_ArrayKernelT<OpenMesh::DefaultTraitsDouble> mesh;
  OpenMesh::IO::Options opt;
  bool read = false;
  if (ext == ".off" && !off_is_binary(req.path)) {
    // OFF allows "#" comments, which OpenMesh's reader does not skip (it then silently reads
    // no faces): it gets the text without them.
    std::istringstream text(strip_off_comments(req.path));
    read = OpenMesh::IO::read_mesh(mesh, text, ".off", opt);
  } else {
    read = OpenMesh::IO::read_mesh(mesh, file, opt);
  }
  if (!read) throw InputError(file, "", "OpenMesh could not read this " + ext.substr(1) + " file (malformed?)");
  for (auto v : mesh.vertices()) {
    const auto &p = mesh.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InputError(file, "vertex " + std::to_string(v.idx()), "non-finite coordinate (NaN or infinity)");
  }
  const long announced = header_face_count(req.path, ext);
  if (announced > long(mesh.n_faces()))
    scene.warnings.push_back(file + ": OpenMesh's reader kept " + std::to_string(mesh.n_faces()) + " of " +
                             std::to_string(announced) +
                             " faces (non-manifold or degenerate faces are dropped); convert to OBJ to keep them");
  for (auto f : mesh.faces()) {
    std::vector<Vec3> poly;
    for (auto v : mesh.fv_range(f)) {
      const auto &p = mesh.point(v);
      poly.push_back(req.transform * Vec3(p[0], p[1], p[2]));
    }
    add_polygon(scene, poly, surface, material);
  }
}

}  // namespace

std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Vec3> &poly) {
  const int n = int(poly.size());
  std::vector<std::array<int, 3>> out;
  if (n < 3) return out;
  if (n == 3) return {{0, 1, 2}};
  // Newell's normal, then ear clipping in the plane it defines; the polygon is
  // counter-clockwise in that plane by construction.
  Vec3 nrm(0, 0, 0);
  for (int i = 0; i < n; ++i) nrm += poly[i].cross(poly[(i + 1) % n]);
  if (!(nrm.norm() > 0)) return out;
  nrm.normalize();
  const Vec3 a = (std::abs(nrm.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(nrm).normalized();
  const Vec3 b = nrm.cross(a);
  std::vector<Eigen::Vector2d> q(n);
  for (int i = 0; i < n; ++i) q[i] = {poly[i].dot(a), poly[i].dot(b)};
  auto cross2 = [](const Eigen::Vector2d &o, const Eigen::Vector2d &p, const Eigen::Vector2d &r) {
    return (p - o).x() * (r - o).y() - (p - o).y() * (r - o).x();
  };
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  while (idx.size() > 3) {
    const int m = int(idx.size());
    int ear = -1;
    for (int i = 0; i < m && ear < 0; ++i) {
      const int i0 = idx[(i + m - 1) % m], i1 = idx[i], i2 = idx[(i + 1) % m];
      if (cross2(q[i0], q[i1], q[i2]) <= 0) continue;  // reflex or flat corner
      bool blocked = false;
      for (int j : idx) {
        // Corners at the same place as the ear's own (the two ends of a keyhole's bridge, which
        // joins a hole to the outline) do not block it.
        if (poly[j] == poly[i0] || poly[j] == poly[i1] || poly[j] == poly[i2]) continue;
        if (cross2(q[i0], q[i1], q[j]) >= 0 && cross2(q[i1], q[i2], q[j]) >= 0 &&
            cross2(q[i2], q[i0], q[j]) >= 0) {
          blocked = true;
          break;
        }
      }
      if (!blocked) ear = i;
    }
    if (ear < 0) {
      // No ear: drop a flat corner (it bounds no area) and try again.
      for (int i = 0; i < m && ear < 0; ++i)
        if (cross2(q[idx[(i + m - 1) % m]], q[idx[i]], q[idx[(i + 1) % m]]) == 0) ear = i;
      if (ear >= 0) {
        idx.erase(idx.begin() + ear);
        continue;
      }
      // Not a simple polygon: a fan of what is left is the best there is.
      for (std::size_t k = 1; k + 1 < idx.size(); ++k) out.push_back({idx[0], idx[k], idx[k + 1]});
      return out;
    }
    out.push_back({idx[(ear + m - 1) % m], idx[ear], idx[(ear + 1) % m]});
    idx.erase(idx.begin() + ear);
  }
  out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

void load_geometry(const GeometryRequest &req, Scene &scene, LoadContext &ctx) {
  const std::string ext = lower(req.path.extension().string());
  // Options of one format, given to another: refused before the file is read.
  if (req.apertures && ext != ".hbjson")
    throw InputError(req.scene_file, req.where + "/apertures", "\"apertures\" is for Honeybee models (.hbjson)");
  if (req.emission_scale_lm_m2 && !assimp_format(ext))
    throw InputError(req.scene_file, req.where + "/emission_scale_lm_m2",
                     "\"emission_scale_lm_m2\" is for the formats read by Assimp (gltf, glb, fbx, dae, 3ds, stl, dxf)");
  if (ext == ".obj") {
    if (req.surface)
      throw InputError(req.scene_file, req.where + "/surface",
                       "OBJ files name their own surfaces (groups); \"surface\" is for PLY and OFF");
    load_obj(req, scene, ctx);
  } else if (ext == ".ply" || ext == ".off") {
    load_openmesh(req, scene, ctx, ext);
  } else if (ext == ".hbjson") {
    if (req.surface || req.material)
      throw InputError(req.scene_file, req.where + (req.surface ? "/surface" : "/material"),
                       "a Honeybee model names its own surfaces and materials");
    load_hbjson(req, scene, ctx);
  } else if (assimp_format(ext)) {
    load_assimp(req, scene, ctx);
  } else {
    throw InputError(req.scene_file, req.where.empty() ? "" : req.where + "/file",
                     "unsupported geometry format \"" + ext +
                         "\" (obj, ply, off, hbjson, gltf, glb, fbx, dae, 3ds, stl, dxf)");
  }
}

bool bare_model_format(const std::string &lower_ext) {
  return lower_ext == ".obj" || lower_ext == ".hbjson" || assimp_format(lower_ext);
}

Vec3 format_up(const std::string &lower_ext) { return lower_ext == ".hbjson" ? Vec3::UnitZ() : Vec3::UnitY(); }

}  // namespace lw
