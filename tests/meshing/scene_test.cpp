// Scene loading: OBJ groups and MTL materials, PLY and OFF, transforms, emission, lights,
// grids, views, settings, bare OBJ scenes, and the bundled scenes.
#include "lightwell/scene.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using lw::Rgb;
using lw::Vec3;
using lwtest::TempDir;

void expect_rgb_near(const Rgb &got, const Rgb &want, double tol = 1e-12) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tol) << "channel " << c;
}

double triangle_area(const lw::InputTriangle &t) { return 0.5 * (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).norm(); }

const lw::Material &material(const lw::Scene &s, const std::string &name) {
  const int id = s.find_material(name);
  EXPECT_GE(id, 0) << "no material " << name;
  return s.materials.at(std::size_t(std::max(id, 0)));
}

// A unit square in the plane z = 0 facing +z, as one OBJ quad (4 vertices, 1 face).
const char *kSquareObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl grey\nf 1 2 3 4\n";
// A minimal scene around a geometry file.
std::string scene_with(const std::string &geometry, const std::string &rest = "") {
  return "{ \"geometry\": [" + geometry + "]" + (rest.empty() ? "" : ", " + rest) + " }";
}

TEST(ObjMtl, GroupsAndMaterialsSurvive) {
  TempDir dir;
  dir.write("room.mtl",
            "# test materials\n"
            "newmtl paint\n"
            "Kd 0.6 0.5 0.4\n"
            "newmtl lamp\n"
            "Kd 0.7 0.7 0.7\n"
            "Ke 100 90 80\n"
            "newmtl glossy\n"
            "Kd 0.3 0.3 0.3\n"
            "Ks 0.2 0.2 0.2\n"
            "Ns 120\n"
            "Ni 1.5\n"
            "d 0.75\n"
            "newmtl grey\n"
            "Kd 0.4\n"
            "newmtl veil\n"
            "Kd 0.2 0.2 0.2\n"
            "d -halo 0.6\n"
            "newmtl tinted\n"
            "Kd 0.1 0.1 0.1\n"
            "Tr 0.3\n");
  dir.write("room.obj",
            "mtllib room.mtl\n"
            "v 0 0 0\nv 2 0 0\nv 2 0 2\nv 0 0 2\n"
            "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
            "g floor\n"
            "usemtl paint\n"
            "f 1 4 3\n"
            "usemtl glossy\n"
            "f 1 3 2\n"
            "g lamp\n"
            "usemtl lamp\n"
            "f 5 6 7 8\n"
            "o shelf\n"
            "usemtl grey\n"
            "f 1 2 6 5\n"
            "g floor\n"
            "usemtl paint\n"
            "f 5 8 4 1\n"
            "g sheer\n"  // the shelf's other side (drawn the same way, the later face would win)
            "usemtl veil\n"
            "f 6 2 1\n"
            "usemtl tinted\n"
            "f 5 6 1\n");
  const lw::Scene s = lw::load_scene(dir / "room.obj");
  ASSERT_EQ(s.surfaces.size(), 4u);  // floor appears twice in the file: one surface
  std::vector<std::pair<std::string, std::string>> faces;
  for (const auto &t : s.triangles)
    faces.push_back({s.surfaces[t.surface].name, s.materials[t.material].name});
  const std::vector<std::pair<std::string, std::string>> want = {
      {"floor", "paint"}, {"floor", "glossy"}, {"lamp", "lamp"},  {"lamp", "lamp"},
      {"shelf", "grey"},  {"shelf", "grey"},   {"floor", "paint"}, {"floor", "paint"},
      {"sheer", "veil"},  {"sheer", "tinted"}};
  EXPECT_EQ(faces, want);
  for (const auto &surf : s.surfaces) EXPECT_EQ(lwtest::fs::path(surf.file).filename(), "room.obj");

  // MTL statements map to the material: Kd, Ke (lm/m²), Ks, Ns, Ni, d.
  expect_rgb_near(material(s, "paint").diffuse, {0.6, 0.5, 0.4}, 1e-6);
  expect_rgb_near(material(s, "paint").emission_lm_m2, {0, 0, 0});
  EXPECT_FALSE(material(s, "paint").emissive());
  expect_rgb_near(material(s, "lamp").emission_lm_m2, {100, 90, 80}, 1e-5);
  EXPECT_TRUE(material(s, "lamp").emissive());
  const lw::Material &g = material(s, "glossy");
  expect_rgb_near(g.specular, {0.2, 0.2, 0.2}, 1e-6);
  EXPECT_NEAR(g.phong_exponent, 120, 1e-9);
  EXPECT_NEAR(g.ior, 1.5, 1e-6);
  expect_rgb_near(g.transmittance, {0.25, 0.25, 0.25}, 1e-6);  // 1 - d
  // One number is grey in MTL (tinyobjloader alone would read 0.4, 0, 0).
  expect_rgb_near(material(s, "grey").diffuse, {0.4, 0.4, 0.4}, 1e-6);
  // "d -halo v" is d = v; without d, Tr is the transmittance.
  expect_rgb_near(material(s, "veil").transmittance, {0.4, 0.4, 0.4}, 1e-12);
  expect_rgb_near(material(s, "tinted").transmittance, {0.3, 0.3, 0.3}, 1e-12);
  // Absent statements keep lightwell's defaults, not tinyobjloader's.
  const lw::Material defaults;
  EXPECT_EQ(material(s, "paint").phong_exponent, defaults.phong_exponent);
  EXPECT_EQ(material(s, "paint").ior, defaults.ior);
  expect_rgb_near(material(s, "paint").transmittance, {0, 0, 0});
  EXPECT_EQ(s.name, "room");
}

