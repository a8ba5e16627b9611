// lightwell._lightwell: the C++ libraries under the Python package (python/lightwell). Scenes,
// patches and solutions are held by shared pointers; their arrays are read-only numpy views
// of the C++ vectors, kept alive by the object they came from. Meshing, solving and rendering
// release the GIL. The Python layer (lightwell/__init__.py) adds keyword defaults, tqdm,
// warnings, pandas and the batch.
#include "bindings.h"

#include "lightwell/progress.h"
#include "lightwell/solver.h"

#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <tbb/global_control.h>

#include <cmath>
#include <mutex>
#include <optional>

namespace lw::py_bindings {

// ---- progress ------------------------------------------------------------------------------

struct ProgressScope::State {
  py::object callback;
  std::mutex mutex;
  bool failed = false;
  std::optional<py::error_already_set> error;
};

ProgressScope::ProgressScope(py::object callback) : state_(std::make_shared<State>()) {
  if (callback.is_none()) return;
  state_->callback = std::move(callback);
  std::weak_ptr<State> weak = state_;
  Progress::set_observer([weak](const std::string &stage, double fraction, double elapsed_s, bool done) {
    const auto s = weak.lock();
    if (!s) return;
    {
      std::lock_guard<std::mutex> lock(s->mutex);
      if (s->failed) return;
    }
    py::gil_scoped_acquire gil;
    try {
      s->callback(stage, fraction, elapsed_s, done);
    } catch (py::error_already_set &e) {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->failed = true;
      if (!s->error) s->error.emplace(std::move(e));
    }
  });
}

ProgressScope::~ProgressScope() {
  if (state_->callback) Progress::set_observer(nullptr);
  py::gil_scoped_acquire gil;  // the callback is a Python object
  state_->error.reset();
  state_->callback = py::object();
}

void ProgressScope::rethrow() {
  Progress::set_observer(nullptr);
  if (state_->error) {
    py::error_already_set e = std::move(*state_->error);
    state_->error.reset();
    throw e;
  }
}

namespace {

// ---- scenes --------------------------------------------------------------------------------

using ScenePtr = std::shared_ptr<Scene>;

std::vector<MeshArrays> mesh_arrays(const py::list &meshes) {
  std::vector<MeshArrays> out;
  for (const py::handle item : meshes) {
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    MeshArrays m;
    const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["vertices_m"]);
    const auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(d["faces"]);
    if (!v || v.ndim() != 2 || v.shape(1) != 3) throw py::value_error("vertices_m must be an N×3 array of floats (m)");
    if (!f || f.ndim() != 2 || f.shape(1) != 3) throw py::value_error("faces must be an M×3 array of vertex indices");
    m.vertices_m.resize(std::size_t(v.shape(0)));
    for (py::ssize_t i = 0; i < v.shape(0); ++i) m.vertices_m[std::size_t(i)] = Vec3(v.at(i, 0), v.at(i, 1), v.at(i, 2));
    m.faces.resize(std::size_t(f.shape(0)));
    for (py::ssize_t i = 0; i < f.shape(0); ++i) m.faces[std::size_t(i)] = {f.at(i, 0), f.at(i, 1), f.at(i, 2)};
    if (d.contains("face_material") && !d["face_material"].is_none()) {
      const auto fm = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(d["face_material"]);
      if (!fm || fm.ndim() != 1) throw py::value_error("face_material must be a vector of material indices");
      m.face_material.assign(fm.data(), fm.data() + fm.shape(0));
      m.material_names = d["material_names"].cast<std::vector<std::string>>();
    }
    out.push_back(std::move(m));
  }
  return out;
}

template <typename Items>
py::list names_of(const Items &items) {
  py::list l;
  for (const auto &i : items) l.append(i.name);
  return l;
}

void bind_scene(py::module_ &m) {
  py::class_<Scene, ScenePtr>(m, "Scene", "A loaded scene: geometry (m), materials, lights, grids, views, settings.")
      .def_readonly("name", &Scene::name)
      .def_property_readonly("source", [](const Scene &s) { return s.source.string(); }, "The scene file, or the name a document was given.")
      .def_property_readonly("up", [](const Scene &s) { return std::vector<double>{s.up.x(), s.up.y(), s.up.z()}; })
      .def_property_readonly("materials", [](const Scene &s) { return names_of(s.materials); })
      .def_property_readonly("surfaces", [](const Scene &s) { return names_of(s.surfaces); })
      .def_property_readonly("grids", [](const Scene &s) { return names_of(s.grids); })
      .def_property_readonly("views", [](const Scene &s) { return names_of(s.views); })
      .def_property_readonly("lights", [](const Scene &s) { return names_of(s.lights); })
      .def_property_readonly("triangles", [](const Scene &s) { return s.triangles.size(); }, "Input triangles kept.")
      .def_readonly("input_area_m2", &Scene::input_area_m2)
      .def_readonly("dropped_degenerate", &Scene::dropped_degenerate)
      .def_readonly("warnings", &Scene::warnings)
      .def_property_readonly("max_edge_m", [](const Scene &s) { return s.meshing.max_edge_m; },
                             "The scene's maximum patch edge (m).")
      .def_property_readonly("has_sky", [](const Scene &s) { return s.sky.has_value(); })
      .def("__repr__", [](const Scene &s) {
        return "<lightwell.Scene '" + s.name + "': " + std::to_string(s.triangles.size()) + " triangles, " +
               std::to_string(s.materials.size()) + " materials, " + std::to_string(s.lights.size()) + " lights, " +
               std::to_string(s.grids.size()) + " grids>";
      });

  m.def("load", [](const std::filesystem::path &path) {
        py::gil_scoped_release nogil;
        return std::make_shared<Scene>(load_scene(path));
      },
      py::arg("path"), "Reads a scene file (.json) or a model file as a scene. Raises InputError.");
  m.def("parse_scene", [](const std::string &text, const std::filesystem::path &path, const py::list &meshes) {
        std::vector<MeshArrays> arrays = mesh_arrays(meshes);
        py::gil_scoped_release nogil;
        return std::make_shared<Scene>(parse_scene(text, path, arrays));
      },
      py::arg("text"), py::arg("path"), py::arg("meshes") = py::list(),
      "A scene document's JSON text; `path` names it and starts its relative paths; `meshes` are the "
      "in-memory meshes its geometry entries name by {\"mesh\": index}.");
}

// ---- patches -------------------------------------------------------------------------------

// The scene with its maximum patch edge replaced (m), as the command line's --max-edge does.
Scene with_max_edge(const Scene &scene, std::optional<double> max_edge_m) {
  Scene s = scene;
  if (max_edge_m) {
    if (!(*max_edge_m > 0) || !std::isfinite(*max_edge_m)) throw py::value_error("max_edge_m must be a positive length (m)");
    s.meshing.max_edge_m = *max_edge_m;
  }
  return s;
}

void bind_patches(py::module_ &m) {
  static_assert(std::is_standard_layout_v<Patch>, "Patch fields are viewed by offset");
  using P = Patches;
  const auto field = [](auto member, std::size_t columns, auto tag) {
    using T = decltype(tag);
    return [member, columns](py::object self) {
      const P &p = self.cast<const P &>();
      const std::vector<Patch> &v = p.mesh->patches();
      const char *base = v.empty() ? nullptr : reinterpret_cast<const char *>(&(v[0].*member));
      return view<T>(base, v.size(), sizeof(Patch), columns, self);
    };
  };
  py::class_<P, std::shared_ptr<P>>(m, "Patches", "The patch mesh: triangles of at most max_edge_m (m).")
      .def("__len__", [](const P &p) { return p.mesh->size(); })
      .def_property_readonly("faces", field(&Patch::vertex, 3, int{}), "F×3 vertex indices (int32), counter-clockwise about the normal.")
      .def_property_readonly("normals", field(&Patch::normal, 3, double{}), "F×3 unit normals.")
      .def_property_readonly("centroids_m", field(&Patch::centroid_m, 3, double{}), "F×3 centroids (m).")
      .def_property_readonly("area_m2", field(&Patch::area_m2, 0, double{}), "F areas (m²).")
      .def_property_readonly("material", field(&Patch::material, 0, int{}), "F material indices (Scene.materials).")
      .def_property_readonly("surface", field(&Patch::surface, 0, int{}), "F surface indices (Scene.surfaces).")
      .def_property_readonly("region", field(&Patch::region, 0, int{}), "F planar-region indices.")
      .def_property_readonly("vertices_m", [](py::object self) {
            const P &p = self.cast<const P &>();
            const OMesh &om = p.mesh->mesh();
            static_assert(sizeof(OMesh::Point) == 3 * sizeof(double));
            return view<double>(om.points(), om.n_vertices(), sizeof(OMesh::Point), 3, self);
          }, "V×3 vertex positions (m).")
      .def_property_readonly("stats", [](const P &p) {
        const MeshingStats &s = p.stats;
        py::dict d;
        d["patches"] = s.patches, d["vertices"] = s.vertices, d["surfaces"] = s.surfaces, d["regions"] = s.regions;
        d["area_m2"] = s.patch_area_m2, d["input_area_m2"] = s.input_area_m2, d["max_edge_m"] = s.max_edge_m;
        d["dropped_degenerate_faces"] = s.dropped_degenerate;
        return d;
      })
      .def_property_readonly("warnings", [](const P &p) { return p.stats.warnings; })
      .def("__repr__", [](const P &p) {
        return "<lightwell.Patches: " + std::to_string(p.mesh->size()) + " patches, " +
               std::to_string(p.mesh->mesh().n_vertices()) + " vertices>";
      });

  m.def("mesh", [](const Scene &scene, std::optional<double> max_edge_m, py::object progress) {
        const Scene s = with_max_edge(scene, max_edge_m);
        ProgressScope scope(progress);
        auto p = std::make_shared<Patches>();
        {
          py::gil_scoped_release nogil;
          p->mesh = std::make_shared<const PatchMesh>(mesh_scene(s, &p->stats));
        }
        scope.rethrow();
        return p;
      },
      py::arg("scene"), py::arg("max_edge_m") = py::none(), py::arg("progress") = py::none());
}

// ---- solutions -----------------------------------------------------------------------------

using SolvedPtr = std::shared_ptr<SolvedScene>;

// One grid of a solution; its arrays view the solution's points.
struct GridView {
  SolvedPtr solved;
  std::size_t index = 0;
  const GridResult &grid() const { return solved->grids[index]; }
};

// Photometric Y of per-patch RGB values, times `scale`: a new array.
py::array_t<double> y_of(const std::vector<Rgb> &v, double scale) {
  py::array_t<double> a(py::ssize_t(v.size()));
  auto w = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) w(py::ssize_t(i)) = luminance_y(v[i]) * scale;
  return a;
}

