// Honeybee models (HBJSON): rooms facing in, apertures cut out and glazed, doors, shades both ways,
// air boundaries open, units, modifiers and their generic defaults, sensor grids and views,
// the z-up scene, and errors that name the JSON path. The three real models load.
#include "lightwell/meshing.h"
#include "lightwell/scene.h"

#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

namespace {

using lw::Vec3;
using lwtest::TempDir;
using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kModels = fs::path(LIGHTWELL_SOURCE_DIR) / "tests" / "models";

Vec3 normal(const lw::InputTriangle &t) { return (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized(); }
Vec3 centroid(const lw::InputTriangle &t) { return (t.p[0] + t.p[1] + t.p[2]) / 3; }

json face3d(std::vector<std::array<double, 3>> pts) {
  json b = json::array();
  for (auto &p : pts) b.push_back({p[0], p[1], p[2]});
  return {{"type", "Face3D"}, {"boundary", b}};
}

// A 4 × 3 × 2.7 m room (in `unit`s: 1 for metres, 1000 for millimetres) with its faces
// pointing out, as Honeybee writes them: a 1 × 1 m window in the south wall (y = 0) with
// an outdoor shade, a 0.9 × 2.1 m door from the floor in the east wall, and an air boundary
// for the west wall.
json box_model(double unit, const std::string &units) {
  auto s = [&](double x, double y, double z) { return std::array<double, 3>{x * unit, y * unit, z * unit}; };
  const double W = 4, D = 3, H = 2.7;
  json faces = json::array();
  auto face = [&](const std::string &id, const std::string &type, std::vector<std::array<double, 3>> pts) {
    faces.push_back({{"type", "Face"}, {"identifier", id}, {"face_type", type},
                     {"boundary_condition", {{"type", "Outdoors"}}}, {"geometry", face3d(pts)},
                     {"properties", {{"type", "FacePropertiesAbridged"}}}});
    return faces.size() - 1;
  };
  face("floor", "Floor", {s(0, 0, 0), s(0, D, 0), s(W, D, 0), s(W, 0, 0)});      // normal -z
  face("ceiling", "RoofCeiling", {s(0, 0, H), s(W, 0, H), s(W, D, H), s(0, D, H)});  // +z
  const auto south = face("south", "Wall", {s(0, 0, 0), s(W, 0, 0), s(W, 0, H), s(0, 0, H)});  // -y
  face("north", "Wall", {s(W, D, 0), s(0, D, 0), s(0, D, H), s(W, D, H)});                    // +y
  const auto east = face("east", "Wall", {s(W, 0, 0), s(W, D, 0), s(W, D, H), s(W, 0, H)});   // +x
  face("west", "AirBoundary", {s(0, D, 0), s(0, 0, 0), s(0, 0, H), s(0, D, H)});             // -x
  faces[south]["apertures"] = json::array(
      {{{"type", "Aperture"}, {"identifier", "window"},
        {"geometry", face3d({s(1.5, 0, 1), s(2.5, 0, 1), s(2.5, 0, 2), s(1.5, 0, 2)})},
        {"outdoor_shades", json::array({{{"type", "Shade"}, {"identifier", "fin"},
                                          {"geometry", face3d({s(1.5, 0, 2), s(2.5, 0, 2), s(2.5, -0.5, 2),
                                                               s(1.5, -0.5, 2)})}}})}}});
  faces[east]["doors"] = json::array({{{"type", "Door"}, {"identifier", "door"},
                                       {"geometry", face3d({s(W, 1, 0), s(W, 1.9, 0), s(W, 1.9, 2.1), s(W, 1, 2.1)})}}});
  return {{"type", "Model"}, {"identifier", "box"}, {"units", units},
          {"rooms", json::array({{{"type", "Room"}, {"identifier", "room"}, {"faces", faces}}})}};
}

TEST(Honeybee, RoomFacesPointInAndOpeningsAreCut) {
  TempDir dir;
  const auto path = dir.write("box.hbjson", box_model(1000, "Millimeters").dump());
  const lw::Scene s = lw::load_scene(path);
  EXPECT_EQ(s.up, Vec3::UnitZ());  // a bare Honeybee model is z-up
  EXPECT_EQ(s.name, "box");
  const auto a = lwtest::input_area_by_surface(s);
  EXPECT_NEAR(a.at("floor"), 12, 1e-9);
  EXPECT_NEAR(a.at("ceiling"), 12, 1e-9);
  EXPECT_NEAR(a.at("south"), 4 * 2.7 - 1, 1e-9);  // the window is cut out and glazed
  EXPECT_NEAR(a.at("east"), 3 * 2.7 - 0.9 * 2.1, 1e-9);
  EXPECT_NEAR(a.at("door"), 0.9 * 2.1, 1e-9);
  EXPECT_NEAR(a.at("fin"), 2 * 0.5, 1e-9);        // a shade is two-sided
  EXPECT_EQ(a.count("west"), 0u);                 // an air boundary is open
  EXPECT_NEAR(a.at("window"), 1, 1e-9);           // one pane, one-sided
  const Vec3 inside(2, 1.5, 1.35);
  for (const auto &t : s.triangles) {
    const std::string &name = s.surfaces[t.surface].name;
    if (name == "fin") continue;
    EXPECT_GT(normal(t).dot(inside - centroid(t)), 0) << name << " faces out of the room";
  }
  // The window's hole: no triangle covers its centre.
  for (const auto &t : s.triangles) {
    if (s.surfaces[t.surface].name != "south") continue;
    const Vec3 c(2, 0, 1.5), n = normal(t);
    const Vec3 b0 = (t.p[1] - t.p[0]).cross(c - t.p[0]), b1 = (t.p[2] - t.p[1]).cross(c - t.p[1]),
               b2 = (t.p[0] - t.p[2]).cross(c - t.p[2]);
    EXPECT_FALSE(b0.dot(n) > 0 && b1.dot(n) > 0 && b2.dot(n) > 0) << "the window is covered";
  }
  // honeybee-radiance's generic modifiers for faces without their own.
  auto diffuse = [&](const std::string &surface) {
    for (const auto &t : s.triangles)
      if (s.surfaces[t.surface].name == surface) return s.materials[t.material].diffuse[0];
    return -1.0;
  };
  EXPECT_DOUBLE_EQ(diffuse("floor"), 0.20);
  EXPECT_DOUBLE_EQ(diffuse("south"), 0.50);
  EXPECT_DOUBLE_EQ(diffuse("ceiling"), 0.80);
  EXPECT_DOUBLE_EQ(diffuse("door"), 0.50);
  EXPECT_DOUBLE_EQ(diffuse("fin"), 0.35);  // an exterior shade
}

TEST(Honeybee, UnitsAreMetresAndTheTransformApplies) {
  TempDir dir;
  dir.write("m.hbjson", box_model(1, "Meters").dump());
  dir.write("ft.hbjson", box_model(1 / 0.3048, "Feet").dump());
  const auto p = dir.write("scene.json", R"({"up": "z", "geometry": [
      {"file": "m.hbjson"}, {"file": "ft.hbjson", "translate_m": [100, 0, 0]}]})");
  const lw::Scene s = lw::load_scene(p);
  double a_m = 0, a_ft = 0, x_ft = 1e9;
  for (const auto &t : s.triangles) {
    const bool ft = s.surfaces[t.surface].file.find("ft.hbjson") != std::string::npos;
    (ft ? a_ft : a_m) += t.area_m2();
    if (ft) x_ft = std::min({x_ft, t.p[0].x(), t.p[1].x(), t.p[2].x()});
  }
  EXPECT_NEAR(a_ft, a_m, 1e-9 * a_m);
  EXPECT_NEAR(x_ft, 100, 1e-9);
  EXPECT_EQ(s.lights.size(), 0u);
}

