// The radiosity system and its solvers: Gauss-Seidel and Jacobi gathering over a dense
// float matrix, Eigen's LU for validation, and matrix-free progressive refinement.
#include "lightwell/radiosity.h"

#include "convergence.h"
#include "hierarchical.h"
#include "lw_parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

namespace lw {

namespace {

// Per-channel vectors in double: the solve accumulates in double whatever F is stored in.
struct Channels {
  std::vector<double> c[3];
  explicit Channels(std::size_t n = 0) {
    for (auto &v : c) v.assign(n, 0.0);
  }
  Rgb at(std::size_t i) const { return {c[0][i], c[1][i], c[2][i]}; }
  void set(std::size_t i, const Rgb &v) {
    for (int k = 0; k < 3; ++k) c[k][i] = v[k];
  }
};

// g = Σ_j F_ij B_j for one row of F, per channel, accumulated in double.
inline void gather(const float *row, const Channels &B, std::size_t n, double g[3]) {
  g[0] = g[1] = g[2] = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double f = row[j];
    g[0] += f * B.c[0][j];
    g[1] += f * B.c[1][j];
    g[2] += f * B.c[2][j];
  }
}

struct System {
  std::size_t n = 0;
  std::vector<double> area;   // m²
  Channels rho, e0;           // reflectance; initial exitance E' = E + ρ H_points (lm/m²)
};

// Σ_i A_i |r_i| / Σ_i A_i B_i per channel, worst channel; r = E' + ρ F B − B.
double relative_residual(const System &s, const std::vector<float> &F, const Channels &B) {
  double worst = 0;
  std::vector<double> res(s.n * 3), flux(s.n * 3);
  lw::par::parallel_for(std::size_t(0), s.n, [&](std::size_t i) {
    const float *row = F.data() + i * s.n;
    double g[3];
    gather(row, B, s.n, g);
    for (int k = 0; k < 3; ++k) {
      res[3 * i + k] = s.area[i] * std::abs(s.e0.c[k][i] + s.rho.c[k][i] * g[k] - B.c[k][i]);
      flux[3 * i + k] = s.area[i] * std::abs(B.c[k][i]);
    }
  });
  for (int k = 0; k < 3; ++k) {
    double r = 0, b = 0;
    for (std::size_t i = 0; i < s.n; ++i) {  // serial sum: the same order whatever the threads
      r += res[3 * i + k];
      b += flux[3 * i + k];
    }
    if (b > 0) worst = std::max(worst, r / b);
  }
  return worst;
}

// Gauss-Seidel or Jacobi sweeps. The residual comes from the sweep itself: each row's
// update B_i' − B_i is its residual r_i = E'_i + ρ_i (F B)_i − B_i as the sweep meets it
// (Jacobi: of the previous iterate exactly; Gauss-Seidel: with the rows before it already
// updated), so that convergence costs no second pass over the matrix.
void gather_sweeps(const System &s, const std::vector<float> &F, bool jacobi, const SolveSettings &st,
                   RadiositySolution &sol, Channels &B) {
  B = s.e0;
  Channels next = B;
  std::vector<double> res(s.n * 3), flux(s.n * 3);
  auto relative = [&] {  // serial sums: the same order whatever the threads
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
      double r = 0, b = 0;
      for (std::size_t i = 0; i < s.n; ++i) r += res[3 * i + k], b += flux[3 * i + k];
      if (b > 0) worst = std::max(worst, r / b);
    }
    return worst;
  };
  auto update = [&](std::size_t i, Channels &out) {
    double g[3];
    gather(F.data() + i * s.n, B, s.n, g);
    for (int k = 0; k < 3; ++k) {
      const double b = s.e0.c[k][i] + s.rho.c[k][i] * g[k];
      res[3 * i + k] = s.area[i] * std::abs(b - B.c[k][i]);
      flux[3 * i + k] = s.area[i] * std::abs(b);
      out.c[k][i] = b;
    }
  };
  std::unique_ptr<ConvergenceProgress> progress;
  for (int it = 1; it <= st.max_iterations; ++it) {
    if (jacobi) {
      lw::par::parallel_for(std::size_t(0), s.n, [&](std::size_t i) { update(i, next); });
      std::swap(B, next);
    } else {
      // Gauss-Seidel is sequential in i by nature; each row's dot product is the work.
      for (std::size_t i = 0; i < s.n; ++i) update(i, B);
    }
    sol.iterations = it;
    sol.residual = relative();
    if (!progress)
      progress = std::make_unique<ConvergenceProgress>(jacobi ? "solve (Jacobi)" : "solve (Gauss-Seidel)",
                                                       sol.residual, st.tolerance);
    progress->update(sol.residual);
    if (sol.residual <= st.tolerance) {
      sol.converged = true;
      return;
    }
  }
}

