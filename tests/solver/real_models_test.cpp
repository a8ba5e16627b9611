// Real models in the solve. The three real Honeybee models solve with a light per room that
// the test places: every room's work plane is lit; with the windows closed, a room with no
// light and no air boundary to a lit one stays dark (no leak through the back-to-back walls
// between rooms), and the office floor's air boundaries pass light to the neighbours.
// glTF, GLB and COLLADA files solve like the equivalent OBJ, and a georeferenced model
// 10⁶ m from the origin like the same model at the origin.
#include "lightwell/form_factors.h"
#include "lightwell/meshing.h"
#include "lightwell/radiosity.h"

#include "scene_builder.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>

namespace {

using namespace lw;
using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kModels = fs::path(LIGHTWELL_SOURCE_DIR) / "tests" / "models";

// Per surface name: (∫ B dA in lm, A in m²) of the photometric radiosity Y(B).
std::map<std::string, std::pair<double, double>> per_surface_radiosity(const test::Solved &r) {
  std::map<std::string, std::pair<double, double>> by;
  for (std::size_t i = 0; i < r.mesh.size(); ++i) {
    auto &[flux, area] = by[r.scene.surfaces[r.mesh[i].surface].name];
    flux += luminance_y(r.sol.radiosity[i]) * r.mesh[i].area_m2;
    area += r.mesh[i].area_m2;
  }
  return by;
}

// A room as the test sees it, from the model's own JSON (z up, metres).
struct Room {
  std::string id;
  std::vector<Vec3> probes;    // work-plane points: 0.8 m over the floor, 0.3 m inside its edges
  Vec3 light{0, 0, 0};         // 1.6 m over the floor, at the probe nearest the probes' centre
  std::set<std::string> air;   // rooms beyond its air boundaries
};

bool inside(const Eigen::Vector2d &p, const std::vector<Eigen::Vector2d> &poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < poly[j].x() + (p.y() - poly[j].y()) * (poly[i].x() - poly[j].x()) / (poly[i].y() - poly[j].y()))
      in = !in;
  return in;
}

double edge_distance(const Eigen::Vector2d &p, const std::vector<Eigen::Vector2d> &poly) {
  double d = 1e300;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d a = poly[j], ab = poly[i] - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    d = std::min(d, (a + t * ab - p).norm());
  }
  return d;
}

std::vector<Room> rooms_of(const json &model) {
  std::vector<Room> out;
  for (const auto &r : model.at("rooms")) {
    Room room;
    room.id = r.at("identifier");
    for (const auto &f : r.at("faces")) {
      if (f.at("face_type") == "AirBoundary") room.air.insert(f.at("boundary_condition").at("boundary_condition_objects").back());
      if (f.at("face_type") != "Floor") continue;
      std::vector<Eigen::Vector2d> poly;
      double z = 0;
      for (const auto &p : f.at("geometry").at("boundary")) {
        poly.push_back({p[0].get<double>(), p[1].get<double>()});
        z += p[2].get<double>() / double(f.at("geometry").at("boundary").size());
      }
      Eigen::Vector2d lo = poly[0], hi = poly[0];
      for (const auto &p : poly) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      for (double x = lo.x() + 0.25; x < hi.x(); x += 0.5)
        for (double y = lo.y() + 0.25; y < hi.y(); y += 0.5)
          if (inside({x, y}, poly) && edge_distance({x, y}, poly) >= 0.3) room.probes.push_back({x, y, z + 0.8});
    }
    if (room.probes.empty()) continue;
    Vec3 c(0, 0, 0);
    for (const Vec3 &p : room.probes) c += p / double(room.probes.size());
    Vec3 best = room.probes[0];
    for (const Vec3 &p : room.probes)
      if ((p - c).norm() < (best - c).norm()) best = p;
    room.light = best + Vec3(0, 0, 0.8);
    out.push_back(std::move(room));
  }
  return out;
}

struct Lit {
  std::vector<Room> rooms;
  std::map<std::string, GridResult> grids;  // by room
};

