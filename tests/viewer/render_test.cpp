// The final ray-traced pass: optics against closed forms, the diffuse pass against the baked
// solution, mirrors against the mirrored camera, golden images, determinism and outputs.
#include "keep_outputs.h"
#include "lightwell/render.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <sys/wait.h>

namespace lw {
namespace {

namespace fs = std::filesystem;

const std::string kGolden = std::string(LIGHTWELL_SOURCE_DIR) + "/tests/viewer/golden/";
constexpr double kDeg = M_PI / 180;

// A temporary folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("lw-render-test-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    lwtest::keep_outputs(path);  // for the suite's NaN/Inf scan
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string &name) const { return (path / name).string(); }
};

// ---- Scenes built in code ----------------------------------------------------------------

int add_material(Scene &s, const std::string &name, const Rgb &diffuse) {
  Material m;
  m.name = name;
  m.diffuse = diffuse;
  s.materials.push_back(m);
  return int(s.materials.size()) - 1;
}

int add_surface(Scene &s, const std::string &name) {
  s.surfaces.push_back({name, "test", std::nullopt});
  return int(s.surfaces.size()) - 1;
}

// Quad a b c d facing `facing`.
void quad(Scene &s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, const Vec3 &facing, int surf, int mat) {
  if ((b - a).cross(c - a).dot(facing) < 0) std::swap(b, d);
  s.triangles.push_back({{a, b, c}, surf, mat});
  s.triangles.push_back({{a, c, d}, surf, mat});
}

// An axis-aligned box; faces inward (a room) or outward (a block). mat_of(face index 0..5:
// y0, y1, x0, x1, z0, z1).
template <class MatOf>
void box(Scene &s, const Vec3 &lo, const Vec3 &hi, bool inward, const std::string &name, MatOf mat_of) {
  const Vec3 c = (lo + hi) / 2;
  const double sg = inward ? 1 : -1;
  const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  const Vec3 f[6][4] = {{{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}},
                        {{x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}},
                        {{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}},
                        {{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}},
                        {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}},
                        {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}}};
  static const char *names[6] = {"y0", "y1", "x0", "x1", "z0", "z1"};
  for (int k = 0; k < 6; ++k) {
    const Vec3 centre = (f[k][0] + f[k][1] + f[k][2] + f[k][3]) / 4;
    const int m = mat_of(k);
    if (m < 0) continue;
    quad(s, f[k][0], f[k][1], f[k][2], f[k][3], sg * (c - centre), add_surface(s, name + names[k]), m);
  }
}

// A scene baked without solving (every radiosity zero): enough for ray paths.
BakedSolution bake_unlit(const Scene &scene) {
  const PatchMesh mesh = mesh_scene(scene);
  RadiositySolution sol;
  sol.emission.assign(mesh.size(), Rgb(0, 0, 0));
  sol.radiosity = sol.irradiance_lx = sol.direct_points_lx = sol.emission;
  sol.vertex_radiosity.assign(mesh.mesh().n_vertices(), Rgb(0, 0, 0));
  return bake(scene, mesh, sol);
}

BakedSolution bake_solved(const Scene &scene) {
  const PatchMesh mesh = mesh_scene(scene);
  const RayEngine rays(mesh);
  SolveSettings st;
  st.method = SolveMethod::GaussSeidel;
  st.tolerance = 1e-7;
  return bake(scene, mesh, solve_radiosity(scene, mesh, rays, st));
}

Scene glass_box(const Vec3 &lo, const Vec3 &hi, double ior) {
  Scene s;
  s.name = "glass";
  const int g = add_material(s, "glass", Rgb::Constant(0.0));
  s.materials[std::size_t(g)].transmittance = Rgb::Constant(0.9);
  s.materials[std::size_t(g)].ior = ior;
  box(s, lo, hi, false, "slab", [&](int) { return g; });
  s.meshing.max_edge_m = 10;
  return s;
}

double mean_luminance(const Image &img) {
  double sum = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) sum += luminance_y(Rgb(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)));
  return sum / (double(img.width) * img.height);
}

// ---- Optics ------------------------------------------------------------------------------

class Media : public ::testing::TestWithParam<double> {};

