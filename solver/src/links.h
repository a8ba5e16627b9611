// Links of hierarchical radiosity and their refinement oracle (docs/hierarchical.md).
// Private to solver/src.
//
// A link joins two nodes, clusters or elements, and carries light both ways: its
// coefficients K_gh = ∫_g ∫_h cosθ cosθ' V / (π r²) dA dA' (m²), one per pair of the two
// nodes' orientation groups, are symmetric, so reciprocity holds by construction. The flux
// into group g is Σ_h K_gh B_h (lm), with B_h the mean radiosity of group h (lm/m²).
//
// Refinement splits a link into its children's links until the oracle accepts it: the flux
// it may carry wrongly, its transported flux times a relative error bound η, is at most ε.
#pragma once

#include "hierarchy.h"
#include "occluders.h"

#include "lightwell/form_factors.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace lw::hr {

// Link::pool of a link whose one coefficient k carries a constant irradiance only (no linear
// term): a pair that a plane cuts, estimated by Monte Carlo.
constexpr std::uint32_t kConstantOnly = 0xfffffffeu;

struct Link {
  std::uint32_t a = 0, b = 0;  // node ids
  float k = 0;                 // one group each side: K (m²)
  std::uint32_t pool = kNone;  // more groups: G_a × G_b coefficients (row-major) at pool[pool];
                               // kNone or kConstantOnly: k alone
  float eta_a = 0, eta_b = 0;  // the oracle's error factors of the flux into a and into b
  float vis = 1;               // visible fraction (weighted by the kernel), in (0, 1]
};

// A link named by node references, as refinement makes it (before new elements are nodes).
struct RefLink {
  NodeRef a = 0, b = 0;
  float k = 0;
  std::uint32_t pool = kNone;  // into the refinement output's pool
  float eta_a = 0, eta_b = 0, vis = 1;
};

struct OracleSettings {
  double epsilon_lm = 0;      // flux a link may carry wrongly (lm, photometric)
  double min_element_m = 0;   // an element splits while its longest edge is ≥ 2 × this
  // A rough estimate only (the hierarchical solve's first, coarse pass): pairs too close for
  // the kernel whose nodes both hold at most this many patches are left out, not refined to
  // the dense estimator. 0: off.
  std::uint32_t near_field_patches = 0;
  FormFactorSettings form_factors;  // element pairs: the dense estimator's rays and seed
};

struct RefineStats {
  std::uint64_t evaluated = 0;      // pairs the oracle judged
  std::uint64_t element_links = 0;  // accepted: element pairs (the dense estimator)
  std::uint64_t kernel_links = 0;   // accepted: a cluster on one side at least
  std::uint64_t partial_links = 0;  // accepted while partly hidden (at the minimum size)
  std::uint64_t hidden = 0;         // found hidden: dropped, never refined
  std::uint64_t sampled_links = 0;  // accepted: a plane cuts a side, the kernel sampled
  std::uint64_t splits = 0;         // pairs split into their children's, for these reasons:
  std::uint64_t split_near = 0;     //   too close for the kernel
  std::uint64_t split_cut = 0;      //   a plane cuts a side of many groups
  std::uint64_t split_error = 0;    //   the oracle's error over ε
  std::uint64_t split_visibility = 0;  // too much flux to judge with the rays allowed
  std::uint64_t split_partial = 0;  //   partly hidden
  std::uint64_t rays = 0;
  double visibility_seconds = 0;    // thread-seconds spent casting rays
  void operator+=(const RefineStats &o);
};

struct RefineOutput {
  std::vector<RefLink> links;
  std::vector<float> pool;
  RefineStats stats;
};

// The current estimate the oracle reads, per group: its mean radiosity, photometric (lm/m²),
// and the share of ε that a link into it may carry wrongly, in (0, 1]: its irradiance over
// the scene's mean, so that a dim space (a corridor lit through doors) is solved to the
// same relative accuracy as the bright ones.
struct Estimate {
  std::vector<double> b, tolerance;
};

class Refiner {
public:
  Refiner(const Hierarchy &h, const RayEngine &rays, const OracleSettings &s, const Estimate &estimate);

  // Refines the candidate pairs (in order) until the oracle accepts every link. Each pair is
  // refined on its own, depth first, so the result does not depend on the thread count;
  // `progress` (may be empty) is told of each pair finished.
  RefineOutput refine(const std::vector<std::pair<NodeRef, NodeRef>> &pairs,
                      const std::function<void()> &progress = {}) const;

  // The pairs of the root's self-interaction, expanded level by level until there are about
  // `target` of them to share among threads (refined pairs so far are in `out`).
  std::vector<std::pair<NodeRef, NodeRef>> expand_root(std::size_t target, RefineOutput &out) const;

  // Whether an accepted link must split under the current estimate, and into which pairs.
  // Returns false if it stands.
  bool recheck(const Link &l, const std::vector<float> &pool, std::vector<std::pair<NodeRef, NodeRef>> *children) const;

  // The flux into each side of a link under the current estimate, unoccluded (lm).
  void flux(const Link &l, const std::vector<float> &pool, double *into_a, double *into_b) const;

  const OracleSettings &settings() const { return s_; }

  struct Work;

private:
  void evaluate(NodeRef a, NodeRef b, Work &w) const;

  const Hierarchy &h_;
  const RayEngine &rays_;
  OracleSettings s_;
  const std::vector<double> &group_b_, &group_tol_;
  double coplanar_tolerance_ = 0;
  // Scenes with few occluders skip the rays of pairs none can come between (form_factors.h's
  // cull_unoccludable); with none at all (a convex room), every link is wholly visible.
  OccluderSet occluders_;
  bool convex_ = false;
};

// The first-order part of a kernel link: ∇_d k of the point kernel k = (n_g·d)(−n_h·d)/|d|⁴ at
// d = c_h − c_g (m⁻³). A point c_g + δ of g sees k − ∇_d k·δ of h's centroid, a point c_h + δ
// of h is seen as k + ∇_d k·δ: so a link carries a cluster's irradiance as a linear
// function over it, and a cluster's radiosity counts with its first moment.
Vec3 kernel_gradient(const Group &g, const Group &h);

// What the linear representation leaves: the largest |k(x) − (k + ∇k·δ)| over r's extent
// (r's centroid ± its radius along two axes of its plane), over k at the centroid, with y
// (normal ny) the other end; plus the bend of a group whose normals spread. 1 where r
// cannot see y.
double kernel_residual(const Group &r, const Vec3 &y, const Vec3 &ny);

// A strict bound of two groups' unoccluded kernel: A_g A_h / (π d²), d the least distance of
// their bounding spheres (cosines at most 1); infinite where the spheres meet.
double kernel_bound(const Group &g, const Group &h);

// The oracle's relative error of a kernel link's pair of groups: `base` (the kernel's
// remainder and any part behind a cutting plane), plus what the linear representation leaves
// of the kernel's variation over each side that is a cluster (kernel_residual).
double kernel_error(const Group &g, const Group &h, bool g_cluster, bool h_cluster, double base);

// The moment-corrected kernel of two groups: ∫_g ∫_h (n_g·d)(−n_h·d) / (π |d|⁴) dA dA' to
// second order in the groups' extents (the Hessian of the kernel against the sum of their
// covariances), unoccluded, for groups in front of each other (m²). Public for its tests.
double group_kernel(const Group &g, const Group &h);

}  // namespace lw::hr