void direct_lu(const System &s, const std::vector<float> &F, RadiositySolution &sol, Channels &B) {
  const Eigen::Index n = Eigen::Index(s.n);
  Eigen::MatrixXd Fd(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) Fd(i, j) = F[std::size_t(i) * s.n + std::size_t(j)];
  B = Channels(s.n);
  for (int k = 0; k < 3; ++k) {
    Eigen::Map<const Eigen::VectorXd> rho(s.rho.c[k].data(), n), e0(s.e0.c[k].data(), n);
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) - rho.asDiagonal() * Fd;
    Eigen::VectorXd x = A.partialPivLu().solve(e0);
    for (Eigen::Index i = 0; i < n; ++i) B.c[k][std::size_t(i)] = x[i];
  }
  sol.iterations = 1;
  sol.residual = relative_residual(s, F, B);
  sol.converged = true;
}

// Incident illuminance H_i = Σ_j F_ij B_j (lx per channel), from the dense matrix.
Channels gather_irradiance(const System &s, const std::vector<float> &F, const Channels &B) {
  Channels H(s.n);
  lw::par::parallel_for(std::size_t(0), s.n, [&](std::size_t i) {
    const float *row = F.data() + i * s.n;
    double g[3];
    gather(row, B, s.n, g);
    for (int k = 0; k < 3; ++k) H.c[k][i] = g[k];
  });
  return H;
}

double y_of(const Channels &c, std::size_t i) { return luminance_y(c.at(i)); }

// One shooter's column F_ji (j = receivers), kept sparse: in a building most receivers
// face away or are occluded, so a column is a small fraction of N.
struct SparseColumn {
  std::vector<std::uint32_t> j;
  std::vector<float> f;
  double reach = 0;  // Σ_j A_j F_ji / A_i: the share of i's light that reaches a patch
  double bytes() const { return double(j.size()) * 8 + 64; }
};

SparseColumn sparse_column(const FormFactors &ff, const System &s, int i) {
  std::vector<float> dense;
  ff.column(i, dense);
  SparseColumn c;
  double reach = 0;
  for (std::size_t j = 0; j < dense.size(); ++j)
    if (dense[j] > 0) {
      c.j.push_back(std::uint32_t(j));
      c.f.push_back(dense[j]);
      reach += s.area[j] * double(dense[j]);
    }
  c.reach = reach / s.area[std::size_t(i)];
  return c;
}

