// lightwell — the radiosity solve: B_i = E_i + ρ_i Σ_j F_ij B_j per RGB channel, vertex
// radiosities, illuminance at measurement points, energy balance and the baked solution.
//
// Units: exitance and radiosity in lm/m², illuminance in lx, flux in lm, luminance in cd/m²
// (B/π for a Lambertian surface). Colour is linear Rec.709 RGB; photometric values are Y.
#pragma once

#include "lightwell/form_factors.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lw {

enum class SolveMethod { Auto, GaussSeidel, Jacobi, Progressive, Direct, Hierarchical };
SolveMethod parse_method(const std::string &name);  // throws std::invalid_argument
const char *method_name(SolveMethod m);

// Hierarchical radiosity with clustering (docs/hierarchical.md).
struct HierarchicalSettings {
  // τ: a link may carry wrongly at most ε = τ × Σ_i A_i B_i / N, the mean flux of a patch (lm),
  // times its receiver's irradiance over the scene's mean (at least 0.1, at most 1).
  double link_tolerance = 0.03;
  // Elements below the patches split while their longest edge is at least twice this (m);
  // 0: a quarter of the scene's max_edge_m.
  double min_element_m = 0;
  int max_passes = 6;  // refine → solve passes at most
  // Refinement has settled when a pass splits fewer than this share of the links.
  double settled_share = 0.01;
};

// Past this many patches, `auto` solves hierarchically: there it is faster than the dense
// solve at equal accuracy (docs/hierarchical.md, "Choosing the method").
constexpr std::size_t kAutoHierarchicalPatches = 1000;

struct SolveSettings {
  SolveMethod method = SolveMethod::Auto;
  // Gathering methods stop when the relative residual Σ A_i |r_i| / Σ A_i B_i (the
  // unbalanced share of the radiosity flux, worst channel) falls below this; progressive
  // refinement stops when the unshot flux falls below this fraction of the emitted flux.
  double tolerance = 1e-5;
  double progressive_tolerance = 1e-3;  // "light absorbed": 0.1% of the emitted flux unshot
  int max_iterations = 10000;           // sweeps (gathering) or shots / 1000 (progressive)
  double memory_budget_gib = 2.0;       // dense float matrix budget; past it, progressive
  bool ambient = false;                 // progressive: add the ambient term to the result
  FormFactorSettings form_factors;
  HierarchicalSettings hierarchical;
};

struct StageTime {
  std::string stage;
  double seconds = 0;
};

struct EnergyBalance {
  double emitted_lm = 0;   // emitters' Σ E_i A_i, point sources' flux and the daylight that lands (Y)
  double absorbed_lm = 0;  // Σ (1 − ρ_i) A_i H_i (Y)
  double escaped_lm = 0;   // flux leaving through openings: Σ A_j B_j (1 − Σ_k F_jk) + point flux hitting nothing
                           // (dense: each patch clamped at 0; hierarchical: net over the leaves, see hierarchical.cpp)
  double relative_error() const {
    return emitted_lm > 0 ? std::abs(absorbed_lm + escaped_lm - emitted_lm) / emitted_lm : 0.0;
  }
};

// What the hierarchical method built and how its time went.
struct HierarchyStats {
  std::size_t clusters = 0, elements = 0, leaves = 0;  // elements: patches and the pieces split below them
  std::size_t links = 0, element_links = 0, kernel_links = 0, partial_links = 0;
  std::uint64_t hidden_pairs = 0;   // pairs found hidden, dropped once and never refined
  std::uint64_t pairs_evaluated = 0;
  double link_bytes = 0;            // links, their coefficients and adjacency
  double epsilon_lm = 0;            // the final pass's ε
  double link_tolerance = 0;        // τ as used (raised if the memory budget asked)
  double min_element_m = 0;
  int passes = 0;
  double refine_seconds = 0, visibility_thread_seconds = 0, solve_seconds = 0;  // timings.json, not report.json
};

// A run's wall times and peak resident memory, written to OUTDIR/timings.json apart from
// the results (report.json and the rest), which are then byte-identical from run to run
// whatever the thread count (docs/outputs.md). `hierarchy`: its refine and solve times too.
void write_timings(const std::string &outdir, const std::vector<StageTime> &stages, double total_seconds,
                   const HierarchyStats *hierarchy = nullptr);
double peak_resident_mib();  // this process's peak resident memory so far (MiB)

// Makes OUTDIR and withdraws its report.json, which marks a complete
// result, before the first output is replaced: a run killed halfway then leaves no report
// beside a mix of old and new files. Each output is then written atomically, the report last;
// the temporary files of a run killed before (NAME.tmpDIGITS) are removed.
void begin_outputs(const std::string &outdir);

struct HierarchicalSolve;  // the hierarchy as solved, for grids (opaque)

struct RadiositySolution {
  std::vector<Rgb> emission;           // E_i: own exitance (lm/m²)
  std::vector<Rgb> direct_points_lx;   // illuminance from point sources, patch average (lx)
  std::vector<Rgb> direct_daylight_lx;  // from the sky, the ground beyond the scene and the sun (lx); empty without a sky
  std::vector<Rgb> radiosity;          // B_i (lm/m²)
  std::vector<Rgb> irradiance_lx;      // H_i = Σ_j F_ij B_j + point sources + daylight: incident illuminance (lx)
  std::vector<Rgb> vertex_radiosity;   // per OpenMesh vertex (lm/m²)