py::dict stages_dict(const std::vector<StageTime> &stages) {
  py::dict d;
  for (const auto &s : stages) d[py::str(s.stage)] = s.seconds;
  return d;
}

void bind_solution(py::module_ &m) {
  using G = GridView;
  const auto point_field = [](auto member, std::size_t columns) {
    return [member, columns](py::object self) {
      const G &g = self.cast<const G &>();
      const auto &pts = g.grid().points;
      const char *base = pts.empty() ? nullptr : reinterpret_cast<const char *>(&(pts[0].*member));
      return view<double>(base, pts.size(), sizeof(PointIlluminance), columns, self);
    };
  };
  py::class_<G>(m, "Grid", "A measurement grid's illuminance, photometric Y (lx).")
      .def_property_readonly("name", [](const G &g) { return g.grid().name; })
      .def("__len__", [](const G &g) { return g.grid().points.size(); })
      .def_property_readonly("points_m", point_field(&PointIlluminance::position_m, 3), "N×3 positions (m).")
      .def_property_readonly("normals", point_field(&PointIlluminance::normal, 3), "N×3 unit normals.")
      .def_property_readonly("E_direct_lx", point_field(&PointIlluminance::direct_lx, 0), "Direct illuminance (lx).")
      .def_property_readonly("E_indirect_lx", point_field(&PointIlluminance::indirect_lx, 0), "Interreflected illuminance (lx).")
      .def_property_readonly("E_lx", [](const G &g) {
            const auto &pts = g.grid().points;
            py::array_t<double> a(py::ssize_t(pts.size()));
            auto w = a.mutable_unchecked<1>();
            for (std::size_t k = 0; k < pts.size(); ++k) w(py::ssize_t(k)) = pts[k].total_lx();
            return a;
          }, "Illuminance, direct + indirect (lx): a new array.")
      .def_property_readonly("Eavg_lx", [](const G &g) { return g.grid().e_avg_lx; })
      .def_property_readonly("Emin_lx", [](const G &g) { return g.grid().e_min_lx; })
      .def_property_readonly("Emax_lx", [](const G &g) { return g.grid().e_max_lx; })
      .def_property_readonly("U0", [](const G &g) { return g.grid().uniformity_u0(); }, "Emin / Eavg.")
      .def_property_readonly("cell_area_m2", [](const G &g) { return g.grid().cell_area_m2; })
      .def("csv", [](const G &g) { return grid_csv(g.grid()); }, "The grid as grids/NAME.csv holds it (without daylight factors).")
      .def("__repr__", [](const G &g) {
        char b[160];
        std::snprintf(b, sizeof b, "<lightwell.Grid '%s': %zu points, Eavg %.4g lx, U0 %.3f>", g.grid().name.c_str(),
                      g.grid().points.size(), g.grid().e_avg_lx, g.grid().uniformity_u0());
        return std::string(b);
      });

  using S = SolvedScene;
  py::class_<S, SolvedPtr>(m, "Solution", "A solved scene: per-patch radiosity (lm/m²), illuminance (lx) and grids.")
      .def_property_readonly("scene", [](const SolvedPtr &s) { return ScenePtr(s, &s->scene); },
                             "The scene as solved (it keeps the solution alive).")
      .def_property_readonly("radiosity", [](py::object self) { return rgb_view(self.cast<const S &>().solution.radiosity, self); },
                             "B: N×3 radiosity per patch, linear Rec.709 RGB (lm/m²). A view, no copy.")
      .def_property_readonly("emission", [](py::object self) { return rgb_view(self.cast<const S &>().solution.emission, self); },
                             "E: N×3 own exitance per patch (lm/m²).")
      .def_property_readonly("illuminance_rgb_lx", [](py::object self) { return rgb_view(self.cast<const S &>().solution.irradiance_lx, self); },
                             "N×3 incident illuminance per patch, RGB (lx). A view, no copy.")
      .def_property_readonly("illuminance_lx", [](const S &s) { return y_of(s.solution.irradiance_lx, 1); },
                             "Incident illuminance per patch, photometric Y (lx), as solution.vtp's illuminance_lx: a new array.")
      .def_property_readonly("luminance_cd_m2", [](const S &s) { return y_of(s.solution.radiosity, 1 / M_PI); },
                             "Luminance per patch, Y(B)/π (cd/m²), as solution.vtp's luminance_cd_m2: a new array.")
      .def_property_readonly("vertex_radiosity", [](py::object self) { return rgb_view(self.cast<const S &>().solution.vertex_radiosity, self); },
                             "V×3 radiosity at the patches' vertices (lm/m²), what renders interpolate.")
      .def_property_readonly("patches", [](const SolvedPtr &s) {
            auto p = std::make_shared<Patches>();
            p->mesh = std::shared_ptr<const PatchMesh>(s, &s->patches());  // keeps the solution alive
            p->stats = s->meshing;
            return p;
          }, "The patches the per-patch arrays refer to (a hierarchical solve's leaves).")
      .def_property_readonly("grids", [](const SolvedPtr &s) {
            py::dict d;
            for (std::size_t i = 0; i < s->grids.size(); ++i) d[py::str(s->grids[i].name)] = G{s, i};
            return d;
          })
      .def_property_readonly("method", [](const S &s) { return std::string(method_name(s.solution.method)); })
      .def_property_readonly("iterations", [](const S &s) { return s.solution.iterations; })
      .def_property_readonly("residual", [](const S &s) { return s.solution.residual; })
      .def_property_readonly("converged", [](const S &s) { return s.solution.converged; })
      .def_property_readonly("rays", [](const S &s) { return s.solution.rays; })
      .def_property_readonly("energy_lm", [](const S &s) {
        py::dict d;
        d["emitted"] = s.solution.energy.emitted_lm, d["absorbed"] = s.solution.energy.absorbed_lm;
        d["escaped"] = s.solution.energy.escaped_lm, d["balance_relative_error"] = s.solution.energy.relative_error();
        return d;
      })
      .def_property_readonly("warnings", [](const S &s) {
        std::vector<std::string> w = s.meshing.warnings;
        w.insert(w.end(), s.solution.warnings.begin(), s.solution.warnings.end());
        return w;
      })
      .def_property_readonly("stages_s", [](const S &s) { return stages_dict(s.solution.stages); }, "Wall time per stage (s).")
      .def_readonly("seconds", &S::seconds, "Wall time of the solve (s).")
      .def("report_json", &solution_report_json, "report.json's text.")
      .def("write", [](const S &s, const std::filesystem::path &outdir) {
            py::gil_scoped_release nogil;
            write_solution(s, outdir.string());
          }, py::arg("outdir"), "Writes what `lightwell solve` writes to OUTDIR, report.json last.")
      .def("__repr__", [](const S &s) {
        char b[200];
        std::snprintf(b, sizeof b, "<lightwell.Solution '%s': %zu patches, %s, %d iterations, residual %.3g>",
                      s.scene.name.c_str(), s.patches().size(), method_name(s.solution.method), s.solution.iterations,
                      s.solution.residual);
        return std::string(b);
      });

  m.def("solve", [](const Scene &scene, std::optional<std::string> method, std::optional<double> tolerance,
                    std::optional<int> rays, std::optional<std::uint64_t> seed, std::optional<double> memory_budget_gib,
                    std::optional<double> link_tolerance, std::optional<double> max_edge_m, bool ambient,
                    py::object progress) {
        // As `lightwell solve` turns its options into settings: solve_settings_of's ranges
        // and errors (std::invalid_argument, a ValueError here).
        const Scene s = with_max_edge(scene, max_edge_m);
        SolveOverrides v;
        v.method = std::move(method), v.tolerance = tolerance, v.rays_per_pair = rays, v.seed = seed;
        v.memory_budget_gib = memory_budget_gib, v.link_tolerance = link_tolerance, v.ambient = ambient;
        const SolveSettings st = solve_settings_of(s, v);
        ProgressScope scope(progress);
        SolvedPtr out;
        {
          py::gil_scoped_release nogil;
          out = std::make_shared<SolvedScene>(solve_scene(s, st));
        }
        scope.rethrow();
        return out;
      },
      py::arg("scene"), py::arg("method") = py::none(), py::arg("tolerance") = py::none(), py::arg("rays") = py::none(),
      py::arg("seed") = py::none(), py::arg("memory_budget_gib") = py::none(), py::arg("link_tolerance") = py::none(),
      py::arg("max_edge_m") = py::none(), py::arg("ambient") = false, py::arg("progress") = py::none());
}

