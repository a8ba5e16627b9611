// lightwell's validation report: every analytic case of shared/reference/analytic.md (form
// factors, the furnace, CIE 171:2006 TC 5.2, 5.3, 5.4 and 5.8), the Cornell Box against
// Mitsuba 3, luminaires against Radiance, and daylight (daylight_rows.cpp), as a table of case, quantity, reference, lightwell, error and tolerance. The
// solves run by Gauss-Seidel (and the furnace by every dense method), and again hierarchically.
//
//   lightwell_validate --markdown docs/validation.md --json docs/validation.json
//                      [--svg docs/validation-convergence.svg]
//   lightwell_validate --check docs/validation.json
//
// --check recomputes every row and fails (exit 1) if a row is outside its tolerance, or if
// the committed value differs from the fresh one by more than the row's tolerance (the
// committed table is stale). scripts/validate regenerates the files.
#include "validation.h"

#include "analytic.h"
#include "cornell_reference.h"
#include "luminaire_support.h"
#include "scene_builder.h"

#include "lightwell/annual.h"
#include "lightwell/progress.h"
#include "lightwell/weather.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace lwvalidate {

struct Row {
  std::string group, name, quantity, unit;
  double reference = 0, value = 0, tolerance = 0;  // tolerance: relative, or absolute if reference is 0
  bool relative = true;
  double error() const { return relative ? value / reference - 1 : value - reference; }
  bool pass() const { return std::abs(error()) <= tolerance; }
};

std::vector<Row> rows;

// Checks that are not a number against a reference: each is listed in the report, and a
// false one fails the run like a row out of its tolerance.
std::vector<std::pair<std::string, bool>> checks;
void require(bool holds, const std::string &what) {
  checks.emplace_back(what, holds);
  if (!holds) std::fprintf(stderr, "check failed: %s\n", what.c_str());
}

void add(const std::string &group, const std::string &name, const std::string &quantity, const std::string &unit,
         double reference, double value, double tolerance, bool relative) {
  rows.push_back({group, name, quantity, unit, reference, value, tolerance, relative});
  const Row &r = rows.back();
  std::fprintf(stderr, "%-14s %-34s %12.6g %12.6g %+9.4f%s %s\n", group.c_str(), name.c_str(), reference, value,
               relative ? 100 * r.error() : r.error(), relative ? "%" : "", r.pass() ? "" : "FAIL");
}

}  // namespace lwvalidate

