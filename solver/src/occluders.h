// Which patch pairs no occluder can come between (form_factors.cpp uses it to skip rays).
//
// A patch whose plane has the whole scene on its front side (within a tolerance) lies on the
// boundary of the scene's convex hull: a segment between two points in front of it cannot
// cross it. Every other patch is an occluder. A pair's rays all lie in the convex hull of
// the two patches (each end offset by ε), which lies in a capsule about the segment between
// their centroids of radius max(ρ_i, ρ_j) + ε (ρ: bounding radius). If no occluder's
// bounding sphere meets that capsule, and every occluder that does is behind or in the
// plane of i or of j (the rays run in front of both), the pair's visibility is exactly 1.
#pragma once

#include "lightwell/meshing.h"

#include <vector>

namespace lw {

class OccluderSet {
public:
  OccluderSet() = default;  // culling off: no pair is unoccludable
  // `tolerance_m`: how far behind a patch's plane a scene vertex may lie and the patch still
  // count as a hull patch (keep it below ε/2). `epsilon_m`: the ray engine's end offset.
  OccluderSet(const PatchMesh &mesh, double tolerance_m, double epsilon_m);

  bool enabled() const { return enabled_; }
  std::size_t occluder_count() const { return patch_.size(); }
  std::size_t hull_patch_count() const { return hull_patches_; }

  // Per-row state: the occluders in or behind receiver i's plane, which its rays never meet.
  class Row {
  public:
    bool unoccludable(const Vec3 &centroid_j, double radius_j, const Vec3 &normal_j) const;

  private:
    friend class OccluderSet;
    const OccluderSet *set_ = nullptr;
    Vec3 c_i_{0, 0, 0};
    double radius_i_ = 0;
    std::vector<unsigned char> ignore_;  // per occluder
  };
  Row row(const Vec3 &centroid_i, double radius_i, const Vec3 &normal_i) const;

private:
  struct Occ {
    Vec3 v[3];
    Vec3 centre;
    double radius = 0;
  };
  struct Node {
    Vec3 centre;
    double radius = 0;
    int first = 0, count = 0;  // leaf: occluders [first, first + count)
    int left = -1, right = -1;
  };
  int build(int first, int count);

  bool enabled_ = false;
  double tolerance_ = 0, epsilon_ = 0;
  std::size_t hull_patches_ = 0;
  std::vector<Occ> patch_;
  std::vector<Node> node_;
};

}  // namespace lw