// Snell's law: n1 sin θ1 = n2 sin θ2, in both directions; past the critical angle, going
// out of the denser medium, total internal reflection.
TEST_P(Media, SnellsLawAndTotalInternalReflectionPastTheCriticalAngle) {
  const double n = GetParam();
  const Vec3 normal(0, 1, 0);
  const double crit = optics::critical_angle(n, 1.0);
  EXPECT_NEAR(crit, std::asin(1 / n), 1e-12);
  for (double deg = 0; deg < 89.5; deg += 0.5) {
    const double th = deg * kDeg;
    const Vec3 i(std::sin(th), -std::cos(th), 0);  // travelling down onto the surface
    Vec3 t;
    // Air into the medium: always refracts, towards the normal.
    ASSERT_TRUE(optics::refract(i, normal, 1.0 / n, &t)) << deg;
    EXPECT_NEAR(t.norm(), 1.0, 1e-12);
    EXPECT_NEAR(n * t.x(), i.x(), 1e-12) << "n2 sin θ2 = n1 sin θ1 at " << deg << "°";
    EXPECT_LT(t.y(), 0);
    EXPECT_NEAR(t.z(), 0, 1e-15);
    // The medium into air.
    const bool tir = !optics::refract(i, normal, n, &t);
    const optics::FresnelSplit f = optics::fresnel_split(i, normal, n, 1.0);
    EXPECT_EQ(tir, f.total_internal) << deg;
    if (th < crit - 1e-9) {
      ASSERT_FALSE(tir) << deg << "° is below the critical angle " << crit / kDeg << "°";
      EXPECT_NEAR(t.x(), n * i.x(), 1e-12);
    } else if (th > crit + 1e-9) {
      EXPECT_TRUE(tir) << deg << "° is past the critical angle " << crit / kDeg << "°";
      EXPECT_EQ(f.reflect, 1.0);
      EXPECT_EQ(f.transmit, 0.0);
    }
  }
  // Just past the critical angle it reflects totally; just below it refracts, grazing.
  Vec3 t;
  EXPECT_FALSE(optics::refract(Vec3(std::sin(crit + 1e-6), -std::cos(crit + 1e-6), 0), normal, n, &t));
  ASSERT_TRUE(optics::refract(Vec3(std::sin(crit - 1e-6), -std::cos(crit - 1e-6), 0), normal, n, &t));
  EXPECT_GT(std::abs(t.x()), 0.999);
}

TEST_P(Media, FresnelWeightsSumToOne) {
  const double n = GetParam();
  const Vec3 normal = Vec3(0.3, 1, -0.2).normalized();
  Vec3 a, b;
  Eigen::Vector3d tmp = normal.unitOrthogonal();
  a = tmp;
  b = normal.cross(a);
  for (double deg = 0; deg < 90; deg += 1.0)
    for (double n1 : {1.0, n}) {
      const double n2 = n1 == 1.0 ? n : 1.0;
      const Vec3 i = (std::sin(deg * kDeg) * a - std::cos(deg * kDeg) * normal).normalized();
      const optics::FresnelSplit f = optics::fresnel_split(i, normal, n1, n2);
      EXPECT_NEAR(f.reflect + f.transmit, 1.0, 1e-15);
      EXPECT_GE(f.reflect, 0);
      EXPECT_LE(f.reflect, 1);
      EXPECT_NEAR(f.reflected.dot(normal), -i.dot(normal), 1e-12);  // the mirror direction
    }
  // Normal incidence: R0 = ((n − 1)/(n + 1))², the same from both sides.
  const double r0 = std::pow((n - 1) / (n + 1), 2);
  EXPECT_NEAR(optics::schlick(1.0, 1.0, n), r0, 1e-15);
  EXPECT_NEAR(optics::schlick(1.0, n, 1.0), r0, 1e-15);
  EXPECT_NEAR(optics::schlick(0.0, 1.0, n), 1.0, 1e-15);  // grazing
}

INSTANTIATE_TEST_SUITE_P(WaterGlassDiamond, Media, ::testing::Values(1.33, 1.5, 2.42));

// A ray through a glass slab leaves parallel to its entry, shifted sideways by
// h sin(θi − θt) / cos θt: through the renderer's own path, two real interfaces. Positions
// agree to a few ε (the offset of each spawned ray along the normal, RayEngine::epsilon_m).
TEST_P(Media, RayThroughAGlassSlabExitsParallel) {
  const double n = GetParam(), h = 0.1;
  const Renderer r(bake_unlit(glass_box(Vec3(-1, 0, -1), Vec3(1, h, 1), n)));
  const double tol = 1e-4;  // ε is 2.8e-5 m here
  for (double deg : {0.0, 15.0, 40.0, 70.0, 85.0}) {
    const Vec3 d(std::sin(deg * kDeg), -std::cos(deg * kDeg), 0.0);
    const Vec3 entry(-0.3, h, 0.2);
    const auto path = r.follow(entry - d, d, 4);
    ASSERT_GE(path.size(), 2u) << deg;
    EXPECT_TRUE(path[0].front && path[0].refracted) << deg;
    EXPECT_NEAR((path[0].position_m - entry).norm(), 0.0, 1e-6);
    EXPECT_FALSE(path[1].front);  // leaving through the bottom face, from inside
    EXPECT_TRUE(path[1].refracted) << deg;
    EXPECT_NEAR(path[1].position_m.y(), 0.0, 1e-9);
    EXPECT_NEAR((path[1].outgoing - d).norm(), 0.0, 1e-9) << "exit parallel to entry at " << deg << "°";
    const double tt = std::asin(std::sin(deg * kDeg) / n);
    const Vec3 through = path[1].position_m - path[0].position_m;
    EXPECT_NEAR(through.x(), h * std::tan(tt), tol) << deg;
    const double sideways = (through - through.dot(d) * d).norm();
    EXPECT_NEAR(sideways, h * std::sin(deg * kDeg - tt) / std::cos(tt), tol) << deg;
  }
}