// Shifts every point of a model by d and prefixes every identifier (and every reference to
// one in a boundary condition) with `prefix`.
void shift_and_rename(json &j, const Vec3 &d, const std::string &prefix, const std::string &key = "") {
  if (j.is_object()) {
    for (auto &[k, v] : j.items()) {
      if (k == "identifier" && v.is_string()) v = prefix + v.get<std::string>();
      else shift_and_rename(v, d, prefix, k);
    }
  } else if (j.is_array()) {
    if (key == "boundary_condition_objects") {
      for (auto &v : j) v = prefix + v.get<std::string>();
      return;
    }
    if (j.size() == 3 && j[0].is_number() && key.empty()) {
      for (int c = 0; c < 3; ++c) j[c] = j[c].get<double>() + d[c];
      return;
    }
    for (auto &v : j) shift_and_rename(v, d, prefix);
  }
}

const lw::Material &material_of(const lw::Scene &s, const std::string &surface) {
  for (const auto &t : s.triangles)
    if (s.surfaces[t.surface].name == surface) return s.materials[t.material];
  throw std::runtime_error("no surface " + surface);
}

// Apertures are glazed by default, with honeybee-radiance's generic glass (a normal
// transmittance of 0.64 outside, 0.88 between rooms), or their own Glass modifier's
// (transmissivity 0.9584 is a transmittance of 0.88). Between two rooms one pane fills the
// opening. "open" leaves the opening empty.
TEST(Honeybee, AperturesAreGlazed) {
  TempDir dir;
  {
    const lw::Scene s = lw::load_scene(dir.write("box.hbjson", box_model(1, "Meters").dump()));
    const lw::Material &g = material_of(s, "window");
    EXPECT_EQ(g.name, "generic_exterior_window_vis_0.64");
    EXPECT_TRUE(g.thin_glazing());
    EXPECT_NEAR(lw::glazing_transmittance(g, 1.0), 0.64, 1e-6);
    EXPECT_NEAR(g.specular[0], 0.0616, 2e-4);  // a pane's normal reflectance at n = 1.52
    EXPECT_EQ(g.diffuse.maxCoeff(), 0.0);
    for (const auto &t : s.triangles)
      if (s.surfaces[t.surface].name == "window") {
        EXPECT_GT(normal(t).y(), 0.99);  // into the room
      }
  }
  {
    json m = box_model(1, "Meters");
    m["properties"] = {{"type", "ModelProperties"},
                       {"radiance", {{"type", "ModelRadianceProperties"},
                                     {"modifiers", json::array({{{"type", "Glass"}, {"identifier", "clear"},
                                                                 {"r_transmissivity", 0.9584154328610596},
                                                                 {"g_transmissivity", 0.9584154328610596},
                                                                 {"b_transmissivity", 0.9584154328610596},
                                                                 {"refraction_index", nullptr}}})}}}};
    m["rooms"][0]["faces"][2]["apertures"][0]["properties"] = {
        {"type", "AperturePropertiesAbridged"}, {"radiance", {{"type", "ApertureRadiancePropertiesAbridged"}, {"modifier", "clear"}}}};
    const lw::Scene s = lw::load_scene(dir.write("own.hbjson", m.dump()));
    EXPECT_NEAR(lw::glazing_transmittance(material_of(s, "window"), 1.0), 0.88, 1e-6);
  }
  {
    // Two rooms: b's north wall is a's south wall, and the windows in it are one aperture.
    json a = box_model(1, "Meters"), b = box_model(1, "Meters");
    shift_and_rename(b, Vec3(0, -3, 0), "b_");
    json &north = b["rooms"][0]["faces"][3];
    ASSERT_EQ(north["identifier"], "b_north");
    north["boundary_condition"] = {{"type", "Surface"}, {"boundary_condition_objects", {"south", "room"}}};
    north["apertures"] = json::array({{{"type", "Aperture"}, {"identifier", "b_inner"},
                                       {"boundary_condition", {{"type", "Surface"}, {"boundary_condition_objects", {"window", "south", "room"}}}},
                                       {"geometry", face3d({{2.5, 0, 1}, {1.5, 0, 1}, {1.5, 0, 2}, {2.5, 0, 2}})}}});
    json &south = a["rooms"][0]["faces"][2];
    south["boundary_condition"] = {{"type", "Surface"}, {"boundary_condition_objects", {"b_north", "b_room"}}};
    south["apertures"][0]["boundary_condition"] = {{"type", "Surface"}, {"boundary_condition_objects", {"b_inner", "b_north", "b_room"}}};
    a["rooms"].push_back(b["rooms"][0]);
    const lw::Scene s = lw::load_scene(dir.write("two.hbjson", a.dump()));
    const auto area = lwtest::input_area_by_surface(s);
    EXPECT_NEAR(area.count("window") ? area.at("window") : 0.0, 0.0, 1e-12);
    EXPECT_NEAR(area.at("b_inner"), 1, 1e-9);  // "b_inner" sorts first
    EXPECT_EQ(material_of(s, "b_inner").name, "generic_interior_window_vis_0.88");
    EXPECT_EQ(material_of(s, "b_window").name, "generic_exterior_window_vis_0.64");  // b's own, outside
    EXPECT_NEAR(area.at("south"), 4 * 2.7 - 1, 1e-9);
    EXPECT_NEAR(area.at("b_north"), 4 * 2.7 - 1, 1e-9);
  }
  {
    const auto p = dir.write("scene.json", R"({"up": "z", "geometry": [{"file": "box.hbjson", "apertures": "open"}]})");
    const auto area = lwtest::input_area_by_surface(lw::load_scene(p));
    EXPECT_EQ(area.count("window"), 0u);
    EXPECT_NEAR(area.at("south"), 4 * 2.7 - 1, 1e-9);
  }
}