namespace {

using namespace lw;
using namespace lwvalidate;
using nlohmann::json;

// ---- form factors ------------------------------------------------------------------------

double factor(const lwtest::Geometry &g, bool refined, double edge, int a, int b) {
  const PatchMesh mesh = refined ? g.refined(edge) : g.single();
  const RayEngine engine(mesh);
  const FormFactors ff(mesh, engine);
  return lwtest::surface_factor(mesh, ff.dense_matrix(), a, b);
}

void form_factors() {
  using lwtest::Geometry;
  struct P {
    double a, b, c;
  };
  for (const P p : {P{1, 1, 1}, P{2, 2, 1}, P{1, 1.5, 0.5}}) {
    Geometry g;
    const int A = g.quad({0, 0, 0}, {p.a, 0, 0}, {0, p.b, 0});
    const int B = g.quad({0, 0, p.c}, {0, p.b, 0}, {p.a, 0, 0});
    const double exact = lwtest::c11_parallel(p.a, p.b, p.c);
    char name[80];
    std::snprintf(name, sizeof name, "C-11 a=%g b=%g c=%g", p.a, p.b, p.c);
    add("form factor", std::string(name) + ", 1 patch each", "F", "", exact, factor(g, false, 0, A, B), 0.005);
    add("form factor", std::string(name) + ", subdivided", "F", "", exact, factor(g, true, 0.25 * p.c, A, B), 0.005);
  }
  for (const P p : {P{1, 1, 1}, P{1, 1, 2}}) {  // l, w, h
    Geometry g;
    const int A = g.quad({0, 0, 0}, {p.a, 0, 0}, {0, p.b, 0});   // floor, w along y
    const int B = g.quad({0, 0, 0}, {0, 0, p.c}, {p.a, 0, 0});   // wall, h along z
    const double exact = lwtest::c14_perpendicular(p.a, p.b, p.c);
    char name[80];
    std::snprintf(name, sizeof name, "C-14 l=%g w=%g h=%g", p.a, p.b, p.c);
    add("form factor", std::string(name) + ", 1 patch each", "F", "", exact, factor(g, false, 0, A, B), 0.005);
    add("form factor", std::string(name) + ", subdivided", "F", "", exact, factor(g, true, 0.2, A, B), 0.005);
  }
  const int sides = 96;
  for (const P p : {P{1, 1, 1}, P{0.1, 0.2, 0.5}}) {  // r1, r2, h
    const double k = std::sqrt(2 * lwtest::kPi / (sides * std::sin(2 * lwtest::kPi / sides)));
    Geometry g;
    const int A = g.disk({0, 0, 0}, p.a * k, sides, true);
    const int B = g.disk({0, 0, p.c}, p.b * k, sides, false);
    const double exact = lwtest::c41_disks(p.a, p.b, p.c);
    char name[80];
    std::snprintf(name, sizeof name, "C-41 r1=%g r2=%g h=%g (96-gon)", p.a, p.b, p.c);
    add("form factor", std::string(name) + ", 1 fan each", "F", "", exact, factor(g, false, 0, A, B), 0.005);
    add("form factor", std::string(name) + ", subdivided", "F", "", exact, factor(g, true, 0.25 * p.a, A, B), 0.005);
  }
  for (const P p : {P{1, 1, 1}, P{2, 1, 0.5}}) {
    Geometry g;
    g.quad({0, 0, p.c}, {0, p.b, 0}, {p.a, 0, 0});
    const PatchMesh mesh = g.refined(0.1);
    const RayEngine engine(mesh);
    const FormFactors ff(mesh, engine);
    double f = 0;
    for (std::size_t j = 0; j < mesh.size(); ++j) f += ff.point_to_patch(Vec3::Zero(), Vec3::UnitZ(), int(j), 1);
    char name[80];
    std::snprintf(name, sizeof name, "B-3 a=%g b=%g c=%g, point to patches", p.a, p.b, p.c);
    add("form factor", name, "F", "", lwtest::b3_corner(p.a, p.b, p.c), f, 0.005);
  }
}

// ---- the solve ---------------------------------------------------------------------------

using test::settings;
using test::solve;
using test::Solved;

void furnace() {
  for (SolveMethod m : {SolveMethod::GaussSeidel, SolveMethod::Jacobi, SolveMethod::Progressive, SolveMethod::Direct,
                        SolveMethod::Hierarchical})
    for (double rho : {0.5, 0.9, 0.95}) {
      Scene s;
      const int mat = test::material(s, "wall", Rgb::Constant(rho), Rgb::Constant(100));
      test::box(s, Vec3(0, 0, 0), Vec3(1.0, 0.8, 1.2), true, "", [&](const std::string &) { return mat; });
      s.meshing.max_edge_m = 0.3;
      // Hierarchically at τ = 0.003: the furnace's ρ / (1 − ρ) amplifies the links' row
      // errors, and the default τ = 0.03 leaves its worst patch 1.5 % high (rows below).
      SolveSettings st = settings(m, m == SolveMethod::Progressive ? 1e-4 : 1e-7);
      st.hierarchical.link_tolerance = 0.003;
      const Solved r = solve(s, st);
      const double expected = 100 / (1 - rho);
      double worst = expected;
      for (const Rgb &b : r.sol.radiosity)
        if (std::abs(b[1] - expected) > std::abs(worst - expected)) worst = b[1];
      char name[80];
      std::snprintf(name, sizeof name, "furnace rho=%.2f, %s%s", rho, method_name(m),
                    m == SolveMethod::Hierarchical ? ", tau=0.003" : "");
      add("furnace", name, "B, worst patch", "lm/m²", expected, worst, 0.005);
    }
  // Hierarchically at the default τ = 0.03 and 0.1 m, where clusters carry most of the light:
  // each leaf's B errs by ρ times its links' row-sum error (about ±1 %), the area mean by
  // ρ / (1 − ρ) times their mean.
  for (double rho : {0.5, 0.9, 0.95}) {
    Scene s;
    const int mat = test::material(s, "wall", Rgb::Constant(rho), Rgb::Constant(100));
    test::box(s, Vec3(0, 0, 0), Vec3(1.0, 0.8, 1.2), true, "", [&](const std::string &) { return mat; });
    s.meshing.max_edge_m = 0.1;
    const Solved r = solve(s, settings(SolveMethod::Hierarchical, 1e-7));
    const PatchMesh &leaves = r.sol.patches(r.mesh);
    const double expected = 100 / (1 - rho);
    double worst = expected, mean = 0, area = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      const double b = r.sol.radiosity[i][1];
      if (std::abs(b - expected) > std::abs(worst - expected)) worst = b;
      mean += leaves[i].area_m2 * b;
      area += leaves[i].area_m2;
    }
    char name[80];
    std::snprintf(name, sizeof name, "furnace rho=%.2f, hierarchical, 0.1 m, tau=0.03", rho);
    add("furnace", name, "B, area mean", "lm/m²", expected, mean / area, 0.005);
    add("furnace", name, "B, worst leaf", "lm/m²", expected, worst, 0.02);
    add("furnace", name, "energy balance error", "%", 0, 100 * r.sol.energy.relative_error(), 0.1, false);
  }
}

