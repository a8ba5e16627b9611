// The hierarchical method's solved state, kept with the solution so that grids can gather
// from the hierarchy (hierarchical_lighting.cpp), and the pieces its files share. Private to
// solver/src; RadiositySolution holds it as an opaque HierarchicalSolve.
#pragma once

#include "hierarchy.h"
#include "links.h"

#include "lightwell/radiosity.h"

#include <functional>
#include <memory>
#include <vector>

namespace lw {

struct HierarchicalSolve {
  explicit HierarchicalSolve(const PatchMesh &mesh) : h(mesh) {}
  hr::Hierarchy h;
  std::vector<Rgb> group_b;   // mean radiosity of each group (lm/m²)
  std::vector<Rgb> group_e;   // mean own exitance of each group (lm/m²)
  // First moments Σ A B (c − c_g), Σ A E (c − c_g) of each group (lm m; rows x, y, z).
  std::vector<Eigen::Matrix3d> group_b1, group_e1;
  double mean_irradiance_lx = 0;  // area-weighted mean over the leaves, Y (grids' tolerance)
  std::vector<double> row_sum;    // per face of the solution's patches: Σ_j F_ij over the links
  double link_tolerance = 0;
  FormFactorSettings form_factors;
  std::vector<std::uint32_t> leaf_nodes;  // the leaves' node ids, in the order of ManyRhs's vectors
};

// Many right-hand sides through one hierarchy (annual daylight coefficients). After the solve
// of the scene itself, `ready` sees the hierarchy with the scene's radiosities (to record
// grids' gathers); then, for r = 0 … count − 1, `direct` gives each leaf's direct illuminance
// (lx, white; leaves as in HierarchicalSolve::leaf_nodes, the vector zeroed), the system is
// solved again on the same links to `tolerance`, and `done` reads that solution's group
// radiosities (hs.group_b, group_b1). The solution returned is the scene's own.
struct ManyRhs {
  std::size_t count = 0;
  double tolerance = 1e-4;
  std::function<void(const HierarchicalSolve &hs)> ready;
  std::function<void(std::size_t r, std::vector<double> &leaf_lx)> direct;
  std::function<void(std::size_t r, const HierarchicalSolve &hs)> done;
};

// A grid point's gather from the hierarchy as weights on group radiosities, to replay on the
// solutions of other right-hand sides: illuminance += weight B_g + grad · B1_g (grad already / π).
struct GatherTerm {
  std::uint32_t group;
  float weight;
  float grad[3];
};

namespace hr {

// The point sources' direct illuminance on every patch (lx, per channel), through the
// hierarchy: a light's rays prove whole clusters hidden, so a light costs what it can see;
// at the patches it reaches it is exact, as in the dense solve (lighting.cpp's kernel, the
// same seeds). Fills `lights_of` (the lights that reach each patch, CSR by patch) and
// `partial` (a shadow boundary crosses the patch).
struct PatchDirect {
  std::vector<Rgb> lx;        // point sources and daylight
  std::vector<Rgb> daylight;  // the daylight part (sky, ground beyond the scene, sun)
  std::vector<std::uint32_t> light_begin, light;  // CSR: patch i's lights at [begin[i], begin[i+1])
  std::vector<std::uint8_t> partial;
  std::uint64_t rays = 0;
};
PatchDirect patch_direct(const Scene &scene, const Hierarchy &h, const RayEngine &rays, const FormFactorSettings &ff);

// The grid's points' illuminance gathered from the hierarchy (radiosity.h's
// grid_illuminance, which adds the summary).
GridResult grid_from_hierarchy(const Scene &scene, const Grid &grid, const HierarchicalSolve &hs,
                               const RayEngine &rays);

// The gather at x (facing nx) that grid_from_hierarchy makes, as terms: its ε from the
// hierarchy's radiosities and `direct_lx`, the point's direct light. Emitters' exitance is
// counted as reflected light: use it where nothing emits.
std::vector<GatherTerm> record_gather(const HierarchicalSolve &hs, const RayEngine &rays, const Vec3 &x,
                                      const Vec3 &nx, std::uint64_t salt, const Rgb &direct_lx);
// The illuminance that the terms give on hs's present radiosities (lx per channel).
Rgb replay_gather(const HierarchicalSolve &hs, const std::vector<GatherTerm> &terms);

// A conforming mesh of the leaves: where a split element meets an unsplit neighbour of its
// planar region, the neighbour is fanned about its centroid through the split's edge
// midpoints, so that every vertex is shared and vertex radiosities stay continuous.
// `face_leaf[f]` is the leaf (an index into `leaves`) that face f lies in.
PatchMesh conforming_leaf_mesh(const Hierarchy &h, const std::vector<std::uint32_t> &leaves,
                               std::vector<std::uint32_t> *face_leaf);

}  // namespace hr

// The hierarchical method (hierarchical.cpp), called by solve_radiosity; with `many`, more
// right-hand sides after it.
void solve_hierarchical(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays, const SolveSettings &st,
                        RadiositySolution &sol, const ManyRhs *many = nullptr);

}  // namespace lw