// Progressive refinement (Southwell shooting). The patches with the most unshot flux shoot
// first, a batch of a fixed size at a time: columns computed in parallel, shots applied in
// order, so the result does not depend on the thread count. A shot from i sends ΔB_i F_ji
// to every receiver j, with the very F_ji that gathering uses, so both solve one system.
// Columns are cached, sparse, while the memory budget allows.
void progressive(const Scene &scene, const System &s, const FormFactors &ff, const SolveSettings &st,
                 RadiositySolution &sol, Channels &B, Channels &H) {
  constexpr std::size_t kBatch = 8;
  const std::size_t n = s.n;
  Channels U = s.e0;
  B = s.e0;
  double emitted = 0;
  for (std::size_t i = 0; i < n; ++i) emitted += s.area[i] * luminance_y(sol.emission[i]);
  for (const auto &l : scene.lights) emitted += l.flux_lm();
  std::vector<double> unshot_flux(n);
  for (std::size_t i = 0; i < n; ++i) unshot_flux[i] = s.area[i] * y_of(U, i);
  std::vector<std::unique_ptr<SparseColumn>> cache(n);
  double cache_bytes = 0;
  const double budget = st.memory_budget_gib * double(1ull << 30);
  const std::size_t max_shots = std::size_t(st.max_iterations) * 1000;
  const double stop = st.progressive_tolerance * emitted;
  double total = std::accumulate(unshot_flux.begin(), unshot_flux.end(), 0.0);
  ConvergenceProgress progress("solve (progressive)", total, stop);
  std::size_t shots = 0;
  double escaped = 0;
  std::vector<int> order(n);
  while (true) {
    total = 0;
    for (double u : unshot_flux) total += u;
    sol.unshot_fraction = emitted > 0 ? total / emitted : 0;
    progress.update(total);
    if (total <= stop) {
      sol.converged = true;
      break;
    }
    if (shots >= max_shots) break;
    std::iota(order.begin(), order.end(), 0);
    const std::size_t k = std::min(kBatch, n);
    std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) {
      return unshot_flux[a] != unshot_flux[b] ? unshot_flux[a] > unshot_flux[b] : a < b;
    });
    std::vector<std::unique_ptr<SparseColumn>> fresh(k);
    lw::par::parallel_for(std::size_t(0), k, [&](std::size_t b) {
      if (!cache[order[b]]) fresh[b] = std::make_unique<SparseColumn>(sparse_column(ff, s, order[b]));
    });
    for (std::size_t b = 0; b < k; ++b) {
      const int i = order[b];
      if (fresh[b] && !cache[i] && cache_bytes + fresh[b]->bytes() <= budget) {
        cache_bytes += fresh[b]->bytes();
        cache[i] = std::move(fresh[b]);
      }
      const SparseColumn &col = cache[i] ? *cache[i] : *fresh[b];
      if (unshot_flux[i] <= 0) continue;
      const Rgb dB = U.at(i);
      U.set(i, Rgb(0, 0, 0));
      unshot_flux[i] = 0;
      escaped += s.area[i] * luminance_y(dB) * std::max(0.0, 1 - col.reach);
      for (std::size_t e = 0; e < col.j.size(); ++e) {
        const std::size_t j = col.j[e];
        const double f = col.f[e];
        for (int c = 0; c < 3; ++c) {
          const double arriving = dB[c] * f;  // illuminance at j from i's shot (lx)
          H.c[c][j] += arriving;
          const double add = s.rho.c[c][j] * arriving;
          B.c[c][j] += add;
          U.c[c][j] += add;
        }
        unshot_flux[j] = s.area[j] * y_of(U, j);
      }
      ++shots;
    }
  }
  sol.iterations = int(shots);
  sol.residual = sol.unshot_fraction;
  if (st.ambient) {
    // The ambient term (Cohen et al. 1988): the unshot flux spread evenly and
    // inter-reflected by the mean reflectance, for previews before convergence.
    double area = 0;
    Rgb unshot(0, 0, 0), rho_mean(0, 0, 0);
    for (std::size_t i = 0; i < n; ++i) {
      area += s.area[i];
      unshot += s.area[i] * U.at(i);
      rho_mean += s.area[i] * s.rho.at(i);
    }
    rho_mean /= area;
    const Rgb ambient = unshot / area / (1 - rho_mean);
    for (std::size_t i = 0; i < n; ++i) B.set(i, B.at(i) + s.rho.at(i) * ambient);
  }
  sol.energy.escaped_lm = escaped;
}

}  // namespace