void cie171(SolveMethod method) {
  const std::string suffix = method == SolveMethod::GaussSeidel ? "" : std::string(", ") + method_name(method);
  {  // TC 5.2
    Scene s;
    const int black = test::material(s, "black", Rgb::Zero());
    test::quad(s, {-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}, Vec3::UnitY(), test::surface(s, "plane"), black);
    PointLight l;
    l.position_m = Vec3(0, 3, 0);
    l.intensity_cd = 1000;
    l.distribution = LightDistribution::Lambertian;
    l.axis = -Vec3::UnitY();
    s.lights.push_back(l);
    s.meshing.max_edge_m = 0.5;
    const Solved r = solve(s, settings(method, 1e-6));
    Grid g;
    const double off[4][2] = {{0, 0}, {0.5, 0}, {0.5, 0.5}, {1.5, 1.5}}, ref[4] = {111.11, 105.19, 99.73, 49.38};
    for (auto &o : off) g.points.push_back({Vec3(o[0], 0, o[1]), Vec3::UnitY()});
    const FormFactors ff(r.mesh, *r.rays);
    const GridResult res = grid_illuminance(r.scene, g, r.mesh, *r.rays, ff, r.sol);
    for (int k = 0; k < 4; ++k) {
      char name[80];
      std::snprintf(name, sizeof name, "TC 5.2 point source, offset (%g, %g)", off[k][0], off[k][1]);
      add("CIE 171", name + suffix, "E", "lx", ref[k], res.points[k].total_lx(), 0.01);
    }
  }
  {  // TC 5.3
    Scene s = test::tc53_room();
    s.meshing.max_edge_m = 0.5;
    const Solved r = solve(s, settings(method, 1e-6));
    Grid g;
    const double z[4] = {0.25, 0.75, 1.25, 1.75}, ref[4] = {61.42, 79.26, 95.67, 105.78};
    for (double zz : z) g.points.push_back({Vec3(2, 0, zz), Vec3::UnitY()});
    const FormFactors ff(r.mesh, *r.rays);
    const GridResult res = grid_illuminance(r.scene, g, r.mesh, *r.rays, ff, r.sol);
    for (int k = 0; k < 4; ++k) {
      char name[80];
      std::snprintf(name, sizeof name, "TC 5.3 area source, floor at %.2f m", z[k]);
      add("CIE 171", name + suffix, "E", "lx", ref[k], res.points[k].total_lx(), 0.01);
    }
  }
  {  // TC 5.4
    Scene s;
    const int black = test::material(s, "black", Rgb::Zero());
    test::box(s, Vec3(0, 0, 0), Vec3(4, 3, 4), true, "", [&](const std::string &) { return black; });
    PointLight l;
    l.position_m = Vec3(1.3, 2.1, 2.6);
    l.intensity_cd = 10000 / (4 * M_PI);
    s.lights.push_back(l);
    s.meshing.max_edge_m = 0.5;
    const Solved r = solve(s, settings(method, 1e-6));
    const PatchMesh &leaves = r.sol.patches(r.mesh);
    double received = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) received += leaves[i].area_m2 * luminance_y(r.sol.irradiance_lx[i]);
    add("CIE 171", "TC 5.4 flux conservation, black room" + suffix, "flux received", "lm", 10000, received, 0.005);
  }
  for (double rho : {0.5, 0.8, 0.9, 0.95}) {  // TC 5.8
    Scene s;
    const int m = test::material(s, "wall", Rgb::Constant(rho));
    test::box(s, Vec3(0, 0, 0), Vec3(4, 4, 4), true, "", [&](const std::string &) { return m; });
    PointLight l;
    l.position_m = Vec3(2, 2, 2);
    l.intensity_cd = 10000 / (4 * M_PI);
    s.lights.push_back(l);
    // Hierarchically at 0.25 m (7,680 patches), where clusters carry most of the light.
    s.meshing.max_edge_m = method == SolveMethod::Hierarchical ? 0.25 : 0.6;
    const Solved r = solve(s, settings(method, 1e-9));
    const PatchMesh &leaves = r.sol.patches(r.mesh);
    double indirect = 0, area = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      indirect += leaves[i].area_m2 * luminance_y(r.sol.irradiance_lx[i] - r.sol.direct_points_lx[i]);
      area += leaves[i].area_m2;
    }
    char name[80];
    std::snprintf(name, sizeof name, "TC 5.8 inter-reflections, rho=%.2f%s", rho, suffix.c_str());
    add("CIE 171", name, "mean indirect E", "lx", rho * 10000 / (96 * (1 - rho)), indirect / area, 0.01);
  }
}