// Inside a glass cube, a ray that entered through the top at 60° meets a side face past the
// critical angle for water, glass and diamond alike: it reflects totally.
TEST_P(Media, TotalInternalReflectionInsideACube) {
  const double n = GetParam();
  const Renderer r(bake_unlit(glass_box(Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5), n)));
  const Vec3 d(std::sin(60 * kDeg), -std::cos(60 * kDeg), 0.0);
  const auto path = r.follow(Vec3(0.2, 0.5, 0.1) - 2 * d, d, 3);
  ASSERT_GE(path.size(), 2u);
  EXPECT_NEAR(path[1].position_m.x(), 0.5, 1e-9);  // the side face x = 0.5
  const double cos_inside = -path[1].incoming.dot(path[1].normal);
  EXPECT_GT(std::acos(cos_inside), optics::critical_angle(n, 1.0));
  EXPECT_TRUE(path[1].total_internal);
  EXPECT_FALSE(path[1].refracted);
  EXPECT_NEAR((path[1].outgoing - optics::reflect(path[1].incoming, path[1].normal)).norm(), 0.0, 1e-12);
}

// ---- The diffuse pass against the baked solution ----------------------------------------

RenderSettings small(DiffuseMode mode, int size = 64, int spp = 4) {
  RenderSettings s;
  s.width = s.height = size;
  s.spp = spp;
  s.diffuse = mode;
  return s;
}

// The Cornell Box as its scene file meshes it, solved once for the tests that need the
// scene's own resolution (about 8 s on 2 cores).
const BakedSolution &cornell_box_solved() {
  static const BakedSolution b = [] {
    const Scene scene = load_scene(std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json");
    return bake_solved(scene);
  }();
  return b;
}

// The mean radiance of a purely diffuse view matches the baked patch luminance B_i/π of the
// surfaces its pixels see (the flat image, same rays), within 1%, over the view and over
// each surface material, for vertex interpolation and for final gather. The comparison for
// final gather is the same: it moves direct light within each patch (sharp shadows, exact
// falloff) but its patch average is the solve's direct light, and the indirect rest is the
// baked one; neither mode may add or lose light.
TEST(DiffusePass, MeanRadianceMatchesTheBakedLuminanceWithinOnePercent) {
  const Renderer r(cornell_box_solved());
  const View &v = r.view("");
  RenderSettings rs = small(DiffuseMode::Flat, 128, 1);
  rs.jitter = false;  // pixel centres: each pixel sees exactly the patch its centre ray hits
  const Image flat = r.render(v, rs).radiance;
  rs.diffuse = DiffuseMode::Interpolated;
  const Image interp = r.render(v, rs).radiance;
  rs.diffuse = DiffuseMode::FinalGather;
  const Image gather = r.render(v, rs).radiance;

  const BakedSolution &b = r.baked();
  const PatchMesh mesh = patch_mesh_of(b);
  const RayEngine rays(mesh);
  const Camera cam = Camera::from_view(v, flat.width, flat.height);
  std::map<int, std::array<double, 4>> by_material;  // flat, interpolated, gather, pixels
  for (int y = 0; y < flat.height; ++y)
    for (int x = 0; x < flat.width; ++x) {
      const RayEngine::Hit h = rays.intersect(cam.eye, cam.direction(x + 0.5, y + 0.5), 0, 1e30);
      auto &acc = by_material[h.hit ? b.face_material[std::size_t(h.patch)] : -1];
      const Image *im[3] = {&flat, &interp, &gather};
      for (int k = 0; k < 3; ++k)
        acc[std::size_t(k)] += luminance_y(Rgb(im[k]->at(x, y, 0), im[k]->at(x, y, 1), im[k]->at(x, y, 2)));
      acc[3] += 1;
    }
  for (const auto &[m, acc] : by_material) {
    if (m < 0 || acc[3] < 40) continue;
    std::printf("%-6s %5.0f pixels: flat %.5f cd/m2, interpolated %+.3f%%, final gather %+.3f%%\n",
                b.materials[std::size_t(m)].name.c_str(), acc[3], acc[0] / acc[3], 100 * (acc[1] / acc[0] - 1),
                100 * (acc[2] / acc[0] - 1));
    EXPECT_NEAR(acc[1] / acc[0], 1.0, 0.01) << b.materials[std::size_t(m)].name;
    EXPECT_NEAR(acc[2] / acc[0], 1.0, 0.01) << b.materials[std::size_t(m)].name;
  }
  const double f = mean_luminance(flat), i = mean_luminance(interp), g = mean_luminance(gather);
  std::printf("view   mean luminance: flat %.5f cd/m2, interpolated %+.3f%%, final gather %+.3f%%\n", f,
              100 * (i / f - 1), 100 * (g / f - 1));
  EXPECT_GT(f, 0);
  EXPECT_NEAR(i / f, 1.0, 0.01);
  EXPECT_NEAR(g / f, 1.0, 0.01);
}

// Final gather's split: H_direct (recomputed as the solve computed it) never exceeds the
// baked incident illuminance, so B − E − ρ H_direct, the reflected indirect light, is not
// negative: the recomputation matches the solve's own direct light.
TEST(DiffusePass, FinalGatherDirectPartIsTheSolvesOwn) {
  const Renderer r(read_baked(kGolden + "cornell-box.lwb"));
  const BakedSolution &b = r.baked();
  const auto &direct = r.face_direct_lx();
  double over = 0, total = 0, direct_sum = 0;
  for (std::size_t i = 0; i < direct.size(); ++i) {
    over += luminance_y((direct[i] - b.face_irradiance_lx[i]).max(0.0));
    total += luminance_y(b.face_irradiance_lx[i]);
    direct_sum += luminance_y(direct[i]);
  }
  std::printf("direct share of the incident light %.3f; direct above the total: %.2e of it\n", direct_sum / total,
              over / total);
  EXPECT_GT(direct_sum / total, 0.3);
  EXPECT_LT(direct_sum / total, 0.95);
  EXPECT_LT(over / total, 1e-4);
  // On the floor at the front right, which sees the whole lamp past both blocks, the direct
  // light is the lamp's exitance times the analytic form factor; patch average against its
  // centroid: within 2%.
  const PatchMesh mesh = patch_mesh_of(b);
  std::size_t best = 0;
  double best_d = 1e30;
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    const double d = (mesh[i].centroid_m - Vec3(0.45, 0.0, 0.10)).norm();
    if (mesh[i].normal.y() > 0.99 && mesh[i].centroid_m.y() < 0.01 && d < best_d) best = i, best_d = d;
  }
  Rgb analytic(0, 0, 0);
  for (std::size_t j = 0; j < mesh.size(); ++j)
    if (b.face_emission[j].maxCoeff() > 0)
      analytic += b.face_emission[j] * point_to_polygon(mesh[best].centroid_m, mesh[best].normal, mesh[j].v, 3);
  std::printf("floor at the front right: direct %.4f lx, analytic %.4f lx\n", luminance_y(direct[best]),
              luminance_y(analytic));
  EXPECT_NEAR(luminance_y(direct[best]) / luminance_y(analytic), 1.0, 0.02);
}

