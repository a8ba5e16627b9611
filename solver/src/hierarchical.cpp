// The hierarchical method (docs/hierarchical.md): point sources through the hierarchy,
// link refinement, the solve by gathering over the links with push-pull through the
// hierarchy (conjugate gradients on the symmetric form of the system), refine → solve →
// refine until nothing refines, and the leaves as the solution's patches.
#include "hierarchical.h"

#include "convergence.h"
#include "direct_light.h"
#include "transport.h"
#include "lw_parallel.h"


#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <numeric>
#include <stdexcept>

namespace lw {

namespace {

using namespace hr;

// Candidate pairs are shared among threads once the root's interaction is expanded to this many.
constexpr std::size_t kExpandTarget = 8192;
// The estimate's coarse pass: ε this many times the solve's, to a loose tolerance.
constexpr double kEstimateCoarsening = 8;
constexpr std::uint32_t kEstimateNearField = 16;  // patches: nearer pairs are left out
constexpr double kEstimateTolerance = 1e-3;
constexpr double kPassTolerance = 1e-3;  // the solves between refinement passes
// ε's share for links into a group is its irradiance over the scene's mean, at least this.
constexpr double kDimFloor = 0.05;
constexpr std::uint64_t kSubElementSalt = 0x7375622d656c656dull;  // "sub-elem"

// Deterministic parallel sums: fixed chunks, added in order.
template <class F>
Rgb reduce(std::size_t n, F f) {
  constexpr std::size_t kChunk = 4096;
  const std::size_t m = (n + kChunk - 1) / kChunk;
  std::vector<Rgb> part(m, Rgb::Zero());
  lw::par::parallel_for(std::size_t(0), m, [&](std::size_t c) {
    Rgb s = Rgb::Zero();
    for (std::size_t i = c * kChunk, e = std::min(n, i + kChunk); i < e; ++i) s += f(i);
    part[c] = s;
  });
  Rgb t = Rgb::Zero();
  for (const Rgb &p : part) t += p;
  return t;
}

double worst_channel(const Rgb &num, const Rgb &den) {
  double w = 0;
  for (int c = 0; c < 3; ++c)
    if (den[c] > 0) w = std::max(w, num[c] / den[c]);
  return w;
}

// out ← out followed by more (its coefficients after out's).
void append(RefineOutput &out, RefineOutput &&more) {
  const std::uint32_t base = std::uint32_t(out.pool.size());
  for (RefLink &l : more.links)
    if (l.pool != kNone && l.pool != kConstantOnly) l.pool += base;
  out.links.insert(out.links.end(), more.links.begin(), more.links.end());
  out.pool.insert(out.pool.end(), more.pool.begin(), more.pool.end());
  out.stats += more.stats;
}

class Solver {
public:
  Solver(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays, const SolveSettings &st,
         RadiositySolution &sol, const ManyRhs *many)
      : scene_(scene), mesh_(mesh), rays_(rays), st_(st), sol_(sol), many_(many) {}

  void run();

private:
  // ---- the leaves and their data ---------------------------------------------------------
  void init_elements(std::uint32_t first);
  void collect_leaves();
  void direct_on(std::uint32_t id);
  void refine_direct();
  void make_nodes(const std::vector<RefLink> &links);
  void add_links(RefineOutput &&out);
  void build_adjacency();

  // ---- the operator and the solve --------------------------------------------------------
  void apply(const std::vector<Rgb> &b, std::vector<Rgb> &h) { transport_->apply(b, h); }
  void set_estimate();
  bool solve(double tolerance);
  double epsilon() const;
  Rgb radiosity(std::uint32_t id) const { return emission_[id] + rho_[id] * (direct_lx_[id] + node_h_[id]); }
  double link_bytes(std::size_t links, std::size_t pool) const {
    return double(links) * (sizeof(Link) + 2 * sizeof(std::uint32_t)) + double(pool) * sizeof(float);
  }
  void finish(bool converged);
  // Each group's mean of per-leaf values, and its first moment, through the transport's pull.
  void pull_groups(const std::vector<Rgb> &leaf_values, std::vector<Rgb> &mean, std::vector<Eigen::Matrix3d> &moment);
  void store_groups();  // hs_'s group radiosities from leaf_b_
  void solve_many(const ManyRhs &m);