// ---- the Cornell Box against Mitsuba 3 -----------------------------------------------------

struct ConvergencePoint {
  double max_edge_m;
  std::size_t patches;
  double mean_abs, worst;
};
std::vector<ConvergencePoint> convergence;

// The floor's R/G in its left third over its right third, of a 64 × 64 image.
double floor_bleeding(const Image &img) {
  const auto &ref = lwtest::reference();
  int floor_id = -1;
  for (std::size_t k = 0; k < ref.names.size(); ++k)
    if (ref.names[k] == "floor") floor_id = int(k);
  const int step = ref.mask.width / 64;
  auto side = [&](bool left) {
    double r = 0, g = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        if (int(std::lround(ref.mask.at(x * step + step / 2, y * step + step / 2, 0))) != floor_id) continue;
        if (left ? x >= 64 / 3 : x < 2 * 64 / 3) continue;
        r += img.at(x, y, 0);
        g += img.at(x, y, 1);
      }
    return r / g;
  };
  return side(true) / side(false);
}

void cornell() {
  const auto &ref = lwtest::reference();
  for (double h : {0.08, 0.05, 0.035}) {
    const lwtest::Solved s = lwtest::solve_cornell(h, SolveMethod::GaussSeidel);
    const auto img = lwtest::render(*s.renderer, ref.mask.width, 4, DiffuseMode::Interpolated);
    const auto means = lwtest::surface_means(img);
    ConvergencePoint cp{h, s.patches, 0, 0};
    int n = 0;
    for (std::size_t k = 0; k < ref.names.size(); ++k) {
      if (ref.pixels[k] < 100) continue;
      const double err = std::abs(lwtest::luminance_error(means[k], ref.mean[k]));
      cp.mean_abs += err;
      cp.worst = std::max(cp.worst, err);
      ++n;
      if (h == 0.035)
        add("Cornell Box", ref.names[k] + " (" + std::to_string(s.patches) + " patches)", "mean luminance", "cd/m²",
            luminance_y(ref.mean[k]), luminance_y(means[k]), lwtest::is_block_face(ref.names[k]) ? 0.05 : 0.03);
    }
    cp.mean_abs /= std::max(n, 1);
    convergence.push_back(cp);
    if (h == 0.035) {
      const lwtest::Solved hr = lwtest::solve_cornell(h, SolveMethod::Hierarchical);
      const auto hr_means = lwtest::surface_means(lwtest::render(*hr.renderer, ref.mask.width, 4, DiffuseMode::Interpolated));
      for (std::size_t k = 0; k < ref.names.size(); ++k)
        if (ref.pixels[k] >= 100)
          add("Cornell Box", ref.names[k] + " (" + std::to_string(hr.patches) + " patches), hierarchical",
              "mean luminance", "cd/m²", luminance_y(ref.mean[k]), luminance_y(hr_means[k]),
              lwtest::is_block_face(ref.names[k]) ? 0.05 : 0.03);
      const Image i64 = lwtest::render(*s.renderer, 64, 16, DiffuseMode::Interpolated);
      const Image g64 = lwtest::render(*s.renderer, 64, 16, DiffuseMode::FinalGather);
      add("Cornell Box", "64 x 64 image, interpolated", "relative RMS difference", "", 0, lwtest::relative_rms(i64, ref.radiance64),
          0.05, false);
      const double rms_interp = lwtest::relative_rms(i64, ref.radiance64), rms_gather = lwtest::relative_rms(g64, ref.radiance64);
      add("Cornell Box", "64 x 64 image, final gather", "relative RMS difference", "", 0, rms_gather, 0.05, false);
      // Final gather recomputes the direct light per pixel, so it must come closer.
      require(rms_gather < rms_interp, "the 64 x 64 image with final gather is closer to Mitsuba than the interpolated one");
      // Colour bleeding: the floor's R/G in its left third (by the red wall) over its right
      // third, against the reference's 64 × 64 image with the mask sampled at every 4th pixel.
      add("Cornell Box", "floor colour bleeding, 64 x 64", "R/G left third / R/G right third", "",
          floor_bleeding(ref.radiance64), floor_bleeding(i64), 0.05);
    }
  }
  for (std::size_t k = 1; k < convergence.size(); ++k) {
    char what[160];
    std::snprintf(what, sizeof what, "the Cornell Box's mean surface error does not grow from %.3g m to %.3g m patches",
                  convergence[k - 1].max_edge_m, convergence[k].max_edge_m);
    require(convergence[k].mean_abs <= convergence[k - 1].mean_abs + 1e-3, what);
  }
}