TEST(ObjMtl, SceneMaterialsOverrideAndExtendTheMtl) {
  TempDir dir;
  dir.write("a.mtl", "newmtl paint\nKd 0.6 0.5 0.4\nKs 0.1 0.1 0.1\n");
  dir.write("a.obj", "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                     "g wall\nusemtl paint\nf 1 2 3 4\ng trim\nusemtl chrome\nf 2 5 3\n");
  const auto scene = dir.write(
      "scene.json", scene_with(R"({ "file": "a.obj" })",
                               R"("materials": {
                                    "paint": { "diffuse": [0.2, 0.3, 0.4] },
                                    "chrome": { "diffuse": 0.05, "specular": [0.8, 0.8, 0.8], "phong_exponent": 500 },
                                    "unused": { "diffuse": 0.5 } })"));
  const lw::Scene s = lw::load_scene(scene);
  expect_rgb_near(material(s, "paint").diffuse, {0.2, 0.3, 0.4});
  expect_rgb_near(material(s, "paint").specular, {0.1, 0.1, 0.1}, 1e-6);  // kept from the MTL
  expect_rgb_near(material(s, "chrome").diffuse, {0.05, 0.05, 0.05});
  expect_rgb_near(material(s, "chrome").specular, {0.8, 0.8, 0.8});
  EXPECT_EQ(material(s, "chrome").phong_exponent, 500);
  EXPECT_GE(s.find_material("unused"), 0);  // defined, though no face uses it
  EXPECT_EQ(s.find_material("nothing"), -1);
}

TEST(ObjMtl, GeometryEntryMaterialAppliesToEveryFace) {
  TempDir dir;
  dir.write("a.mtl", "newmtl paint\nKd 0.6 0.5 0.4\nnewmtl oak\nKd 0.45 0.3 0.2\n");
  dir.write("a.obj", "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng top\nusemtl paint\nf 1 2 3\nf 1 3 4\n");
  // The entry's material may come from the OBJ's own MTL...
  lw::Scene s = lw::load_scene(dir.write("s1.json", scene_with(R"({ "file": "a.obj", "material": "oak" })")));
  for (const auto &t : s.triangles) EXPECT_EQ(s.materials[t.material].name, "oak");
  expect_rgb_near(material(s, "oak").diffuse, {0.45, 0.3, 0.2}, 1e-6);
  // ... or from the scene's materials.
  s = lw::load_scene(dir.write("s2.json", scene_with(R"({ "file": "a.obj", "material": "marble" })",
                                                      R"("materials": { "marble": { "diffuse": 0.7 } })")));
  for (const auto &t : s.triangles) EXPECT_EQ(s.materials[t.material].name, "marble");
  EXPECT_EQ(s.surfaces.at(0).name, "top");
}

TEST(OpenMeshFormats, PlyAndOffLoad) {
  TempDir dir;
  // A 2 m × 1 m rectangle as two triangles (ASCII PLY) facing +z.
  dir.write("floor.ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n2 0 0\n2 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  // A 3 m × 1 m quad in x = 0 facing +x (OFF keeps the polygon), with OFF's "#" comments.
  dir.write("wall.off", "OFF\n# a wall\n4 1 0\n0 0 0\n0 1 0\n0 1 3\n0 0 3  # top\n4 0 1 2 3\n");
  const auto scene = dir.write("scene.json", scene_with(R"(
      { "file": "floor.ply", "material": "carpet", "surface": "floor" },
      { "file": "wall.off", "material": "paint" })",
                                                        R"("materials": { "carpet": { "diffuse": 0.2 },
                                                                          "paint": { "diffuse": 0.6 } })"));
  const lw::Scene s = lw::load_scene(scene);
  const auto area = lwtest::input_area_by_surface(s);
  ASSERT_EQ(area.size(), 2u);
  EXPECT_NEAR(area.at("floor"), 2.0, 1e-12);  // the entry's "surface"
  EXPECT_NEAR(area.at("wall"), 3.0, 1e-12);   // default: the file's stem
  EXPECT_NEAR(s.input_area_m2, 5.0, 1e-12);
  for (const auto &t : s.triangles) {
    const std::string surf = s.surfaces[t.surface].name, mat = s.materials[t.material].name;
    EXPECT_EQ(mat, surf == "floor" ? "carpet" : "paint");
    const Vec3 n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
    EXPECT_NEAR(n.dot(surf == "floor" ? Vec3::UnitZ() : Vec3::UnitX()), 1.0, 1e-12) << surf;
  }
}

// Scale, then rotate about x, then y, then z (fixed axes, degrees), then translate.
TEST(Transform, ScaleRotateTranslateInThatOrder) {
  TempDir dir;
  dir.write("tri.obj", "v 1 0 0\nv 0 1 0\nv 0 0 1\nusemtl grey\nf 1 2 3\n");
  const auto scene = dir.write(
      "scene.json", scene_with(R"({ "file": "tri.obj", "scale": [2, 3, 4], "rotate_deg": [30, 45, 60],
                                    "translate_m": [1, -2, 0.5] })",
                               R"("materials": { "grey": {} })"));
  const lw::Scene s = lw::load_scene(scene);
  ASSERT_EQ(s.triangles.size(), 1u);
  // The same composition, step by step, with hand-written rotation matrices.
  auto rx = [](double a) {
    Eigen::Matrix3d m;
    m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    return m;
  };
  auto ry = [](double a) {
    Eigen::Matrix3d m;
    m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
    return m;
  };
  auto rz = [](double a) {
    Eigen::Matrix3d m;
    m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    return m;
  };
  const double d = M_PI / 180;
  const Vec3 in[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < 3; ++k) {
    Vec3 p = in[k].cwiseProduct(Vec3(2, 3, 4));
    p = rx(30 * d) * p;
    p = ry(45 * d) * p;
    p = rz(60 * d) * p;
    p += Vec3(1, -2, 0.5);
    EXPECT_NEAR((s.triangles[0].p[k] - p).norm(), 0, 1e-12) << "corner " << k;
  }
}