// Solves `model` with a 1000 lm isotropic light in each room that `lit` accepts.
Lit solve_model(const std::string &model, bool windows_closed, const std::function<bool(const Room &)> &lit,
                SolveMethod method = SolveMethod::Hierarchical) {
  std::ifstream in(kModels / model);
  const json doc = json::parse(in);
  Lit out;
  out.rooms = rooms_of(doc);
  json scene = {{"up", "z"},
                {"geometry", json::array({{{"file", (kModels / model).string()},
                                           {"apertures", windows_closed ? "closed" : "open"}}})},
                {"meshing", {{"max_edge_m", 1.0}}}};
  scene["lights"] = json::array();
  scene["grids"] = json::array();
  for (const Room &r : out.rooms) {
    if (lit(r))
      scene["lights"].push_back({{"name", r.id}, {"position_m", {r.light.x(), r.light.y(), r.light.z()}}, {"flux_lm", 1000}});
    json pts = json::array();
    for (const Vec3 &p : r.probes) pts.push_back({p.x(), p.y(), p.z()});
    scene["grids"].push_back({{"name", r.id}, {"points", pts}, {"normal", {0, 0, 1}}});
  }
  lwtest::TempDir dir;
  const Scene s = load_scene(dir.write("scene.json", scene.dump()));
  EXPECT_FALSE(s.lights.empty());
  test::Solved solved = test::solve(s, test::settings(method, 1e-4));
  FormFactors ff(solved.mesh, *solved.rays, FormFactorSettings{});
  for (const Grid &g : solved.scene.grids)
    out.grids[g.name] = grid_illuminance(solved.scene, g, solved.mesh, *solved.rays, ff, solved.sol);
  return out;
}

TEST(HoneybeeSolve, EveryRoomIsLit) {
  for (const char *model :
       {"single_family_home.hbjson", "model_complete_office_floor.hbjson", "model_radiance_grid_views.hbjson"}) {
    const Lit r = solve_model(model, false, [](const Room &) { return true; });
    ASSERT_FALSE(r.rooms.empty()) << model;
    for (const Room &room : r.rooms) {
      const GridResult &g = r.grids.at(room.id);
      EXPECT_GT(g.e_avg_lx, 2.0) << model << " " << room.id;
      EXPECT_GT(g.e_min_lx, 0.0) << model << " " << room.id;
    }
  }
}