std::string svg_plot() {
  // Mean and worst per-surface error against patch size, log-log-ish axes drawn plainly.
  std::ostringstream o;
  const double W = 480, H = 300, L = 60, R = 20, T = 20, B = 50;
  double emax = 0;
  for (const auto &c : convergence) emax = std::max(emax, c.worst);
  emax = std::max(0.01, std::ceil(emax * 100) / 100);
  auto X = [&](double h) { return L + (W - L - R) * (0.09 - h) / (0.09 - 0.03); };
  auto Y = [&](double e) { return T + (H - T - B) * (1 - e / emax); };
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif' font-size='12'>\n";
  o << "<rect width='100%' height='100%' fill='white'/>\n";
  o << "<line x1='" << L << "' y1='" << H - B << "' x2='" << W - R << "' y2='" << H - B << "' stroke='black'/>\n";
  o << "<line x1='" << L << "' y1='" << T << "' x2='" << L << "' y2='" << H - B << "' stroke='black'/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double e = emax * k / 4;
    o << "<text x='" << L - 6 << "' y='" << Y(e) + 4 << "' text-anchor='end'>" << std::fixed;
    o.precision(1);
    o << 100 * e << "%</text>\n";
  }
  for (const auto &c : convergence) {
    o.precision(3);
    o << "<text x='" << X(c.max_edge_m) << "' y='" << H - B + 16 << "' text-anchor='middle'>" << c.max_edge_m * 100
      << " cm</text>\n";
  }
  o << "<text x='" << (L + W - R) / 2 << "' y='" << H - 10 << "' text-anchor='middle'>maximum patch edge</text>\n";
  auto line = [&](auto get, const char *colour, const char *label, double ly) {
    o << "<polyline fill='none' stroke='" << colour << "' stroke-width='2' points='";
    o.precision(2);
    for (const auto &c : convergence) o << X(c.max_edge_m) << "," << Y(get(c)) << " ";
    o << "'/>\n";
    for (const auto &c : convergence)
      o << "<circle cx='" << X(c.max_edge_m) << "' cy='" << Y(get(c)) << "' r='3' fill='" << colour << "'/>\n";
    o << "<text x='" << W - R - 150 << "' y='" << ly << "' fill='" << colour << "'>" << label << "</text>\n";
  };
  line([](const ConvergencePoint &c) { return c.worst; }, "#c0392b", "worst surface", T + 14);
  line([](const ConvergencePoint &c) { return c.mean_abs; }, "#2c3e50", "mean over surfaces", T + 30);
  o << "</svg>\n";
  return o.str();
}

