// Hull patches, occluders and the capsule test (occluders.h).
#include "occluders.h"

#include "lightwell/sampling.h"
#include "lw_parallel.h"


#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

namespace lw {

namespace {

constexpr int kLeafSize = 4;
// Classifying hull patches compares patches with scene vertices; past this many
// comparisons (a huge scene with many hull patches) culling is left off instead.
constexpr std::uint64_t kMaxHullWork = 2'000'000'000ull;
// The capsule test walks a tree of the occluders for every pair. It costs less than the one
// or two rays it saves only while the occluders are few (measured on the Cornell Box at
// 5,000 patches, 1,000 of them occluders: a 200 ns test against a 185 ns ray). Past this
// many occluder patches culling is left off.
constexpr std::size_t kMaxOccluders = 48;

double point_segment_distance2(const Vec3 &c, const Vec3 &a, const Vec3 &d, double dd) {
  const Vec3 w = c - a;
  const double t = dd > 0 ? std::clamp(w.dot(d) / dd, 0.0, 1.0) : 0.0;
  return (w - t * d).squaredNorm();
}

}  // namespace

OccluderSet::OccluderSet(const PatchMesh &mesh, double tolerance_m, double epsilon_m)
    : tolerance_(tolerance_m), epsilon_(epsilon_m) {
  const std::size_t n = mesh.size();
  if (n == 0) return;
  // Scene vertices in a fixed pseudo-random order, so that a patch that is not on the hull
  // usually finds a vertex behind it within a few tries.
  std::vector<Vec3> points;
  points.reserve(3 * n);
  for (const Patch &p : mesh.patches())
    for (const Vec3 &v : p.v) points.push_back(v);
  std::sort(points.begin(), points.end(), [](const Vec3 &a, const Vec3 &b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  for (std::size_t k = points.size(); k > 1; --k)
    std::swap(points[k - 1], points[detail::mix64(k) % k]);

  std::vector<unsigned char> hull(n, 0);
  std::atomic<std::uint64_t> work{0};
  std::atomic<std::size_t> occluders{0};
  std::atomic<bool> gave_up{false};
  lw::par::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    if (gave_up.load(std::memory_order_relaxed)) return;
    const Patch &p = mesh[i];
    const double offset = p.normal.dot(p.v[0]);
    std::size_t k = 0;
    for (; k < points.size(); ++k)
      if (p.normal.dot(points[k]) - offset < -tolerance_) break;
    hull[i] = k == points.size();
    // Past kMaxOccluders culling is off whatever the rest would show: stop at once (a
    // building's hull patches would each scan every vertex).
    if (!hull[i] && occluders.fetch_add(1, std::memory_order_relaxed) + 1 > kMaxOccluders) gave_up = true;
    if (work.fetch_add(k + 1, std::memory_order_relaxed) > kMaxHullWork) gave_up = true;
  });
  if (gave_up) return;

  for (std::size_t i = 0; i < n; ++i) {
    if (hull[i]) {
      ++hull_patches_;
      continue;
    }
    Occ o;
    for (int k = 0; k < 3; ++k) o.v[k] = mesh[i].v[k];
    Eigen::AlignedBox3d box;
    for (const Vec3 &v : o.v) box.extend(v);
    o.centre = box.center();
    for (const Vec3 &v : o.v) o.radius = std::max(o.radius, (v - o.centre).norm());
    patch_.push_back(o);
  }
  if (patch_.size() > kMaxOccluders) {
    patch_.clear();
    return;
  }
  if (!patch_.empty()) build(0, int(patch_.size()));
  enabled_ = true;
}

int OccluderSet::build(int first, int count) {
  const int id = int(node_.size());
  node_.emplace_back();
  Eigen::AlignedBox3d box, centres;
  for (int k = first; k < first + count; ++k) {
    for (const Vec3 &v : patch_[k].v) box.extend(v);
    centres.extend(patch_[k].centre);
  }
  Node nd;
  nd.centre = box.center();
  for (int k = first; k < first + count; ++k)
    for (const Vec3 &v : patch_[k].v) nd.radius = std::max(nd.radius, (v - nd.centre).norm());
  nd.first = first;
  nd.count = count;
  if (count > kLeafSize) {
    int axis;
    centres.diagonal().maxCoeff(&axis);
    const int half = count / 2;
    std::nth_element(patch_.begin() + first, patch_.begin() + first + half, patch_.begin() + first + count,
                     [axis](const Occ &a, const Occ &b) { return a.centre[axis] < b.centre[axis]; });
    nd.left = build(first, half);
    nd.right = build(first + half, count - half);
    nd.count = 0;
  }
  node_[id] = nd;
  return id;
}

OccluderSet::Row OccluderSet::row(const Vec3 &centroid_i, double radius_i, const Vec3 &normal_i) const {
  Row r;
  r.set_ = this;
  r.c_i_ = centroid_i;
  r.radius_i_ = radius_i;
  if (!enabled_) return r;
  r.ignore_.resize(patch_.size());
  for (std::size_t k = 0; k < patch_.size(); ++k) {
    const Occ &o = patch_[k];
    double h = -1e300;
    for (const Vec3 &v : o.v) h = std::max(h, normal_i.dot(v - centroid_i));
    r.ignore_[k] = h <= tolerance_;  // in or behind i's plane
  }
  return r;
}

bool OccluderSet::Row::unoccludable(const Vec3 &centroid_j, double radius_j, const Vec3 &normal_j) const {
  if (!set_ || !set_->enabled_) return false;
  const OccluderSet &s = *set_;
  if (s.node_.empty()) return true;  // a convex scene: nothing can occlude
  const Vec3 d = centroid_j - c_i_;
  const double dd = d.squaredNorm();
  const double reach = std::max(radius_i_, radius_j) + 2 * s.epsilon_;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node &nd = s.node_[stack[--top]];
    const double lim = nd.radius + reach;
    if (point_segment_distance2(nd.centre, c_i_, d, dd) >= lim * lim) continue;
    if (nd.count == 0) {
      if (top + 2 > 64) return false;  // too deep to tell: assume it may be occluded
      stack[top++] = nd.left;
      stack[top++] = nd.right;
      continue;
    }
    for (int k = nd.first; k < nd.first + nd.count; ++k) {
      if (ignore_[k]) continue;
      const Occ &o = s.patch_[k];
      const double l = o.radius + reach;
      if (point_segment_distance2(o.centre, c_i_, d, dd) >= l * l) continue;
      double h = -1e300;
      for (const Vec3 &v : o.v) h = std::max(h, normal_j.dot(v - centroid_j));
      if (h <= s.tolerance_) continue;  // in or behind j's plane
      return false;
    }
  }
  return true;
}

}  // namespace lw
