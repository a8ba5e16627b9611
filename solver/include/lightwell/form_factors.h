// lightwell — the ray engine (Embree 3, behind a pimpl) and form factors with visibility.
//
// F_ij = 1/A_i ∫_Ai ∫_Aj cosθi cosθj / (π r²) V(x, y) dA_j dA_i: the fraction of the energy
// leaving patch i that arrives at patch j. Units: lengths in m, areas in m².
#pragma once

#include "lightwell/meshing.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace lw {

// One Embree device and scene over a patch mesh (geometry ID 0, primitive ID = patch index).
// Non-copyable; thread-safe for queries once built.
//
// Thin glazing (Material::thin_glazing) passes light: a visibility ray that crosses a pane
// carries on, weighted by the pane's glazing_transmittance at the ray's angle of incidence
// (docs/form-factors.md). Built from a mesh alone, every patch is opaque.
class RayEngine {
public:
  struct Options {
    bool robust = false;  // RTC_SCENE_FLAG_ROBUST: watertight traversal, 3× the form factors' time
    // ε = epsilon_relative × scene diagonal, clamped to [1 µm, 1 mm], and at each ray end
    // never below 64 float ulps of that end's coordinates (docs/form-factors.md).
    double epsilon_relative = 1e-5;
  };
  explicit RayEngine(const PatchMesh &mesh);
  RayEngine(const PatchMesh &mesh, Options options);
  // Patches whose material (materials[patch.material]) is thin glazing pass light.
  RayEngine(const PatchMesh &mesh, const std::vector<Material> &materials);
  RayEngine(const PatchMesh &mesh, const std::vector<Material> &materials, Options options);
  ~RayEngine();
  RayEngine(const RayEngine &) = delete;
  RayEngine &operator=(const RayEngine &) = delete;

  // Shadow-ray offset (m), relative to the scene's size: both ends of a visibility ray
  // move this far along their normals, or further where float precision needs it (far from
  // the scene's centre). This is the largest offset anywhere in the scene.
  double epsilon_m() const;
  double scene_diagonal_m() const;

  // The fraction of light that passes along the segment from p to q: 1 when nothing is in
  // the way, 0 when an opaque patch is, else the product of the transmittances of the
  // glazing panes it crosses. Both ends are offset by ε along their normals (n_p, n_q, unit,
  // each facing the other side's half-space as it should: the caller orients them), and the
  // ray stops just short of q. One rtcOccluded1.
  double visibility(const Vec3 &p, const Vec3 &n_p, const Vec3 &q, const Vec3 &n_q) const;

  // visibility() for `count` segments p[k] → q[k] whose ends share the normals n_p, n_q,
  // into vis[k]. Returns the number with vis[k] > 0; counted as `count` rays.
  int visibility_many(const Vec3 *p, const Vec3 &n_p, const Vec3 *q, const Vec3 &n_q, int count, float *vis) const;

  // visibility() along the ray from p (offset by ε along n_p) in direction `dir` to infinity:
  // the sky or the sun seen from p. One rtcOccluded1.
  double visibility_towards(const Vec3 &p, const Vec3 &n_p, const Vec3 &dir) const;

  // The normal-incidence luminous transmittance of patch i's glazing; 0 for an opaque patch.
  double patch_transmittance(int i) const;
  bool has_glazing() const;

  struct Hit {
    bool hit = false;
    double t = 0;     // ray parameter, in units of |d| (the distance in m for a unit d)
    int patch = -1;   // patch index
    double u = 0, v = 0;  // barycentrics of the hit: p = (1-u-v) v0 + u v1 + v v2
  };
  // Closest hit along o + t d, t in (tmin, tmax); d need not be unit (t is in units of |d|).
  Hit intersect(const Vec3 &o, const Vec3 &d, double tmin, double tmax) const;

  // Occlusion rays cast so far through visibility() and visibility_many() (all threads).
  std::uint64_t rays_cast() const;