std::string markdown() {
  std::ostringstream o;
  o << "# Validation\n\n"
       "Generated by `scripts/validate` (the `lightwell_validate` program, tests/validation/); do not edit by hand.\n"
       "CI recomputes every row and checks it against its tolerance and against this table.\n\n"
       "The cases: the form-factor closed forms, the furnace and the CIE 171:2006 test cases of\n"
       "`shared/reference/analytic.md`, the Cornell Box against Mitsuba 3's path tracer\n"
       "(tests/reference/, made by `tests/reference/make_cornell_reference.py`), luminaires against\n"
       "Radiance ([luminaires.md](luminaires.md)), and daylight ([daylight.md](daylight.md)): the\n"
       "sky component and an obstruction's reflection of CIE 171 TC 5.9–5.13 against integrals\n"
       "over the openings, the side-lit office's daylight factors against Radiance (`rtrace -ab 12`),\n"
       "the Perez sky against gendaylit and gendaymtx, and a year under an open sky. The error is\n"
       "relative (lightwell / reference − 1) unless the reference is 0, where it is absolute.\n\n"
       "Each solve runs by Gauss-Seidel (the furnace by every dense method) and again by the\n"
       "hierarchical method (rows marked `hierarchical`, [hierarchical.md](hierarchical.md)), at\n"
       "its default link tolerance τ = 0.03 unless the row names another. The furnace amplifies\n"
       "the links' row-sum errors by ρ / (1 − ρ): its per-patch rows hold ±0.5 % at τ = 0.003,\n"
       "and at the default τ its worst leaf is 1.5 % high at ρ = 0.95 (its own rows).\n\n"
       "| group | case | quantity | reference | lightwell | error | tolerance | |\n"
       "|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const Row &r : rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %s%s | %.6g | %.6g | %s%.3f%s | %s%.2f%s | %s |\n", r.group.c_str(),
                  r.name.c_str(), r.quantity.c_str(), r.unit.empty() ? "" : (" (" + r.unit + ")").c_str(), r.reference,
                  r.value, r.error() >= 0 ? "+" : "", r.relative ? 100 * r.error() : r.error(), r.relative ? " %" : "",
                  "±", r.relative ? 100 * r.tolerance : r.tolerance, r.relative ? " %" : "", r.pass() ? "ok" : "**FAIL**");
    o << buf;
  }
  o << "\n## Worst error per group\n\n| group | worst error | its case |\n|---|---|---|\n";
  std::map<std::string, const Row *> worst;
  for (const Row &r : rows)
    if (r.relative && (!worst.count(r.group) || std::abs(r.error()) > std::abs(worst[r.group]->error())))
      worst[r.group] = &r;
  for (const auto &[g, r] : worst) {
    std::snprintf(buf, sizeof buf, "| %s | %.3f %% | %s |\n", g.c_str(), 100 * r->error(), r->name.c_str());
    o << buf;
  }
  o << "\n## Further checks\n\n";
  for (const auto &[what, holds] : checks) o << "- " << (holds ? "holds" : "**FAILS**") << ": " << what << "\n";
  o << "\n## Cornell Box: error against patch size\n\n![error against patch size](validation-convergence.svg)\n\n"
       "| max patch edge | patches | mean error over surfaces | worst surface |\n|---|---|---|---|\n";
  for (const auto &c : convergence) {
    std::snprintf(buf, sizeof buf, "| %.3f m | %zu | %.2f %% | %.2f %% |\n", c.max_edge_m, c.patches, 100 * c.mean_abs,
                  100 * c.worst);
    o << buf;
  }
  return o.str();
}