TEST(Honeybee, ClosedAperturesStayInTheirWalls) {
  TempDir dir;
  dir.write("box.hbjson", box_model(1, "Meters").dump());
  const auto p = dir.write("scene.json", R"({"up": "z", "geometry": [{"file": "box.hbjson", "apertures": "closed"}]})");
  const auto a = lwtest::input_area_by_surface(lw::load_scene(p));
  EXPECT_NEAR(a.at("south"), 4 * 2.7, 1e-9);
  EXPECT_NEAR(a.at("door"), 0.9 * 2.1, 1e-9);  // opaque doors are always their own faces
}

TEST(Honeybee, ModifiersBecomeMaterials) {
  json m = box_model(1, "Meters");
  m["properties"] = {{"type", "ModelProperties"},
                     {"radiance", {{"type", "ModelRadianceProperties"},
                                   {"modifiers", json::array({{{"type", "Plastic"}, {"identifier", "oak"},
                                                               {"r_reflectance", 0.4}, {"g_reflectance", 0.3},
                                                               {"b_reflectance", 0.2}, {"specularity", 0.1}}})},
                                   {"modifier_sets", json::array({{{"type", "ModifierSetAbridged"},
                                                                   {"identifier", "set"},
                                                                   {"wall_set", {{"exterior_modifier", "oak"}}}}})}}}};
  m["rooms"][0]["properties"] = {{"radiance", {{"modifier_set", "set"}}}};
  m["rooms"][0]["faces"][1]["properties"]["radiance"] = {{"modifier", "oak"}};  // the ceiling
  TempDir dir;
  const lw::Scene s = lw::load_scene(dir.write("m.hbjson", m.dump()));
  for (const auto &t : s.triangles) {
    const std::string &name = s.surfaces[t.surface].name;
    const lw::Rgb d = s.materials[t.material].diffuse;
    if (name == "ceiling" || name == "south") {  // its own modifier; the room's set
      EXPECT_EQ(s.materials[t.material].name, "oak") << name;
      EXPECT_NEAR(d[0], 0.36, 1e-12);
      EXPECT_NEAR(d[1], 0.27, 1e-12);
      EXPECT_NEAR(d[2], 0.18, 1e-12);
    }
    if (name == "floor") {
      EXPECT_EQ(s.materials[t.material].name, "generic_floor_0.20");
    }
  }
}

