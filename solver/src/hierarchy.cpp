// The hierarchy: clusters over the patches and elements below them (hierarchy.h).
#include "hierarchy.h"

#include "lightwell/sampling.h"
#include "lw_parallel.h"


#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

namespace lw::hr {

namespace {

// Groups whose normals are this close are one: a planar region (normals within 1° of one
// another, as meshing makes them) stays one group at every level.
constexpr double kMergeAngle = 2.0 * M_PI / 180;

// Parts of planar regions up to this many median patch radii are the primitives of the tree
// over the scene: small enough that a room's clusters stay apart from the next room's, large
// enough that the scene's tree is shallow.
constexpr double kChunkPatchRadii = 8;

constexpr int kSahBins = 16;

double angle_between(const Vec3 &a, const Vec3 &b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Moment outer(const Vec3 &d, double w) {
  return {float(w * d.x() * d.x()), float(w * d.y() * d.y()), float(w * d.z() * d.z()),
          float(w * d.x() * d.y()), float(w * d.x() * d.z()), float(w * d.y() * d.z())};
}

void add(Moment &m, const Moment &o, double w) {
  for (int k = 0; k < 6; ++k) m[k] += float(w * o[k]);
}

// a ← a ∪ b: area, centroid, second moment, normal, radius and spread of the union.
void merge_into(Group &a, const Group &b) {
  const double A = a.area_m2 + b.area_m2;
  if (!(A > 0)) return;
  const double wa = a.area_m2 / A, wb = b.area_m2 / A;
  const Vec3 c = wa * a.centroid_m + wb * b.centroid_m;
  Moment m{};
  add(m, a.moment, wa);
  add(m, outer(a.centroid_m - c, wa), 1);
  add(m, b.moment, wb);
  add(m, outer(b.centroid_m - c, wb), 1);
  Vec3 n = a.area_m2 * a.normal + b.area_m2 * b.normal;
  n = n.squaredNorm() > 0 ? Vec3(n.normalized()) : a.normal;
  const double radius = std::max((a.centroid_m - c).norm() + a.radius_m, (b.centroid_m - c).norm() + b.radius_m);
  const double spread =
      std::max(angle_between(a.normal, n) + a.spread_rad, angle_between(b.normal, n) + b.spread_rad);
  a.normal = n;
  a.centroid_m = c;
  a.moment = m;
  a.area_m2 = A;
  a.radius_m = float(radius);
  a.spread_rad = float(std::min(spread, M_PI));
  for (int k = 0; k < 3; ++k) a.lo[k] = std::min(a.lo[k], b.lo[k]), a.hi[k] = std::max(a.hi[k], b.hi[k]);
}

}  // namespace

std::array<Vec3, 3> child_triangle(const std::array<Vec3, 3> &t, int k) {
  const Vec3 m01 = 0.5 * (t[0] + t[1]), m12 = 0.5 * (t[1] + t[2]), m20 = 0.5 * (t[2] + t[0]);
  switch (k) {
    case 0: return {t[0], m01, m20};
    case 1: return {m01, t[1], m12};
    case 2: return {m20, m12, t[2]};
    default: return {m12, m20, m01};
  }
}

Group Hierarchy::triangle_group(const std::array<Vec3, 3> &t, const Vec3 &normal) {
  Group g;
  g.normal = normal;
  g.centroid_m = (t[0] + t[1] + t[2]) / 3.0;
  g.area_m2 = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
  // A uniform triangle's covariance is (1/12) Σ_k (v_k − c)(v_k − c)ᵀ.
  double r = 0;
  for (const Vec3 &v : t) {
    add(g.moment, outer(v - g.centroid_m, 1.0 / 12.0), 1);
    r = std::max(r, (v - g.centroid_m).norm());
  }
  g.radius_m = float(r);
  for (int k = 0; k < 3; ++k) {
    // Rounded outwards, so that the float box holds the double corners.
    g.lo[k] = std::nextafter(float(std::min({t[0][k], t[1][k], t[2][k]})), -1e30f);
    g.hi[k] = std::nextafter(float(std::max({t[0][k], t[1][k], t[2][k]})), 1e30f);
  }
  return g;
}

std::pair<double, double> heights(const Group &g, const Vec3 &n, const Vec3 &c) {
  double lo = 0, hi = 0;  // of the box: per axis, the corner that minimises (maximises) n·x
  for (int k = 0; k < 3; ++k) {
    const double a = n[k] * double(g.lo[k]), b = n[k] * double(g.hi[k]);
    lo += std::min(a, b), hi += std::max(a, b);
  }
  const double base = n.dot(c);
  lo -= base, hi -= base;
  const double mid = n.dot(g.centroid_m) - base;
  return {std::max(lo, mid - g.radius_m), std::min(hi, mid + g.radius_m)};
}

Hierarchy::Hierarchy(const PatchMesh &mesh) : mesh_(mesh) {
  const std::size_t n = mesh.size();
  if (n == 0) throw std::invalid_argument("hierarchy: the mesh has no patches");
  if (n >= (1u << 31)) throw std::invalid_argument("hierarchy: too many patches");
  nodes_.reserve(2 * n + 1);
  groups_.reserve(2 * n + 1);
  boxes_.reserve(2 * n + 1);
  std::vector<double> radii(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Patch &p = mesh[i];
    Node e;
    e.kind = Kind::Element;
    e.patch = std::uint32_t(i);
    e.area_m2 = p.area_m2;
    const std::array<Vec3, 3> t{p.v[0], p.v[1], p.v[2]};
    Group g = triangle_group(t, p.normal);
    g.area_m2 = p.area_m2;
    e.centre_m = g.centroid_m;
    e.radius_m = g.radius_m;
    e.group_begin = std::uint32_t(groups_.size());
    e.group_count = 1;
    groups_.push_back(g);
    nodes_.push_back(e);
    Box b;
    for (const Vec3 &v : p.v) b.extend(v);
    boxes_.push_back(b);
    radii[i] = e.radius_m;
  }
  std::vector<double> sorted = radii;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(n / 2), sorted.end());
  chunk_radius_ = kChunkPatchRadii * sorted[n / 2];