json to_json() {
  json j = json::array();
  for (const Row &r : rows)
    j.push_back({{"group", r.group}, {"case", r.name}, {"quantity", r.quantity}, {"unit", r.unit},
                 {"reference", r.reference}, {"lightwell", r.value}, {"tolerance", r.tolerance},
                 {"relative", r.relative}});
  return j;
}

}  // namespace

// ---- photometric luminaires (docs/luminaires.md) ----------------------------------------

void luminaires() {
  using namespace lw::test;
  const auto &dir = photometry_dir();
  const std::string g = "luminaires";
  // The flux of analytic files, each 1000 lm, integrated from the interpolant.
  for (const char *f : {"iso_full.ies", "lamb_isym0.ldt", "cos3_q90.ies", "quad_isym3.ldt", "asym_full.ies"})
    add(g, std::string("flux ") + f, "flux", "lm", 1000, read_photometry(dir / "analytic" / f).integrated_flux_lm, 0.005);
  // I(γ) cos γ / d² of I = (2000/π) cos³γ, 3 m up, at 2.5 m off the nadir.
  {
    const Vec3 p(2.5, 0, 0.8), light(0, 3, 0);
    const Vec3 v = p - light;
    const double cg = -v.normalized().y();
    const double want = 2000 / M_PI * std::pow(cg, 3) * cg / v.squaredNorm();
    add(g, "cos3 on a plane (cos3_isym3.ldt)", "E", "lx", want,
        direct_at({luminaire(dir / "analytic" / "cos3_isym3.ldt", light)}, {{p, Vec3::UnitY()}})[0], 0.005);
  }
  // Near field: 0.3 m below a Lambertian 0.6 m square and 0.3 m disc of 1000 lm.
  {
    const double h = 0.3, i0 = 1000 / M_PI, x = 0.3 / h;
    // A point below a corner of an a × a rectangle, a = h x: F = x/√(1+x²) atan(x/√(1+x²)) / π;
    // four of them, at the luminance L = I0 / A.
    const double corner = x / std::sqrt(1 + x * x) * std::atan(x / std::sqrt(1 + x * x)) / M_PI;
    const double square = M_PI * (i0 / 0.36) * 4 * corner;
    const double disc = i0 / (h * h + 0.15 * 0.15);
    const std::vector<GridPoint> below = {{Vec3(0, 0, 0), Vec3::UnitY()}};
    add(g, "near field, 0.6 m square at 0.3 m", "E", "lx", square,
        direct_at({luminaire(dir / "analytic" / "panel_near.ies", Vec3(0, h, 0))}, below)[0], 0.005);
    add(g, "near field, 0.3 m disc at 0.3 m", "E", "lx", disc,
        direct_at({luminaire(dir / "analytic" / "disc_near.ies", Vec3(0, h, 0))}, below)[0], 0.005);
  }
  // CIE 171 TC 5.4's flux conservation for real files in a black 5 × 3 × 4 m room, MF 0.8.
  for (const char *f : {"luxpy_test_lid_file.ies", "luxpy_test_lid_file2b.ies"}) {
    Scene s;
    const int black = material(s, "black", Rgb::Zero());
    box(s, Vec3(0, 0, 0), Vec3(5, 3, 4), true, "", [&](const std::string &) { return black; });
    PointLight l = luminaire(dir / "real" / f, Vec3(2.5, 2.4, 2));
    l.maintenance_factor = l.intensity_scale = 0.8;
    s.lights.push_back(l);
    s.meshing.max_edge_m = 0.3;
    Solved r = solve(s, settings(SolveMethod::Hierarchical));
    const PatchMesh &leaves = r.sol.patches(r.mesh);
    double received = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) received += leaves[i].area_m2 * luminance_y(r.sol.irradiance_lx[i]);
    add(g, std::string("black room, ") + f, "flux", "lm", 0.8 * l.photometry->integrated_flux_lm, received, 0.005);
  }
  // Radiance (ies2rad, rtrace -I -ab 0): each case's worst point.
  for (const RadianceCase &rc : radiance_cases()) {
    std::size_t k = 0;
    worst_against_radiance(rc, &k);
    add(g, "Radiance " + rc.name + ", worst point", "E", "lx", rc.e_lx[k], direct_at({rc.light}, {rc.points[k]})[0],
        0.02);
  }
}