// ---- Luminaires --------------------------------------------------------------------------

// A camera looking up at a recessed Lambertian panel (0.6 × 0.6 m, I = (1000/π) cos γ)
// sees its opening at the luminance I / (A cos γ) = 1000 / (π · 0.36) cd/m², uniform, and
// the ceiling around it; a ray past the panel sees the ceiling, not the panel.
TEST(Luminaire, OpeningShowsItsLuminance) {
  Scene s;
  s.name = "panel-room";
  const int white = add_material(s, "white", Rgb(0.7, 0.7, 0.7));
  box(s, Vec3(0, 0, 0), Vec3(4, 3, 4), true, "room", [&](int) { return white; });
  PointLight panel;
  panel.name = "panel";
  panel.photometry = std::make_shared<const Photometry>(
      read_photometry(std::filesystem::path(LIGHTWELL_REFERENCE_DIR) / "photometry" / "analytic" / "panel_near.ies"));
  panel.distribution = LightDistribution::Photometric;
  panel.position_m = Vec3(2, 2.999, 2);
  s.lights.push_back(panel);
  s.meshing.max_edge_m = 0.6;
  const BakedSolution b = bake_solved(s);
  View cam;
  cam.eye_m = Vec3(2.1, 1.0, 1.9);
  cam.look_at_m = Vec3(2.1, 3.0, 1.9);
  cam.up = Vec3(0, 0, 1);
  cam.vfov_deg = 60;
  RenderSettings rs = small(DiffuseMode::Interpolated, 64, 1);
  rs.jitter = false;
  const Image img = Renderer(b).render(cam, rs).radiance;
  const double want = 1000 / (M_PI * 0.36);
  int on = 0, off = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double L = img.at(x, y, 1);  // white light: every channel alike
      if (std::abs(L - want) < 1e-3 * want) ++on;
      else if (L < 0.2 * want) ++off;
    }
  // The panel spans about 0.6 m at 2 m, against 2 × 2 tan 30° = 2.31 m of view: (0.6/2.31)²
  // of the pixels.
  const double share = double(on) / (img.width * img.height);
  EXPECT_NEAR(share, std::pow(0.6 / (2 * 2 * std::tan(M_PI / 6)), 2), 0.02);
  EXPECT_EQ(on + off, img.width * img.height);  // nothing brighter than the ceiling but the panel
}

// ---- Mirrors -----------------------------------------------------------------------------