  const Scene &scene_;
  const PatchMesh &mesh_;
  const RayEngine &rays_;
  const SolveSettings &st_;
  RadiositySolution &sol_;
  const ManyRhs *many_;
  bool quiet_ = false;  // no progress line (the many right-hand sides show their own)
  std::shared_ptr<HierarchicalSolve> hs_;
  Hierarchy *h_ = nullptr;
  PatchDirect direct_;
  double min_element_m_ = 0, tau_ = 0;
  std::uint64_t rays_cast_ = 0;

  // Per node (elements only): reflectance, own exitance (lm/m²), point-source illuminance
  // (lx) and whether a shadow boundary of a point source crosses it.
  std::vector<Rgb> rho_, emission_, direct_lx_, daylight_lx_;  // direct_lx_ includes daylight_lx_
  std::optional<SkyDistribution> sky_;
  std::vector<std::uint8_t> direct_partial_;
  std::vector<Rgb> node_h_;  // elements: the estimate of the irradiance from other patches (lx)
  std::vector<std::uint32_t> leaves_, leaf_of_;  // leaf node ids in output order; node → leaf
  std::vector<Rgb> leaf_b_, leaf_h_;             // per leaf: radiosity (lm/m²), irradiance from patches (lx)
  Estimate estimate_;                            // the oracle's, per group