// ---- daylight: the Perez sky against Radiance, and a year under an open sky ---------------

int main(int argc, char **argv) {
  std::string md, js, svg, check;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a], v = argv[a + 1];
    if (k == "--markdown") md = v;
    else if (k == "--json") js = v;
    else if (k == "--svg") svg = v;
    else if (k == "--check") check = v;
    else {
      std::fprintf(stderr, "usage: lightwell_validate [--markdown F] [--json F] [--svg F] [--check F]\n");
      return 2;
    }
  }
  Progress::set_enabled(false);
  try {
    // Each section's wall time goes to stderr, for whoever keeps the suite's time down.
    const std::pair<const char *, std::function<void()>> sections[] = {
        {"form factors", form_factors},
        {"furnace", furnace},
        {"CIE 171, Gauss-Seidel", [] { cie171(SolveMethod::GaussSeidel); }},
        {"CIE 171, hierarchical", [] { cie171(SolveMethod::Hierarchical); }},
        {"Cornell Box", cornell},
        {"luminaires", luminaires},
        {"daylight", lwvalidate::daylight_cases}};
    for (const auto &[name, run] : sections) {
      const auto t0 = std::chrono::steady_clock::now();
      run();
      std::fprintf(stderr, "section %-24s %6.1f s\n", name,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lightwell_validate: %s\n", e.what());
    return 1;
  }
  int failures = 0;
  for (const Row &r : rows) failures += !r.pass();
  for (const auto &c : checks) failures += !c.second;
  if (!md.empty()) write_file_atomic(md, markdown());
  if (!js.empty()) write_file_atomic(js, to_json().dump(1) + "\n");
  if (!svg.empty()) write_file_atomic(svg, svg_plot());
  if (!check.empty()) {
    std::ifstream in(check);
    if (!in) {
      std::fprintf(stderr, "lightwell_validate: cannot read %s\n", check.c_str());
      return 1;
    }
    const json committed = json::parse(in);
    if (committed.size() != rows.size()) {
      std::fprintf(stderr, "%s has %zu rows, a fresh run %zu: regenerate it (scripts/validate)\n", check.c_str(),
                   committed.size(), rows.size());
      return 1;
    }
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row &r = rows[k];
      const double old = committed[k]["lightwell"].get<double>();
      const double diff = r.relative ? std::abs(old - r.value) / std::abs(r.reference) : std::abs(old - r.value);
      if (committed[k]["case"] != r.name || diff > r.tolerance) {
        std::fprintf(stderr, "stale row %zu (%s): committed %.6g, fresh %.6g\n", k, r.name.c_str(), old, r.value);
        ++failures;
      }
    }
  }
  std::fprintf(stderr, "%zu rows, %d failing\n", rows.size(), failures);
  return failures ? 1 : 0;
}