// A room whose far wall (z = 4) is a mirror; the image of the mirror is, pixel for pixel,
// the mirror's reflectance times the image of the mirrored camera (eye reflected in the
// plane, looking back) in the room without the mirror wall, flipped left to right.
TEST(Mirror, ShowsWhatItMirrors) {
  Scene s;
  s.name = "mirror-room";
  const int white = add_material(s, "white", Rgb(0.7, 0.7, 0.7));
  const int red = add_material(s, "red", Rgb(0.7, 0.15, 0.1));
  const int green = add_material(s, "green", Rgb(0.15, 0.6, 0.1));
  const int blue = add_material(s, "blue", Rgb(0.1, 0.2, 0.7));
  const int orange = add_material(s, "orange", Rgb(0.8, 0.4, 0.05));
  const int mirror = add_material(s, "mirror", Rgb(0.0, 0.0, 0.0));
  s.materials[std::size_t(mirror)].specular = Rgb::Constant(0.95);
  s.materials[std::size_t(mirror)].phong_exponent = 1e5;
  const int mats[6] = {red, white, green, blue, white, mirror};
  box(s, Vec3(0, 0, 0), Vec3(4, 3, 4), true, "room", [&](int k) { return mats[k]; });
  box(s, Vec3(1.0, 0.0, 0.1), Vec3(2.0, 1.6, 0.6), false, "block", [&](int k) { return k == 0 ? -1 : orange; });
  box(s, Vec3(2.5, 0.0, 0.2), Vec3(3.2, 0.7, 0.5), false, "crate", [&](int k) { return k == 0 ? -1 : blue; });
  PointLight light;
  light.name = "lamp";
  light.position_m = Vec3(0.3, 2.9, 0.3);  // its image in the mirror lies outside the view
  light.intensity_cd = 50;
  s.lights.push_back(light);
  s.meshing.max_edge_m = 0.6;
  const BakedSolution b = bake_solved(s);

  View cam;
  cam.name = "at-mirror";
  cam.eye_m = Vec3(2.0, 1.5, 0.8);
  cam.look_at_m = Vec3(2.0, 1.4, 4.0);
  cam.vfov_deg = 20;
  View image = cam;  // reflected in the plane z = 4
  image.eye_m.z() = 8.0 - cam.eye_m.z();
  image.look_at_m.z() = 8.0 - cam.look_at_m.z();

  BakedSolution open = b;  // the room without its mirror wall, same radiosities
  open.faces.clear();
  open.face_material.clear();
  open.face_surface.clear();
  open.face_radiosity.clear();
  open.face_emission.clear();
  open.face_irradiance_lx.clear();
  for (std::size_t i = 0; i < b.faces.size(); ++i) {
    if (b.face_material[i] == mirror) continue;
    open.faces.push_back(b.faces[i]);
    open.face_material.push_back(b.face_material[i]);
    open.face_surface.push_back(b.face_surface[i]);
    open.face_radiosity.push_back(b.face_radiosity[i]);
    open.face_emission.push_back(b.face_emission[i]);
    open.face_irradiance_lx.push_back(b.face_irradiance_lx[i]);
  }
  RenderSettings rs = small(DiffuseMode::Interpolated, 96, 1);
  rs.jitter = false;  // pixel centres, symmetric under the flip
  const Image a = Renderer(b).render(cam, rs).radiance;
  const Image m = Renderer(open).render(image, rs).radiance;
  int close = 0, n = 0;
  double worst = 0, sum_rel = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const Rgb pa(a.at(x, y, 0), a.at(x, y, 1), a.at(x, y, 2));
      const int xm = a.width - 1 - x;
      const Rgb pm = 0.95 * Rgb(m.at(xm, y, 0), m.at(xm, y, 1), m.at(xm, y, 2));
      const double rel = ((pa - pm).abs() / (pm.abs() + 1e-6)).maxCoeff();
      ++n;
      close += rel < 1e-3;
      worst = std::max(worst, rel);
      sum_rel += rel;
    }
  std::printf("mirror vs mirrored camera: %d of %d pixels within 0.1%%, mean %.2e, worst %.3f\n", close, n,
              sum_rel / n, worst);
  EXPECT_GT(mean_luminance(a), 0);
  EXPECT_GE(close, int(0.99 * n));
  EXPECT_LT(sum_rel / n, 2e-3);

  // False colour in lux treats the mirror as glass is treated: each pixel shows the
  // illuminance at the first diffuse surface along the reflected ray, which is what the
  // mirrored camera sees directly (not attenuated by ρ_s: it is that surface's illuminance).
  rs.illuminance = true;
  const Image la = Renderer(b).render(cam, rs).illuminance, lm = Renderer(open).render(image, rs).illuminance;
  int lux_close = 0, lit = 0;
  for (int y = 0; y < la.height; ++y)
    for (int x = 0; x < la.width; ++x) {
      const double want = lm.at(la.width - 1 - x, y, 0);
      lit += want > 0;
      lux_close += std::abs(la.at(x, y, 0) - want) <= 1e-3 * want;
    }
  std::printf("mirror's false colour vs mirrored camera: %d of %d pixels within 0.1%%\n", lux_close, n);
  EXPECT_EQ(lit, n);  // the mirrored view sees lit surfaces everywhere: nothing black
  EXPECT_GE(lux_close, int(0.99 * n));
}

