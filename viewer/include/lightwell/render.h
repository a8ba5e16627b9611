// lightwell — the final ray-traced pass: Whitted-style specular reflection and refraction
// over the baked vertex radiosities, to HDR radiance images and display images
// (docs/render.md).
//
// Units: radiance in cd/m² per linear Rec.709 channel (the baked radiosity B in lm/m², over
// π), illuminance in lx, lengths in m. The photometric value of a pixel is
// Y = 0.2126 R + 0.7152 G + 0.0722 B (lw::luminance_y).
#pragma once

#include "lightwell/radiosity.h"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lw {

// ---- Optics ------------------------------------------------------------------------------
// Directions are unit vectors; `i` is the incident direction (travelling towards the
// surface) and `n` the unit normal on the incident side (n·i < 0).
namespace optics {

// The mirror direction of i about n: i − 2 (n·i) n.
Vec3 reflect(const Vec3 &i, const Vec3 &n);

// Snell's law for the relative index η = n1 / n2 (incident medium over the other):
// t = η i + (η c1 − c2) n with c1 = −n·i and c2 = sqrt(1 − η² (1 − c1²)). Returns false
// under total internal reflection (c2² < 0), leaving *t untouched.
bool refract(const Vec3 &i, const Vec3 &n, double eta, Vec3 *t);

// Schlick's approximation of the Fresnel reflectance going from index n1 into n2, for
// cos_i = −n·i: R0 + (1 − R0)(1 − c)⁵ with R0 = ((n1 − n2)/(n1 + n2))², where c is the
// cosine on the optically thinner side (cos_i when n1 ≤ n2, else the transmitted cosine).
// 1 under total internal reflection.
double schlick(double cos_i, double n1, double n2);

// What an interface n1 → n2 does with light arriving along i: the Fresnel split
// (reflect + transmit = 1) and both directions. Under total internal reflection
// reflect = 1, transmit = 0 and `transmitted` is zero.
struct FresnelSplit {
  double reflect = 1, transmit = 0;
  bool total_internal = false;
  Vec3 reflected{0, 0, 0}, transmitted{0, 0, 0};
};
FresnelSplit fresnel_split(const Vec3 &i, const Vec3 &n, double n1, double n2);

// The critical angle (rad) from n1 into n2 < n1: asin(n2 / n1); π/2 when n1 ≤ n2.
double critical_angle(double n1, double n2);

}  // namespace optics

// ---- Cameras -----------------------------------------------------------------------------

// A pinhole camera from a scene view: eye, look-at, up, vertical field of view. Its image
// plane has x to the right and y down, in pixels: (0, 0) is the top-left corner of the
// top-left pixel, (width, height) the bottom-right corner of the last one.
struct Camera {
  Vec3 eye{0, 0, 0};
  Vec3 forward{0, 0, 1}, right{-1, 0, 0}, up{0, 1, 0};  // unit, right = forward × up
  double tan_half_vfov = 0.414;
  int width = 1, height = 1;

  static Camera from_view(const View &view, int width, int height);
  Vec3 direction(double x, double y) const;  // unit direction through image point (x, y)
};

// ---- Images ------------------------------------------------------------------------------

// Row-major pixels, the top row first, channels interleaved.
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;
  std::vector<std::string> channel_names;  // e.g. R, G, B; empty: named by the writer

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, 0.0f) {}
  float &at(int x, int y, int c) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(std::size_t(y) * width + x) * channels + c]; }
};

// ---- The render pass ---------------------------------------------------------------------

enum class DiffuseMode {
  Interpolated,  // the baked vertex radiosities, interpolated with the hit's barycentrics
  FinalGather,   // direct light recomputed per sample, plus the baked indirect part
  Flat,          // the hit patch's own radiosity (no interpolation): a reference for tests
};
const char *diffuse_mode_name(DiffuseMode m);  // "interpolated", "final-gather", "flat"

struct RenderSettings {
  int width = 0, height = 0;  // 0: the view's size
  int spp = 0;                // samples per pixel (stratified); 0: the view's
  bool jitter = true;         // jitter within each stratum (false: stratum centres)
  // Classic adaptive subsampling instead of --spp: trace the pixel's corners and split a
  // square into four while its corners differ by more than `adaptive_threshold` (contrast
  // |a − b| / (a + b) in any channel), at most `adaptive_depth` times (1/2^depth pixel).
  bool adaptive = false;
  double adaptive_threshold = 0.1;
  int adaptive_depth = 3;
  DiffuseMode diffuse = DiffuseMode::Interpolated;
  int max_depth = 5;          // ray-tree depth: the primary ray is depth 1
  double min_weight = 0.05;   // a branch whose accumulated weight (max channel) falls below stops
  // Highlights of emitter patches: light samples per emitter patch and samples of the
  // highlight lobe per shading point, combined by multiple importance sampling (power heuristic).
  int emitter_samples = 4;
  int lobe_samples = 4;
  // Specular faces of one surface that meet at a small angle (a meshed sphere) reflect and
  // refract about normals interpolated across them, as the curved surface would.
  bool smooth_normals = true;
  Rgb background{0, 0, 0};    // radiance of a miss (cd/m²)
  bool illuminance = false;   // also the illuminance (lx) at the first diffuse hit
  int tile_size = 16;         // pixels; results do not depend on it
  std::uint64_t seed = 1;
};