  SolveMethod method = SolveMethod::Auto;  // the method that ran
  int iterations = 0;       // sweeps, or shots for progressive
  double residual = 0;      // final relative residual (gathering) or unshot fraction (progressive)
  double unshot_fraction = 0;
  bool converged = false;
  std::uint64_t rays = 0;   // form-factor and point-source rays
  FormFactorDiagnostics form_factors;
  EnergyBalance energy;
  std::vector<StageTime> stages;
  double matrix_bytes = 0;  // dense matrix memory (0 when matrix-free)
  std::vector<std::string> warnings;  // what the solve noticed but could go on with

  // Hierarchical: the leaves that the per-patch arrays above refer to, where refinement split
  // patches (null: they are the input mesh's patches), and the hierarchy, which grids gather
  // from. Both refer to the input mesh, which must outlive them.
  std::shared_ptr<const PatchMesh> leaves;
  std::shared_ptr<const HierarchicalSolve> hierarchy;
  HierarchyStats hierarchy_stats;
  // The patches of the per-patch arrays: the leaves, or else `input`.
  const PatchMesh &patches(const PatchMesh &input) const { return leaves ? *leaves : input; }
};

// Solves the scene's radiosity on `mesh`. Throws std::runtime_error on no convergence
// within max_iterations (the message says how far it got).
RadiositySolution solve_radiosity(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                  const SolveSettings &settings);

// The solve's building blocks, public so that tests can check each.

// Point sources' direct illuminance on every patch, averaged over the patch with visibility:
// exact solid angle (isotropic) or projected solid angle (Lambertian) times the unoccluded
// fraction of shadow rays to stratified points.
std::vector<Rgb> point_source_irradiance(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                         const FormFactorSettings &ff, std::uint64_t *rays_cast = nullptr);

// Daylight's direct illuminance on every patch (lx, white), averaged over the patch: the sky
// and the ground beyond the scene at stratified points, and the sun through stratified shadow
// rays (docs/daylight.md). Empty when the scene has no sky.
std::vector<Rgb> daylight_irradiance(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                     const FormFactorSettings &ff, std::uint64_t *rays_cast = nullptr);

// One light's illuminance at p facing n (lx, Y per unit of its colour), with visibility: a
// shadow ray to its centre, or, near a luminaire's opening, one to each of the opening's
// cells (docs/luminaires.md). `rays_cast` counts the rays.
double light_illuminance_at(const PointLight &light, const RayEngine &rays, const Vec3 &p, const Vec3 &n,
                            std::uint64_t *rays_cast = nullptr);

// Vertex values from patch values, mean-preserving: per planar region, the least-squares
// fit of the patches' means by the linear interpolant's, with a small penalty on its kinks
// between patches (solver/src/reconstruction.cpp, docs/render.md). It reproduces linear
// fields exactly and keeps each region's integral; values are clamped at zero.
std::vector<Rgb> vertex_values(const PatchMesh &mesh, const std::vector<Rgb> &patch_values);

struct PointIlluminance {
  Vec3 position_m, normal;
  double direct_lx = 0, indirect_lx = 0;  // photometric Y
  Rgb direct_rgb{0, 0, 0}, indirect_rgb{0, 0, 0};
  double total_lx() const { return direct_lx + indirect_lx; }
};

struct GridResult {
  std::string name;
  std::vector<PointIlluminance> points;
  double e_avg_lx = 0, e_min_lx = 0, e_max_lx = 0;
  double uniformity_u0() const { return e_avg_lx > 0 ? e_min_lx / e_avg_lx : 0.0; }
  double min_over_max() const { return e_max_lx > 0 ? e_min_lx / e_max_lx : 0.0; }
  double cell_area_m2 = 0;  // the area each point stands for (m²); 0 for a list of points
  // Each light's direct flux onto the grid's surface (lm, Y), by the lights' order in the
  // scene; with cell_area_m2 = 0, all zero.
  std::vector<double> light_flux_lm;
};

// Illuminance at a grid's points: direct from point sources and emitters (own exitance E_j),
// indirect from every patch's reflected exitance B_j − E_j, both with visibility. A
// hierarchical solution gathers from its hierarchy, each node at the level the point needs;
// any other from every patch (`mesh` is the input mesh either way).
GridResult grid_illuminance(const Scene &scene, const Grid &grid, const PatchMesh &mesh,
                            const RayEngine &rays, const FormFactors &ff, const RadiositySolution &sol);

// The baked solution, for `render` and `view` without solving again: patches, materials,
// lights, views and radiosities. Binary, little-endian, versioned; written atomically.
struct BakedSolution {
  std::string scene_name;
  std::vector<Material> materials;
  std::vector<PointLight> lights;
  std::vector<View> views;
  Vec3 up{0, 1, 0};  // the scene's up (unit); +y in files written before LWBAKE03
  std::vector<Vec3> vertices_m;
  std::vector<std::array<int, 3>> faces;  // vertex indices per patch
  std::vector<int> face_material, face_surface;
  std::vector<Rgb> face_radiosity, face_emission, face_irradiance_lx, vertex_radiosity;
};
// `mesh`: the input mesh; a hierarchical solution bakes its leaves.
BakedSolution bake(const Scene &scene, const PatchMesh &mesh, const RadiositySolution &sol);
void write_baked(const std::string &path, const BakedSolution &b);
BakedSolution read_baked(const std::string &path);  // throws InputError

// The patch mesh of a baked solution, for ray casting: patch i is baked face i, with its
// corners in the face's vertex order (so a hit's barycentrics weight faces[i]'s vertices).
PatchMesh patch_mesh_of(const BakedSolution &b);

}  // namespace lw
