// lightwell — meshing: a scene's input faces become radiosity patches.
//
// Every input surface is cut into triangular patches no longer than the maximum edge
// length (CGAL constrained Delaunay refinement of each planar region). A patch never
// straddles two surfaces or two materials, and patches share vertices only within one
// planar region of one surface and material, so vertex radiosities never blend across a
// crease or a material edge.
#pragma once

#include "lightwell/scene.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstddef>
#include <string>
#include <vector>

namespace lw {

struct PatchMeshTraits : public OpenMesh::DefaultTraitsDouble {
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<PatchMeshTraits>;

// Per-patch data, one entry per OpenMesh face, in face-index order. The same values live
// in the mesh's face properties; this flat copy is made once, when the mesh is built, so
// that the hot loops of form factors and rendering read contiguous memory.
struct Patch {
  Vec3 v[3];        // corners (m), counter-clockwise about `normal`
  int vertex[3] = {-1, -1, -1};  // the OpenMesh vertex index of each corner, in v's order
  Vec3 normal;      // unit normal, the side that emits and receives
  Vec3 centroid_m;
  double area_m2 = 0;
  int surface = -1;
  int material = -1;
  int region = -1;  // planar region: vertices are shared only within one region
};

// Named OpenMesh face properties of a patch mesh ("area_m2", "normal", "centroid_m",
// "surface_id", "material_id", "region_id").
struct PatchProperties {
  OpenMesh::FPropHandleT<double> area_m2;
  OpenMesh::FPropHandleT<Vec3> normal;
  OpenMesh::FPropHandleT<Vec3> centroid_m;
  OpenMesh::FPropHandleT<int> surface, material, region;
};

class PatchMesh {
public:
  // Topology: vertex-face adjacency and boundary flags come from here (OpenMesh).
  const OMesh &mesh() const { return mesh_; }
  const PatchProperties &properties() const { return props_; }
  const std::vector<Patch> &patches() const { return patches_; }
  std::size_t size() const { return patches_.size(); }
  const Patch &operator[](std::size_t i) const { return patches_[i]; }
  int region_count() const { return region_count_; }

  // Builds the mesh from triangles that are already patches (no refinement). Each triangle
  // is its own region unless `regions` gives one id per triangle; vertices at equal
  // positions within a region are shared. Degenerate triangles are dropped.
  static PatchMesh from_triangles(const std::vector<InputTriangle> &tris,
                                  const std::vector<int> &regions = {});

  double total_area_m2() const;
  double max_edge_m() const;

private:
  friend class PatchMeshBuilder;
  OMesh mesh_;
  PatchProperties props_;
  std::vector<Patch> patches_;
  int region_count_ = 0;
};

struct MeshingStats {
  std::size_t surfaces = 0, regions = 0, patches = 0, vertices = 0;
  std::size_t dropped_degenerate = 0;
  double input_area_m2 = 0, patch_area_m2 = 0;
  double min_patch_area_m2 = 0, max_patch_area_m2 = 0;
  double max_edge_m = 0;
  std::vector<std::string> warnings;  // what meshing noticed but could go on with
};

// Subdivides every input surface of the scene into patches. The edge-length target of a face
// is its surface's max_edge_m if set, else its material's, else scene.meshing.max_edge_m.
// A scene estimated to make more than scene.meshing.max_patches patches is refused before
// any work, with an InputError that gives the estimate and the memory it would need.
PatchMesh mesh_scene(const Scene &scene, MeshingStats *stats = nullptr);

// The number of patches mesh_scene would make, estimated from the faces' areas and edge
// targets (within about a factor of 2), in moments.
double estimate_patches(const Scene &scene);

// The memory this process may still take (bytes): the kernel's MemAvailable, or less where
// a cgroup (a container, a Slurm job) caps it; LIGHTWELL_MEMORY_AVAILABLE_GIB, if set, says
// it instead (to share a machine, and for tests). 0 where none of them can be read. Meshing
// and the solvers refuse up front what would not fit, rather than meet the OOM killer.
double available_memory_bytes();

// Patch-mesh data for VTK XML PolyData export: named per-cell and per-point arrays.
struct VtkArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  // size = components × (cells or points)
};

// Writes the patch mesh as .vtp (VTK XML PolyData), atomically (temp file, then rename).
// The standard cell arrays (patch_id, surface_id, material_id, region_id, area_m2,
// reflectance, emission_lm_m2) are always written; `cell_arrays`/`point_arrays` add more.
void write_patches_vtp(const std::string &path, const Scene &scene, const PatchMesh &mesh,
                       const std::vector<VtkArray> &cell_arrays = {},
                       const std::vector<VtkArray> &point_arrays = {});

// Writes points (with normals) as .vtp vertices with per-point arrays, atomically.
void write_points_vtp(const std::string &path, const std::vector<Vec3> &points_m,
                      const std::vector<Vec3> &normals, const std::vector<VtkArray> &point_arrays);

// Writes `text` to `path` atomically: a temporary file beside it, then a rename.
void write_file_atomic(const std::string &path, const std::string &text);

// Hash of a point's exact position (−0 and +0 alike), for welding points by position:
// std::unordered_map<Vec3, int, PositionHash>.
struct PositionHash {
  std::size_t operator()(const Vec3 &p) const;
};

}  // namespace lw
