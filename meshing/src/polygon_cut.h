// Private: cutting holes out of a planar polygon (windows out of their walls).
#pragma once

#include "lightwell/scene.h"

#include <vector>

namespace lw {

// A planar 3D polygon `outer` minus the union of `holes` (polygons in its plane, of any
// orientation, concave, touching or crossing the outline or one another). Returns pieces
// (vertical trapezoids in the face's plane, with their neighbours' corners added along
// their sides so that neighbours meet corner to corner, without T-junctions), each wound
// like `outer`. Returns {outer} when no hole has area. `snap_m` merges coordinates closer
// than that (m).
std::vector<std::vector<Vec3>> cut_holes(const std::vector<Vec3> &outer, const std::vector<std::vector<Vec3>> &holes,
                                         double snap_m = 1e-7);

// Unit in-plane axes (a, b) of a plane of unit normal n, with a × b = n, so that
// counter-clockwise in (a, b) faces along n; a is horizontal in a z-up frame unless n is
// nearly vertical.
void plane_axes(const Vec3 &n, Vec3 *a, Vec3 *b);

// Twice the vector area of a 3D polygon: its normal by the right-hand rule (Newell).
Vec3 newell_normal(const std::vector<Vec3> &poly);

}  // namespace lw
