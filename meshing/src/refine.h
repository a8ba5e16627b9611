// Private: 2D constrained Delaunay refinement of one planar region (CGAL lives behind this).
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace lw::detail {

struct Refined2D {
  std::vector<Eigen::Vector2d> vertices;
  std::vector<std::array<int, 3>> faces;  // counter-clockwise
  std::vector<int> source;                // per face: the input triangle that contains it
  bool size_only = false;  // refined to the size bound alone: quality refinement ran away
};

// Triangulates the union of `tris` (counter-clockwise 2D triangles that tile a region
// without overlap) and refines it until no edge is longer than `max_edge`. Edge k of
// triangle i (corner k to corner k+1) is a constraint where `constrained[i][k]` (every edge
// if `constrained` is empty): the region's boundary and its creases must be, so that each
// output face lies inside the union of input triangles that share one plane. `source` names
// the input triangle that holds each face's centroid. Where the input's angles are so sharp
// (a needle) that quality refinement inserts far more vertices than the region needs, the
// region is refined to the size bound alone (size_only); where even that runs away, it
// throws std::length_error.
Refined2D refine_region(const std::vector<std::array<Eigen::Vector2d, 3>> &tris,
                        const std::vector<std::array<bool, 3>> &constrained, double max_edge);

}  // namespace lw::detail