// An emitter seen in a sharp mirror has the radiance ρ_s E/π: counted once, by the highlight
// (light samples and lobe samples under multiple importance sampling), not again by the
// reflected ray.
TEST(Mirror, EmitterSeenInAMirrorIsCountedOnce) {
  Scene s;
  s.name = "mirror-floor";
  const int mirror = add_material(s, "mirror", Rgb(0.0, 0.0, 0.0));
  s.materials[std::size_t(mirror)].specular = Rgb::Constant(0.8);
  s.materials[std::size_t(mirror)].phong_exponent = 1e5;
  const int lamp = add_material(s, "lamp", Rgb(0.0, 0.0, 0.0));
  s.materials[std::size_t(lamp)].emission_lm_m2 = Rgb(100, 80, 60);
  quad(s, Vec3(-2, 0, -2), Vec3(2, 0, -2), Vec3(2, 0, 2), Vec3(-2, 0, 2), Vec3(0, 1, 0), add_surface(s, "floor"), mirror);
  quad(s, Vec3(-0.5, 1, -0.5), Vec3(0.5, 1, -0.5), Vec3(0.5, 1, 0.5), Vec3(-0.5, 1, 0.5), Vec3(0, -1, 0),
       add_surface(s, "panel"), lamp);
  s.meshing.max_edge_m = 0.3;
  const Renderer r(bake_solved(s));
  auto mean_radiance = [&](const RenderSettings &rs, double x) {  // over 64 sample patterns
    const Vec3 o(x, 0.5, -1.5), target(0.1 * x, -1.0, 0.1);  // looking at the panel's image
    Rgb sum(0, 0, 0);
    for (int k = 0; k < 64; ++k) sum += r.radiance(o, (target - o).normalized(), rs, std::uint64_t(k));
    return Rgb(sum / 64.0);
  };
  const Rgb expect = 0.8 * Rgb(100, 80, 60) / M_PI;
  for (double x : {-0.3, 0.0, 0.25}) {
    const Rgb L = mean_radiance(RenderSettings{}, x);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c] / expect[c], 1.0, 0.02) << x << " channel " << c;
  }
  // A glossy mirror (exponent 100) blurs the panel: its highlight is less, and light samples
  // alone, lobe samples alone and both together agree (the combination is unbiased).
  s.materials[std::size_t(mirror)].phong_exponent = 100;
  const Renderer glossy(bake_solved(s));
  RenderSettings only_light, only_lobe, both;
  only_light.lobe_samples = 0;
  only_light.emitter_samples = 16;
  only_lobe.emitter_samples = 0;
  only_lobe.lobe_samples = 64;
  double sums[3] = {0, 0, 0};
  const RenderSettings *settings[3] = {&only_light, &only_lobe, &both};
  for (int t = 0; t < 3; ++t)
    for (int k = 0; k < 32; ++k)
      sums[t] += glossy.radiance(Vec3(0, 0.5, -1.5), (Vec3(0, -1, 0.1) - Vec3(0, 0.5, -1.5)).normalized(),
                                 *settings[t], std::uint64_t(k))[0];
  std::printf("glossy highlight / sharp one: light samples %.4f, lobe samples %.4f, both %.4f\n",
              sums[0] / 32 / expect[0], sums[1] / 32 / expect[0], sums[2] / 32 / expect[0]);
  EXPECT_LT(sums[2] / 32, 0.9 * expect[0]);
  EXPECT_NEAR(sums[0] / sums[2], 1.0, 0.02);
  EXPECT_NEAR(sums[1] / sums[2], 1.0, 0.02);
}

// ---- Golden images -----------------------------------------------------------------------

struct Golden {
  const char *lwb, *exr;
  DiffuseMode mode;
};
// How ctest's test names show the parameter (the default prints its bytes, pointers and all,
// so the name changed with every build).
void PrintTo(const Golden &g, std::ostream *os) { *os << g.lwb << " -> " << g.exr; }

class GoldenImage : public ::testing::TestWithParam<Golden> {};

// 64 × 64, 4 spp, from committed baked solutions; tests/viewer/make_golden.sh regenerates
// them. Per pixel: within 0.1% (plus 1e-6 cd/m²) in every channel; up to 0.5% of the
// pixels may differ more (an edge pixel whose ray grazes another triangle on another CPU).
TEST_P(GoldenImage, MatchesTheReferencePerPixel) {
  const Golden g = GetParam();
  const Renderer r(read_baked(kGolden + g.lwb));
  const Image img = r.render(r.view(""), small(g.mode)).radiance;
  const Image ref = read_image(kGolden + g.exr);
  ASSERT_EQ(ref.width, img.width);
  ASSERT_EQ(ref.height, img.height);
  ASSERT_EQ(ref.channels, 3);
  int off = 0;
  double worst = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double a = img.at(x, y, c), e = ref.at(x, y, c);
        const double err = std::abs(a - e) / (1e-3 * std::abs(e) + 1e-6);
        worst = std::max(worst, std::abs(a - e) / (std::abs(e) + 1e-6));
        if (err > 1) {
          ++off;
          break;
        }
      }
  std::printf("%s: %d pixels off, worst relative difference %.2e\n", g.exr, off, worst);
  EXPECT_LE(off, img.width * img.height / 200);
}

