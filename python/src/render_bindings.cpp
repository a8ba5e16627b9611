// The final ray-traced pass and image files, for lightwell.render and Image.save.
#include "bindings.h"

#include "lightwell/plan.h"

#include "lightwell/render.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cctype>
#include <cmath>

namespace lw::py_bindings {

namespace {

// An H×W×C float32 array that owns `image`'s pixels (moved, not copied).
py::array image_array(Image &&image) {
  auto *held = new Image(std::move(image));
  py::capsule owner(held, [](void *p) { delete static_cast<Image *>(p); });
  const py::ssize_t h = held->height, w = held->width, c = held->channels, f = sizeof(float);
  return py::array_t<float>({h, w, c}, {w * c * f, c * f, f}, held->pixels.data(), owner);
}

Image image_of(const py::array &a) {
  const auto arr = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr || arr.ndim() != 3 || arr.shape(2) < 1 || arr.shape(2) > 4)
    throw py::value_error("an image is an H×W×C array with 1 to 4 channels");
  Image img(int(arr.shape(1)), int(arr.shape(0)), int(arr.shape(2)));
  std::copy(arr.data(), arr.data() + arr.size(), img.pixels.begin());
  return img;
}

std::string lower_ext(const std::filesystem::path &p) {
  std::string e = p.extension().string();
  for (char &c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

py::tuple render(const BakedSolution &baked, const FormFactorSettings &ff, const std::optional<std::string> &view_name,
                 const RenderSettings &rs) {
  RenderResult res;
  std::string view;
  {
    py::gil_scoped_release nogil;
    const Renderer renderer(baked, ff);
    const View &v = renderer.view(view_name.value_or(""));
    view = v.name;
    res = renderer.render(v, rs);
  }
  py::dict info;
  info["view"] = view;
  info["scene"] = baked.scene_name;
  info["mode"] = diffuse_mode_name(res.mode);
  info["spp"] = res.spp;
  info["samples"] = res.stats.samples;
  info["secondary_rays"] = res.stats.secondary_rays;
  info["shadow_rays"] = res.stats.shadow_rays;
  info["seconds"] = res.stats.seconds;
  py::object illuminance = py::none();
  if (rs.illuminance) illuminance = image_array(std::move(res.illuminance));
  return py::make_tuple(image_array(std::move(res.radiance)), illuminance, info);
}

}  // namespace

void bind_render(py::module_ &m) {
  py::class_<RenderSettings>(m, "RenderSettings", "The final pass's settings (docs/render.md).")
      .def(py::init<>())
      .def_readwrite("width", &RenderSettings::width, "Pixels; 0: the view's.")
      .def_readwrite("height", &RenderSettings::height, "Pixels; 0: the view's.")
      .def_readwrite("spp", &RenderSettings::spp, "Samples per pixel, stratified; 0: the view's.")
      .def_readwrite("adaptive", &RenderSettings::adaptive)
      .def_readwrite("adaptive_threshold", &RenderSettings::adaptive_threshold)
      .def_readwrite("adaptive_depth", &RenderSettings::adaptive_depth)
      .def_readwrite("max_depth", &RenderSettings::max_depth, "Ray-tree depth; the primary ray is depth 1.")
      .def_readwrite("illuminance", &RenderSettings::illuminance, "Also the illuminance at the first diffuse hit (lx).")
      .def_property("final_gather", [](const RenderSettings &s) { return s.diffuse == DiffuseMode::FinalGather; },
                    [](RenderSettings &s, bool on) { s.diffuse = on ? DiffuseMode::FinalGather : DiffuseMode::Interpolated; },
                    "Direct light recomputed per sample, plus the baked indirect part; else the vertex radiosities.")
      .def_readwrite("seed", &RenderSettings::seed);

  m.def("render_solution", [](const SolvedScene &s, const std::optional<std::string> &view, const RenderSettings &rs) {
        BakedSolution baked;
        {
          py::gil_scoped_release nogil;
          baked = bake(s.scene, *s.mesh, s.solution);
        }
        return render(baked, s.settings.form_factors, view, rs);
      },
      py::arg("solution"), py::arg("view"), py::arg("settings"));
  m.def("plot_solved",
        [](const std::string &outdir, const std::string &grid, const std::string &out, int width_px,
           const std::vector<double> &levels_lx) {
          PlanSettings ps;
          ps.width_px = width_px;
          ps.levels_lx = levels_lx;
          py::gil_scoped_release nogil;
          return plot_solved(outdir, grid, out, ps);
        },
        py::arg("outdir"), py::arg("grid"), py::arg("out"), py::arg("width_px"), py::arg("levels_lx"),
        "Isolux plans of a solved folder's grids, as `lightwell plot` draws them (plan.h).");
  m.def("render_solved", [](const std::string &path, const std::optional<std::string> &view, const RenderSettings &rs) {
        SolvedFiles solved;
        {
          py::gil_scoped_release nogil;
          solved = read_solved(path);
        }
        return render(solved.baked, solved.form_factors, view, rs);
      },
      py::arg("path"), py::arg("view"), py::arg("settings"),
      "A solved folder or .lwb file, as `lightwell render` reads them (read_solved).");
  m.def("write_image", [](const std::filesystem::path &path, const py::array &pixels, const ImageAttributes &attrs,
                          std::optional<double> ev100) {
        Image img = image_of(pixels);
        const std::string ext = lower_ext(path);
        py::gil_scoped_release nogil;
        if (ext == ".exr") {
          write_exr(path.string(), img, attrs);
          return 0.0;
        }
        if (img.channels != 3) throw std::invalid_argument("a display image needs 3 channels (RGB, cd/m²)");
        const double ev = ev100 ? *ev100 : ev100_for_luminance(log_average_luminance(img));
        ImageAttributes a = attrs;
        a["lightwell:exposure_ev100"] = std::to_string(ev);
        a["lightwell:tone_map"] = "saturation-based exposure (1.2 * 2^EV100 cd/m2 is white), clipped, sRGB";
        write_display_image(path.string(), tone_map(img, ev), a);
        return ev;
      },
      py::arg("path"), py::arg("pixels"), py::arg("attributes"), py::arg("ev100") = py::none(),
      "Writes linear radiance (cd/m²) as OpenEXR, or tone-mapped sRGB (PNG, JPEG, TIFF) at EV100 (None: auto). "
      "Returns the EV100 used (0 for EXR).");
  m.def("read_image", [](const std::filesystem::path &path) {
        ImageAttributes attrs;
        Image img;
        {
          py::gil_scoped_release nogil;
          img = read_image(path.string(), &attrs);
        }
        return py::make_tuple(image_array(std::move(img)), attrs);
      },
      py::arg("path"));
}

}  // namespace lw::py_bindings