// ---- threads -------------------------------------------------------------------------------

// The command line's --threads: at most this many worker threads for every later call.
std::unique_ptr<tbb::global_control> g_thread_limit;

void bind_threads(py::module_ &m) {
  m.def("set_threads", [](std::optional<int> n) {
        if (n && *n < 0) throw py::value_error("threads must be at least 1 (None or 0: every core)");
        g_thread_limit.reset();
        if (n && *n > 0)
          g_thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(*n));
      },
      py::arg("threads"), "At most `threads` worker threads for later calls (None or 0: every core). Results do not depend on it.");
  m.def("threads", [] { return tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism); },
        "The worker threads later calls may use.");
}

}  // namespace

}  // namespace lw::py_bindings

PYBIND11_MODULE(_lightwell, m) {
  namespace py = pybind11;
  using namespace lw::py_bindings;
  m.doc() = "lightwell's C++ libraries (use the lightwell package, not this module)";
  m.attr("__version__") = LIGHTWELL_VERSION;
  m.attr("ray_engine_version") = lw::ray_engine_version();
  // lw::InputError becomes lightwell.InputError (lightwell/_errors.py), with its file, where
  // and reason.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lw::InputError &e) {
      const py::object type = py::module_::import("lightwell._errors").attr("InputError");
      const py::object error = type(e.what(), e.file(), e.where(), e.reason());
      PyErr_SetObject(type.ptr(), error.ptr());
    }
  });
  // Python callers see progress through their callback; the terminal line is the CLI's.
  lw::Progress::set_enabled(false);
  bind_scene(m);
  bind_patches(m);
  bind_solution(m);
  bind_render(m);
  bind_threads(m);
}
