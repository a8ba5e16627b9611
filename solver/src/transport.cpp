// The transport operator (transport.h).
#include "transport.h"
#include "lw_parallel.h"


#include <cmath>

namespace lw::hr {

namespace {
constexpr std::uint32_t kSideB = 0x80000000u;  // adjacency entry: the node is the link's b side
}

Transport::Transport(const Hierarchy &h, const std::vector<Link> &links, const std::vector<float> &pool,
                     const std::vector<std::uint32_t> &leaves, const std::vector<std::uint32_t> &leaf_of)
    : h_(h), links_(links), pool_(pool), leaves_(leaves), leaf_of_(leaf_of) {
  const std::size_t n = h.size();
  adj_begin_.assign(n + 1, 0);
  for (const Link &l : links) ++adj_begin_[l.a + 1], ++adj_begin_[l.b + 1];
  for (std::size_t i = 0; i < n; ++i) adj_begin_[i + 1] += adj_begin_[i];
  adj_.resize(adj_begin_[n]);
  std::vector<std::uint64_t> fill(adj_begin_.begin(), adj_begin_.end() - 1);
  for (std::size_t e = 0; e < links.size(); ++e) {  // each node's links in link order: sums in a fixed order
    adj_[fill[links[e].a]++] = std::uint32_t(e);
    adj_[fill[links[e].b]++] = std::uint32_t(e) | kSideB;
  }
  levels_ = h.levels();
  s0_.assign(h.group_count(), Rgb::Zero());
  h0_.assign(h.group_count(), Rgb::Zero());
  s1_.assign(h.group_count(), Eigen::Matrix3d::Zero());
  grad_.assign(h.group_count(), Eigen::Matrix3d::Zero());
}

void Transport::pull(const std::vector<Rgb> &b) {
  const Hierarchy &H = h_;
  for (std::size_t d = levels_.size(); d-- > 0;) {
    lw::par::parallel_for(std::size_t(0), levels_[d].size(), [&](std::size_t i) {
      const std::uint32_t id = levels_[d][i];
      const Node &nd = H.node(id);
      if (nd.is_leaf()) {
        s0_[nd.group_begin] = nd.area_m2 * b[leaf_of_[id]];
        s1_[nd.group_begin].setZero();
        return;
      }
      for (std::uint32_t g = nd.group_begin; g < nd.group_begin + nd.group_count; ++g) {
        s0_[g] = Rgb::Zero();
        s1_[g].setZero();
      }
      for (int k = 0; k < nd.child_count; ++k) {
        const Node &c = H.node(H.child(nd, k));
        for (std::uint32_t g = c.group_begin; g < c.group_begin + c.group_count; ++g) {
          const Group &G = H.group(g);
          const Vec3 shift = G.centroid_m - H.group(G.parent).centroid_m;
          s0_[G.parent] += s0_[g];
          s1_[G.parent] += s1_[g] + shift * s0_[g].matrix().transpose();
        }
      }
    });
  }
}

void Transport::apply(const std::vector<Rgb> &b, std::vector<Rgb> &h) {
  const Hierarchy &H = h_;
  pull(b);
  lw::par::parallel_for(std::size_t(0), H.size(), [&](std::size_t id) {
    const Node &nd = H.node(std::uint32_t(id));
    for (std::uint32_t g = nd.group_begin; g < nd.group_begin + nd.group_count; ++g) {
      h0_[g] = Rgb::Zero();
      grad_[g].setZero();
    }
    for (std::uint64_t e = adj_begin_[id]; e < adj_begin_[id + 1]; ++e) {
      const bool side_b = (adj_[e] & kSideB) != 0;
      const Link &l = links_[adj_[e] & ~kSideB];
      const Node &o = H.node(side_b ? l.a : l.b);
      if ((nd.is_element() && o.is_element()) || l.pool == kConstantOnly) {  // constant only
        h0_[nd.group_begin] += double(l.k) / H.group(o.group_begin).area_m2 * s0_[o.group_begin];
        continue;
      }
      // A kernel link: per pair of groups, the moment-corrected flux, the source's first
      // moment, and the gradient it makes over the receiving group.
      const float *K = l.pool == kNone ? &l.k : pool_.data() + l.pool;
      const std::uint32_t gb = side_b ? nd.group_count : o.group_count;  // the pool is a-major
      const double vis_pi = double(l.vis) / M_PI;
      for (std::uint32_t g = 0; g < nd.group_count; ++g)
        for (std::uint32_t hh = 0; hh < o.group_count; ++hh) {
          const double k = side_b ? K[hh * gb + g] : K[g * gb + hh];
          if (!(k > 0)) continue;
          const std::uint32_t rg = nd.group_begin + g, sg = o.group_begin + hh;
          const Group &R = H.group(rg), &S = H.group(sg);
          const Vec3 grad_d = kernel_gradient(R, S);  // d from the receiver to the source
          h0_[rg] += k / S.area_m2 * s0_[sg] + (vis_pi * R.area_m2) * (grad_d.transpose() * s1_[sg]).transpose().array();
          grad_[rg] -= vis_pi * grad_d * s0_[sg].matrix().transpose();
        }
    }
  });
  for (std::size_t d = 0; d < levels_.size(); ++d) {
    lw::par::parallel_for(std::size_t(0), levels_[d].size(), [&](std::size_t i) {
      const Node &nd = H.node(levels_[d][i]);
      for (std::uint32_t g = nd.group_begin; g < nd.group_begin + nd.group_count; ++g) {
        const Group &G = H.group(g);
        h0_[g] /= G.area_m2;
        if (G.parent == kNone) continue;
        const Vec3 shift = G.centroid_m - H.group(G.parent).centroid_m;
        h0_[g] += h0_[G.parent] + (shift.transpose() * grad_[G.parent]).transpose().array();
        grad_[g] += grad_[G.parent];
      }
    });
  }
  h.resize(leaves_.size());
  lw::par::parallel_for(std::size_t(0), leaves_.size(),
                    [&](std::size_t i) { h[i] = h0_[H.node(leaves_[i]).group_begin]; });
}

}  // namespace lw::hr