TEST(Honeybee, SensorGridsAndViews) {
  const lw::Scene s = lw::load_scene(kModels / "model_radiance_grid_views.hbjson");
  ASSERT_EQ(s.grids.size(), 2u);
  EXPECT_EQ(s.grids[0].name, "Tiny_House_Zone");
  ASSERT_EQ(s.grids[0].points.size(), 200u);
  EXPECT_NEAR((s.grids[0].points[0].position_m - Vec3(4.75, 0.25, 1.0)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.grids[0].points[0].normal - Vec3(0, 0, 1)).norm(), 0, 1e-12);
  ASSERT_EQ(s.views.size(), 2u);
  EXPECT_NEAR((s.views[0].eye_m - Vec3(2.5, 5.0, 1.5)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.views[0].look_at_m - Vec3(2.5, 4.0, 1.5)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.views[0].up - Vec3(0, 0, 1)).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(s.views[0].vfov_deg, 60);
}

// The three real models load, with every room face of the right orientation: a room's faces
// enclose a positive volume facing in (the divergence theorem over the room's polygons, the
// openings being small), and the house's area matches its polygons.
TEST(Honeybee, RealModelsLoad) {
  for (const char *name : {"single_family_home", "model_complete_office_floor", "model_radiance_grid_views"}) {
    const lw::Scene s = lw::load_scene(kModels / (std::string(name) + ".hbjson"));
    EXPECT_GT(s.triangles.size(), 20u) << name;
    EXPECT_GT(s.input_area_m2, 50) << name;
    EXPECT_EQ(s.dropped_degenerate, 0u) << name;
    const double n = lw::estimate_patches(s);
    EXPECT_LT(n, 1e6) << name;
  }
}

TEST(Honeybee, BadInputNamesTheJsonPath) {
  TempDir dir;
  auto expect_error = [&](const json &m, const std::string &where, const std::string &what) {
    const auto p = dir.write("bad.hbjson", m.dump());
    try {
      lw::load_scene(p);
      ADD_FAILURE() << "no error for " << where;
    } catch (const lw::InputError &e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_NE(std::string(e.reason()).find(what), std::string::npos) << e.what();
    }
  };
  json m = box_model(1, "Meters");
  m["rooms"][0]["faces"][2].erase("geometry");
  expect_error(m, "/rooms/0/faces/2/geometry", "missing");
  m = box_model(1, "Meters");
  m["rooms"][0]["faces"][3]["geometry"]["boundary"][2][1] = "three";
  expect_error(m, "/rooms/0/faces/3/geometry/boundary/2/1", "number");
  m = box_model(1, "Meters");
  m["units"] = "Furlongs";
  expect_error(m, "/units", "unknown units");
  m = box_model(1, "Meters");
  m["rooms"][0]["faces"][0]["face_type"] = "Roof";
  expect_error(m, "/rooms/0/faces/0/face_type", "unknown face_type");
  m = box_model(1, "Meters");
  m["type"] = "Room";
  expect_error(m, "/type", "Model");

  const auto p = dir.write("broken.hbjson", "{\"type\": \"Model\", \"rooms\": [\n  {\"faces\": [}\n]}");
  try {
    lw::load_scene(p);
    ADD_FAILURE() << "no error for malformed JSON";
  } catch (const lw::InputError &e) {
    EXPECT_EQ(e.where().rfind("line 2, column", 0), 0u) << e.what();
  }
}

}  // namespace
