// `lightwell view`: the window, or an offscreen screenshot (the display: offscreen.h).
#include "view_internal.h"

#include "offscreen.h"

#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>

#include <X11/Xlib.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace lw {

namespace fs = std::filesystem;
using namespace offscreen;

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

  // An interactive window needs a display; a screenshot takes a private Xvfb without one.
  std::unique_ptr<OffscreenDisplay> offscreen_display;
  DisplayPtr display;
  if (!o.screenshot.empty()) {
    offscreen_display = std::make_unique<OffscreenDisplay>(width, height, "--screenshot");
  } else {
    std::string why;
    display = open_display(&why);
    if (!display)
      throw std::runtime_error(why + "; the interactive viewer needs one (log in with ssh -X, or use "
                                     "--screenshot FILE for a picture)");
  }
  const std::string display_name = offscreen_display ? offscreen_display->name() : DisplayString(display.get());

  {
    vtkNew<vtkRenderWindow> win;
    win->SetDisplayId(offscreen_display ? offscreen_display->get() : display.get());
    win->AddRenderer(scene.renderer());
    win->SetSize(width, height);
    win->SetWindowName(("lightwell view: " + scene_name + " (" + o.outdir + ")").c_str());

    if (!o.screenshot.empty()) {
      prepare_offscreen_window(win, *offscreen_display);
      scene.set_interactive(false);
      win->Render();
      write_png_atomic(win, o.screenshot);
    } else {
      if (!win->SupportsOpenGL())
        throw std::runtime_error("OpenGL 3.2 is not available on the X display \"" + display_name + "\"");
      keep_gl_driver_loaded();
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