// A lamp 1.5 m outside a window of the grid-views model lights the room behind it through
// the pane: each work-plane point's direct light is the open window's times the generic
// exterior glass's 0.64 × the clear-glass angular factor of the ray's incidence on the pane
// (exact: one ray per point), the room's mean light about 0.64 of the open window's, and
// with the window closed the room stays dark.
TEST(HoneybeeSolve, AWindowPassesLightThroughItsPane) {
  const std::string model = "model_radiance_grid_views.hbjson";
  std::ifstream in(kModels / model);
  const json doc = json::parse(in);
  std::string room_id;
  Vec3 light(0, 0, 0), n(0, 0, 0);
  for (const auto &r : doc.at("rooms")) {
    for (const auto &f : r.at("faces"))
      if (f.contains("apertures") && room_id.empty()) {
        const auto &b = f.at("apertures")[0].at("geometry").at("boundary");
        std::vector<Vec3> pts;
        for (const auto &p : b) pts.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
        Vec3 c(0, 0, 0);
        for (std::size_t i = 0; i < pts.size(); ++i) {
          n += pts[i].cross(pts[(i + 1) % pts.size()]);  // Newell: Honeybee's normal points out
          c += pts[i] / double(pts.size());
        }
        n.normalize();
        light = c + 1.5 * n;
        room_id = r.at("identifier");
      }
  }
  ASSERT_FALSE(room_id.empty());
  const auto rooms = rooms_of(doc);
  const auto room = std::find_if(rooms.begin(), rooms.end(), [&](const Room &r) { return r.id == room_id; });
  ASSERT_NE(room, rooms.end());
  auto solve = [&](const char *apertures) {
    json pts = json::array();
    for (const Vec3 &p : room->probes) pts.push_back({p.x(), p.y(), p.z()});
    const json scene = {{"up", "z"},
                        {"geometry", json::array({{{"file", (kModels / model).string()}, {"apertures", apertures}}})},
                        {"meshing", {{"max_edge_m", 1.0}}},
                        {"lights", json::array({{{"name", "lamp"}, {"position_m", {light.x(), light.y(), light.z()}},
                                                 {"flux_lm", 1000}}})},
                        {"grids", json::array({{{"name", "room"}, {"points", pts}, {"normal", {0, 0, 1}}}})}};
    lwtest::TempDir dir;
    test::Solved solved = test::solve(load_scene(dir.write("scene.json", scene.dump())),
                                      test::settings(SolveMethod::Hierarchical, 1e-4));
    FormFactors ff(solved.mesh, *solved.rays, FormFactorSettings{});
    return grid_illuminance(solved.scene, solved.scene.grids[0], solved.mesh, *solved.rays, ff, solved.sol);
  };
  const GridResult open = solve("open"), glazed = solve("glazed"), closed = solve("closed");
  ASSERT_GT(open.e_avg_lx, 1.0);
  // Closed, the hierarchical solve's cluster links leave 1.3·10⁻⁶ lx, 10⁻⁶ of the open (as for the walls
  // between rooms, NoLeakBetweenRoomsWithoutAnOpening).
  EXPECT_LE(closed.e_max_lx, 1e-5 * open.e_avg_lx);
  std::printf("window: open %.4g lx, glazed %.4g lx (ratio %.4f), closed max %.3g lx\n", open.e_avg_lx,
              glazed.e_avg_lx, glazed.e_avg_lx / open.e_avg_lx, closed.e_max_lx);
  int direct = 0;
  for (std::size_t i = 0; i < open.points.size(); ++i) {
    const PointIlluminance &o = open.points[i], &g = glazed.points[i];
    if (!(o.direct_lx > 0)) {
      EXPECT_EQ(g.direct_lx, 0.0);
      continue;
    }
    ++direct;
    const Vec3 d = (o.position_m - light).normalized();
    const double want = 0.64 * clear_glass_angular_factor(d.dot(n));
    EXPECT_NEAR(g.direct_lx / o.direct_lx, want, 1e-3 * want) << "point " << i;
  }
  EXPECT_GT(direct, 5);
  EXPECT_GT(glazed.e_avg_lx / open.e_avg_lx, 0.55);
  EXPECT_LT(glazed.e_avg_lx / open.e_avg_lx, 0.645);
}

// Rooms reachable from the lit ones through air boundaries.
std::set<std::string> reachable(const std::vector<Room> &rooms, std::set<std::string> from) {
  for (bool grew = true; grew;) {
    grew = false;
    for (const Room &r : rooms)
      if (from.count(r.id))
        for (const auto &n : r.air) grew |= from.insert(n).second;
  }
  return from;
}

