// Private: reading OBJ (with MTL), PLY and OFF geometry into a scene.
#pragma once

#include "lightwell/scene.h"

#include <Eigen/Geometry>

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace lw {

struct GeometryRequest {
  std::filesystem::path path;       // resolved file path
  std::string scene_file;           // for error messages
  std::string where;                // JSON path of the geometry entry ("" for a bare OBJ)
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  std::optional<std::string> material;  // material of every face (required for PLY/OFF)
  std::optional<std::string> surface;   // surface name (PLY/OFF; default: the file's stem)
};

struct LoadContext {
  std::string scene_file;                 // the scene file, for materials it defines
  std::set<std::string> scene_materials;  // names the scene file defines
  // Per scene material: the file and place that defined it, for error messages.
  std::vector<std::pair<std::string, std::string>> material_origin;
  // Per scene material: for MTL materials, "line N (Kd of material "x")" by statement.
  std::vector<std::map<std::string, std::string>> material_key_where;
};

// Appends the file's faces (triangulated, transformed, degenerate ones dropped), its
// surfaces and the materials it uses to `scene`. Throws InputError.
void load_geometry(const GeometryRequest &req, Scene &scene, LoadContext &ctx);

// Triangulates a simple planar polygon (ear clipping in its best-fit plane). Returns
// index triples into `poly`; empty if the polygon is degenerate.
std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Vec3> &poly);

}  // namespace lw