  std::vector<Link> links_;
  std::vector<float> pool_;
  std::unique_ptr<Transport> transport_;
  RefineStats refine_stats_;
};

double Solver::epsilon() const {
  double flux = 0;
  for (std::uint32_t id : leaves_) flux += h_->node(id).area_m2 * luminance_y(radiosity(id));
  return tau_ * flux / double(mesh_.size());
}

// Reflectance, emission and direct light of new elements from their patch and parent.
void Solver::init_elements(std::uint32_t first) {
  const std::size_t n = h_->size();
  rho_.resize(n);
  emission_.resize(n);
  direct_lx_.resize(n, Rgb::Zero());
  daylight_lx_.resize(n, Rgb::Zero());
  direct_partial_.resize(n, 0);
  node_h_.resize(n, Rgb::Zero());
  lw::par::parallel_for(std::size_t(first), n, [&](std::size_t id) {
    const Node &nd = h_->node(std::uint32_t(id));
    if (!nd.is_element()) return;
    const Material &m = scene_.materials[mesh_[nd.patch].material];
    rho_[id] = m.diffuse;
    emission_[id] = m.emission_lm_m2;
    if (nd.depth == 0) {
      direct_lx_[id] = direct_.lx[nd.patch];
      daylight_lx_[id] = direct_.daylight[nd.patch];
      direct_partial_[id] = direct_.partial[nd.patch];
    } else {
      direct_on(std::uint32_t(id));
      node_h_[id] = node_h_[nd.parent];  // the parent's estimate, until the next solve
    }
  });
}

// A sub-element's direct light, from the lights that reach its patch.
void Solver::direct_on(std::uint32_t id) {
  const Node &nd = h_->node(id);
  const std::array<Vec3, 3> t = h_->triangle(h_->ref(id));
  const Vec3 &normal = mesh_[nd.patch].normal;
  Rgb e = Rgb::Zero();
  bool any_partial = false;
  std::uint64_t cast = 0;
  const int samples = std::max(1, st_.form_factors.rays_per_pair);
  for (std::uint32_t k = direct_.light_begin[nd.patch]; k < direct_.light_begin[nd.patch + 1]; ++k) {
    const std::uint32_t l = direct_.light[k];
    bool partial = false;
    e += direct::point_light_on_triangle(scene_.lights[l], l, t.data(), normal, nd.area_m2,
                                         h_->ref(id) ^ kSubElementSalt, st_.form_factors.seed, samples, rays_, &cast,
                                         &partial);
    any_partial |= partial;
  }
  if (sky_ && direct_.daylight[nd.patch].maxCoeff() > 0) {
    bool partial = false;
    daylight_lx_[id] = direct::daylight_on_triangle(*sky_, t.data(), normal, h_->ref(id) ^ kSubElementSalt,
                                                    st_.form_factors.seed, samples, rays_, &cast, &partial);
    e += daylight_lx_[id];
    any_partial |= partial;
  }
  direct_lx_[id] = e;
  direct_partial_[id] = any_partial;
}

void Solver::collect_leaves() {
  leaves_.clear();
  leaf_of_.assign(h_->size(), kNone);
  for (std::uint32_t p = 0; p < mesh_.size(); ++p) {
    std::vector<std::uint32_t> stack{p};
    while (!stack.empty()) {
      const std::uint32_t id = stack.back();
      stack.pop_back();
      const Node &nd = h_->node(id);
      if (nd.is_leaf()) {
        leaf_of_[id] = std::uint32_t(leaves_.size());
        leaves_.push_back(id);
      } else {
        for (int k = nd.child_count - 1; k >= 0; --k) stack.push_back(h_->child(nd, k));
      }
    }
  }
}

// Shadow boundaries of point sources: leaves whose shadow rays disagreed and whose direct
// flux could be wrong by more than ε split, down to the minimum element size.
void Solver::refine_direct() {
  const double eps = epsilon();
  std::vector<std::uint32_t> split;
  for (std::uint32_t id : leaves_) split.push_back(id);
  while (true) {
    std::vector<std::uint32_t> want;
    for (std::uint32_t id : split) {
      const Node &nd = h_->node(id);
      if (!direct_partial_[id] || nd.depth >= kMaxDepth) continue;
      const std::array<Vec3, 3> t = h_->triangle(h_->ref(id));
      const double edge = std::max({(t[1] - t[0]).norm(), (t[2] - t[1]).norm(), (t[0] - t[2]).norm()});
      if (edge < 2 * min_element_m_) continue;
      if (nd.area_m2 * luminance_y(direct_lx_[id]) <= eps) continue;
      want.push_back(id);
    }
    if (want.empty()) break;
    const std::uint32_t first = h_->split(want);
    init_elements(first);
    split.clear();
    for (std::uint32_t id = first; id < h_->size(); ++id) split.push_back(id);
  }
}

// Nodes for every element the links name (and their ancestors), split in a fixed order.
void Solver::make_nodes(const std::vector<RefLink> &links) {
  std::vector<NodeRef> need;
  for (const RefLink &l : links)
    for (NodeRef r : {l.a, l.b})
      if (!is_cluster(r) && ref_depth(r) > 0 && h_->find(r) == kNone) need.push_back(r);
  if (need.empty()) return;
  std::sort(need.begin(), need.end());
  need.erase(std::unique(need.begin(), need.end()), need.end());
  for (int depth = 1; depth <= kMaxDepth; ++depth) {
    std::vector<std::uint32_t> parents;
    for (NodeRef r : need) {
      if (ref_depth(r) < depth) continue;
      NodeRef a = r;
      while (ref_depth(a) > depth) a = parent_ref(a);
      if (h_->find(a) != kNone) continue;
      const std::uint32_t p = h_->find(parent_ref(a));
      if (p == kNone) throw std::logic_error("hierarchical: an element's parent is missing");
      parents.push_back(p);
    }
    if (parents.empty()) continue;
    std::sort(parents.begin(), parents.end());
    parents.erase(std::unique(parents.begin(), parents.end()), parents.end());
    const std::uint32_t first = h_->split(parents);
    init_elements(first);
  }
}

void Solver::add_links(RefineOutput &&out) {
  make_nodes(out.links);
  const std::uint32_t base = std::uint32_t(pool_.size());
  pool_.insert(pool_.end(), out.pool.begin(), out.pool.end());
  links_.reserve(links_.size() + out.links.size());
  for (const RefLink &r : out.links) {
    Link l;
    l.a = h_->find(r.a);
    l.b = h_->find(r.b);
    l.k = r.k;
    l.pool = r.pool == kNone || r.pool == kConstantOnly ? r.pool : r.pool + base;
    l.eta_a = r.eta_a;
    l.eta_b = r.eta_b;
    l.vis = r.vis;
    links_.push_back(l);
  }
  refine_stats_ += out.stats;
}

void Solver::build_adjacency() { transport_ = std::make_unique<Transport>(*h_, links_, pool_, leaves_, leaf_of_); }

// The oracle's estimate from leaf radiosities: each group's mean, photometric.
void Solver::set_estimate() {
  build_adjacency();
  const std::size_t n = leaves_.size(), ng = h_->group_count();
  std::vector<Rgb> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = radiosity(leaves_[i]);
  transport_->pull(v);
  estimate_.b.resize(ng);
  for (std::size_t g = 0; g < ng; ++g) estimate_.b[g] = luminance_y(transport_->flux(std::uint32_t(g))) / h_->group(std::uint32_t(g)).area_m2;
  // Each group's irradiance over the scene's mean, floored: ε's share for links into it.
  double irr = 0, area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = leaves_[i];
    v[i] = node_h_[id] + direct_lx_[id];
    irr += h_->node(id).area_m2 * luminance_y(v[i]);
    area += h_->node(id).area_m2;
  }
  transport_->pull(v);
  const double mean = irr / area;
  estimate_.tolerance.resize(ng);
  for (std::size_t g = 0; g < ng; ++g) {
    const double h = luminance_y(transport_->flux(std::uint32_t(g))) / h_->group(std::uint32_t(g)).area_m2;
    estimate_.tolerance[g] = mean > 0 ? std::clamp(h / mean, kDimFloor, 1.0) : 1.0;
  }
}

// B = E' + ρ F B by conjugate gradients on its symmetric form. With D the areas and R the
// reflectances, A F is symmetric (the links are), so with y = (R D)^½ H the system is
// (I − S) y = (R D)^½ F E', S = (R D)^½ F (R/D)^½, symmetric and positive definite (its
// eigenvalues are those of R F, inside the unit circle). One hierarchical apply per step.
bool Solver::solve(double tolerance) {
  const std::size_t n = leaves_.size();
  std::vector<Rgb> w(n), s(n), e0(n), area(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = leaves_[i];
    const double a = h_->node(id).area_m2;
    area[i] = Rgb::Constant(a);
    w[i] = (rho_[id] * a).sqrt();
    s[i] = (rho_[id] / a).sqrt();
    e0[i] = emission_[id] + rho_[id] * direct_lx_[id];
  }
  std::vector<Rgb> y(n), r(n), p(n), ap(n), tmp(n), bvec(n);
  leaf_h_.resize(n);
  for (std::size_t i = 0; i < n; ++i) leaf_h_[i] = node_h_[leaves_[i]], y[i] = w[i] * leaf_h_[i];
  auto radiosity = [&](const std::vector<Rgb> &yy, std::vector<Rgb> &out) {
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = e0[i] + s[i] * yy[i];
  };
  auto relative = [&](const std::vector<Rgb> &res) {
    const Rgb num = reduce(n, [&](std::size_t i) { return Rgb(w[i] * res[i].abs()); });
    const Rgb den = reduce(n, [&](std::size_t i) { return Rgb(area[i] * e0[i] + w[i] * y[i]); });
    return worst_channel(num, den);
  };
  const int max_it = st_.max_iterations;
  int it = 0;
  bool converged = false;
  std::unique_ptr<ConvergenceProgress> progress;
  for (int restart = 0; restart < 4 && !converged && it < max_it; ++restart) {
    radiosity(y, bvec);
    apply(bvec, tmp);
    for (std::size_t i = 0; i < n; ++i) r[i] = w[i] * tmp[i] - y[i], p[i] = r[i];
    Rgb rr = reduce(n, [&](std::size_t i) { return Rgb(r[i] * r[i]); });
    double res = relative(r);
    if (!progress && !quiet_) progress = std::make_unique<ConvergenceProgress>("solve (hierarchical)", res, tolerance);
    while (res > tolerance && it < max_it) {
      for (std::size_t i = 0; i < n; ++i) tmp[i] = s[i] * p[i];
      apply(tmp, ap);
      for (std::size_t i = 0; i < n; ++i) ap[i] = p[i] - w[i] * ap[i];
      const Rgb pap = reduce(n, [&](std::size_t i) { return Rgb(p[i] * ap[i]); });
      Rgb alpha = Rgb::Zero();
      bool breakdown = false;
      for (int c = 0; c < 3; ++c) {
        if (rr[c] > 0 && pap[c] > 0) alpha[c] = rr[c] / pap[c];
        else if (rr[c] > 0) breakdown = true;
      }
      if (breakdown) break;  // not positive definite in round-off: restart from here
      for (std::size_t i = 0; i < n; ++i) y[i] += alpha * p[i], r[i] -= alpha * ap[i];
      const Rgb rr_new = reduce(n, [&](std::size_t i) { return Rgb(r[i] * r[i]); });
      Rgb beta = Rgb::Zero();
      for (int c = 0; c < 3; ++c) beta[c] = rr[c] > 0 ? rr_new[c] / rr[c] : 0.0;
      rr = rr_new;
      for (std::size_t i = 0; i < n; ++i) p[i] = r[i] + beta * p[i];
      res = relative(r);
      ++it;
      if (progress) progress->update(res);
    }
    // The true residual of B = E' + (R/D)^½ y: the recursion's residual drifts in round-off.
    radiosity(y, bvec);
    apply(bvec, leaf_h_);
    for (std::size_t i = 0; i < n; ++i) tmp[i] = w[i] * leaf_h_[i] - y[i];
    res = relative(tmp);
    converged = res <= tolerance;
    sol_.residual = res;
  }
  sol_.iterations += it;
  // The radiosity consistent with the gathered irradiance: one more gathering step.
  leaf_b_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    leaf_b_[i] = e0[i] + rho_[leaves_[i]] * leaf_h_[i];
    node_h_[leaves_[i]] = leaf_h_[i];
  }
  return converged;
}

