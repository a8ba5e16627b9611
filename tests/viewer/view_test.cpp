// The interactive viewer (`lightwell view`): its colour pipeline against an independent
// computation, the colours it hands VTK, the grids it reads, and screenshots rendered
// offscreen under a virtual X server (Xvfb), checked for what the Cornell Box must show.
#include "lightwell/view.h"
#include "view_internal.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <vtkActor.h>
#include <vtkActorCollection.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>

#include <X11/Xlib.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

namespace {

namespace fs = std::filesystem;

// --- Helpers: temporary folders, the binary, a solved Cornell Box, a virtual display ---

using lwtest::read_file;
using lwtest::TempDir;

std::string quoted(const fs::path &p) { return "'" + p.string() + "'"; }

struct CliResult {
  int status = -1;  // exit status; -1 if killed by a signal (a crash)
  std::string out, err;
};

// Runs `env lightwell ARGS` with its output captured in `dir`.
CliResult run_lightwell(const std::string &env, const std::string &args, const fs::path &dir) {
  const fs::path out = dir / ".stdout", err = dir / ".stderr";
  const std::string cmd = env + " '" + std::string(LIGHTWELL_BINARY) + "' -q " + args + " >" + quoted(out) +
                          " 2>" + quoted(err);
  const int rc = std::system(cmd.c_str());
  CliResult r;
  r.status = (rc != -1 && WIFEXITED(rc)) ? WEXITSTATUS(rc) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

bool on_path(const std::string &exe) {
  const char *path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':'))
    if (!d.empty() && ::access((fs::path(d) / exe).c_str(), X_OK) == 0) return true;
  return false;
}

// One virtual X server for this test process: Xvfb chooses a free display itself and
// reports it once it accepts connections (-displayfd), and never resets (-noreset), so
// consecutive clients do not race its reset. Without Xvfb, $DISPLAY if set; else none.
class Xvfb {
public:
  static const Xvfb &get() {
    static Xvfb x;
    return x;
  }
  const std::string &display() const { return display_; }
  const std::string &why() const { return why_; }
  ~Xvfb() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }

private:
  Xvfb() {
    if (!on_path("Xvfb")) {
      const char *d = std::getenv("DISPLAY");
      if (d && *d) display_ = d;  // a desktop without Xvfb: its own display will do
      why_ = "Xvfb is not installed (Debian package xvfb; scripts/setup installs it), and $DISPLAY is not set";
      return;
    }
    int fds[2];
    if (::pipe(fds) != 0) {
      why_ = "pipe() failed";
      return;
    }
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the test
      ::close(fds[0]);
      const int null = ::open("/dev/null", O_RDWR);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string fd = std::to_string(fds[1]);
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp",
               "-noreset", static_cast<char *>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string n;
    for (;;) {
      pollfd p{fds[0], POLLIN, 0};
      char c;
      if (::poll(&p, 1, 15000) <= 0 || ::read(fds[0], &c, 1) != 1 || c == '\n') break;
      n += c;
    }
    ::close(fds[0]);
    if (n.empty()) {
      why_ = "Xvfb did not start";
      return;
    }
    display_ = ":" + n;
  }
  pid_t pid_ = -1;
  std::string display_, why_;
};

#define REQUIRE_DISPLAY()                                                                  \
  do {                                                                                     \
    if (Xvfb::get().display().empty())                                                     \
      GTEST_SKIP() << "no display can be made for the screenshot: " << Xvfb::get().why(); \
  } while (0)

std::string display_env() { return "env DISPLAY=" + Xvfb::get().display(); }

// The Cornell Box solved once per test process (--max-edge 0.1: under a second).
const fs::path &cornell_outdir() {
  static TempDir dir;
  static const fs::path out = dir / "cb";
  static bool solved = false;
  if (!solved) {
    const CliResult r = run_lightwell(
        "", "solve '" + std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json' --max-edge 0.1 -o " + quoted(out),
        dir.path());
    EXPECT_EQ(r.status, 0) << r.err;
    solved = true;
  }
  return out;
}

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // row 0 at the top
  const unsigned char *at(int x, int y) const { return &rgb[3 * (std::size_t(y) * width + x)]; }
};

