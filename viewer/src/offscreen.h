// Offscreen rendering through X for the viewer's screenshots and the isolux plans. Debian's
// VTK 9.1 renders through X and GLX only (no EGL or OSMesa) and aborts the process when it
// cannot open the display, so the display is opened and checked here first, or a private
// Xvfb started, and then handed to VTK.
#pragma once

#include <memory>
#include <string>

struct _XDisplay;
class vtkRenderWindow;

namespace lw::offscreen {

struct DisplayCloser {
  void operator()(_XDisplay *d) const;
};
using DisplayPtr = std::unique_ptr<_XDisplay, DisplayCloser>;

// Opens the X display `name` ($DISPLAY if null) and checks that it has GLX; on failure
// returns null and says why. The display is opened once and handed to VTK: an X server
// such as Xvfb resets when its last client leaves, and refuses connections meanwhile.
DisplayPtr open_display(std::string *why, const char *name = nullptr);

class PrivateXvfb;

// A display to render offscreen on: $DISPLAY, or else a private Xvfb (unless
// LIGHTWELL_NO_XVFB is set), stopped when this is destroyed. Throws std::runtime_error
// saying why there is none; `what` names the picture in that message.
class OffscreenDisplay {
public:
  OffscreenDisplay(int width, int height, const std::string &what);
  ~OffscreenDisplay();
  _XDisplay *get() const { return display_.get(); }
  std::string name() const;

private:
  std::unique_ptr<PrivateXvfb> xvfb_;  // declared before display_: stops after it is closed
  DisplayPtr display_;
};

// A render window on `display`, offscreen, checked for OpenGL 3.2 (throws otherwise).
void prepare_offscreen_window(vtkRenderWindow *win, const OffscreenDisplay &display);

// Under LeakSanitizer only: keeps the GL driver that a window's context loaded mapped until
// exit, so that LSan still scans it (offscreen.cpp). Call it once a window has a context.
void keep_gl_driver_loaded();

// Grabs the window's back buffer to PNG, atomically (a temporary file, then a rename).
void write_png_atomic(vtkRenderWindow *win, const std::string &path);

}  // namespace lw::offscreen