void Solver::run() {
  auto t = Clock::now();
  min_element_m_ = st_.hierarchical.min_element_m > 0 ? st_.hierarchical.min_element_m
                                                      : 0.25 * scene_.meshing.max_edge_m;
  tau_ = st_.hierarchical.link_tolerance;
  hs_ = std::make_shared<HierarchicalSolve>(mesh_);
  h_ = &hs_->h;
  sol_.stages.push_back({"hierarchy", seconds_since(t)});

  t = Clock::now();
  sky_ = direct::sky_of(scene_);
  direct_ = patch_direct(scene_, *h_, rays_, st_.form_factors);
  rays_cast_ += direct_.rays;
  init_elements(0);
  collect_leaves();
  // The first estimate: own exitance plus the ambient term (Cohen et al. 1988) of all of it,
  // so that the first refinement sees light wherever it will arrive.
  {
    double area = 0, flux = 0;
    Rgb rho_area = Rgb::Zero();
    for (std::uint32_t id : leaves_) {
      const double a = h_->node(id).area_m2;
      area += a;
      rho_area += a * rho_[id];
      flux += a * luminance_y(emission_[id] + rho_[id] * direct_lx_[id]);
    }
    const double ambient = flux / (area * std::max(1e-3, 1 - luminance_y(rho_area) / area));
    for (std::uint32_t id : leaves_) node_h_[id] = Rgb::Constant(ambient);
  }
  refine_direct();
  collect_leaves();
  sol_.stages.push_back({"point sources", seconds_since(t)});

  // Refine → solve → refine.
  OracleSettings os;
  os.min_element_m = min_element_m_;
  os.form_factors = st_.form_factors;
  // The links' budget, and never more than most of the memory free on this machine.
  const double free_bytes = available_memory_bytes();
  const bool machine_bound = free_bytes > 0 && 0.8 * free_bytes < st_.memory_budget_gib * double(1ull << 30);
  const double budget = machine_bound ? 0.8 * free_bytes : st_.memory_budget_gib * double(1ull << 30);
  std::vector<std::pair<NodeRef, NodeRef>> pairs;
  std::vector<std::uint8_t> replaced;
  bool converged = false;
  double refine_s = 0, solve_s = 0;
  double last_pass1_bytes = std::numeric_limits<double>::infinity();
  // An estimate first: a coarse solve (ε × kEstimateCoarsening, no elements below the
  // patches, the near field between small clusters left out), whose links are then dropped. Pass 1 judges every link by where light really
  // goes, not by the ambient guess: what it finds hidden it drops for good, and a dim space
  // (lit through doors) must be judged dim from the start.
  {
    t = Clock::now();
    set_estimate();
    OracleSettings coarse = os;
    coarse.epsilon_lm = kEstimateCoarsening * epsilon();
    coarse.min_element_m = std::numeric_limits<double>::infinity();
    coarse.near_field_patches = kEstimateNearField;
    const Refiner refiner(*h_, rays_, coarse, estimate_);
    RefineOutput out;
    pairs = refiner.expand_root(kExpandTarget, out);
    {
      Progress progress("estimate", pairs.size());
      RefineOutput more = refiner.refine(pairs, [&] { progress.add(); });
      append(out, std::move(more));
    }
    if (link_bytes(out.links.size(), out.pool.size()) <= budget) {
      add_links(std::move(out));
      build_adjacency();
      solve(kEstimateTolerance);
      sol_.iterations = 0;
    }
    links_.clear();
    pool_.clear();
    refine_stats_ = RefineStats{};
    sol_.stages.push_back({"estimate (coarse pass)", seconds_since(t)});
  }
  for (int pass = 1;; ++pass) {
    t = Clock::now();
    set_estimate();
    os.epsilon_lm = epsilon();
    const Refiner refiner(*h_, rays_, os, estimate_);
    RefineOutput out;
    if (pass == 1) {
      pairs = refiner.expand_root(kExpandTarget, out);
    } else {
      // Links that the new estimate no longer accepts give way to their children's.
      std::vector<std::vector<std::pair<NodeRef, NodeRef>>> kids(links_.size());
      std::vector<std::uint8_t> split(links_.size(), 0);
      lw::par::parallel_for(std::size_t(0), links_.size(),
                        [&](std::size_t e) { split[e] = refiner.recheck(links_[e], pool_, &kids[e]); });
      pairs.clear();
      std::size_t splits = 0;
      for (std::size_t e = 0; e < links_.size(); ++e)
        if (split[e]) pairs.insert(pairs.end(), kids[e].begin(), kids[e].end()), ++splits;
      // Settled: few links still fail (and the last solve converged), or no passes are left.
      if (pairs.empty() || pass > st_.hierarchical.max_passes ||
          (converged && double(splits) < st_.hierarchical.settled_share * double(links_.size())))
        break;
      // The failing links go once their children's are known to fit.
      replaced.swap(split);
    }
    {
      Progress progress("refine (pass " + std::to_string(pass) + ")", pairs.size());
      append(out, refiner.refine(pairs, [&] { progress.add(); }));
    }
    if (link_bytes(links_.size() + out.links.size(), pool_.size() + out.pool.size()) > budget) {
      if (pass == 1) {  // coarser links until they fit
        const double bytes = link_bytes(out.links.size(), out.pool.size());
        // Past ε = the whole flux no link errs too much: what is left (the near field) is the
        // least the scene needs, and so it is for links that stop getting fewer.
        if (tau_ >= double(mesh_.size()) || bytes > 0.95 * last_pass1_bytes) {
          char buf[300];
          if (machine_bound)
            std::snprintf(buf, sizeof buf,
                          "this scene's links need %.3g GiB at least (link tolerance %.3g), more than this machine "
                          "can give them (%.3g GiB free): coarsen the patches or solve it where there is more memory",
                          bytes / double(1ull << 30), tau_, free_bytes / double(1ull << 30));
          else
            std::snprintf(buf, sizeof buf,
                          "memory_budget_gib %.3g is too small for this scene's links: they need %.3g GiB at least "
                          "(link tolerance %.3g); raise the budget or coarsen the patches",
                          st_.memory_budget_gib, bytes / double(1ull << 30), tau_);
          throw std::runtime_error(buf);
        }
        last_pass1_bytes = bytes;
        tau_ *= 2;
        char buf[160];
        std::snprintf(buf, sizeof buf, "links over the memory budget: link tolerance raised to %.3g", tau_);
        sol_.warnings.push_back(buf);
        pass = 0;
        continue;
      }
      sol_.warnings.push_back("refinement stopped at the memory budget: the links of pass " + std::to_string(pass) +
                              " would not fit");
      break;  // the links of the last solve stand
    }
    if (!replaced.empty()) {
      std::size_t kept = 0;
      for (std::size_t e = 0; e < links_.size(); ++e)
        if (!replaced[e]) links_[kept++] = links_[e];
      links_.resize(kept);
      replaced.clear();
    }
    add_links(std::move(out));
    collect_leaves();
    build_adjacency();
    refine_s += seconds_since(t);
    sol_.stages.push_back({"refine (pass " + std::to_string(pass) + ")", seconds_since(t)});

    // A pass's solve only feeds the next rechecks: to kPassTolerance; the final one to the
    // tolerance asked for, from there.
    t = Clock::now();
    converged = solve(std::max(st_.tolerance, kPassTolerance));
    solve_s += seconds_since(t);
    sol_.stages.push_back({"solve (pass " + std::to_string(pass) + ")", seconds_since(t)});
    sol_.hierarchy_stats.passes = pass;
    sol_.hierarchy_stats.epsilon_lm = os.epsilon_lm;
  }
  if (!links_.empty() || converged) {
    t = Clock::now();
    converged = solve(st_.tolerance);
    solve_s += seconds_since(t);
    sol_.stages.push_back({"solve (final)", seconds_since(t)});
  }
  sol_.hierarchy_stats.refine_seconds = refine_s;
  sol_.hierarchy_stats.solve_seconds = solve_s;
  finish(converged);
}