INSTANTIATE_TEST_SUITE_P(CornellBoxes, GoldenImage,
                         ::testing::Values(Golden{"cornell-box.lwb", "cornell-box.exr", DiffuseMode::Interpolated},
                                           Golden{"cornell-box.lwb", "cornell-box-final-gather.exr",
                                                  DiffuseMode::FinalGather},
                                           Golden{"cornell-box-specular.lwb", "cornell-box-specular.exr",
                                                  DiffuseMode::Interpolated}),
                         // Named after the golden image.
                         [](const ::testing::TestParamInfo<Golden> &info) {
                           std::string n = info.param.exr;
                           n = n.substr(0, n.find('.'));
                           for (char &c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// ---- Determinism, sampling -----------------------------------------------------------------

// The same image for any thread count and tile size, bit for bit.
TEST(Render, SameImageForAnyThreadCountAndTileSize) {
  const Renderer r(read_baked(kGolden + "cornell-box-specular.lwb"));
  RenderSettings rs = small(DiffuseMode::Interpolated, 48, 3);  // 3 spp: n-rooks
  Image one;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    rs.tile_size = 5;
    one = r.render(r.view(""), rs).radiance;
  }
  rs.tile_size = 16;
  const Image many = r.render(r.view(""), rs).radiance;
  EXPECT_EQ(one.pixels, many.pixels);
  rs.adaptive = true;
  rs.tile_size = 7;
  const Image a1 = r.render(r.view(""), rs).radiance;
  rs.tile_size = 32;
  EXPECT_EQ(a1.pixels, r.render(r.view(""), rs).radiance.pixels);
}

// Adaptive subsampling converges to the supersampled image: its mean is within 1% of 16 spp,
// and it traces fewer rays than 16 spp would, since smooth squares stay unsplit.
TEST(Render, AdaptiveSubsamplingAgreesWithSupersampling) {
  const Renderer r(read_baked(kGolden + "cornell-box-specular.lwb"));
  RenderSettings rs = small(DiffuseMode::Interpolated, 64, 16);
  const RenderResult ss = r.render(r.view(""), rs);
  rs.adaptive = true;
  rs.adaptive_depth = 2;
  const RenderResult ad = r.render(r.view(""), rs);
  std::printf("adaptive: %llu samples (16 spp: %llu); mean %.5f vs %.5f cd/m2\n",
              (unsigned long long)ad.stats.samples, (unsigned long long)ss.stats.samples,
              mean_luminance(ad.radiance), mean_luminance(ss.radiance));
  EXPECT_LT(ad.stats.samples, ss.stats.samples);
  EXPECT_NEAR(mean_luminance(ad.radiance) / mean_luminance(ss.radiance), 1.0, 0.01);
}

// ---- Outputs -------------------------------------------------------------------------------

TEST(Outputs, ExrRoundTripsWithItsMetadata) {
  TempDir dir;
  Image img(5, 3, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(0.001 * double(i * i) + 1e-7);
  write_exr(dir / "a.exr", img, {{"lightwell:mode", "final-gather"}});
  const Image back = read_image(dir / "a.exr");
  EXPECT_EQ(back.pixels, img.pixels);
  EXPECT_EQ(back.channel_names, (std::vector<std::string>{"R", "G", "B"}));
  int leftovers = 0;
  for (const auto &e : fs::directory_iterator(dir.path)) leftovers += e.path().filename() != "a.exr";
  EXPECT_EQ(leftovers, 0) << "the temporary file was renamed";
}

TEST(Outputs, AutoExposurePutsTheLogAverageAtMeterGrey) {
  Image img(4, 1, 3);
  const double Ls[4] = {0.5, 2.0, 8.0, 0.0};  // log-average over non-black: 2
  for (int x = 0; x < 4; ++x)
    for (int c = 0; c < 3; ++c) img.at(x, 0, c) = float(Ls[x]);
  EXPECT_NEAR(log_average_luminance(img), 2.0, 1e-6);
  const double ev = ev100_for_luminance(2.0);
  EXPECT_NEAR(ev, 4.0, 1e-12);  // log2(2 × 100 / 12.5)
  const Image t = tone_map(img, ev);
  // L_avg × 1 / (1.2 × 2^EV) = 1/9.6 linear, 0.359 in sRGB.
  EXPECT_NEAR(t.at(1, 0, 0), 1.055 * std::pow(1 / 9.6, 1 / 2.4) - 0.055, 1e-6);
  EXPECT_EQ(t.at(3, 0, 1), 0.0f);
}

TEST(Outputs, FalseColourScaleStepsLogarithmicallyOverThePercentiles) {
  Image v(10, 10, 1);
  for (int i = 0; i < 100; ++i) v.pixels[std::size_t(i)] = float(0.3 + 0.04 * i);  // up to 4.26
  const FalseColorScale s = false_color_scale(v, "lx");
  ASSERT_FALSE(s.bounds.empty());
  // 1st percentile 0.34, 99th 4.22: from 0.3 to 5 in steps 1, 1.5, 2, 3, 5, 7.
  EXPECT_NEAR(s.bounds.front(), 0.3, 1e-12);
  EXPECT_NEAR(s.bounds.back(), 5.0, 1e-12);
  const std::vector<double> want = {0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0};
  ASSERT_EQ(s.bounds.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(s.bounds[i], want[i], 1e-12);
  const Image fc = false_color(v, s);
  EXPECT_EQ(fc.width, 10);
  EXPECT_GT(fc.height, 10);  // the legend strip
}

// ---- The command line ----------------------------------------------------------------------

struct CliRun {
  int status = -1;
  std::string out;
};

CliRun run(const std::string &args) {
  CliRun r;
  const std::string cmd = std::string(LIGHTWELL_BINARY) + " " + args + " 2>&1";
  FILE *p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// `render OUTDIR` loads OUTDIR/solution.lwb and renders without solving; the EXR holds what
// the library renders, and names its mode in its header and on standard output.
TEST(Cli, RendersAnOutdirToExrAndPngAndSaysWhichMode) {
  TempDir dir;
  fs::create_directories(dir.path / "out");
  fs::copy_file(kGolden + "cornell-box.lwb", dir / "out/solution.lwb");
  const CliRun r = run("-q render " + dir / "out" + " -o " + dir / "a.exr" + " -o " + dir / "a.png" +
                    " --size 40 30 --spp 2 --final-gather");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("mode       final gather"), std::string::npos) << r.out;
  ImageAttributes attrs;
  const Image exr = read_image(dir / "a.exr", &attrs);
  EXPECT_EQ(attrs["lightwell:mode"], "final-gather");
  EXPECT_NE(attrs["lightwell:units"].find("cd/m2"), std::string::npos);
  const Renderer lib(read_baked(kGolden + "cornell-box.lwb"));
  RenderSettings rs;
  rs.width = 40;
  rs.height = 30;
  rs.spp = 2;
  rs.diffuse = DiffuseMode::FinalGather;
  EXPECT_EQ(exr.pixels, lib.render(lib.view(""), rs).radiance.pixels);
  const Image png = read_image(dir / "a.png");
  EXPECT_EQ(png.width, 40);
  EXPECT_EQ(png.height, 30);
  EXPECT_GT(mean_luminance(png), 0.05);  // auto exposure: not black
}

// Given a scene file, `render` solves it first (into --solve-dir) and renders the result.
TEST(Cli, SolvesASceneFirst) {
  TempDir dir;
  {
    std::ofstream obj(dir / "room.obj");
    obj << "mtllib room.mtl\n"
           "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
           "v 0.4 0.999 0.4\nv 0.6 0.999 0.4\nv 0.6 0.999 0.6\nv 0.4 0.999 0.6\n"
           "g room\nusemtl wall\nf 1 2 3 4\nf 5 8 7 6\nf 1 4 8 5\nf 2 6 7 3\nf 4 3 7 8\n"
           "g lamp\nusemtl lamp\nf 9 12 11 10\n";
    std::ofstream mtl(dir / "room.mtl");
    mtl << "newmtl wall\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0.5 0.5 0.5\n";
    std::ofstream js(dir / "room.json");
    js << R"({"geometry": [{"file": "room.obj"}],
              "materials": {"lamp": {"emission_lm_m2": 1000}},
              "views": [{"name": "in", "eye_m": [0.5, 0.5, -0.6], "look_at_m": [0.5, 0.5, 0.5], "vfov_deg": 60}],
              "meshing": {"max_edge_m": 0.25}})";
  }
  const CliRun r = run("-q render " + dir / "room.json" + " --view in --size 24 24 -o " + dir / "r.png" +
                    " --solve-dir " + dir / "solved");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "solved/solution.lwb"));
  EXPECT_TRUE(fs::exists(dir / "solved/report.json"));
  EXPECT_TRUE(fs::exists(dir / "r.png"));
}