struct RenderStats {
  std::uint64_t samples = 0;        // camera samples (primary rays)
  std::uint64_t secondary_rays = 0; // reflection, refraction and highlight-lobe rays (closest hit)
  std::uint64_t shadow_rays = 0;    // occlusion rays (highlights, final gather)
  double seconds = 0;          // the pixel loop (s)
  double prepare_seconds = 0;  // one-off set-up for this render: final gather's split, smoothing (s)
  std::uint64_t rays() const { return samples + secondary_rays + shadow_rays; }
};

struct RenderResult {
  Image radiance;     // RGB, cd/m² per channel
  Image illuminance;  // 1 channel, lx (photometric Y), when settings.illuminance; else empty
  RenderStats stats;
  DiffuseMode mode = DiffuseMode::Interpolated;
  int width = 0, height = 0, spp = 0;
};

// The renderer over one baked solution: builds the ray engine once; thread-safe to render
// from. Every sample position comes from a hash of its pixel and sample index, so an image
// is the same for any thread count and tile size.
class Renderer {
public:
  // `solve_form_factors`: the form-factor settings of the solve that made `baked` (seed,
  // rays per pair), so that final gather subtracts the very direct light the solve added.
  explicit Renderer(BakedSolution baked, FormFactorSettings solve_form_factors = {});
  ~Renderer();
  Renderer(const Renderer &) = delete;
  Renderer &operator=(const Renderer &) = delete;

  const BakedSolution &baked() const;
  // The view of that name; "" gives the first. Throws std::runtime_error naming the views.
  const View &view(const std::string &name) const;

  RenderResult render(const View &view, const RenderSettings &settings) const;

  // The radiance (cd/m²) arriving along one ray, as render() computes it per sample.
  Rgb radiance(const Vec3 &origin, const Vec3 &dir, const RenderSettings &settings,
               std::uint64_t sample_id = 0) const;

  // The dominant path of one ray through specular surfaces (smooth normals), for tests: at
  // each hit it follows the refracted ray where there is one (else the reflected one) and
  // stops at the first surface with neither, at a miss, or after max_depth hits.
  struct PathVertex {
    Vec3 position_m{0, 0, 0};
    Vec3 normal{0, 0, 0};   // geometric normal, flipped to face the incoming ray
    Vec3 incoming{0, 0, 0}, outgoing{0, 0, 0};  // unit; outgoing is zero at the last vertex
    int patch = -1;
    bool front = true;           // the ray hit the patch's front side
    bool refracted = false, total_internal = false;
  };
  std::vector<PathVertex> follow(const Vec3 &origin, const Vec3 &dir, int max_depth = 16) const;

  // Final gather's split of each patch's incident illuminance (lx, RGB): direct from point
  // sources and emitters, as the solve computes it, and the rest (indirect).
  const std::vector<Rgb> &face_direct_lx() const;
  const std::vector<Rgb> &face_indirect_lx() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- Outputs -----------------------------------------------------------------------------

using ImageAttributes = std::map<std::string, std::string>;

// Writes float pixels to an OpenEXR file (linear, zip-compressed), atomically (a temporary
// file beside it, then a rename). Attributes go into the header as strings.
void write_exr(const std::string &path, const Image &image, const ImageAttributes &attributes = {});
// Reads any image OpenImageIO reads, as float, and its header's string attributes if asked.
// Throws InputError.
Image read_image(const std::string &path, ImageAttributes *attributes = nullptr);

// The log-average (geometric mean) luminance of an RGB radiance image (cd/m²) over the
// pixels that are not black; 0 if all are.
double log_average_luminance(const Image &radiance);
// Exposure value at ISO 100 that a reflected-light meter (K = 12.5) gives for luminance L:
// EV100 = log2(L · 100 / 12.5).
double ev100_for_luminance(double luminance_cd_m2);
// Tone mapping for display: saturation-based exposure (luminance 1.2 · 2^EV100 cd/m² maps
// to white), clipped, then the sRGB transfer curve. Returns RGB in [0, 1].
Image tone_map(const Image &radiance, double ev100);

// A false-colour scale: bands between the steps 1, 1.5, 2, 3, 5, 7 of each decade (a log
// scale), lo to hi.
struct FalseColorScale {
  std::string unit;                // "cd/m2" or "lx"
  std::vector<double> bounds;      // band edges, ascending: bounds.size() − 1 bands
};
// The scale for a one-channel image of values: hi is the step at or above the 99th
// percentile of its non-zero values, lo the step at or below the 1st, kept within one to
// three decades below hi.
FalseColorScale false_color_scale(const Image &values, const std::string &unit);
// The legend's title: "illuminance (lx), log scale" or "luminance (cd/m²), log scale".
std::string false_color_title(const FalseColorScale &scale);
// The false-colour picture of a one-channel image, with a legend strip below it: the title
// with the unit, the band colours and their edges in numbers, in DejaVu Sans at 1/28 of the
// image's width (fonts-dejavu-core; throws std::runtime_error without it). RGB in [0, 1],
// sRGB-encoded.
Image false_color(const Image &values, const FalseColorScale &scale);
// Writes 8-bit sRGB to PNG (or any 8-bit format by extension), atomically.
void write_display_image(const std::string &path, const Image &srgb, const ImageAttributes &attributes = {});

}  // namespace lw