  // Each planar region's tree, then its parts no larger than the chunk radius.
  std::map<int, std::vector<std::uint32_t>> regions;
  for (std::size_t i = 0; i < n; ++i) regions[mesh[i].region].push_back(std::uint32_t(i));
  std::vector<std::uint32_t> chunks;
  for (auto &[region, patches] : regions) {
    const std::uint32_t root = build_region(patches, 0, patches.size());
    std::vector<std::uint32_t> stack{root};
    while (!stack.empty()) {
      const std::uint32_t id = stack.back();
      stack.pop_back();
      const Node &nd = nodes_[id];
      if (nd.radius_m <= chunk_radius_ || nd.is_leaf()) {
        chunks.push_back(id);
      } else {
        for (int k = nd.child_count - 1; k >= 0; --k) stack.push_back(child(nd, k));
      }
    }
  }
  root_ = build_top(chunks, 0, chunks.size());
  if (nodes_[root_].is_element()) root_ = new_cluster({root_});  // a scene of one patch
  drop_unreachable(n);

  // Tree order: every cluster's patches are one range of order_.
  order_.reserve(n);
  std::vector<std::pair<std::uint32_t, bool>> stack{{root_, false}};
  while (!stack.empty()) {
    auto [id, done] = stack.back();
    stack.pop_back();
    Node &nd = nodes_[id];
    if (nd.is_element()) {
      nd.leaf_begin = std::uint32_t(order_.size());
      order_.push_back(nd.patch);
      nd.leaf_end = nd.leaf_begin + 1;
    } else if (!done) {
      nd.leaf_begin = std::uint32_t(order_.size());
      stack.push_back({id, true});
      for (int k = nd.child_count - 1; k >= 0; --k) stack.push_back({child(nd, k), false});
    } else {
      nd.leaf_end = std::uint32_t(order_.size());
    }
  }
  position_.resize(n);
  for (std::size_t k = 0; k < n; ++k) position_[order_[k]] = std::uint32_t(k);
  area_prefix_.assign(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) area_prefix_[k + 1] = area_prefix_[k] + mesh[order_[k]].area_m2;