TEST(Cli, FalseColourIlluminanceGoesAlongInTheExr) {
  TempDir dir;
  const CliRun r = run("-q render " + kGolden + "cornell-box.lwb --size 32 32 --spp 1 --false-color lux -o " +
                    dir / "lux.png" + " -o " + dir / "lux.exr");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("illuminance"), std::string::npos) << r.out;
  const Image exr = read_image(dir / "lux.exr");
  ASSERT_EQ(exr.channels, 4);
  EXPECT_EQ(exr.channel_names[3], "E_lx");
  double max_lx = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) max_lx = std::max(max_lx, double(exr.at(x, y, 3)));
  EXPECT_GT(max_lx, 0.1);
  EXPECT_LT(max_lx, 10.0);  // the Cornell Box's floor gets about 0.3 lx (solve report)
  const Image png = read_image(dir / "lux.png");
  EXPECT_EQ(png.width, 32);
  EXPECT_GT(png.height, 32);  // with its legend
}

TEST(Cli, BadRequestsFailWithAMessageAndWriteNothing) {
  TempDir dir;
  CliRun r = run("render " + kGolden + "cornell-box.lwb --view nowhere -o " + dir / "x.exr");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no view named 'nowhere' (the scene has: camera)"), std::string::npos) << r.out;
  r = run("render " + kGolden + "cornell-box.lwb -o " + dir / "x.jpg");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find(".exr or .png"), std::string::npos) << r.out;
  r = run("render " + dir.path.string() + " -o " + dir / "x.exr");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("no solution.lwb"), std::string::npos) << r.out;
  r = run("render " + kGolden + "cornell-box.lwb --exposure bright -o " + dir / "x.png");
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}), 0);
}

}  // namespace
}  // namespace lw