TEST(Transform, UniformScaleTurnsMillimetresIntoMetres) {
  const lw::Scene s = lw::load_scene(lwtest::cornell_scene());
  Vec3 lo = Vec3::Constant(1e30), hi = -lo;
  for (const auto &t : s.triangles)
    for (const auto &p : t.p) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  EXPECT_NEAR((lo - Vec3(0, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((hi - Vec3(0.556, 0.5488, 0.5592)).norm(), 0, 1e-12);
}

TEST(Transform, RotationKeepsFacesFacingTheSameWayRoundTheModel) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const auto scene = dir.write("scene.json", scene_with(R"({ "file": "sq.obj", "rotate_deg": [-90, 0, 0] })",
                                                        R"("materials": { "grey": {} })"));
  const lw::Scene s = lw::load_scene(scene);
  // -90° about x takes +z to +y: the square becomes a floor facing up.
  for (const auto &t : s.triangles) {
    const Vec3 n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
    EXPECT_NEAR(n.dot(Vec3::UnitY()), 1.0, 1e-12);
    for (const auto &p : t.p) EXPECT_NEAR(p.y(), 0.0, 1e-12);
  }
}

TEST(Emission, FluxIsSpreadOverTheMaterialsArea) {
  TempDir dir;
  // Two panels of the same material, 1 m² and 2 m²: 1200 lm over 3 m² is 400 lm/m².
  dir.write("panels.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 0 0\nv 7 0 0\nv 7 1 0\nv 5 1 0\n"
            "g panel_a\nusemtl lamp\nf 1 2 3 4\ng panel_b\nusemtl lamp\nf 5 6 7 8\n");
  const auto scene = dir.write(
      "scene.json", scene_with(R"({ "file": "panels.obj" })",
                               R"("materials": { "lamp": { "emission_flux_lm": 1200, "emission_color": [1, 0.5, 0.25] } })"));
  const lw::Scene s = lw::load_scene(scene);
  const lw::Material &m = material(s, "lamp");
  ASSERT_TRUE(m.emission_flux_lm.has_value());
  EXPECT_EQ(*m.emission_flux_lm, 1200);
  EXPECT_NEAR(lw::luminance_y(m.emission_color), 1.0, 1e-12);  // chromaticity normalised to Y = 1
  EXPECT_NEAR(lw::luminance_y(m.emission_lm_m2), 400.0, 1e-9);
  // The colour's ratios survive.
  EXPECT_NEAR(m.emission_lm_m2[1] / m.emission_lm_m2[0], 0.5, 1e-12);
  EXPECT_NEAR(m.emission_lm_m2[2] / m.emission_lm_m2[0], 0.25, 1e-12);
  // Exitance × area gives back the flux.
  double phi = 0;
  for (const auto &t : s.triangles) phi += lw::luminance_y(s.materials[t.material].emission_lm_m2) * triangle_area(t);
  EXPECT_NEAR(phi, 1200.0, 1e-9);
  EXPECT_TRUE(m.emissive());
}

TEST(Emission, ExitanceGivenDirectly) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const lw::Scene s = lw::load_scene(dir.write(
      "scene.json", scene_with(R"({ "file": "sq.obj" })", R"("materials": { "grey": { "emission_lm_m2": [10, 20, 30] } })")));
  expect_rgb_near(material(s, "grey").emission_lm_m2, {10, 20, 30});
  EXPECT_FALSE(material(s, "grey").emission_flux_lm.has_value());
}

// The office's two recessed panels: one photometric array of data/office/luminaires/panel.ldt
// (I = I0 cos γ, a 4000 lm lamp set at LOR 85 %), rescaled to 4400 lm lamps and maintained
// at 0.8: 4400 × 0.85 × 0.8 = 2992 lm each. Nothing else emits.
TEST(Luminaires, OfficePanelsCarryTheirFlux) {
  const lw::Scene s = lw::load_scene(lwtest::office_scene());
  ASSERT_EQ(s.lights.size(), 2u);
  for (const auto &l : s.lights) {
    EXPECT_EQ(l.distribution, lw::LightDistribution::Photometric) << l.name;
    ASSERT_TRUE(l.photometry) << l.name;
    EXPECT_EQ(l.photometry->format, "EULUMDAT");
    EXPECT_NEAR(l.photometry->opening.area_m2(), 0.36, 1e-9);
    EXPECT_NEAR(l.maintenance_factor, 0.8, 1e-12);
    EXPECT_NEAR(l.flux_lm(), 2992, 0.005 * 2992) << l.name;
    EXPECT_NEAR(l.intensity_towards_cd(Vec3(0, -1, 0)), 4400 * 0.85 / M_PI * 0.8, 0.005 * 1000) << l.name;
    EXPECT_EQ(l.intensity_towards_cd(Vec3(0, 1, 0)), 0);
  }
  EXPECT_EQ(s.lights[0].photometry, s.lights[1].photometry);  // one file, read once
  EXPECT_NEAR((s.lights[1].position_m - s.lights[0].position_m).norm(), 2.0, 1e-9);  // spacing_m
  for (const auto &m : s.materials) EXPECT_FALSE(m.emissive()) << m.name;
}

TEST(PointLights, FluxAndIntensity) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const lw::Scene s = lw::load_scene(dir.write("scene.json", scene_with(R"({ "file": "sq.obj" })", R"(
      "materials": { "grey": {} },
      "lights": [
        { "name": "bulb", "position_m": [1, 2, 3], "flux_lm": 1000 },
        { "name": "downlight", "position_m": [0, 2.5, 0], "flux_lm": 1000, "distribution": "lambertian",
          "axis": [0, -2, 0], "color": [1, 0.8, 0.6] },
        { "position_m": [0, 1, 0], "intensity_cd": 50, "distribution": "lambertian" } ])")));
  ASSERT_EQ(s.lights.size(), 3u);
  const lw::PointLight &bulb = s.lights[0], &down = s.lights[1], &third = s.lights[2];
  EXPECT_EQ(bulb.name, "bulb");
  EXPECT_EQ(bulb.position_m, Vec3(1, 2, 3));
  EXPECT_EQ(bulb.distribution, lw::LightDistribution::Isotropic);
  EXPECT_NEAR(bulb.intensity_cd, 1000 / (4 * M_PI), 1e-12);  // Φ = 4π I
  EXPECT_NEAR(bulb.flux_lm(), 1000, 1e-9);
  EXPECT_NEAR(bulb.intensity_towards_cd(Vec3(0, 0, 1)), bulb.intensity_cd, 1e-12);

  EXPECT_EQ(down.distribution, lw::LightDistribution::Lambertian);
  EXPECT_NEAR(down.intensity_cd, 1000 / M_PI, 1e-12);  // Φ = π I₀
  EXPECT_NEAR(down.flux_lm(), 1000, 1e-9);
  EXPECT_NEAR((down.axis - Vec3(0, -1, 0)).norm(), 0, 1e-15);  // normalised
  EXPECT_NEAR(down.intensity_towards_cd(Vec3(0, -1, 0)), 1000 / M_PI, 1e-9);
  EXPECT_NEAR(down.intensity_towards_cd(Vec3(std::sin(M_PI / 3), -std::cos(M_PI / 3), 0)), 0.5 * 1000 / M_PI, 1e-9);
  EXPECT_EQ(down.intensity_towards_cd(Vec3(0, 1, 0)), 0);  // nothing upwards
  EXPECT_NEAR(lw::luminance_y(down.color), 1.0, 1e-12);

  EXPECT_EQ(third.name, "light2");
  EXPECT_EQ(third.intensity_cd, 50);
  EXPECT_NEAR(third.flux_lm(), M_PI * 50, 1e-9);
  EXPECT_EQ(third.axis, Vec3(0, -1, 0));  // default: down, scenes being y-up
  expect_rgb_near(third.color, {1, 1, 1});
}

TEST(Grids, RectangleHasPointsAtCellCentres) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const lw::Scene s = lw::load_scene(dir.write("scene.json", scene_with(R"({ "file": "sq.obj" })", R"(
      "materials": { "grey": {} },
      "grids": [ { "name": "desk", "origin_m": [1, 0.8, 2], "u_m": [4, 0, 0], "v_m": [0, 0, 2], "counts": [4, 2],
                   "normal": [0, 1, 0] },
                 { "origin_m": [0, 0, 0], "u_m": [1, 0, 0], "v_m": [0, 1, 0], "counts": [1, 1] } ])")));
  ASSERT_EQ(s.grids.size(), 2u);
  const lw::Grid &g = s.grids[0];
  EXPECT_EQ(g.name, "desk");
  EXPECT_EQ(g.nu, 4);
  EXPECT_EQ(g.nv, 2);
  ASSERT_EQ(g.points.size(), 8u);
  // u runs fastest; cells are 1 m × 1 m, centres at +0.5.
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 4; ++i) {
      const lw::GridPoint &p = g.points[std::size_t(j * 4 + i)];
      EXPECT_NEAR((p.position_m - Vec3(1.5 + i, 0.8, 2.5 + j)).norm(), 0, 1e-12) << i << "," << j;
      EXPECT_EQ(p.normal, Vec3(0, 1, 0));
    }
  // Without "normal", the normal is u × v.
  EXPECT_EQ(s.grids[1].name, "grid1");
  ASSERT_EQ(s.grids[1].points.size(), 1u);
  EXPECT_NEAR((s.grids[1].points[0].position_m - Vec3(0.5, 0.5, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((s.grids[1].points[0].normal - Vec3(0, 0, 1)).norm(), 0, 1e-15);
}

TEST(Grids, ExplicitPoints) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const lw::Scene s = lw::load_scene(dir.write("scene.json", scene_with(R"({ "file": "sq.obj" })", R"(
      "materials": { "grey": {} },
      "grids": [ { "name": "sensors", "normal": [0, 2, 0],
                   "points": [ [1, 0.8, 1], { "position_m": [2, 1.2, 0], "normal": [1, 0, 0] } ] } ])")));
  ASSERT_EQ(s.grids.size(), 1u);
  const lw::Grid &g = s.grids[0];
  EXPECT_EQ(g.nu, 0);
  EXPECT_EQ(g.nv, 0);
  ASSERT_EQ(g.points.size(), 2u);
  EXPECT_EQ(g.points[0].position_m, Vec3(1, 0.8, 1));
  EXPECT_EQ(g.points[0].normal, Vec3(0, 1, 0));  // the grid's normal, normalised
  EXPECT_EQ(g.points[1].position_m, Vec3(2, 1.2, 0));
  EXPECT_EQ(g.points[1].normal, Vec3(1, 0, 0));
}

TEST(Grids, OfficeWorkPlaneFollowsEn12464) {
  const lw::Scene s = lw::load_scene(lwtest::office_scene());
  ASSERT_EQ(s.grids.size(), 1u);
  const lw::Grid &g = s.grids[0];
  // 6 m × 4 m room minus a 0.5 m border: 5 m × 3 m. p = 0.2 · 5^log10(5) ≈ 0.617 m; cells no
  // larger than p: ⌈5/p⌉ × ⌈3/p⌉ = 9 × 5.
  const double p = 0.2 * std::pow(5.0, std::log10(5.0));
  EXPECT_EQ(g.nu, int(std::ceil(5.0 / p)));
  EXPECT_EQ(g.nv, int(std::ceil(3.0 / p)));
  EXPECT_EQ(g.nu, 9);
  EXPECT_EQ(g.nv, 5);
  Vec3 lo = Vec3::Constant(1e30), hi = -lo;
  for (const auto &q : g.points) {
    EXPECT_NEAR(q.position_m.y(), 0.8, 1e-12);
    EXPECT_EQ(q.normal, Vec3(0, 1, 0));
    lo = lo.cwiseMin(q.position_m);
    hi = hi.cwiseMax(q.position_m);
  }
  EXPECT_NEAR(lo.x(), 0.5 + 5.0 / 18, 1e-12);  // first cell centre
  EXPECT_NEAR(hi.x(), 5.5 - 5.0 / 18, 1e-12);
  EXPECT_NEAR(lo.z(), 0.5 + 0.3, 1e-12);
  EXPECT_NEAR(hi.z(), 3.5 - 0.3, 1e-12);
}

TEST(Views, FieldsAndDefaults) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const lw::Scene s = lw::load_scene(dir.write("scene.json", scene_with(R"({ "file": "sq.obj" })", R"(
      "materials": { "grey": {} },
      "views": [ { "name": "door", "eye_m": [0.3, 1.6, 0.75], "look_at_m": [6, 1.3, 2.4], "up": [0, 2, 0],
                   "vfov_deg": 60, "size": [768, 512], "spp": 16 },
                 { "eye_m": [0, 0, 5], "look_at_m": [0, 0, 0] } ])")));
  ASSERT_EQ(s.views.size(), 2u);
  const lw::View &v = s.views[0];
  EXPECT_EQ(v.name, "door");
  EXPECT_EQ(v.eye_m, Vec3(0.3, 1.6, 0.75));
  EXPECT_EQ(v.look_at_m, Vec3(6, 1.3, 2.4));
  EXPECT_EQ(v.up, Vec3(0, 1, 0));
  EXPECT_EQ(v.vfov_deg, 60);
  EXPECT_EQ(v.width, 768);
  EXPECT_EQ(v.height, 512);
  EXPECT_EQ(v.spp, 16);
  const lw::View defaults;
  const lw::View &d = s.views[1];
  EXPECT_EQ(d.name, "view1");
  EXPECT_EQ(d.up, defaults.up);
  EXPECT_EQ(d.vfov_deg, defaults.vfov_deg);
  EXPECT_EQ(d.width, defaults.width);
  EXPECT_EQ(d.height, defaults.height);
  EXPECT_EQ(d.spp, defaults.spp);
}

TEST(Settings, MeshingAndSolver) {
  TempDir dir;
  dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng left\nusemtl grey\nf 1 2 3\ng right\nusemtl red\nf 1 3 4\n");
  const lw::Scene s = lw::load_scene(dir.write("scene.json", scene_with(R"({ "file": "a.obj" })", R"(
      "materials": { "grey": { "max_edge_m": 0.3 }, "red": { "diffuse": [0.6, 0.1, 0.1] } },
      "meshing": { "max_edge_m": 0.125, "per_material": { "red": 0.05 }, "per_surface": { "left": 0.02 } },
      "solver": { "method": "progressive", "tolerance": 1e-6, "rays_per_pair": 8, "seed": 42,
                  "memory_budget_gib": 0.5, "max_iterations": 77 })")));
  EXPECT_EQ(s.meshing.max_edge_m, 0.125);
  EXPECT_EQ(material(s, "grey").max_edge_m.value_or(-1), 0.3);
  EXPECT_EQ(material(s, "red").max_edge_m.value_or(-1), 0.05);
  for (const auto &surf : s.surfaces) {
    if (surf.name == "left") {
      EXPECT_EQ(surf.max_edge_m.value_or(-1), 0.02);
    } else {
      EXPECT_FALSE(surf.max_edge_m.has_value()) << surf.name;
    }
  }
  EXPECT_EQ(s.solver.method, "progressive");
  EXPECT_EQ(s.solver.tolerance, 1e-6);
  EXPECT_EQ(s.solver.rays_per_pair, 8);
  EXPECT_EQ(s.solver.seed, 42u);
  EXPECT_EQ(s.solver.memory_budget_gib, 0.5);
  EXPECT_EQ(s.solver.max_iterations, 77);
}

TEST(Settings, DefaultsWhenAbsent) {
  TempDir dir;
  dir.write("sq.obj", kSquareObj);
  const lw::Scene s = lw::load_scene(dir.write("my-room.json", scene_with(R"({ "file": "sq.obj" })",
                                                                          R"("materials": { "grey": {} })")));
  const lw::MeshingSettings mesh;
  const lw::SolverSettings solver;
  EXPECT_EQ(s.name, "my-room");  // the file's stem
  EXPECT_EQ(s.meshing.max_edge_m, mesh.max_edge_m);
  EXPECT_EQ(s.meshing.max_edge_m, 0.25);
  EXPECT_EQ(s.solver.method, solver.method);
  EXPECT_EQ(s.solver.tolerance, solver.tolerance);
  EXPECT_EQ(s.solver.rays_per_pair, solver.rays_per_pair);
  EXPECT_EQ(s.solver.seed, solver.seed);
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.grids.empty());
  EXPECT_TRUE(s.views.empty());
  expect_rgb_near(material(s, "grey").diffuse, lw::Material{}.diffuse);
}

TEST(BareObj, AnObjIsAScene) {
  TempDir dir;
  dir.write("lobby.mtl", "newmtl stone\nKd 0.5 0.45 0.4\nnewmtl lamp\nKd 0.8 0.8 0.8\nKe 500 500 500\n");
  dir.write("lobby.obj", "mtllib lobby.mtl\nv 0 0 0\nv 4 0 0\nv 4 0 4\nv 0 0 4\nv 1 3 1\nv 2 3 1\nv 2 3 2\nv 1 3 2\n"
                         "g floor\nusemtl stone\nf 1 4 3 2\ng lamp\nusemtl lamp\nf 5 6 7 8\n");
  const lw::Scene s = lw::load_scene(dir / "lobby.obj");
  EXPECT_EQ(s.name, "lobby");
  EXPECT_EQ(s.source, dir / "lobby.obj");
  EXPECT_EQ(s.surfaces.size(), 2u);
  EXPECT_EQ(s.materials.size(), 2u);
  expect_rgb_near(material(s, "lamp").emission_lm_m2, {500, 500, 500});
  EXPECT_NEAR(s.input_area_m2, 17.0, 1e-12);
  EXPECT_EQ(s.meshing.max_edge_m, lw::MeshingSettings{}.max_edge_m);
  // The Cornell Box's OBJ, without its scene file: millimetres, and the MTL's Ke.
  const lw::Scene cb = lw::load_scene(lwtest::data_dir() / "cornell-box" / "cornell_box.obj");
  EXPECT_EQ(cb.surfaces.size(), 8u);
  expect_rgb_near(material(cb, "light").emission_lm_m2, {17, 12, 4}, 1e-5);
  EXPECT_NEAR(cb.input_area_m2, 1.9207e6, 100);  // mm²
}

TEST(BundledScenes, CornellBox) {
  const lw::Scene s = lw::load_scene(lwtest::cornell_scene());
  EXPECT_EQ(s.name, "cornell-box");
  EXPECT_EQ(s.surfaces.size(), 8u);
  EXPECT_EQ(s.materials.size(), 4u);
  expect_rgb_near(material(s, "white").diffuse, {0.725, 0.71, 0.68}, 1e-6);
  expect_rgb_near(material(s, "red").diffuse, {0.63, 0.065, 0.05}, 1e-6);
  expect_rgb_near(material(s, "green").diffuse, {0.14, 0.45, 0.091}, 1e-6);
  // The scene's exitance is π × the published radiance (17, 12, 4).
  expect_rgb_near(material(s, "light").emission_lm_m2, Rgb(17, 12, 4) * M_PI, 1e-5);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.views[0].eye_m, Vec3(0.278, 0.273, -0.8));
  ASSERT_EQ(s.grids.size(), 1u);
  EXPECT_EQ(s.grids[0].points.size(), 100u);
  EXPECT_EQ(s.meshing.max_edge_m, 0.05);
  EXPECT_EQ(s.dropped_degenerate, 0u);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(BundledScenes, OfficeReflectancesAreRealistic) {
  const lw::Scene s = lw::load_scene(lwtest::office_scene());
  EXPECT_EQ(s.name, "office");
  for (const auto &m : s.materials)
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(m.diffuse[c], 0) << m.name;
      EXPECT_LT(m.diffuse[c], 1) << m.name;
    }
  const double floor = lw::luminance_y(material(s, "floor").diffuse);
  const double wall = lw::luminance_y(material(s, "wall").diffuse);
  const double ceiling = lw::luminance_y(material(s, "ceiling").diffuse);
  EXPECT_GE(floor, 0.2);
  EXPECT_LE(floor, 0.3);
  EXPECT_GE(wall, 0.5);
  EXPECT_LE(wall, 0.7);
  EXPECT_NEAR(ceiling, 0.8, 0.05);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.views[0].name, "door");
  EXPECT_EQ(s.meshing.max_edge_m, 0.25);
}

// The office's surfaces against its drawing: 6 × 4 × 3 m, a 2.4 × 1.5 m window opening, a
// 0.9 × 2.1 m door, two 0.6 × 0.6 m luminaires, a 1.6 × 0.8 × 0.03 m desk top on four
// 0.05 × 0.05 × 0.72 m legs.
TEST(BundledScenes, OfficeSurfaceAreasMatchItsDimensions) {
  const lw::Scene s = lw::load_scene(lwtest::office_scene());
  const auto a = lwtest::input_area_by_surface(s);
  const std::map<std::string, double> want = {
      {"floor", 6 * 4},
      {"ceiling", 6 * 4 - 2 * 0.6 * 0.6},
      {"luminaire_1", 0.6 * 0.6},
      {"luminaire_2", 0.6 * 0.6},
      {"wall_south", 6 * 3},
      {"wall_north", 6 * 3},
      {"wall_east", 4 * 3 - 2.4 * 1.5},
      {"wall_west", 4 * 3 - 0.9 * 2.1},
      {"door", 0.9 * 2.1},
      {"desk", 2 * (1.6 * 0.8) + 2 * (1.6 * 0.03) + 2 * (0.8 * 0.03)},
      {"desk_legs", 4 * 4 * (0.05 * 0.72)},
  };
  ASSERT_EQ(a.size(), want.size());
  for (const auto &[name, area] : want) {
    ASSERT_TRUE(a.count(name)) << name;
    EXPECT_NEAR(a.at(name), area, 1e-9 * area) << name;
  }
}

}  // namespace