// Every other room lit, windows closed, so that light could reach a dark room only through
// its walls. The dense solve gives exactly 0 lx behind the two rooms' clean walls, and at most
// 2.4·10⁻⁸ lx (6·10⁻¹⁰ of the lit rooms' 44 lx) behind the house's (30° walls, concave rooms,
// corners welded at the model's 1 cm tolerance); the hierarchical solve's cluster links leave
// at most 1.3·10⁻⁶ lx (3·10⁻⁸). The bounds below are 10⁻⁸ and 10⁻⁶ of the lit rooms.
// The same two solves, in the lit rooms: the hierarchical one against the dense one at the
// same 1 m patches, point by point within 2 % and each room's Eavg within 1 %, as
// HierarchicalVsDense checks its scenes (hierarchical_test.cpp).
TEST(HoneybeeSolve, NoLeakBetweenRoomsWithoutAnOpening) {
  for (const char *model : {"single_family_home.hbjson", "model_radiance_grid_views.hbjson"}) {
    std::set<std::string> lit;
    {
      std::ifstream in(kModels / model);
      const auto rooms = rooms_of(json::parse(in));
      for (std::size_t i = 0; i < rooms.size(); i += 2) lit.insert(rooms[i].id);
    }
    std::map<SolveMethod, Lit> by_method;
    for (SolveMethod method : {SolveMethod::Hierarchical, SolveMethod::GaussSeidel}) {
      const Lit &r = by_method[method] =
          solve_model(model, true, [&](const Room &room) { return lit.count(room.id) > 0; }, method);
      const auto bright = reachable(r.rooms, lit);
      double lit_mean = 0;
      for (const Room &room : r.rooms)
        if (bright.count(room.id)) lit_mean = std::max(lit_mean, r.grids.at(room.id).e_avg_lx);
      const bool clean = std::string(model) == "model_radiance_grid_views.hbjson";
      const double allowed = (method == SolveMethod::GaussSeidel ? (clean ? 0.0 : 1e-8) : 1e-6) * lit_mean;
      int dark = 0;
      for (const Room &room : r.rooms) {
        const GridResult &g = r.grids.at(room.id);
        if (bright.count(room.id)) {
          EXPECT_GT(g.e_min_lx, 0.0) << model << " " << room.id;
        } else {
          ++dark;
          EXPECT_LE(g.e_max_lx, allowed) << model << " " << method_name(method) << ": " << room.id
                                         << " has no light, yet receives some (lit rooms: " << lit_mean << " lx)";
        }
      }
      EXPECT_GT(dark, 0) << model << ": the test has no dark room";
    }
    const Lit &h = by_method.at(SolveMethod::Hierarchical), &d = by_method.at(SolveMethod::GaussSeidel);
    const auto bright = reachable(h.rooms, lit);
    double worst_point = 0, worst_eavg = 0;
    std::size_t points = 0;
    for (const Room &room : h.rooms) {
      if (!bright.count(room.id)) continue;
      const GridResult &a = h.grids.at(room.id), &b = d.grids.at(room.id);
      worst_eavg = std::max(worst_eavg, std::abs(a.e_avg_lx / b.e_avg_lx - 1));
      for (std::size_t k = 0; k < a.points.size(); ++k, ++points)
        worst_point = std::max(worst_point, std::abs(a.points[k].total_lx() / b.points[k].total_lx() - 1));
    }
    std::printf("%s: hierarchical against dense over %zu points: worst point %.3f %%, worst Eavg %.3f %%\n", model,
                points, 100 * worst_point, 100 * worst_eavg);
    EXPECT_GE(points, 100u) << model;
    EXPECT_LT(worst_point, 0.02) << model << ": grid illuminance, worst point";
    EXPECT_LT(worst_eavg, 0.01) << model << ": Eavg, worst room";
  }
}

TEST(HoneybeeSolve, AirBoundariesPassLight) {
  const std::string model = "model_complete_office_floor.hbjson";
  std::ifstream in(kModels / model);
  const auto rooms = rooms_of(json::parse(in));
  ASSERT_FALSE(rooms.at(0).air.empty());
  const std::string one = rooms[0].id;
  const Lit r = solve_model(model, true, [&](const Room &room) { return room.id == one; });
  for (const Room &room : r.rooms)
    if (rooms[0].air.count(room.id)) {
      EXPECT_GT(r.grids.at(room.id).e_avg_lx, 0.05) << room.id << " beside the lit " << one;
      EXPECT_GT(r.grids.at(room.id).e_max_lx, 0.0) << room.id;
    }
}


// glTF, GLB and COLLADA copies of one room (tests/meshing/assimp, make_fixtures.py: nested
// node transforms; the DAE in centimetres and z up) solve like the equivalent OBJ: the same
// surfaces with the same mean radiosity: within 2·10⁻⁴, the Monte Carlo noise of a mesh whose
// input triangles differ (the glTF's triangles against the OBJ's quads).
TEST(ImportedModels, SolveLikeTheEquivalentObj) {
  const fs::path dir = fs::path(LIGHTWELL_SOURCE_DIR) / "tests" / "meshing" / "assimp";
  auto solve_file = [&](const std::string &file) {
    lwtest::TempDir tmp;
    json scene = {{"geometry", json::array({{{"file", (dir / file).string()}}})}, {"meshing", {{"max_edge_m", 0.5}}}};
    if (file != "box.obj") scene["geometry"][0]["emission_scale_lm_m2"] = 100;
    const Scene s = load_scene(tmp.write("scene.json", scene.dump()));
    test::Solved r = test::solve(s, test::settings(SolveMethod::GaussSeidel, 1e-8));
    return per_surface_radiosity(r);
  };
  const auto want = solve_file("box.obj");
  ASSERT_EQ(want.size(), 2u);
  EXPECT_GT(want.at("room").first, 0);
  for (const char *file : {"box.gltf", "box.glb", "box.dae"}) {
    const auto got = solve_file(file);
    ASSERT_EQ(got.size(), want.size()) << file;
    for (const auto &[name, fa] : want) {
      ASSERT_TRUE(got.count(name)) << file << " has no surface " << name;
      EXPECT_NEAR(got.at(name).second, fa.second, 1e-6 * fa.second) << file << " " << name << " area";
      const double b_want = fa.first / fa.second, b_got = got.at(name).first / got.at(name).second;
      EXPECT_NEAR(b_got, b_want, 2e-4 * b_want) << file << " " << name << " mean radiosity (lm/m²)";
    }
  }
}


