// Offscreen rendering through X: the display, a private Xvfb, PNG grabs (offscreen.h).
#include "offscreen.h"

#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <X11/Xlib.h>

#include <dlfcn.h>
#include <fcntl.h>
#include <link.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <vector>

namespace lw::offscreen {

namespace fs = std::filesystem;

namespace {

}  // namespace

void DisplayCloser::operator()(_XDisplay *d) const {
  if (d) XCloseDisplay(d);
}

DisplayPtr open_display(std::string *why, const char *name) {
  if (!name) name = std::getenv("DISPLAY");
  if (!name || !*name) {
    if (why) *why = "no X display: $DISPLAY is not set";
    return nullptr;
  }
  DisplayPtr d(XOpenDisplay(name));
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

namespace {

std::string find_on_path(const std::string &exe) {
  const char *path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path p = fs::path(dirs.substr(start, end - start)) / exe;
    if (end > start && ::access(p.c_str(), X_OK) == 0) return p.string();
    start = end + 1;
  }
  return {};
}

}  // namespace

// A private virtual X server for a screenshot without a display: Xvfb picks a free display
// number itself and writes it to a pipe once it accepts connections (-displayfd), so that
// two at once never race for a number. Stopped (SIGTERM, then reaped) on destruction.
class PrivateXvfb {
public:
  static std::unique_ptr<PrivateXvfb> start(int width, int height, std::string *why) {
    const std::string exe = find_on_path("Xvfb");
    if (exe.empty()) {
      *why = "Xvfb is not installed (Debian package xvfb)";
      return nullptr;
    }
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      *why = "cannot create a pipe for Xvfb";
      return nullptr;
    }
    const std::string fd = std::to_string(fds[1]);
    const std::string screen = std::to_string(std::max(width, 1280)) + "x" + std::to_string(std::max(height, 1024)) + "x24";
    std::vector<std::string> args = {exe, "-displayfd", fd, "-screen", "0", screen, "-nolisten", "tcp", "-noreset"};
    std::vector<char *> argv;
    for (auto &a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      *why = "cannot start Xvfb (fork failed)";
      return nullptr;
    }
    if (pid == 0) {  // the child: only async-signal-safe calls until exec
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive lightwell, even when it is killed
      ::fcntl(fds[1], F_SETFD, 0);
      const int null = ::open("/dev/null", O_RDWR);
      if (null >= 0) {
        ::dup2(null, 0);
        ::dup2(null, 1);
        ::dup2(null, 2);
      }
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    auto x = std::unique_ptr<PrivateXvfb>(new PrivateXvfb(pid));
    std::string number;
    for (;;) {
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, 15000) <= 0) break;  // 15 s: a software GL server starts in well under one
      char c;
      if (::read(fds[0], &c, 1) != 1 || c == '\n') break;
      number += c;
    }
    ::close(fds[0]);
    if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) {
      *why = "Xvfb did not start";
      return nullptr;
    }
    x->display_ = ":" + number;
    return x;
  }
  ~PrivateXvfb() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  PrivateXvfb(const PrivateXvfb &) = delete;
  PrivateXvfb &operator=(const PrivateXvfb &) = delete;
  const std::string &display() const { return display_; }

private:
  explicit PrivateXvfb(pid_t pid) : pid_(pid) {}
  pid_t pid_;
  std::string display_;
};

OffscreenDisplay::OffscreenDisplay(int width, int height, const std::string &what) {
  std::string why;
  display_ = open_display(&why);
  if (display_) return;
  // Offscreen pictures render through X too (Debian's VTK has no EGL or OSMesa): start a
  // private Xvfb, unless told not to.
  std::string xwhy = "LIGHTWELL_NO_XVFB is set";
  if (!std::getenv("LIGHTWELL_NO_XVFB")) xvfb_ = PrivateXvfb::start(width, height, &xwhy);
  if (xvfb_) display_ = open_display(&xwhy, xvfb_->display().c_str());
  if (!display_)
    throw std::runtime_error(why + ", and no private X server for " + what + ": " + xwhy +
                             " (run under xvfb-run -a, or install xvfb)");
}

OffscreenDisplay::~OffscreenDisplay() = default;

std::string OffscreenDisplay::name() const { return DisplayString(display_.get()); }

#if defined(__SANITIZE_ADDRESS__)
#define LW_LEAK_CHECKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LW_LEAK_CHECKS 1
#endif
#endif

// Under LeakSanitizer, the GL driver that Mesa loaded for a window (a `*_dri.so`) stays
// mapped until exit. XCloseDisplay unloads it; LSan then no longer scans its data for
// pointers, and the blocks the driver still holds there are reported as leaks of an
// "<unknown module>", which no suppression can name (docs/hardening.md). Only in sanitizer
// builds: elsewhere the driver is unloaded as Mesa intends.
void keep_gl_driver_loaded() {
#ifdef LW_LEAK_CHECKS
  std::vector<std::string> drivers;
  dl_iterate_phdr(
      [](dl_phdr_info *info, size_t, void *out) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("_dri.so") != std::string::npos)
          static_cast<std::vector<std::string> *>(out)->push_back(name);
        return 0;
      },
      &drivers);
  // Outside the callback, which holds the loader's lock. The handle is kept on purpose.
  for (const std::string &d : drivers) dlopen(d.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
#endif
}

void prepare_offscreen_window(vtkRenderWindow *win, const OffscreenDisplay &display) {
  win->SetDisplayId(display.get());
  win->SetOffScreenRendering(1);
  if (!win->SupportsOpenGL())
    throw std::runtime_error("OpenGL 3.2 is not available on the X display \"" + display.name() +
                             "\" (Mesa's libgl1-mesa-dri gives a software one)");
  keep_gl_driver_loaded();  // SupportsOpenGL made a context: the driver is loaded
}

void write_png_atomic(vtkRenderWindow *win, const std::string &path) {
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd() % 1000000);
  if (!std::ofstream(tmp, std::ios::binary))  // fail with our own message, before VTK's
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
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


}  // namespace lw::offscreen
