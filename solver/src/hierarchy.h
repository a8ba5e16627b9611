// The hierarchy of hierarchical radiosity (docs/hierarchical.md): clusters over the patches,
// from the whole scene down to single patches, and below each patch its elements, split on
// demand a triangle into four. Private to solver/src.
//
// Every node, cluster or element, holds its surface area as a few orientation groups: the
// members that share one normal (within kMergeAngle), each with its area, centroid and
// second moment. A plane is one group, a room six. Light leaving or reaching a node is
// carried per group, so that a cluster never sends light from a face's back or lights a face
// turned away: the clamped cosines of the transfer are those of the groups (Sillion 1995's
// oriented clusters, with Smits, Arvo and Greenberg 1994's bounds).
//
// Units: m, m², unit normals.
#pragma once

#include "lightwell/meshing.h"

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace lw::hr {

constexpr std::uint32_t kNone = 0xffffffffu;
constexpr int kMaxGroups = 8;      // per node; past it the closest normals merge
constexpr int kMaxDepth = 14;      // element levels below a patch (the key holds 2 bits each)

// Second moment of a set of surface points about their centroid (m²): xx, yy, zz, xy, xz, yz.
using Moment = std::array<float, 6>;

struct Group {
  Vec3 normal{0, 0, 1};    // unit, area-weighted mean of the members'
  Vec3 centroid_m{0, 0, 0};
  Moment moment{};         // covariance of the members' points (m²)
  double area_m2 = 0;
  float radius_m = 0;      // bounding radius about centroid_m
  float spread_rad = 0;    // largest angle between a member's normal and `normal`
  std::uint32_t parent = kNone;  // the group of the parent node that holds this one
  std::array<float, 3> lo{}, hi{};  // bounding box of the members' points (m)
};

// The range of heights (m) of group g's points above the plane through c with unit normal n:
// the tighter of its box's and its sphere's.
std::pair<double, double> heights(const Group &g, const Vec3 &n, const Vec3 &c);

enum class Kind : std::uint8_t { Cluster, Element };

struct Node {
  Vec3 centre_m{0, 0, 0};  // area-weighted centroid
  double radius_m = 0;     // bounding sphere about centre_m
  double area_m2 = 0;
  std::uint32_t parent = kNone;
  std::uint32_t child_begin = 0;  // children: Hierarchy::children(), from here
  std::uint32_t group_begin = 0;
  std::uint32_t leaf_begin = 0, leaf_end = 0;  // clusters and patches: their patches, as a range of order()
  std::uint32_t patch = kNone;  // elements: the input patch they lie in
  std::uint32_t path = 0;       // elements: child indices below the patch, 2 bits a level
  std::uint16_t group_count = 0;
  std::uint8_t child_count = 0;
  std::uint8_t depth = 0;       // elements: levels below the patch
  Kind kind = Kind::Cluster;
  bool is_leaf() const { return child_count == 0; }
  bool is_element() const { return kind == Kind::Element; }
};

// A node named during refinement, before the elements below patches exist as nodes: a cluster
// by its id, an element by its key (patch, depth, path). Ordered: clusters after elements.
using NodeRef = std::uint64_t;
constexpr NodeRef kClusterBit = 1ull << 63;
inline NodeRef cluster_ref(std::uint32_t id) { return kClusterBit | id; }
inline NodeRef element_ref(std::uint32_t patch, int depth, std::uint32_t path) {
  return (NodeRef(patch) << 32) | (NodeRef(depth) << 28) | path;
}
inline bool is_cluster(NodeRef r) { return (r & kClusterBit) != 0; }
inline std::uint32_t ref_patch(NodeRef r) { return std::uint32_t(r >> 32); }
inline int ref_depth(NodeRef r) { return int((r >> 28) & 0xf); }
inline std::uint32_t ref_path(NodeRef r) { return std::uint32_t(r & 0x0fffffffu); }
inline NodeRef child_ref(NodeRef r, int k) {
  const int d = ref_depth(r);
  return element_ref(ref_patch(r), d + 1, ref_path(r) | (std::uint32_t(k) << (2 * d)));
}
inline NodeRef parent_ref(NodeRef r) {
  const int d = ref_depth(r) - 1;
  return element_ref(ref_patch(r), d, ref_path(r) & ((1u << (2 * d)) - 1));
}

// The bounding box of each node while the tree is built (m).
struct Box {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void extend(const Vec3 &p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
  void extend(const Box &b) { lo = lo.cwiseMin(b.lo), hi = hi.cwiseMax(b.hi); }
  double half_area() const {
    const Vec3 d = (hi - lo).cwiseMax(0.0);
    return d.x() * d.y() + d.y() * d.z() + d.z() * d.x();
  }
};

// Child k of triangle (a, b, c) in the midpoint split: corners, midpoints m_ab, m_bc, m_ca;
// children 0–2 at the corners, 3 the middle one. All keep the parent's orientation.
std::array<Vec3, 3> child_triangle(const std::array<Vec3, 3> &t, int k);

class Hierarchy {
public:
  // Clusters over `mesh`: a tree of bounding spheres over each planar region's patches
  // (median splits), their parts up to `chunk_radius_m` as the primitives of a tree over the
  // scene (binned surface-area heuristic). Patch i is element node i; clusters follow.
  explicit Hierarchy(const PatchMesh &mesh);

  const PatchMesh &mesh() const { return mesh_; }
  std::size_t size() const { return nodes_.size(); }
  const Node &node(std::uint32_t id) const { return nodes_[id]; }
  std::uint32_t child(const Node &n, int k) const { return children_[n.child_begin + std::uint32_t(k)]; }
  const Group &group(std::uint32_t g) const { return groups_[g]; }
  std::size_t group_count() const { return groups_.size(); }
  std::uint32_t root() const { return root_; }
  std::size_t cluster_count() const { return clusters_; }
  std::size_t patch_count() const { return mesh_.size(); }
  double chunk_radius_m() const { return chunk_radius_; }

  // The patches in tree order, and the prefix sums of their areas (m²): a cluster's patches
  // are order()[leaf_begin, leaf_end), and area_before(k) = Σ area of order()[0, k).
  const std::vector<std::uint32_t> &order() const { return order_; }
  double area_before(std::uint32_t k) const { return area_prefix_[k]; }
  // Whether patch p lies in node id's subtree (clusters and patches).
  bool holds(std::uint32_t id, std::uint32_t patch) const {
    const std::uint32_t k = position_[patch];
    return k >= nodes_[id].leaf_begin && k < nodes_[id].leaf_end;
  }
  // The patch of node `id`'s area that a uniform u ∈ [0, 1) falls on (clusters and patches).
  std::uint32_t patch_at(std::uint32_t id, double u) const;
  // Sample t of a set drawn over cluster `id` by radix descent: child t mod k of a node of k
  // children, then (t div k) below it. Every child of every node is drawn before any twice,
  // so a small part of a cluster is never left out by chance. Returns the patch and the
  // probability of drawing it (for the sample's weight, area / probability).
  std::uint32_t patch_stratified(std::uint32_t id, std::uint64_t t, double *probability) const;
  // Sample t of node `id` (cluster or element), at (u, v) ∈ [0, 1)² within the triangle it
  // falls on: the point, its unit normal, and its weight (area over probability, m²), for
  // estimates of ∫ f dA over the node as the mean of weight × f. A cluster's patches are
  // drawn evenly, every part of its tree before any twice (see patch_stratified).
  // `patch` (may be null) returns the patch it lies in.
  Vec3 sample(std::uint32_t id, std::uint64_t t, double u, double v, Vec3 *normal, double *weight,
              std::uint32_t *patch = nullptr) const;

  // Elements: the triangle of an element (by its key), and its node once it exists.
  std::array<Vec3, 3> triangle(NodeRef element) const;
  std::uint32_t find(NodeRef r) const;  // kNone: an element not (yet) a node
  NodeRef ref(std::uint32_t id) const;
  // The deepest existing node at or above element `r` (its ancestor that is a node).
  std::uint32_t existing_ancestor(NodeRef r) const;

  // Splits existing leaf elements into four children each (in the order given, which the
  // caller makes deterministic). Returns the first new node id.
  std::uint32_t split(const std::vector<std::uint32_t> &elements);

  // Nodes by depth below the root (for level-parallel push and pull), deepest last.
  std::vector<std::vector<std::uint32_t>> levels() const;

  // The geometry of an element not yet a node: one group of one triangle.
  static Group triangle_group(const std::array<Vec3, 3> &t, const Vec3 &normal);

private:
  void drop_unreachable(std::size_t patches);
  std::uint32_t new_cluster(const std::vector<std::uint32_t> &kids);
  int centroid_axis(const std::vector<std::uint32_t> &ids, std::size_t lo, std::size_t hi, Box *box) const;
  std::size_t median_split(std::vector<std::uint32_t> &ids, std::size_t lo, std::size_t hi, int axis) const;
  std::uint32_t build_region(std::vector<std::uint32_t> &patches, std::size_t lo, std::size_t hi);
  std::uint32_t build_top(std::vector<std::uint32_t> &chunks, std::size_t lo, std::size_t hi);
  void merge_groups(std::uint32_t id);

  const PatchMesh &mesh_;
  std::vector<Node> nodes_;
  std::vector<Group> groups_;
  std::vector<std::uint32_t> children_;
  std::vector<std::uint32_t> order_, position_;  // patches in tree order; each patch's place in it
  std::vector<double> area_prefix_;
  std::vector<Box> boxes_;  // while building
  std::unordered_map<NodeRef, std::uint32_t> sub_elements_;  // key → id, below patches
  std::uint32_t root_ = kNone;
  std::size_t clusters_ = 0;
  double chunk_radius_ = 0;
};

}  // namespace lw::hr
