// lightwell — the interactive viewer: a baked solution drawn with VTK (`lightwell view`).
//
// The colour pipeline lives here, in project types, so that tests can check it without a
// window: vertex radiosity B (lm/m² per RGB channel) → radiance L = B/π (cd/m² per
// channel, the patches being Lambertian) → exposure L·2^EV → clip to [0, 1] → sRGB
// encoding → 8-bit colour. VTK only draws the result (docs/viewer.md).
#pragma once

#include "lightwell/radiosity.h"

#include <array>
#include <filesystem>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lw {

using Srgb8 = std::array<std::uint8_t, 3>;

// --- The colour pipeline ---

// The sRGB transfer function (IEC 61966-2-1) of a linear value, clipped to [0, 1] first.
double srgb_encode(double linear);
// A linear Rec.709/sRGB colour, each channel clipped to [0, 1], encoded and rounded to 8 bits.
Srgb8 srgb8(const Rgb &linear);

// The display colour of a radiance L (cd/m² per channel) at exposure EV: srgb8(L · 2^EV).
// EV is in stops: EV 0 shows 1 cd/m² as full white.
Srgb8 display_colour(const Rgb &radiance_cd_m2, double exposure_ev);

// Every vertex's display colour: display_colour(vertex_radiosity[v] / π, exposure_ev).
std::vector<Srgb8> vertex_display_colours(const BakedSolution &b, double exposure_ev);

// Area-weighted log-average luminance of the surfaces (cd/m², photometric Y of B/π per
// face), exp(Σ A_i ln(δ + L_i) / Σ A_i), with δ = 10⁻⁴ × the area-weighted mean luminance
// so that black patches do not pull it to zero. 0 for a scene without light.
double log_average_luminance_cd_m2(const BakedSolution &b);

// The exposure that shows the log-average luminance as middle grey (0.18 linear):
// log2(0.18 / L_avg). 0 for a scene without light.
double auto_exposure_ev(const BakedSolution &b);

// --- False colour ---

enum class FalseColour { Off, Illuminance, Luminance };  // not "None": X11 defines that
const char *false_colour_title(FalseColour f);  // the legend's title, with its unit

// Illuminance at each vertex (lx, photometric Y): the area-weighted mean of the incident
// illuminance (face_irradiance_lx) of the faces around it.
std::vector<double> vertex_illuminance_lx(const BakedSolution &b);
// Luminance at each vertex (cd/m², photometric Y of vertex_radiosity / π).
std::vector<double> vertex_luminance_cd_m2(const BakedSolution &b);

// The false-colour ramp at t ∈ [0, 1] (clipped), from dark blue (low) through green and
// yellow to dark red (high): Google's Turbo map, as 8-bit sRGB.
Srgb8 false_colour_ramp(double t);
// A value's false colour on [lo, hi]: the ramp at (v − lo) / (hi − lo); values above hi
// (light sources seen in luminance) are white.
Srgb8 false_colour(double value, double lo, double hi);
constexpr Srgb8 kAboveRangeColour{255, 255, 255};

// The default false-colour range: 0 to the largest value at a vertex of a non-emitting
// face (and at a grid point, for illuminance), so that light sources do not squash it.
std::array<double, 2> false_colour_range(const BakedSolution &b, FalseColour f,
                                         const std::vector<double> &vertex_values,
                                         const std::vector<double> &grid_values_lx = {});

// --- Measurement grids ---

// One grid as `lightwell solve` writes it to OUTDIR/grids/NAME.csv.
struct MeasurementGrid {
  std::string name;  // the file's stem
  std::vector<Vec3> position_m, normal;
  std::vector<double> e_lx, e_direct_lx, e_indirect_lx;  // illuminance (lx)
};
// Reads one grid file as `lightwell solve` writes it. Throws InputError naming the file and
// line of a malformed row.
MeasurementGrid read_grid_csv(const std::filesystem::path &path);
// Reads OUTDIR/grids/*.csv, sorted by name; no folder means no grids. Throws InputError
// naming the file and line of a malformed row.
std::vector<MeasurementGrid> read_grids(const std::string &outdir);

// --- The viewer ---

struct ViewOptions {
  std::string outdir;              // holds solution.lwb and grids/
  std::string screenshot;          // PNG to write offscreen; empty: an interactive window
  std::string view;                // named view to start at; empty: the first, else the whole scene
  FalseColour false_colour = FalseColour::Off;
  std::optional<std::array<double, 2>> range;  // false-colour range; default false_colour_range
  int width = 0, height = 0;       // 0: the view's size, else 1024 × 768
  std::optional<double> exposure_ev;  // nullopt: automatic
  bool edges = false;              // draw the patch edges
  bool grids = false;              // draw the measurement grids
};

// Opens the viewer, or writes the screenshot. Both need an X display with GLX (Debian's
// VTK has no EGL or OSMesa): $DISPLAY, or for a screenshot without one a private Xvfb that
// lives as long as the call (not if $LIGHTWELL_NO_XVFB is set). Throws InputError for a
// missing or bad solution, grid file or view name, and std::runtime_error when there is no
// display or no OpenGL; it never aborts: the display is checked before VTK opens it.
void run_viewer(const ViewOptions &options);

}  // namespace lw