Image read_png(const fs::path &p) {
  Image img;
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return img;
  const OIIO::ImageSpec &spec = in->spec();
  img.width = spec.width;
  img.height = spec.height;
  std::vector<unsigned char> all(std::size_t(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, all.data());
  in->close();
  img.rgb.resize(std::size_t(img.width) * img.height * 3);
  for (std::size_t i = 0; i < std::size_t(img.width) * img.height; ++i)
    for (int k = 0; k < 3; ++k) img.rgb[3 * i + k] = all[i * spec.nchannels + std::min(k, spec.nchannels - 1)];
  return img;
}

// A quad of constant radiosity `b` (lm/m²) in the plane z = 0, [-1, 1]², facing +z, with a
// view from z = 3 that it fills.
lw::BakedSolution flat_quad(const lw::Rgb &b) {
  lw::BakedSolution s;
  s.scene_name = "quad";
  lw::Material m;
  m.name = "grey";
  s.materials = {m};
  s.vertices_m = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  s.faces = {{0, 1, 2}, {0, 2, 3}};
  s.face_material = {0, 0};
  s.face_surface = {0, 0};
  s.face_radiosity = {b, b};
  s.face_emission = {lw::Rgb(0, 0, 0), lw::Rgb(0, 0, 0)};
  s.face_irradiance_lx = {b / 0.5, b / 0.5};
  s.vertex_radiosity = {b, b, b, b};
  lw::View v;
  v.name = "front";
  v.eye_m = {0, 0, 3};
  v.look_at_m = {0, 0, 0};
  v.up = {0, 1, 0};
  v.vfov_deg = 30;
  v.width = 64;
  v.height = 48;
  s.views = {v};
  return s;
}

// An sRGB encoder written apart from the viewer's: the piecewise curve of IEC 61966-2-1
// through exp/log, on a value already clipped.
int independent_srgb8(double linear) {
  const double c = linear < 0 ? 0 : linear > 1 ? 1 : linear;
  const double v = c < 0.0031308 ? c * 12.92 : 1.055 * std::exp(std::log(c) / 2.4) - 0.055;
  return int(std::floor(v * 255 + 0.5));
}

// --- The colour pipeline ---

TEST(ViewColour, SrgbEncodingKnownValues) {
  EXPECT_DOUBLE_EQ(lw::srgb_encode(0), 0);
  EXPECT_DOUBLE_EQ(lw::srgb_encode(1), 1);
  EXPECT_DOUBLE_EQ(lw::srgb_encode(-0.5), 0);  // clipped
  EXPECT_DOUBLE_EQ(lw::srgb_encode(7), 1);
  EXPECT_NEAR(lw::srgb_encode(0.0031308), 0.04045, 1e-6);  // the two pieces meet
  EXPECT_NEAR(lw::srgb_encode(0.18), 0.461356, 1e-6);      // middle grey
  EXPECT_NEAR(lw::srgb_encode(0.5), 0.735357, 1e-6);
  const lw::Srgb8 c = lw::srgb8({0.18, 0.5, 1.0});
  EXPECT_EQ(int(c[0]), 118);
  EXPECT_EQ(int(c[1]), 188);
  EXPECT_EQ(int(c[2]), 255);
}

TEST(ViewColour, ExposureIsInStops) {
  // 1 cd/m² at EV 0 is white; at EV −1 it is linear 0.5.
  EXPECT_EQ(lw::display_colour({1, 1, 1}, 0), (lw::Srgb8{255, 255, 255}));
  EXPECT_EQ(lw::display_colour({1, 1, 1}, -1), lw::srgb8({0.5, 0.5, 0.5}));
  EXPECT_EQ(lw::display_colour({0.25, 0.5, 1}, 2), lw::srgb8({1, 1, 1}));
}

TEST(ViewColour, CornellVertexColoursAreExposedSrgbOfRadiance) {
  const lw::BakedSolution b = lw::read_baked((cornell_outdir() / "solution.lwb").string());
  ASSERT_GT(b.vertex_radiosity.size(), 100u);
  for (double ev : {lw::auto_exposure_ev(b), -1.0, 0.0, 3.5}) {
    const std::vector<lw::Srgb8> got = lw::vertex_display_colours(b, ev);
    ASSERT_EQ(got.size(), b.vertex_radiosity.size());
    std::size_t exact = 0, channels = 0;
    for (std::size_t v = 0; v < got.size(); ++v)
      for (int k = 0; k < 3; ++k) {
        // Radiance of a Lambertian surface: B/π cd/m² per channel; exposure 2^EV.
        const double linear = b.vertex_radiosity[v][k] / M_PI * std::pow(2.0, ev);
        const int want = independent_srgb8(linear);
        ASSERT_LE(std::abs(int(got[v][std::size_t(k)]) - want), 1) << "vertex " << v << " channel " << k;
        exact += int(got[v][std::size_t(k)]) == want;
        ++channels;
      }
    EXPECT_GE(double(exact), 0.999 * double(channels)) << "EV " << ev;  // only rounding ties may differ
  }
}

TEST(ViewColour, VtkGetsTheComputedColoursUnlit) {
  lw::BakedSolution b = lw::read_baked((cornell_outdir() / "solution.lwb").string());
  const lw::BakedSolution copy = b;
  lw::ViewOptions o;
  o.outdir = cornell_outdir().string();
  o.exposure_ev = 1.5;
  lw::viewer::ViewerScene scene(std::move(b), {}, o);
  auto colours = [&] {
    auto *a = vtkUnsignedCharArray::SafeDownCast(scene.patches()->GetPointData()->GetScalars());
    EXPECT_NE(a, nullptr);
    EXPECT_STREQ(a->GetName(), lw::viewer::kColourArray);
    std::vector<lw::Srgb8> out(std::size_t(a->GetNumberOfTuples()));
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
      for (int k = 0; k < 3; ++k) out[std::size_t(i)][std::size_t(k)] = a->GetTypedComponent(i, k);
    return out;
  };
  EXPECT_EQ(colours(), lw::vertex_display_colours(copy, 1.5));
  scene.step_exposure(-2);
  EXPECT_EQ(colours(), lw::vertex_display_colours(copy, -0.5));
  scene.set_auto_exposure();
  EXPECT_EQ(colours(), lw::vertex_display_colours(copy, lw::auto_exposure_ev(copy)));

  // VTK draws those bytes as they are: direct scalars (no lookup table), no lighting.
  vtkActorCollection *actors = scene.renderer()->GetActors();
  actors->InitTraversal();
  vtkActor *patch = actors->GetNextActor();
  ASSERT_NE(patch, nullptr);
  auto *mapper = vtkPolyDataMapper::SafeDownCast(patch->GetMapper());
  ASSERT_NE(mapper, nullptr);
  EXPECT_EQ(mapper->GetInput(), scene.patches());
  EXPECT_EQ(mapper->GetColorMode(), VTK_COLOR_MODE_DIRECT_SCALARS);
  EXPECT_TRUE(mapper->GetScalarVisibility());
  EXPECT_FALSE(patch->GetProperty()->GetLighting());
  EXPECT_EQ(patch->GetProperty()->GetAmbient(), 1.0);
  EXPECT_EQ(patch->GetProperty()->GetDiffuse(), 0.0);
  EXPECT_EQ(patch->GetProperty()->GetInterpolation(), VTK_GOURAUD);
  EXPECT_STREQ(mapper->GetArrayName(), lw::viewer::kColourArray);

  // False colour: the vertex values, mapped through the ramp after interpolation.
  scene.set_false_colour(lw::FalseColour::Illuminance);
  EXPECT_EQ(mapper->GetColorMode(), VTK_COLOR_MODE_MAP_SCALARS);
  EXPECT_TRUE(mapper->GetInterpolateScalarsBeforeMapping());
  ASSERT_STREQ(mapper->GetArrayName(), lw::viewer::kLuxArray);
  vtkDataArray *lux = scene.patches()->GetPointData()->GetArray(lw::viewer::kLuxArray);
  ASSERT_NE(lux, nullptr);
  const std::vector<double> want_lux = lw::vertex_illuminance_lx(copy);
  ASSERT_EQ(lux->GetNumberOfTuples(), vtkIdType(want_lux.size()));
  for (std::size_t v = 0; v < want_lux.size(); ++v) ASSERT_EQ(lux->GetTuple1(vtkIdType(v)), want_lux[v]);
  auto *lut = vtkLookupTable::SafeDownCast(mapper->GetLookupTable());
  ASSERT_NE(lut, nullptr);
  EXPECT_TRUE(mapper->GetUseLookupTableScalarRange());
  EXPECT_EQ(lut->GetTableRange()[0], scene.range(lw::FalseColour::Illuminance)[0]);
  EXPECT_EQ(lut->GetTableRange()[1], scene.range(lw::FalseColour::Illuminance)[1]);
  for (vtkIdType i = 0; i < lut->GetNumberOfTableValues(); ++i) {
    const lw::Srgb8 c = lw::false_colour_ramp(double(i) / double(lut->GetNumberOfTableValues() - 1));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(lut->GetTableValue(i)[k] * 255, c[std::size_t(k)], 1e-9);
  }
  EXPECT_TRUE(lut->GetUseAboveRangeColor());
  scene.set_false_colour(lw::FalseColour::Luminance);
  EXPECT_STREQ(mapper->GetArrayName(), lw::viewer::kCdArray);
  scene.set_false_colour(lw::FalseColour::Off);
  EXPECT_EQ(mapper->GetColorMode(), VTK_COLOR_MODE_DIRECT_SCALARS);
  EXPECT_STREQ(mapper->GetArrayName(), lw::viewer::kColourArray);
}

TEST(ViewColour, AutoExposureShowsTheLogAverageAsMiddleGrey) {
  const double l = 0.37;  // cd/m²
  const lw::BakedSolution q = flat_quad(lw::Rgb::Constant(M_PI * l));
  EXPECT_NEAR(lw::log_average_luminance_cd_m2(q), l, 2e-4 * l);  // l + δ, δ = 10⁻⁴ × mean
  EXPECT_NEAR(lw::auto_exposure_ev(q), std::log2(0.18 / l), 1e-3);
  // A log average, not a mean: half at 4 cd/m², half at 1 → 2 cd/m².
  lw::BakedSolution two = flat_quad(lw::Rgb::Constant(M_PI));
  two.face_radiosity[0] = lw::Rgb::Constant(4 * M_PI);
  EXPECT_NEAR(lw::log_average_luminance_cd_m2(two), 2.0, 1e-3);
  // No light: no exposure change, no NaN.
  EXPECT_EQ(lw::auto_exposure_ev(flat_quad(lw::Rgb::Zero())), 0.0);
}

TEST(ViewColour, VertexIlluminanceIsTheAreaWeightedMeanAround) {
  lw::BakedSolution q = flat_quad(lw::Rgb::Constant(1));
  q.vertices_m[3] = {-1, 3, 0};  // face 1 = (0, 2, 3) now has area 4, face 0 area 2
  q.face_irradiance_lx = {lw::Rgb::Constant(10), lw::Rgb::Constant(20)};
  const std::vector<double> e = lw::vertex_illuminance_lx(q);
  EXPECT_NEAR(e[1], 10, 1e-12);                       // only face 0
  EXPECT_NEAR(e[3], 20, 1e-12);                       // only face 1
  EXPECT_NEAR(e[0], (2 * 10 + 4 * 20) / 6.0, 1e-12);  // both
  EXPECT_NEAR(lw::vertex_luminance_cd_m2(q)[0], 1 / M_PI, 1e-15);
}

TEST(ViewColour, FalseColourRampAndRange) {
  const lw::Srgb8 lo = lw::false_colour_ramp(0), hi = lw::false_colour_ramp(1), mid = lw::false_colour_ramp(0.5);
  EXPECT_LT(int(lo[0]) + lo[1] + lo[2], 120);                // dark at the bottom
  EXPECT_GT(int(hi[0]), 2 * std::max(int(hi[1]), int(hi[2])));  // red at the top
  EXPECT_GT(int(mid[1]), 200);        // green-yellow in the middle
  EXPECT_EQ(lw::false_colour(5, 0, 10), lw::false_colour_ramp(0.5));
  EXPECT_EQ(lw::false_colour(10, 0, 10), lw::false_colour_ramp(1));
  EXPECT_EQ(lw::false_colour(11, 0, 10), lw::kAboveRangeColour);
  EXPECT_EQ(lw::false_colour(-1, 0, 10), lw::false_colour_ramp(0));

  // The range stops at the brightest non-emitting surface: the light itself is "above".
  lw::BakedSolution q = flat_quad(lw::Rgb::Constant(1));
  q.vertices_m.push_back({5, 5, 0});
  q.faces.push_back({1, 4, 2});
  q.face_material.push_back(0);
  q.face_surface.push_back(0);
  q.face_radiosity.push_back(lw::Rgb::Constant(100));
  q.face_emission.push_back(lw::Rgb::Constant(100));
  q.face_irradiance_lx.push_back(lw::Rgb::Constant(1));
  q.vertex_radiosity.push_back(lw::Rgb::Constant(100));
  const std::vector<double> cd = {1, 2, 3, 4, 1000};
  EXPECT_EQ(lw::false_colour_range(q, lw::FalseColour::Luminance, cd), (std::array<double, 2>{0, 4}));
  EXPECT_EQ(lw::false_colour_range(q, lw::FalseColour::Illuminance, cd, {7}), (std::array<double, 2>{0, 7}));
  EXPECT_STREQ(lw::false_colour_title(lw::FalseColour::Illuminance), "Illuminance (lx)");
  EXPECT_STREQ(lw::false_colour_title(lw::FalseColour::Luminance), "Luminance (cd/m\xc2\xb2)");
}

// --- Grids ---

TEST(ViewGrids, ReadsTheGridsThatSolveWrites) {
  const std::vector<lw::MeasurementGrid> grids = lw::read_grids(cornell_outdir().string());
  ASSERT_EQ(grids.size(), 1u);
  const lw::MeasurementGrid &g = grids[0];
  EXPECT_EQ(g.name, "floor");
  ASSERT_EQ(g.position_m.size(), 100u);  // 10 × 10
  ASSERT_EQ(g.e_lx.size(), 100u);
  double sum = 0;
  for (std::size_t i = 0; i < g.e_lx.size(); ++i) {
    EXPECT_NEAR(g.position_m[i].y(), 0.0, 1e-9);
    EXPECT_NEAR(g.normal[i].y(), 1.0, 1e-9);
    EXPECT_NEAR(g.e_lx[i], g.e_direct_lx[i] + g.e_indirect_lx[i], 1e-6 * (1 + g.e_lx[i]));
    sum += g.e_lx[i];
  }
  EXPECT_GT(sum, 0);
}

TEST(ViewGrids, NoGridFolderIsNoGrids) {
  TempDir dir;
  EXPECT_TRUE(lw::read_grids(dir.path().string()).empty());
}

TEST(ViewGrids, MalformedRowNamesFileAndLine) {
  TempDir dir;
  fs::create_directories(dir / "grids");
  std::ofstream(dir / "grids" / "desk.csv") << "x,y,z,nx,ny,nz,E_lx,E_direct_lx,E_indirect_lx\n"
                                            << "0,0,0,0,1,0,5,4,1\n"
                                            << "0,0,zero,0,1,0,5,4,1\n";
  try {
    lw::read_grids(dir.path().string());
    FAIL() << "no error";
  } catch (const lw::InputError &e) {
    EXPECT_NE(std::string(e.what()).find("desk.csv"), std::string::npos) << e.what();
    EXPECT_NE(e.where().find("line 3"), std::string::npos) << e.what();
    EXPECT_NE(e.where().find("column z"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "grids" / "desk.csv") << "x,y,z,E_lx\n1,2,3,4\n";
  EXPECT_THROW(lw::read_grids(dir.path().string()), lw::InputError);  // no normal columns
}

// --- The command line and its screenshots ---

TEST(ViewCli, UnknownViewIsBadInputListingTheViews) {
  TempDir dir;
  fs::create_directories(dir / "out");
  lw::write_baked((dir / "out" / "solution.lwb").string(), flat_quad(lw::Rgb::Constant(1)));
  const CliResult r = run_lightwell("", "view " + quoted(dir / "out") + " --view nowhere --screenshot " +
                                            quoted(dir / "x.png"),
                                    dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("front"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.png"));

  const CliResult missing = run_lightwell("", "view " + quoted(dir / "nothing-here"), dir.path());
  EXPECT_EQ(missing.status, 2) << missing.err;
  EXPECT_NE(missing.err.find("solution.lwb"), std::string::npos) << missing.err;
}

TEST(ViewCli, WithoutADisplayItSaysSoAndFails) {
  TempDir dir;
  fs::create_directories(dir / "out");
  lw::write_baked((dir / "out" / "solution.lwb").string(), flat_quad(lw::Rgb::Constant(1)));
  // The window: no display, no fallback.
  const CliResult w = run_lightwell("env -u DISPLAY", "view " + quoted(dir / "out"), dir.path());
  EXPECT_EQ(w.status, 1) << w.err;  // an exit, not a crash (-1)
  EXPECT_NE(w.err.find("no X display"), std::string::npos) << w.err;
  // A screenshot with the private Xvfb switched off.
  const CliResult s = run_lightwell("env -u DISPLAY LIGHTWELL_NO_XVFB=1",
                                    "view " + quoted(dir / "out") + " --screenshot " + quoted(dir / "x.png"),
                                    dir.path());
  EXPECT_EQ(s.status, 1) << s.err;
  EXPECT_NE(s.err.find("no X display"), std::string::npos) << s.err;
  EXPECT_NE(s.err.find("xvfb"), std::string::npos) << s.err;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  // A display that is not there.
  const CliResult bad = run_lightwell("env DISPLAY=:4711 LIGHTWELL_NO_XVFB=1",
                                      "view " + quoted(dir / "out") + " --screenshot " + quoted(dir / "x.png"),
                                      dir.path());
  EXPECT_EQ(bad.status, 1) << bad.err;
  EXPECT_NE(bad.err.find(":4711"), std::string::npos) << bad.err;
}

TEST(ViewScreenshot, WithoutADisplayItStartsItsOwnXvfb) {
  if (!on_path("Xvfb")) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb)";
  TempDir dir;
  fs::create_directories(dir / "out");
  lw::write_baked((dir / "out" / "solution.lwb").string(), flat_quad(lw::Rgb::Constant(1)));
  const CliResult r = run_lightwell("env -u DISPLAY",
                                    "view " + quoted(dir / "out") + " --screenshot " + quoted(dir / "a" / "x.png"),
                                    dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const Image img = read_png(dir / "a" / "x.png");
  EXPECT_EQ(img.width, 64);  // the view's size
  EXPECT_EQ(img.height, 48);
  for (const auto &e : fs::directory_iterator(dir / "a"))  // written atomically: no temporary left
    EXPECT_EQ(e.path().filename(), "x.png");
}

TEST(ViewScreenshot, UniformPatchPixelIsTheComputedColour) {
  REQUIRE_DISPLAY();
  TempDir dir;
  fs::create_directories(dir / "out");
  const lw::Rgb b(0.9, 0.45, 0.12);  // lm/m²
  lw::write_baked((dir / "out" / "solution.lwb").string(), flat_quad(b));
  const CliResult r = run_lightwell(display_env(),
                                    "view " + quoted(dir / "out") + " --exposure 1 --size 40 30 --screenshot " +
                                        quoted(dir / "q.png"),
                                    dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const Image img = read_png(dir / "q.png");
  ASSERT_EQ(img.width, 40);
  ASSERT_EQ(img.height, 30);
  const lw::Srgb8 want = lw::display_colour(b / M_PI, 1);
  const unsigned char *p = img.at(20, 15);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(int(p[k]), int(want[std::size_t(k)]), 1) << "channel " << k;
}

double mean_channel(const Image &img, int x0, int x1, int k) {
  double s = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < x1; ++x) s += img.at(x, y)[k];
  return s / (double(x1 - x0) * img.height);
}

TEST(ViewScreenshot, CornellBoxFromThePublishedCamera) {
  REQUIRE_DISPLAY();
  TempDir dir;
  const CliResult r = run_lightwell(display_env(),
                                    "view " + quoted(cornell_outdir()) + " --view camera --screenshot " +
                                        quoted(dir / "cb.png"),
                                    dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const Image img = read_png(dir / "cb.png");
  ASSERT_EQ(img.width, 512);  // the scene's camera is 512 × 512
  ASSERT_EQ(img.height, 512);
  double total = 0;
  for (unsigned char c : img.rgb) total += c;
  EXPECT_GT(total / double(img.rgb.size()), 40) << "the picture is (nearly) black";
  // The red wall is on the left, the green one on the right.
  const int third = img.width / 3;
  const double left_red = mean_channel(img, 0, third, 0) - mean_channel(img, 0, third, 1);
  const double right_red = mean_channel(img, 2 * third, img.width, 0) - mean_channel(img, 2 * third, img.width, 1);
  EXPECT_GT(left_red, right_red + 20) << "left R-G " << left_red << ", right R-G " << right_red;
  EXPECT_GT(left_red, 0);
  EXPECT_LT(right_red, 0);
}

// The legend's colour ramp: a column in the image's right half whose pixels, bottom to top,
// walk the false-colour ramp from its low end to its high end. Returns the ramp span found.
double legend_ramp_span(const Image &img) {
  std::vector<lw::Srgb8> ramp;
  for (int i = 0; i <= 255; ++i) ramp.push_back(lw::false_colour_ramp(i / 255.0));
  double best = 0;
  for (int x = img.width / 2; x < img.width; ++x) {
    double lo = 2, hi = -1, last = -1;
    int monotone = 0, on_ramp = 0;
    for (int y = img.height - 1; y >= 0; --y) {
      const unsigned char *p = img.at(x, y);
      int best_i = -1, best_d = 1 << 30;
      for (int i = 0; i < 256; ++i) {
        int d = 0;
        for (int k = 0; k < 3; ++k) d += (p[k] - ramp[std::size_t(i)][std::size_t(k)]) * (p[k] - ramp[std::size_t(i)][std::size_t(k)]);
        if (d < best_d) best_d = d, best_i = i;
      }
      if (best_d > 3 * 6 * 6) continue;  // not a ramp colour
      const double t = best_i / 255.0;
      ++on_ramp;
      if (t >= last) ++monotone;
      last = t;
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (on_ramp > img.height / 3 && monotone > 0.95 * on_ramp) best = std::max(best, hi - lo);
  }
  return best;
}

TEST(ViewScreenshot, FalseColourLuxHasItsLegend) {
  REQUIRE_DISPLAY();
  TempDir dir;
  const std::string base = "view " + quoted(cornell_outdir()) + " --size 400 400 --screenshot ";
  const CliResult lux = run_lightwell(display_env(), base + quoted(dir / "lux.png") + " --false-color lux", dir.path());
  ASSERT_EQ(lux.status, 0) << lux.err;
  const CliResult plain = run_lightwell(display_env(), base + quoted(dir / "plain.png"), dir.path());
  ASSERT_EQ(plain.status, 0) << plain.err;
  const Image a = read_png(dir / "lux.png"), b = read_png(dir / "plain.png");
  ASSERT_EQ(a.width, 400);
  ASSERT_EQ(b.width, 400);
  EXPECT_GT(legend_ramp_span(a), 0.9) << "no colour ramp at the right of the false-colour image";
  EXPECT_LT(legend_ramp_span(b), 0.5) << "a colour ramp where no legend should be";
}

// --- Keys and mouse ---

lw::Vec3 cam_vec(const double *p) { return {p[0], p[1], p[2]}; }

// A z-up scene without views (a Honeybee model) opens upright: the camera's up is +z, it looks
// down on the scene from above one corner, and mouse look yaws about +z.
TEST(ViewStyle, ZUpSceneOpensUpright) {
  lw::BakedSolution b = flat_quad(lw::Rgb::Constant(1));  // a floor in z = 0
  b.views.clear();
  b.up = lw::Vec3::UnitZ();
  lw::ViewOptions o;
  o.outdir = "unused";
  lw::viewer::ViewerScene scene(std::move(b), {}, o);
  EXPECT_EQ(scene.world_up(), lw::Vec3::UnitZ());
  vtkCamera *cam = scene.renderer()->GetActiveCamera();
  const lw::Vec3 up = cam_vec(cam->GetViewUp()), eye = cam_vec(cam->GetPosition()), focal = cam_vec(cam->GetFocalPoint());
  const lw::Vec3 d = (focal - eye).normalized();
  EXPECT_GT(eye.z(), focal.z());                        // from above
  EXPECT_NEAR(up.dot(d), 0, 1e-9);                       // a proper camera frame
  EXPECT_NEAR(up.normalized().dot((lw::Vec3::UnitZ() - lw::Vec3::UnitZ().dot(d) * d).normalized()), 1, 1e-9);  // no roll
  vtkNew<lw::viewer::ViewerStyle> style;
  style->set_scene(&scene);
  style->look(90, 0);
  const lw::Vec3 d2 = (cam_vec(cam->GetFocalPoint()) - cam_vec(cam->GetPosition())).normalized();
  EXPECT_NEAR(d2.z(), d.z(), 1e-9);  // a yaw about +z keeps the elevation
  EXPECT_NEAR(d2.dot(d), d.z() * d.z(), 1e-9);
}

TEST(ViewStyle, KeysDriveTheCameraAndTheScene) {
  lw::BakedSolution b = flat_quad(lw::Rgb::Constant(1));
  lw::View side = b.views[0];
  side.name = "side";
  side.eye_m = {3, 0, 0.5};
  b.views.push_back(side);
  const lw::BakedSolution copy = b;
  lw::ViewOptions o;
  o.outdir = "unused";
  lw::viewer::ViewerScene scene(std::move(b), {}, o);
  vtkNew<vtkRenderWindowInteractor> rwi;  // no window: events go straight to the style
  vtkNew<lw::viewer::ViewerStyle> style;
  style->set_scene(&scene);
  rwi->SetInteractorStyle(style);
  auto key = [&](const char *sym, char code = 0, int shift = 0) {
    rwi->SetKeyEventInformation(0, shift, code, 1, sym);
    rwi->InvokeEvent(vtkCommand::KeyPressEvent);
  };
  vtkCamera *cam = scene.renderer()->GetActiveCamera();
  const double step = std::sqrt(8.0) / 100;  // diagonal / 100
  EXPECT_NEAR(style->step_m(), step, 1e-12);
  EXPECT_EQ(scene.current_view(), 0);
  EXPECT_NEAR((cam_vec(cam->GetPosition()) - lw::Vec3(0, 0, 3)).norm(), 0, 1e-12);

  key("w", 'w');  // forward, level: the view looks along −z
  EXPECT_NEAR((cam_vec(cam->GetPosition()) - lw::Vec3(0, 0, 3 - step)).norm(), 0, 1e-12);
  key("Right");   // strafe right: +x
  key("r", 'r');  // up: +y
  EXPECT_NEAR((cam_vec(cam->GetPosition()) - lw::Vec3(step, step, 3 - step)).norm(), 0, 1e-12);
  EXPECT_NEAR((cam_vec(cam->GetFocalPoint()) - lw::Vec3(step, step, -step)).norm(), 0, 1e-12);  // moved along
  key("bracketright", ']');
  EXPECT_NEAR(style->step_m(), 2 * step, 1e-12);

  // Mouse look: yaw about the scene's up, pitch stopped short of straight up.
  style->look(90, 0);
  const lw::Vec3 d = (cam_vec(cam->GetFocalPoint()) - cam_vec(cam->GetPosition())).normalized();
  EXPECT_NEAR((d - lw::Vec3(-1, 0, 0)).norm(), 0, 1e-9);
  style->look(0, 120);
  const lw::Vec3 d2 = (cam_vec(cam->GetFocalPoint()) - cam_vec(cam->GetPosition())).normalized();
  EXPECT_NEAR(std::asin(d2.y()) * 180 / M_PI, 89, 1e-6);

  // Exposure: half a stop per key, `e` back to automatic.
  const double auto_ev = lw::auto_exposure_ev(copy);
  EXPECT_TRUE(scene.auto_exposure());
  EXPECT_NEAR(scene.exposure_ev(), auto_ev, 1e-12);
  key("plus", '+');
  EXPECT_FALSE(scene.auto_exposure());
  EXPECT_NEAR(scene.exposure_ev(), auto_ev + 0.5, 1e-12);
  key("minus", '-');
  key("minus", '-');
  EXPECT_NEAR(scene.exposure_ev(), auto_ev - 0.5, 1e-12);
  key("e", 'e');
  EXPECT_TRUE(scene.auto_exposure());

  // Colour modes, edges, back faces, help.
  key("c", 'c');
  EXPECT_EQ(scene.false_colour(), lw::FalseColour::Illuminance);
  key("c", 'c');
  EXPECT_EQ(scene.false_colour(), lw::FalseColour::Luminance);
  key("c", 'c');
  EXPECT_EQ(scene.false_colour(), lw::FalseColour::Off);
  key("p", 'p');
  EXPECT_TRUE(scene.edges());
  key("b", 'b');
  EXPECT_TRUE(scene.back_faces());
  key("g", 'g');
  EXPECT_FALSE(scene.grids_visible());  // this scene has none
  key("h", 'h');
  EXPECT_TRUE(scene.help_visible());

  // Named views, and the whole scene.
  key("v", 'v');
  EXPECT_EQ(scene.current_view(), 1);
  EXPECT_NEAR((cam_vec(cam->GetPosition()) - lw::Vec3(3, 0, 0.5)).norm(), 0, 1e-12);
  key("V", 'V', 1);
  EXPECT_EQ(scene.current_view(), 0);
  key("2", '2');
  EXPECT_EQ(scene.current_view(), 1);
  key("0", '0');
  EXPECT_EQ(scene.current_view(), -1);

  // VTK's own keys are off: `w` does not switch to wireframe, `s` not to surface.
  EXPECT_EQ(scene.renderer()->GetActors()->GetLastActor()->GetProperty()->GetRepresentation(), VTK_SURFACE);
  // Walk mode: the wheel steps forward instead of zooming.
  key("m", 'm');
  EXPECT_TRUE(style->walking());
  const lw::Vec3 before = cam_vec(cam->GetPosition());
  rwi->InvokeEvent(vtkCommand::MouseWheelForwardEvent);
  EXPECT_NEAR((cam_vec(cam->GetPosition()) - before).norm(), style->step_m(), 1e-9);
}

// The X window of a running `lightwell view`, found by its title; 0 if none yet.
Window find_viewer_window(Display *d, Window w) {
  char *name = nullptr;
  if (XFetchName(d, w, &name) && name) {
    const bool ok = std::strstr(name, "lightwell view") != nullptr;
    XFree(name);
    if (ok) return w;
  }
  Window root, parent, *kids = nullptr;
  unsigned n = 0;
  if (!XQueryTree(d, w, &root, &parent, &kids, &n)) return 0;
  Window found = 0;
  for (unsigned i = 0; i < n && !found; ++i) found = find_viewer_window(d, kids[i]);
  if (kids) XFree(kids);
  return found;
}

void send_key(Display *d, Window w, const char *keysym) {
  XKeyEvent e{};
  e.display = d;
  e.window = w;
  e.root = DefaultRootWindow(d);
  e.same_screen = True;
  e.keycode = XKeysymToKeycode(d, XStringToKeysym(keysym));
  e.type = KeyPress;
  XSendEvent(d, w, True, KeyPressMask, reinterpret_cast<XEvent *>(&e));
  e.type = KeyRelease;
  XSendEvent(d, w, True, KeyReleaseMask, reinterpret_cast<XEvent *>(&e));
  XFlush(d);
}

TEST(ViewWindow, OpensTakesKeysAndQuits) {
  REQUIRE_DISPLAY();
  TempDir dir;
  fs::create_directories(dir / "out");
  lw::write_baked((dir / "out" / "solution.lwb").string(), flat_quad(lw::Rgb::Constant(1)));
  const std::string display = Xvfb::get().display();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("DISPLAY", display.c_str(), 1);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(LIGHTWELL_BINARY, LIGHTWELL_BINARY, "view", (dir / "out").c_str(), static_cast<char *>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(pid, 0);
  Display *d = XOpenDisplay(display.c_str());
  ASSERT_NE(d, nullptr);
  Window w = 0;
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 100 && !w && !exited; ++i) {  // up to 10 s for the window
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    w = find_viewer_window(d, DefaultRootWindow(d));
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
  }
  EXPECT_FALSE(exited) << "the viewer ended before its window opened, status " << status;
  EXPECT_NE(w, 0u) << "no viewer window";
  if (w && !exited) {
    for (const char *k : {"h", "c", "p", "m", "w", "a", "plus", "e", "v", "0", "q"}) {
      send_key(d, w, k);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (int i = 0; i < 100 && !exited; ++i) {  // `q` quits
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      exited = ::waitpid(pid, &status, WNOHANG) == pid;
    }
    EXPECT_TRUE(exited) << "`q` did not quit";
    if (exited) {
      EXPECT_TRUE(WIFEXITED(status)) << "the viewer crashed";
      EXPECT_EQ(WEXITSTATUS(status), 0);
    }
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  XCloseDisplay(d);
}

}  // namespace