void Solver::finish(bool converged) {
  auto t = Clock::now();
  const std::size_t n = leaves_.size();
  // Row sums Σ_j F_ij of the leaves: the share of each one's hemisphere that sees a patch.
  std::vector<Rgb> ones(n, Rgb::Ones()), row(n);
  apply(ones, row);
  // Each group's mean radiosity and own exitance, for the grids.
  std::vector<Rgb> e(n);
  for (std::size_t i = 0; i < n; ++i) e[i] = emission_[leaves_[i]];
  pull_groups(e, hs_->group_e, hs_->group_e1);
  store_groups();
  hs_->form_factors = st_.form_factors;
  hs_->link_tolerance = tau_;
  hs_->leaf_nodes = leaves_;

  // The leaves as patches: the input mesh itself where nothing split.
  std::vector<std::uint32_t> face_leaf;
  if (n == mesh_.size()) {
    face_leaf.resize(n);
    std::iota(face_leaf.begin(), face_leaf.end(), 0u);
  } else {
    sol_.leaves = std::make_shared<PatchMesh>(conforming_leaf_mesh(*h_, leaves_, &face_leaf));
  }
  const PatchMesh &out = sol_.patches(mesh_);
  const std::size_t faces = out.size();
  sol_.emission.resize(faces);
  sol_.direct_points_lx.resize(faces);
  if (sky_) sol_.direct_daylight_lx.resize(faces);
  sol_.radiosity.resize(faces);
  sol_.irradiance_lx.resize(faces);
  for (std::size_t f = 0; f < faces; ++f) {
    const std::size_t i = face_leaf[f];
    const std::uint32_t id = leaves_[i];
    sol_.emission[f] = emission_[id];
    sol_.direct_points_lx[f] = direct_lx_[id] - daylight_lx_[id];
    if (sky_) sol_.direct_daylight_lx[f] = daylight_lx_[id];
    sol_.radiosity[f] = leaf_b_[i];
    sol_.irradiance_lx[f] = leaf_h_[i] + direct_lx_[id];
  }
  hs_->row_sum.resize(faces);
  for (std::size_t f = 0; f < faces; ++f) hs_->row_sum[f] = row[face_leaf[f]][1];
  sol_.vertex_radiosity = vertex_values(out, sol_.radiosity);

  // The books, photometric, over the leaves. The links are symmetric (A F is), so what the
  // leaves receive is Σ A B row: the escape is Σ A B (1 − row) net, not clamped per leaf. A
  // leaf whose links' row passes 1 (their quadrature error, some ±1 % in a closed box) takes
  // back what it over-delivers; clamping instead would book a closed room's noise as escape.
  EnergyBalance &eb = sol_.energy;
  double points_flux = 0, points_received = 0, irr_area = 0, area = 0;
  for (const auto &l : scene_.lights) points_flux += l.flux_lm();
  eb.emitted_lm = points_flux;
  double rs_min = 1e300, rs_max = 0, rs_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = leaves_[i];
    const double a = h_->node(id).area_m2;
    const Rgb h_all = leaf_h_[i] + direct_lx_[id];
    eb.emitted_lm += a * luminance_y(emission_[id] + daylight_lx_[id]);  // daylight enters as it lands
    eb.absorbed_lm += a * luminance_y((1 - rho_[id]) * h_all);
    eb.escaped_lm += a * luminance_y(leaf_b_[i]) * (1 - row[i][1]);  // net: see below
    points_received += a * luminance_y(direct_lx_[id] - daylight_lx_[id]);
    irr_area += a * luminance_y(h_all);
    area += a;
    rs_min = std::min(rs_min, row[i][1]), rs_max = std::max(rs_max, row[i][1]), rs_sum += row[i][1];
  }
  eb.escaped_lm += std::max(0.0, points_flux - points_received);
  hs_->mean_irradiance_lx = irr_area / area;

  FormFactorDiagnostics &d = sol_.form_factors;
  d.row_sum_mean = rs_sum / double(n);
  d.row_sum_min = rs_min;
  d.row_sum_max = rs_max;
  d.reciprocity_error_mean = d.reciprocity_error_max = 0;  // symmetric links: exact by construction
  d.rays = refine_stats_.rays;
  d.pairs_evaluated = refine_stats_.evaluated;

  HierarchyStats &hst = sol_.hierarchy_stats;
  hst.clusters = h_->cluster_count();
  hst.elements = h_->size() - h_->cluster_count();
  hst.leaves = n;
  hst.links = links_.size();
  hst.element_links = refine_stats_.element_links;
  hst.kernel_links = refine_stats_.kernel_links;
  hst.partial_links = refine_stats_.partial_links;
  hst.hidden_pairs = refine_stats_.hidden;
  hst.pairs_evaluated = refine_stats_.evaluated;
  hst.link_bytes = link_bytes(links_.size(), pool_.size());
  hst.link_tolerance = tau_;
  hst.min_element_m = min_element_m_;
  hst.visibility_thread_seconds = refine_stats_.visibility_seconds;

  sol_.method = SolveMethod::Hierarchical;
  sol_.converged = converged;
  sol_.rays = rays_cast_ + refine_stats_.rays;
  sol_.hierarchy = hs_;
  if (many_ && converged) solve_many(*many_);
  // The links are not needed past the solve; the hierarchy and its radiosities are.
  transport_.reset();
  std::vector<Link>().swap(links_);
  std::vector<float>().swap(pool_);
  sol_.stages.push_back({"outputs (leaves, vertex radiosities)", seconds_since(t)});
  if (!converged) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "hierarchical did not converge in %d iterations: residual %.3g, tolerance %.3g",
                  sol_.iterations, sol_.residual, st_.tolerance);
    throw std::runtime_error(buf);
  }
}