SolveMethod parse_method(const std::string &name) {
  if (name == "auto") return SolveMethod::Auto;
  if (name == "gauss-seidel") return SolveMethod::GaussSeidel;
  if (name == "jacobi") return SolveMethod::Jacobi;
  if (name == "progressive") return SolveMethod::Progressive;
  if (name == "direct") return SolveMethod::Direct;
  if (name == "hierarchical") return SolveMethod::Hierarchical;
  throw std::invalid_argument("unknown method \"" + name +
                              "\" (auto, hierarchical, gauss-seidel, jacobi, progressive, direct)");
}

const char *method_name(SolveMethod m) {
  switch (m) {
    case SolveMethod::Auto: return "auto";
    case SolveMethod::GaussSeidel: return "gauss-seidel";
    case SolveMethod::Jacobi: return "jacobi";
    case SolveMethod::Progressive: return "progressive";
    case SolveMethod::Direct: return "direct";
    case SolveMethod::Hierarchical: return "hierarchical";
  }
  return "?";
}

RadiositySolution solve_radiosity(const Scene &scene, const PatchMesh &mesh, const RayEngine &rays,
                                  const SolveSettings &st) {
  RadiositySolution sol;
  const std::size_t n = mesh.size();
  if (n == 0) throw std::runtime_error("the scene has no patches to solve");
  const double matrix_bytes = double(n) * double(n) * sizeof(float);
  // The matrix fits the budget and, with room to spare, the memory free on this machine.
  const double free_bytes = available_memory_bytes();
  const bool fits_budget = matrix_bytes <= st.memory_budget_gib * double(1ull << 30);
  const bool fits_machine = free_bytes <= 0 || matrix_bytes <= 0.8 * free_bytes;
  const bool fits = fits_budget && fits_machine;
  SolveMethod method = st.method;
  if (method == SolveMethod::Auto)
    method = n > kAutoHierarchicalPatches ? SolveMethod::Hierarchical
             : fits                       ? SolveMethod::GaussSeidel
                                          : SolveMethod::Hierarchical;
  if (method == SolveMethod::Hierarchical) {
    solve_hierarchical(scene, mesh, rays, st, sol);
    return sol;
  }
  System s;
  s.n = n;
  s.area.resize(n);
  s.rho = Channels(n);
  s.e0 = Channels(n);
  sol.emission.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Material &m = scene.materials[mesh[i].material];
    s.area[i] = mesh[i].area_m2;
    s.rho.set(i, m.diffuse);
    sol.emission[i] = m.emission_lm_m2;
  }

  // Point sources shoot first: their direct light, reflected, is the initial unshot exitance.
  auto t = Clock::now();
  std::uint64_t point_rays = 0;
  sol.direct_points_lx = point_source_irradiance(scene, mesh, rays, st.form_factors, &point_rays);
  sol.direct_daylight_lx = daylight_irradiance(scene, mesh, rays, st.form_factors, &point_rays);
  auto direct = [&](std::size_t i) {
    return sol.direct_daylight_lx.empty() ? sol.direct_points_lx[i] : sol.direct_points_lx[i] + sol.direct_daylight_lx[i];
  };
  for (std::size_t i = 0; i < n; ++i) s.e0.set(i, sol.emission[i] + s.rho.at(i) * direct(i));
  sol.stages.push_back({"point sources", seconds_since(t)});

  if (method != SolveMethod::Progressive && !fits) {
    char buf[320];
    if (!fits_budget)
      std::snprintf(buf, sizeof buf,
                    "method %s needs the dense %zu x %zu form-factor matrix (%.2f GiB), over the memory "
                    "budget of %.2f GiB: use --method hierarchical or raise the budget",
                    method_name(method), n, n, matrix_bytes / double(1ull << 30), st.memory_budget_gib);
    else
      std::snprintf(buf, sizeof buf,
                    "method %s needs the dense %zu x %zu form-factor matrix (%.2f GiB), more than this machine "
                    "can give it (%.2f GiB free): use --method hierarchical",
                    method_name(method), n, n, matrix_bytes / double(1ull << 30), free_bytes / double(1ull << 30));
    throw std::runtime_error(buf);
  }
  sol.method = method;
  FormFactors ff(mesh, rays, st.form_factors);
  Channels B(n), H(n);
  std::vector<double> row_sum(n, 0.0);

  if (method != SolveMethod::Progressive) {
    t = Clock::now();
    std::vector<float> F = ff.dense_matrix(&sol.form_factors);
    sol.stages.push_back({"form factors", seconds_since(t)});
    sol.matrix_bytes = matrix_bytes;
    t = Clock::now();
    if (method == SolveMethod::Direct) direct_lu(s, F, sol, B);
    else gather_sweeps(s, F, method == SolveMethod::Jacobi, st, sol, B);
    H = gather_irradiance(s, F, B);
    for (std::size_t i = 0; i < n; ++i) {
      double r = 0;
      for (std::size_t j = 0; j < n; ++j) r += F[i * n + j];
      row_sum[i] = r;
    }
    sol.stages.push_back({std::string("solve (") + method_name(method) + ")", seconds_since(t)});
  } else {
    t = Clock::now();
    progressive(scene, s, ff, st, sol, B, H);
    sol.stages.push_back({"solve (progressive)", seconds_since(t)});
  }

  sol.radiosity.resize(n);
  sol.irradiance_lx.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    sol.radiosity[i] = B.at(i);
    sol.irradiance_lx[i] = H.at(i) + direct(i);
  }
  t = Clock::now();
  sol.vertex_radiosity = vertex_values(mesh, sol.radiosity);
  sol.stages.push_back({"vertex radiosities", seconds_since(t)});

  // Energy balance, photometric. Escape: the point sources' flux that reaches no patch, and
  // each patch's exitance times the share of its hemisphere that sees no patch (1 − Σ_j F_ij).
  EnergyBalance &e = sol.energy;
  double points_flux = 0, points_received = 0;
  for (const auto &l : scene.lights) points_flux += l.flux_lm();
  e.emitted_lm = points_flux;
  for (std::size_t i = 0; i < n; ++i) {
    e.emitted_lm += s.area[i] * luminance_y(sol.emission[i]);
    const Rgb absorbed = (1 - s.rho.at(i)) * sol.irradiance_lx[i];
    e.absorbed_lm += s.area[i] * luminance_y(absorbed);
    points_received += s.area[i] * luminance_y(sol.direct_points_lx[i]);
    if (!sol.direct_daylight_lx.empty()) e.emitted_lm += s.area[i] * luminance_y(sol.direct_daylight_lx[i]);
  }
  const double points_escaped = std::max(0.0, points_flux - points_received);
  if (method != SolveMethod::Progressive) {
    for (std::size_t i = 0; i < n; ++i)
      e.escaped_lm += s.area[i] * luminance_y(sol.radiosity[i]) * std::max(0.0, 1 - row_sum[i]);
    e.escaped_lm += points_escaped;
  } else {
    e.escaped_lm += points_escaped;
    // What is still unshot will be absorbed or escape later; count it with the escape so
    // the books balance, and report it separately (unshot_fraction).
    e.escaped_lm += sol.unshot_fraction * e.emitted_lm;
  }
  sol.rays = ff.rays_cast() + point_rays;
  if (!sol.converged) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s did not converge in %d %s: residual %.3g, tolerance %.3g",
                  method_name(method), sol.iterations, method == SolveMethod::Progressive ? "shots" : "sweeps",
                  sol.residual, method == SolveMethod::Progressive ? st.progressive_tolerance : st.tolerance);
    throw std::runtime_error(buf);
  }
  return sol;
}

}  // namespace lw