// The Cornell Box moved 10⁵–10⁶ m out, as georeferenced models sit: the same radiosity per
// surface as at the origin (Embree's floats are relative to the scene's centre), within the
// Monte Carlo noise of a mesh that rounds differently there (0.5 %). In absolute floats a
// coordinate of 1.2·10⁶ m has an ulp of 0.125 m, and ε would have been 9 m.
TEST(MessyGeometry, FarFromTheOriginSolvesLikeAtTheOrigin) {
  auto per_surface = [](const Vec3 &offset_m) {
    Scene s = load_scene(lwtest::cornell_scene());
    for (auto &t : s.triangles)
      for (auto &p : t.p) p += offset_m;
    s.meshing.max_edge_m = 0.1;
    test::Solved r = test::solve(s, test::settings(SolveMethod::GaussSeidel, 1e-8));
    return per_surface_radiosity(r);
  };
  const auto here = per_surface(Vec3::Zero()), far = per_surface(Vec3(523456.7, 31.4, 1234567.8));
  ASSERT_EQ(here.size(), far.size());
  for (const auto &[name, fa] : here) {
    const double b0 = fa.first / fa.second, b1 = far.at(name).first / far.at(name).second;
    EXPECT_NEAR(b1, b0, 5e-3 * b0) << name << " (lm/m²)";
  }
}


