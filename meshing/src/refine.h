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
};

// Triangulates the union of `tris` (counter-clockwise 2D triangles that tile a region
// without overlap) with every input edge as a constraint, and refines it until no edge is
// longer than `max_edge`. Each output face lies inside exactly one input triangle.
Refined2D refine_region(const std::vector<std::array<Eigen::Vector2d, 3>> &tris, double max_edge);

}  // namespace lw::detail