  // Raw throughput probe for benchmarks: casts `n` occlusion rays of random segments
  // between random patch points (seeded), on all threads; returns the count unoccluded.
  std::uint64_t cast_random_segments(std::uint64_t n, std::uint64_t seed) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct FormFactorSettings {
  int rays_per_pair = 16;  // visibility rays for a pair at full weight (4..32 classic)
  std::uint64_t seed = 1;
  // Adaptive ray budget (docs/form-factors.md): a pair whose unoccluded form factor is F gets
  // ceil(rays_per_pair × F / full_rays_form_factor) rays, at least min_rays_per_pair and at
  // most rays_per_pair. full_rays_form_factor = 0 gives every pair rays_per_pair.
  double full_rays_form_factor = 0.01;
  int min_rays_per_pair = 2;  // two, so that a pair's rays can disagree (penumbra, below)
  // Penumbra: when a pair's first rays disagree, it is cast up to
  // ceil(rays_per_pair × F / penumbra_rays_form_factor) rays in all (at most 256). 0: off.
  double penumbra_rays_form_factor = 0.0005;
  // A pair is "far" when its centroid distance² exceeds far_field_ratio × the larger squared
  // bounding radius of the two; far pairs, wholly in front of each other, take the point
  // kernel cosθi cosθj A_j/(π r²) on a 3 × 3-point rule instead of the contour integral.
  double far_field_ratio = 32;
  // Skip the rays of a pair that no occluder can come between (the occluders are the patches
  // that do not lie on the scene's convex hull); its visibility is then exactly 1. Applied
  // while the scene has at most 48 occluder patches, where the test is cheaper than rays.
  bool cull_unoccludable = true;
};

// Summary figures for the solve report.
struct FormFactorDiagnostics {
  double row_sum_mean = 0, row_sum_min = 0, row_sum_max = 0;  // Σ_j F_ij over patches
  double reciprocity_error_mean = 0, reciprocity_error_max = 0;  // |A_i F_ij − A_j F_ji| / (A_i F_ij)
  std::uint64_t rays = 0;           // visibility rays cast
  std::uint64_t pairs_evaluated = 0;  // front-facing pairs given an estimate
  double seconds = 0;
  // Extensions: how the pairs were treated, and which pairs the reciprocity figures cover
  // (ordered pairs with F_ij ≥ 1/N, the mean share of a row).
  std::uint64_t pairs_far = 0;         // point kernel on a 3 × 3 rule
  std::uint64_t pairs_analytic = 0;    // contour integral, adaptive over the receiver
  std::uint64_t pairs_unoccludable = 0;  // front-facing, no occluder between: no rays
  std::uint64_t pairs_penumbra = 0;      // first rays disagreed: given more
  std::uint64_t reciprocity_pairs = 0;
};

class FormFactors {
public:
  FormFactors(const PatchMesh &mesh, const RayEngine &rays, FormFactorSettings settings = {});

  // Row i of the matrix: out[j] = F_ij for every patch j (out resized to size()).
  // Deterministic: sample positions come from a hash of (i, j, seed).
  void row(int i, std::vector<float> &out) const;

  // Column i: out[j] = F_ji for every patch j, each entry exactly as row(j) computes it.
  // Progressive refinement shoots with it, so that it solves the very system that the
  // gathering methods solve.
  void column(int i, std::vector<float> &out) const;

  // Form factor from a differential receiver at p (unit normal n) to patch j, with
  // visibility: the illuminance there from patch j of uniform exitance M is M × F.
  // `salt` varies the sample pattern between receivers (e.g. a grid point's index).
  double point_to_patch(const Vec3 &p, const Vec3 &n, int j, std::uint64_t salt) const;

  // Every row, dense, N × N, row-major floats: F[i * N + j]. TBB over rows.
  std::vector<float> dense_matrix(FormFactorDiagnostics *diag = nullptr) const;

  std::size_t size() const;
  std::uint64_t rays_cast() const;

  const FormFactorSettings &settings() const { return settings_; }

  struct Cache;  // per-patch data laid out for the hot loop (form_factors.cpp)

private:
  const PatchMesh &mesh_;
  const RayEngine &rays_;
  FormFactorSettings settings_;
  std::shared_ptr<Cache> cache_;
};

// Row sums and reciprocity of a dense matrix (as from FormFactors::dense_matrix).
FormFactorDiagnostics diagnose(const PatchMesh &mesh, const std::vector<float> &F);

// Analytic, unoccluded form factor from a differential area at p (unit normal n) to a
// planar polygon (counter-clockwise about its own normal): Lambert's contour integral,
// with the polygon first clipped to p's tangent half-space.
double point_to_polygon(const Vec3 &p, const Vec3 &n, const Vec3 *poly, int count);

}  // namespace lw
