// `lightwell view`: the window, or an offscreen screenshot. Debian's VTK 9.1 renders through
// X and GLX only (no EGL or OSMesa), and aborts the process when it cannot open the display,
// so the display is opened and checked here first and then handed to VTK.
#include "view_internal.h"

#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkWindowToImageFilter.h>

#include <X11/Xlib.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>

namespace lw {

namespace fs = std::filesystem;

namespace {

struct DisplayCloser {
  void operator()(Display *d) const {
    if (d) XCloseDisplay(d);
  }
};
using DisplayPtr = std::unique_ptr<Display, DisplayCloser>;

// Opens $DISPLAY and checks that it has GLX; on failure returns null and says why.
DisplayPtr open_display(std::string *why) {
  const char *name = std::getenv("DISPLAY");
  if (!name || !*name) {
    if (why) *why = "no X display: $DISPLAY is not set";
    return nullptr;
  }
  DisplayPtr d(XOpenDisplay(nullptr));
  if (!d) {
    if (why) *why = std::string("cannot open the X display \"") + name + "\"";
    return nullptr;
  }
  int opcode = 0, event = 0, error = 0;
  if (!XQueryExtension(d.get(), "GLX", &opcode, &event, &error)) {
    if (why) *why = std::string("the X display \"") + name + "\" has no GLX (OpenGL) extension";
    return nullptr;
  }
  return d;
}

void write_png_atomic(vtkRenderWindow *win, const std::string &path) {
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd() % 1000000);
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> png;
  png->SetInputConnection(grab->GetOutputPort());
  png->SetFileName(tmp.c_str());
  png->Write();
  std::error_code ec;
  if (png->GetErrorCode() != 0 || !fs::exists(tmp, ec)) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path);
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

}  // namespace

bool display_available(std::string *why) { return open_display(why) != nullptr; }

void run_viewer(const ViewOptions &o) {
  const fs::path lwb = fs::path(o.outdir) / "solution.lwb";
  std::error_code ec;
  if (!fs::exists(lwb, ec))
    throw InputError(lwb.string(), "",
                     "no baked solution here: `lightwell solve SCENE -o " + o.outdir + "` writes one");
  BakedSolution baked = read_baked(lwb.string());
  std::vector<MeasurementGrid> grids = read_grids(o.outdir);

  // Input first, so that a bad view name is reported as such even without a display.
  const std::string scene_name = baked.scene_name;
  viewer::ViewerScene scene(std::move(baked), std::move(grids), o);
  int width = o.width, height = o.height;
  if (width <= 0 || height <= 0) {
    const int v = scene.current_view();
    width = v >= 0 ? scene.baked().views[std::size_t(v)].width : 1024;
    height = v >= 0 ? scene.baked().views[std::size_t(v)].height : 768;
  }

  std::string why;
  DisplayPtr display = open_display(&why);
  if (!display) {
    if (o.screenshot.empty())
      throw std::runtime_error(why + "; the interactive viewer needs one (log in with ssh -X, or use "
                                     "--screenshot FILE under xvfb-run -a for a picture)");
    throw std::runtime_error(why + "; --screenshot renders through X too: run it under xvfb-run -a, "
                                   "or install xvfb so that lightwell can start one");
  }

  {
    vtkNew<vtkRenderWindow> win;
    win->SetDisplayId(display.get());
    win->AddRenderer(scene.renderer());
    win->SetSize(width, height);
    win->SetWindowName(("lightwell view: " + scene_name + " (" + o.outdir + ")").c_str());

    if (!o.screenshot.empty()) {
      win->SetOffScreenRendering(1);
      if (!win->SupportsOpenGL())
        throw std::runtime_error("OpenGL 3.2 is not available on the X display \"" +
                                 std::string(std::getenv("DISPLAY")) +
                                 "\" (Mesa's libgl1-mesa-dri gives a software one)");
      scene.set_interactive(false);
      win->Render();
      write_png_atomic(win, o.screenshot);
    } else {
      if (!win->SupportsOpenGL())
        throw std::runtime_error("OpenGL 3.2 is not available on the X display \"" +
                                 std::string(std::getenv("DISPLAY")) + "\"");
      vtkNew<vtkRenderWindowInteractor> rwi;
      vtkNew<viewer::ViewerStyle> style;
      style->set_scene(&scene);
      rwi->SetInteractorStyle(style);
      rwi->SetRenderWindow(win);
      scene.set_interactive(true);
      rwi->Initialize();
      win->Render();
      rwi->Start();
    }
    win->Finalize();
  }
}

}  // namespace lw