// A closed 4 × 3 × 4 m room lit by a 1000 lm lamp, alone and on a ground plane 1,000 km
// across (its own 10⁶ m patches) 1 cm below its floor, outside it: the room's light stays in
// it (escaped flux under 1 lm, 0.1 % of the lamp's: the ground's size raises ε to its 1 mm
// cap, which opens the corners by that) and its work plane is as without it, within 0.5 %.
// Two guards made this fail before: the shadow-ray offset ε, then 64 float ulps of the
// scene's largest coordinate (3.8 m here, now of each ray end's own), and the tolerance under
// which a face counts as drawn on a later coplanar one and is cut away (10⁻⁶ of the scene's
// size: 1.4 m, which took the floor for a face drawn on the ground; now at most 1 mm).
// A ground 10,000 km across is refused, with its size: single-precision ray tests err by
// decimetres next to vertices millions of metres away.
TEST(MessyGeometry, AHugeGroundLeavesAClosedRoomAlone) {
  lwtest::TempDir dir;
  const std::string room = "usemtl wall\n"
                           "v 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nv 0 0 4\nv 4 0 4\nv 4 3 4\nv 0 3 4\n"
                           "f 1 5 6 2\nf 4 3 7 8\nf 1 2 3 4\nf 5 8 7 6\nf 1 4 8 5\nf 2 6 7 3\n";
  dir.write("room.obj", room);
  auto ground = [&](const std::string &half_m) {
    return room + "usemtl ground\nv -" + half_m + " -0.01 -" + half_m + "\nv -" + half_m + " -0.01 " + half_m +
           "\nv " + half_m + " -0.01 " + half_m + "\nv " + half_m + " -0.01 -" + half_m + "\nf 9 10 11 12\n";
  };
  dir.write("ground.obj", ground("5e5"));
  dir.write("earth.obj", ground("5e6"));
  auto solve = [&](const std::string &obj, double *escaped) {
    json scene = {{"geometry", json::array({{{"file", obj}}})},
                  {"materials", {{"wall", {{"diffuse", 0.5}}}, {"ground", {{"diffuse", 0.2}, {"max_edge_m", 1e6}}}}},
                  {"lights", json::array({{{"position_m", {2, 2.5, 2}}, {"flux_lm", 1000}}})},
                  {"grids", json::array({{{"name", "work plane"}, {"origin_m", {0.5, 0.8, 0.5}}, {"u_m", {3, 0, 0}},
                                          {"v_m", {0, 0, 3}}, {"counts", {4, 4}}, {"normal", {0, 1, 0}}}})},
                  {"meshing", {{"max_edge_m", 0.5}}}};
    const Scene s = load_scene(dir.write(obj + ".json", scene.dump()));
    test::Solved r = test::solve(s, test::settings(SolveMethod::GaussSeidel, 1e-8));
    *escaped = r.sol.energy.escaped_lm;
    FormFactors ff(r.mesh, *r.rays, FormFactorSettings{});
    return grid_illuminance(r.scene, r.scene.grids[0], r.mesh, *r.rays, ff, r.sol).e_avg_lx;
  };
  double alone_escaped = 0, ground_escaped = 0;
  const double alone = solve("room.obj", &alone_escaped), on_ground = solve("ground.obj", &ground_escaped);
  EXPECT_LT(alone_escaped, 0.1);
  EXPECT_LT(ground_escaped, 1.0) << "lm out of a closed room";
  EXPECT_NEAR(on_ground, alone, 0.005 * alone) << "the work plane's Eavg (lx)";
  try {
    double escaped = 0;
    solve("earth.obj", &escaped);
    ADD_FAILURE() << "a scene 14,000 km across was solved";
  } catch (const InputError &e) {
    EXPECT_NE(std::string(e.what()).find("/geometry: the scene is 14142 km across"), std::string::npos) << e.what();
  }
}

// A closed 4 × 3 × 2.5 m room lit inside, whose south wall (y = 0) stands 2 mm above the floor,
// as a modelling slip leaves it: light leaves through the crack and reaches a point outside,
// unless meshing.weld_m (5 mm) welds the wall's corners to the floor's and closes it.
TEST(MessyGeometry, WeldingClosesACrack) {
  lwtest::TempDir dir;
  dir.write("room.mtl", "newmtl white\nKd 0.5\n");
  dir.write("room.obj",
            "mtllib room.mtl\nusemtl white\n"
            "v 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nv 0 0 2.5\nv 4 0 2.5\nv 4 3 2.5\nv 0 3 2.5\n"
            "v 0 0 0.002\nv 4 0 0.002\n"
            "g floor\nf 1 2 3 4\ng ceiling\nf 5 8 7 6\n"
            "g south\nf 9 5 6 10\ng north\nf 3 7 8 4\ng west\nf 1 4 8 5\ng east\nf 2 6 7 3\n");
  auto outside_lx = [&](double weld_m) {
    json scene = {{"up", "z"},
                  {"geometry", json::array({{{"file", "room.obj"}}})},
                  {"lights", json::array({{{"position_m", {2, 1.5, 1.5}}, {"flux_lm", 1000}}})},
                  // Just outside the crack, facing it: only light through the crack reaches it.
                  {"grids", json::array({{{"name", "outside"}, {"points", json::array({{2, -0.05, 0.001}})},
                                          {"normal", {0, 1, 0}}}})},
                  {"meshing", {{"max_edge_m", 0.5}, {"weld_m", weld_m}}}};
    const Scene s = load_scene(dir.write("scene.json", scene.dump()));
    test::Solved r = test::solve(s, test::settings(SolveMethod::GaussSeidel, 1e-6));
    FormFactors ff(r.mesh, *r.rays, FormFactorSettings{});
    return grid_illuminance(r.scene, r.scene.grids[0], r.mesh, *r.rays, ff, r.sol).points[0].total_lx();
  };
  EXPECT_GT(outside_lx(0), 0.1);      // the crack lets light out
  EXPECT_EQ(outside_lx(0.005), 0.0);  // welded shut
}

}  // namespace