void Solver::pull_groups(const std::vector<Rgb> &leaf_values, std::vector<Rgb> &mean,
                         std::vector<Eigen::Matrix3d> &moment) {
  const std::size_t ng = h_->group_count();
  mean.resize(ng);
  moment.resize(ng);
  transport_->pull(leaf_values);
  for (std::uint32_t g = 0; g < ng; ++g) {
    mean[g] = transport_->flux(g) / h_->group(g).area_m2;
    moment[g] = transport_->moment(g);
  }
}

void Solver::store_groups() { pull_groups(leaf_b_, hs_->group_b, hs_->group_b1); }

// The same links, other sources: each right-hand side's direct light at the leaves replaces
// the scene's, and the system is solved again from zero (so each solution is the same whatever
// came before). The scene's own solution is put back after.
void Solver::solve_many(const ManyRhs &m) {
  if (m.ready) m.ready(*hs_);
  const std::size_t n = leaves_.size();
  std::vector<Rgb> direct(n), node_h(n);
  for (std::size_t i = 0; i < n; ++i) direct[i] = direct_lx_[leaves_[i]], node_h[i] = node_h_[leaves_[i]];
  const std::vector<Rgb> leaf_b = leaf_b_, leaf_h = leaf_h_;
  const double residual = sol_.residual;
  const int iterations = sol_.iterations;
  quiet_ = true;
  std::vector<double> lx(n);
  for (std::size_t r = 0; r < m.count; ++r) {
    std::fill(lx.begin(), lx.end(), 0.0);
    m.direct(r, lx);
    for (std::size_t i = 0; i < n; ++i) {
      direct_lx_[leaves_[i]] = Rgb::Constant(lx[i]);
      node_h_[leaves_[i]] = Rgb::Zero();
    }
    if (!solve(m.tolerance)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "right-hand side %zu did not converge: residual %.3g, tolerance %.3g", r,
                    sol_.residual, m.tolerance);
      throw std::runtime_error(buf);
    }
    store_groups();
    m.done(r, *hs_);
  }
  quiet_ = false;
  for (std::size_t i = 0; i < n; ++i) direct_lx_[leaves_[i]] = direct[i], node_h_[leaves_[i]] = node_h[i];
  leaf_b_ = leaf_b;
  leaf_h_ = leaf_h;
  store_groups();
  sol_.residual = residual;
  sol_.iterations = iterations;
}

}  // namespace

void solve_hierarchical(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays, const SolveSettings &st,
                        RadiositySolution &sol, const ManyRhs *many) {
  Solver(scene, mesh, rays, st, sol, many).run();
}

}  // namespace lw
