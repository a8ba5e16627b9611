// Private: reading glTF 2.0, FBX, COLLADA, 3DS, STL and DXF geometry through Assimp.
// Assimp's types stay in assimp_io.cpp.
#pragma once

#include "geometry_io.h"

#include <string>

namespace lw {

// Whether load_assimp reads files of this extension: "gltf", "glb", "fbx", "dae", "3ds",
// "stl" or "dxf", lower case, with or without the leading dot (".gltf" as
// std::filesystem::path::extension() gives it).
bool assimp_format(const std::string &lower_ext);

// Appends the file's faces (in scene space, metres: see assimp_io.cpp for each format's
// units and axes), its surfaces and the materials they use to `scene`, like load_geometry.
// Throws InputError.
void load_assimp(const GeometryRequest &req, Scene &scene, LoadContext &ctx);

}  // namespace lw