  // Tighten every cluster's sphere to the farthest corner of its patches.
  lw::par::parallel_for(std::size_t(n), nodes_.size(), [&](std::size_t id) {
    Node &nd = nodes_[id];
    double r2 = 0;
    for (std::uint32_t k = nd.leaf_begin; k < nd.leaf_end; ++k)
      for (const Vec3 &v : mesh[order_[k]].v) r2 = std::max(r2, (v - nd.centre_m).squaredNorm());
    nd.radius_m = std::sqrt(r2);
  });
  clusters_ = nodes_.size() - n;
  boxes_.clear();
  boxes_.shrink_to_fit();
}

// The region trees' nodes above their chunks are not in the final tree: drop them, keeping
// the others' order (children before parents) and their groups.
void Hierarchy::drop_unreachable(std::size_t patches) {
  std::vector<std::uint8_t> reached(nodes_.size(), 0);
  std::vector<std::uint32_t> stack{root_};
  while (!stack.empty()) {
    const std::uint32_t id = stack.back();
    stack.pop_back();
    reached[id] = 1;
    for (int k = 0; k < nodes_[id].child_count; ++k) stack.push_back(child(nodes_[id], k));
  }
  std::vector<std::uint32_t> remap(nodes_.size(), kNone);
  std::uint32_t next = 0;
  for (std::size_t id = 0; id < nodes_.size(); ++id)
    if (id < patches || reached[id]) remap[id] = next++;
  std::vector<Node> nodes;
  std::vector<std::uint32_t> children;
  nodes.reserve(next);
  children.reserve(next);
  for (std::size_t id = 0; id < nodes_.size(); ++id) {
    if (remap[id] == kNone) continue;
    Node nd = nodes_[id];
    if (nd.parent != kNone) nd.parent = remap[nd.parent];
    const std::uint32_t first = nd.child_begin;
    nd.child_begin = std::uint32_t(children.size());
    for (int k = 0; k < nd.child_count; ++k) children.push_back(remap[children_[first + std::uint32_t(k)]]);
    nodes.push_back(nd);
  }
  nodes_.swap(nodes);
  children_.swap(children);
  root_ = remap[root_];
  nodes_[root_].parent = kNone;
}

std::uint32_t Hierarchy::new_cluster(const std::vector<std::uint32_t> &kids) {
  Node c;
  c.kind = Kind::Cluster;
  c.child_begin = std::uint32_t(children_.size());
  c.child_count = std::uint8_t(kids.size());
  Box box;
  Vec3 centre = Vec3::Zero();
  for (std::uint32_t k : kids) {
    c.area_m2 += nodes_[k].area_m2;
    centre += nodes_[k].area_m2 * nodes_[k].centre_m;
    box.extend(boxes_[k]);
    children_.push_back(k);
  }
  c.centre_m = c.area_m2 > 0 ? Vec3(centre / c.area_m2) : nodes_[kids[0]].centre_m;
  for (std::uint32_t k : kids) c.radius_m = std::max(c.radius_m, (nodes_[k].centre_m - c.centre_m).norm() + nodes_[k].radius_m);
  const std::uint32_t id = std::uint32_t(nodes_.size());
  nodes_.push_back(c);
  boxes_.push_back(box);
  for (std::uint32_t k : kids) nodes_[k].parent = id;
  merge_groups(id);
  return id;
}

// The box of nodes ids[lo, hi)'s centroids, and the axis along which it is longest.
int Hierarchy::centroid_axis(const std::vector<std::uint32_t> &ids, std::size_t lo, std::size_t hi, Box *box) const {
  Box cb;
  for (std::size_t k = lo; k < hi; ++k) cb.extend(nodes_[ids[k]].centre_m);
  int axis = 0;
  const Vec3 ext = cb.hi - cb.lo;
  if (ext.y() > ext[axis]) axis = 1;
  if (ext.z() > ext[axis]) axis = 2;
  if (box) *box = cb;
  return axis;
}

// Ids[lo, hi) split at their median centroid along `axis` (ties by id); the middle index.
std::size_t Hierarchy::median_split(std::vector<std::uint32_t> &ids, std::size_t lo, std::size_t hi, int axis) const {
  const std::size_t mid = (lo + hi) / 2;
  std::nth_element(ids.begin() + std::ptrdiff_t(lo), ids.begin() + std::ptrdiff_t(mid), ids.begin() + std::ptrdiff_t(hi),
                   [&](std::uint32_t a, std::uint32_t b) {
                     const double ca = nodes_[a].centre_m[axis], cb = nodes_[b].centre_m[axis];
                     return ca != cb ? ca < cb : a < b;
                   });
  return mid;
}

// A region's patches: object-median splits along the longest axis of their centroids.
std::uint32_t Hierarchy::build_region(std::vector<std::uint32_t> &p, std::size_t lo, std::size_t hi) {
  if (hi - lo == 1) return p[lo];
  const std::size_t mid = median_split(p, lo, hi, centroid_axis(p, lo, hi, nullptr));
  const std::uint32_t l = build_region(p, lo, mid), r = build_region(p, mid, hi);
  return new_cluster({l, r});
}

// The tree over the chunks: binned surface-area heuristic on their boxes, object median when
// the centroids do not separate.
std::uint32_t Hierarchy::build_top(std::vector<std::uint32_t> &c, std::size_t lo, std::size_t hi) {
  if (hi - lo == 1) return c[lo];
  Box cb;
  const int axis = centroid_axis(c, lo, hi, &cb);
  const Vec3 ext = cb.hi - cb.lo;
  std::size_t mid = (lo + hi) / 2;
  if (ext[axis] > 0 && hi - lo > 2) {
    Box bins[kSahBins];
    std::size_t count[kSahBins] = {};
    auto bin_of = [&](std::uint32_t id) {
      const int b = int(kSahBins * (nodes_[id].centre_m[axis] - cb.lo[axis]) / ext[axis]);
      return std::clamp(b, 0, kSahBins - 1);
    };
    for (std::size_t k = lo; k < hi; ++k) {
      const int b = bin_of(c[k]);
      bins[b].extend(boxes_[c[k]]);
      ++count[b];
    }
    double best = 1e300;
    int best_split = -1;
    for (int s = 1; s < kSahBins; ++s) {
      Box l, r;
      std::size_t nl = 0, nr = 0;
      for (int b = 0; b < s; ++b) l.extend(bins[b]), nl += count[b];
      for (int b = s; b < kSahBins; ++b) r.extend(bins[b]), nr += count[b];
      if (nl == 0 || nr == 0) continue;
      const double cost = l.half_area() * double(nl) + r.half_area() * double(nr);
      if (cost < best) best = cost, best_split = s;
    }
    if (best_split > 0) {
      const auto it = std::partition(c.begin() + std::ptrdiff_t(lo), c.begin() + std::ptrdiff_t(hi),
                                     [&](std::uint32_t id) { return bin_of(id) < best_split; });
      mid = std::size_t(it - c.begin());
      // Each side in id order, so that the tree does not depend on partition's order.
      std::sort(c.begin() + std::ptrdiff_t(lo), c.begin() + std::ptrdiff_t(mid));
      std::sort(c.begin() + std::ptrdiff_t(mid), c.begin() + std::ptrdiff_t(hi));
    }
  }
  if (mid == lo || mid == hi || ext[axis] == 0 || hi - lo <= 2) mid = median_split(c, lo, hi, axis);
  const std::uint32_t l = build_top(c, lo, mid), r = build_top(c, mid, hi);
  return new_cluster({l, r});
}

// A cluster's groups from its children's: normals within kMergeAngle merge; past kMaxGroups
// the two closest merge until kMaxGroups remain. Each child group learns its parent group.
void Hierarchy::merge_groups(std::uint32_t id) {
  Node &nd = nodes_[id];
  std::vector<Group> local;
  std::vector<std::uint32_t> owner;  // child group → local index
  std::vector<std::uint32_t> members;
  for (int k = 0; k < nd.child_count; ++k) {
    const Node &ch = nodes_[child(nd, k)];
    for (std::uint32_t g = ch.group_begin; g < ch.group_begin + ch.group_count; ++g) {
      members.push_back(g);
      const Group &cg = groups_[g];
      std::uint32_t hit = kNone;
      for (std::size_t l = 0; l < local.size(); ++l)
        if (angle_between(local[l].normal, cg.normal) <= kMergeAngle) {
          hit = std::uint32_t(l);
          break;
        }
      if (hit == kNone) {
        local.push_back(cg);
        local.back().parent = kNone;
        owner.push_back(std::uint32_t(local.size() - 1));
      } else {
        merge_into(local[hit], cg);
        owner.push_back(hit);
      }
    }
  }
  // Past the limit: merge the closest pair of normals, repeatedly.
  std::vector<std::uint32_t> alias(local.size());
  std::iota(alias.begin(), alias.end(), 0u);
  std::vector<bool> alive(local.size(), true);
  std::size_t live = local.size();
  while (live > std::size_t(kMaxGroups)) {
    double best = 1e300;
    std::size_t ba = 0, bb = 0;
    for (std::size_t a = 0; a < local.size(); ++a)
      for (std::size_t b = a + 1; b < local.size() && alive[a]; ++b)
        if (alive[b]) {
          const double ang = angle_between(local[a].normal, local[b].normal);
          if (ang < best) best = ang, ba = a, bb = b;
        }
    merge_into(local[ba], local[bb]);
    alive[bb] = false;
    for (auto &x : alias)
      if (x == bb) x = std::uint32_t(ba);
    --live;
  }
  std::vector<std::uint32_t> global(local.size(), kNone);
  nd.group_begin = std::uint32_t(groups_.size());
  for (std::size_t l = 0; l < local.size(); ++l)
    if (alive[l]) {
      global[l] = std::uint32_t(groups_.size());
      groups_.push_back(local[l]);
    }
  nd.group_count = std::uint16_t(groups_.size() - nd.group_begin);
  for (std::size_t m = 0; m < members.size(); ++m) groups_[members[m]].parent = global[alias[owner[m]]];
}

std::uint32_t Hierarchy::patch_at(std::uint32_t id, double u) const {
  const Node &nd = nodes_[id];
  const double lo = area_prefix_[nd.leaf_begin], hi = area_prefix_[nd.leaf_end];
  const double target = lo + std::clamp(u, 0.0, 1.0) * (hi - lo);
  const auto first = area_prefix_.begin() + std::ptrdiff_t(nd.leaf_begin) + 1;
  const auto last = area_prefix_.begin() + std::ptrdiff_t(nd.leaf_end);
  const std::size_t k = std::size_t(std::upper_bound(first, last, target) - area_prefix_.begin()) - 1;
  return order_[std::min<std::size_t>(k, nd.leaf_end - 1)];
}

std::uint32_t Hierarchy::patch_stratified(std::uint32_t id, std::uint64_t t, double *probability) const {
  double p = 1;
  while (!nodes_[id].is_element()) {
    const Node &nd = nodes_[id];
    const std::uint64_t k = nd.child_count;
    id = child(nd, int(t % k));
    t /= k;
    p /= double(k);
  }
  *probability = p;
  return nodes_[id].patch;
}

Vec3 Hierarchy::sample(std::uint32_t id, std::uint64_t t, double u, double v, Vec3 *normal, double *weight,
                       std::uint32_t *patch) const {
  const Node &nd = nodes_[id];
  if (nd.is_element()) {
    const std::array<Vec3, 3> tri = triangle(ref(id));
    *normal = mesh_[nd.patch].normal;
    *weight = nd.area_m2;
    if (patch) *patch = nd.patch;
    return detail::square_to_triangle(tri[0], tri[1], tri[2], u, v);
  }
  // In tree order each subtree is one range of patches, so the base-2 radical inverse of t
  // over the cluster's range visits its halves, quarters, … in turn, as a radix descent
  // would, without walking the tree.
  const std::uint32_t count = nd.leaf_end - nd.leaf_begin;
  const std::uint32_t k = std::min<std::uint32_t>(
      count - 1, std::uint32_t(detail::radical_inverse2(std::uint32_t(t)) * double(count)));
  const double prob = 1.0 / double(count);
  const std::uint32_t pi = order_[nd.leaf_begin + k];
  if (patch) *patch = pi;
  const Patch &p = mesh_[pi];
  *normal = p.normal;
  *weight = p.area_m2 / prob;
  return detail::square_to_triangle(p.v[0], p.v[1], p.v[2], u, v);
}

std::array<Vec3, 3> Hierarchy::triangle(NodeRef r) const {
  const Patch &p = mesh_[ref_patch(r)];
  std::array<Vec3, 3> t{p.v[0], p.v[1], p.v[2]};
  const int depth = ref_depth(r);
  const std::uint32_t path = ref_path(r);
  for (int d = 0; d < depth; ++d) t = child_triangle(t, int((path >> (2 * d)) & 3u));
  return t;
}

std::uint32_t Hierarchy::find(NodeRef r) const {
  if (is_cluster(r)) return std::uint32_t(r);
  if (ref_depth(r) == 0) return ref_patch(r);
  const auto it = sub_elements_.find(r);
  return it == sub_elements_.end() ? kNone : it->second;
}

NodeRef Hierarchy::ref(std::uint32_t id) const {
  const Node &nd = nodes_[id];
  return nd.is_element() ? element_ref(nd.patch, nd.depth, nd.path) : cluster_ref(id);
}

std::uint32_t Hierarchy::existing_ancestor(NodeRef r) const {
  while (true) {
    const std::uint32_t id = find(r);
    if (id != kNone) return id;
    r = parent_ref(r);
  }
}

std::uint32_t Hierarchy::split(const std::vector<std::uint32_t> &elements) {
  const std::uint32_t first = std::uint32_t(nodes_.size());
  for (std::uint32_t e : elements) {
    if (!nodes_[e].is_element() || !nodes_[e].is_leaf())
      throw std::logic_error("hierarchy: only leaf elements split");
    if (nodes_[e].depth + 1 > kMaxDepth) throw std::logic_error("hierarchy: element too deep");
    const NodeRef er = ref(e);
    const std::array<Vec3, 3> t = triangle(er);
    const Vec3 normal = groups_[nodes_[e].group_begin].normal;
    const std::uint32_t parent_group = nodes_[e].group_begin;
    nodes_[e].child_begin = std::uint32_t(children_.size());
    nodes_[e].child_count = 4;
    for (int k = 0; k < 4; ++k) {
      const Node &pe = nodes_[e];
      Node c;
      c.kind = Kind::Element;
      c.parent = e;
      c.patch = pe.patch;
      c.depth = std::uint8_t(pe.depth + 1);
      c.path = pe.path | (std::uint32_t(k) << (2 * pe.depth));
      c.leaf_begin = pe.leaf_begin;
      c.leaf_end = pe.leaf_end;
      Group g = triangle_group(child_triangle(t, k), normal);
      g.area_m2 = 0.25 * groups_[parent_group].area_m2;  // exact: the four tile the parent
      g.parent = parent_group;
      c.area_m2 = g.area_m2;
      c.centre_m = g.centroid_m;
      c.radius_m = g.radius_m;
      c.group_begin = std::uint32_t(groups_.size());
      c.group_count = 1;
      groups_.push_back(g);
      const std::uint32_t id = std::uint32_t(nodes_.size());
      children_.push_back(id);
      nodes_.push_back(c);
      sub_elements_.emplace(element_ref(c.patch, c.depth, c.path), id);
    }
  }
  return first;
}

std::vector<std::vector<std::uint32_t>> Hierarchy::levels() const {
  std::vector<std::vector<std::uint32_t>> out;
  std::vector<std::uint32_t> level{root_};
  while (!level.empty()) {
    std::vector<std::uint32_t> next;
    for (std::uint32_t id : level) {
      const Node &nd = nodes_[id];
      for (int k = 0; k < nd.child_count; ++k) next.push_back(child(nd, k));
    }
    out.push_back(std::move(level));
    level = std::move(next);
  }
  return out;
}

}  // namespace lw::hr
