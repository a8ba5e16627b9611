// The transport operator of hierarchical radiosity: H = F B over a set of links, by pull,
// gather and push through the hierarchy (docs/hierarchical.md, "Refinement and the solve").
// Private to solver/src.
#pragma once

#include "hierarchy.h"
#include "links.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace lw::hr {

class Transport {
public:
  // The links' adjacency and the tree's levels. `leaves` are the leaf node ids in the order of
  // the vectors that apply() takes and gives; `leaf_of` maps a node id to its place there.
  // All are held by reference and must outlive the operator.
  Transport(const Hierarchy &h, const std::vector<Link> &links, const std::vector<float> &pool,
            const std::vector<std::uint32_t> &leaves, const std::vector<std::uint32_t> &leaf_of);

  // Each group's flux Σ A B (lm) and first moment Σ A B (c − c_g) (lm m) from the leaves'
  // radiosities b (lm/m²), up the tree.
  void pull(const std::vector<Rgb> &b);
  // h = F b at the leaves (lx): pull; gather, each node's flux and irradiance gradient from
  // its links; push, the irradiance down the tree, linear over each group; read at each
  // leaf's centroid.
  void apply(const std::vector<Rgb> &b, std::vector<Rgb> &h);

  // After pull(): group g's flux (lm) and first moment (lm m; rows x, y, z, columns R, G, B).
  const Rgb &flux(std::uint32_t g) const { return s0_[g]; }
  const Eigen::Matrix3d &moment(std::uint32_t g) const { return s1_[g]; }

private:
  const Hierarchy &h_;
  const std::vector<Link> &links_;
  const std::vector<float> &pool_;
  const std::vector<std::uint32_t> &leaves_, &leaf_of_;
  std::vector<std::uint64_t> adj_begin_;
  std::vector<std::uint32_t> adj_;  // link index, with kSideB where the node is its b side
  std::vector<std::vector<std::uint32_t>> levels_;
  // Per group: flux and first moment; then the gathered flux (lm) → irradiance at the
  // centroid (lx), and the irradiance gradient over it (lx/m).
  std::vector<Rgb> s0_, h0_;
  std::vector<Eigen::Matrix3d> s1_, grad_;
};

}  // namespace lw::hr
