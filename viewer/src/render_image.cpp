// The final pass's outputs: EXR radiance, tone-mapped sRGB, and false-colour pictures with
// a legend, written through OpenImageIO, atomically.
#include "lightwell/render.h"
#include "lightwell/view.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace lw {

namespace fs = std::filesystem;

namespace {

// A temporary name beside `path` with the same extension, so that OpenImageIO picks the
// same format: dir/.NAME.tmp-PID-K.EXT.
std::string temp_beside(const fs::path &path) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + path.filename().string() + ".tmp-" + std::to_string(getpid()) + "-" +
                           std::to_string(counter++) + path.extension().string();
  return (path.parent_path() / name).string();
}

void write_atomic(const std::string &path, const Image &img, OIIO::TypeDesc type, const void *data,
                  const ImageAttributes &attrs, bool compress) {
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = temp_beside(target);
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) throw std::runtime_error("cannot write " + path + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(img.width, img.height, img.channels, type);
  if (!img.channel_names.empty() && int(img.channel_names.size()) == img.channels) spec.channelnames = img.channel_names;
  if (compress) spec.attribute("compression", "zip");
  spec.attribute("Software", "lightwell " LIGHTWELL_VERSION);
  // No DateTime (OpenImageIO writes the clock's otherwise): an image is a function of its
  // inputs alone, byte for byte (docs/solver.md, determinism); the file's mtime says when.
  spec.attribute("DateTime", "");
  for (const auto &[k, v] : attrs) spec.attribute(k, v);
  const bool ok = out->open(tmp, spec) && out->write_image(type, data) && out->close();
  if (!ok) {
    const std::string err = out->geterror();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + err);
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": rename failed");
  }
}

// Google's Turbo colour map (Mikhailov, 2019), polynomial approximation; x in [0, 1],
// sRGB-encoded output.
Rgb turbo(double x) {
  const Srgb8 c = false_colour_ramp(x);  // the viewer's Turbo (view.h)
  return Rgb(c[0], c[1], c[2]) / 255.0;
}

// The legend's steps per decade: 1, 1.5, 2, 3, 5, 7 (about 1.5 apart on a log scale).
constexpr double kSteps[] = {1.0, 1.5, 2.0, 3.0, 5.0, 7.0};

// The step at or above x > 0 (up), or at or below it (down).
double nice_step(double x, bool up) {
  const double k = std::floor(std::log10(x));
  const double p = std::pow(10.0, k), m = x / p;
  if (up) {
    for (double s : kSteps)
      if (m <= s * (1 + 1e-9)) return s * p;
    return 10 * p;
  }
  double best = 1.0;
  for (double s : kSteps)
    if (m >= s * (1 - 1e-9)) best = s;
  return best * p;
}

// A legend number: compact, at most a few characters.
std::string label(double v) {
  char buf[32];
  if (v >= 1e4) std::snprintf(buf, sizeof buf, "%gk", v / 1000);
  else if (v >= 1e-3) std::snprintf(buf, sizeof buf, "%g", v);
  else {
    const int e = int(std::floor(std::log10(v) + 1e-9));
    std::snprintf(buf, sizeof buf, "%.0fe%d", v / std::pow(10.0, e), e);
  }
  return buf;
}

}  // namespace

void write_exr(const std::string &path, const Image &image, const ImageAttributes &attributes) {
  write_atomic(path, image, OIIO::TypeDesc::FLOAT, image.pixels.data(), attributes, true);
}

Image read_image(const std::string &path, ImageAttributes *attributes) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, "", "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec &spec = in->spec();
  if (attributes)
    for (const auto &p : spec.extra_attribs)
      if (p.type() == OIIO::TypeDesc::STRING) (*attributes)[p.name().string()] = p.get_string();
  Image img(spec.width, spec.height, spec.nchannels);
  img.channel_names = spec.channelnames;
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError(path, "", "cannot read the image: " + in->geterror());
  in->close();
  return img;
}

double log_average_luminance(const Image &rgb) {
  double sum = 0;
  std::size_t n = 0;
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x) {
      const double Y = luminance_y(Rgb(rgb.at(x, y, 0), rgb.at(x, y, 1), rgb.at(x, y, 2)));
      if (Y > 0 && std::isfinite(Y)) {
        sum += std::log(Y);
        ++n;
      }
    }
  return n ? std::exp(sum / double(n)) : 0.0;
}

double ev100_for_luminance(double L) { return std::log2(std::max(L, 1e-12) * 100.0 / 12.5); }

Image tone_map(const Image &rgb, double ev100) {
  const double exposure = 1.0 / (1.2 * std::pow(2.0, ev100));
  Image out(rgb.width, rgb.height, 3);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = float(srgb_encode(exposure * rgb.at(x, y, c)));
  return out;
}

FalseColorScale false_color_scale(const Image &values, const std::string &unit) {
  std::vector<float> v;
  for (float f : values.pixels)
    if (f > 0 && std::isfinite(f)) v.push_back(f);
  double lo = 0.1, hi = 1;
  if (!v.empty()) {
    auto percentile = [&](double q) {
      const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size())));
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
      return double(v[k]);
    };
    hi = nice_step(percentile(0.99), true);
    lo = nice_step(percentile(0.01), false);
  }
  lo = std::clamp(lo, hi / 1000, hi / 10);  // one to three decades
  FalseColorScale s;
  s.unit = unit;
  const int k0 = int(std::floor(std::log10(lo))) - 1, k1 = int(std::ceil(std::log10(hi))) + 1;
  for (int k = k0; k <= k1; ++k)
    for (double m : kSteps) {
      const double b = m * std::pow(10.0, k);
      if (b >= lo * (1 - 1e-9) && b <= hi * (1 + 1e-9)) s.bounds.push_back(b);
    }
  return s;
}

namespace {

// The legend's text: DejaVu Sans (Debian's fonts-dejavu-core), drawn by OpenImageIO's
// FreeType text rendering. A missing font is an error that names the package.
constexpr const char *kLegendFont = "DejaVuSans";

int text_width(const std::string &text, int size_px) {
  const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, size_px, kLegendFont);
  if (!r.defined())
    throw std::runtime_error("cannot draw the false-colour legend: the font DejaVu Sans was not found "
                             "(Debian package fonts-dejavu-core): " + OIIO::geterror());
  return r.width();
}

void draw_text(OIIO::ImageBuf &buf, int x, int top_y, const std::string &text, int size_px) {
  const float white[3] = {1, 1, 1};
  if (!OIIO::ImageBufAlgo::render_text(buf, x, top_y, text, size_px, kLegendFont, white, OIIO::ImageBufAlgo::TextAlignX::Left,
                                       OIIO::ImageBufAlgo::TextAlignY::Top))
    throw std::runtime_error("cannot draw the false-colour legend's text: " + buf.geterror());
}

}  // namespace

std::string false_color_title(const FalseColorScale &scale) {
  const std::string unit = scale.unit == "cd/m2" ? "cd/m\u00b2" : scale.unit;
  return (scale.unit == "lx" ? "illuminance (" : "luminance (") + unit + "), log scale";
}

Image false_color(const Image &values, const FalseColorScale &scale) {
  const int W = values.width, H = values.height;
  const int bands = std::max(1, int(scale.bounds.size()) - 1);
  std::vector<Rgb> colour(static_cast<std::size_t>(bands));
  for (int b = 0; b < bands; ++b) colour[std::size_t(b)] = turbo((b + 0.5) / bands);
  auto band_of = [&](double v) {
    int b = 0;
    while (b + 1 < bands && v >= scale.bounds[std::size_t(b + 1)]) ++b;
    return b;
  };
  // The legend strip below the picture, sized to its width: the title with the unit, the
  // bar of bands, and the band edges' numbers. Text is 1/28 of the width (11 px at 320),
  // and the strip about 4 text heights.
  const int fs = std::max(8, int(std::lround(W / 28.0)));
  const int pad = std::max(2, fs / 3), bar_h = fs, tick = std::max(1, fs / 4), line = fs + fs / 4;
  const int legend_h = pad + line + bar_h + tick + line + pad;
  Image out(W, H + legend_h, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double v = values.at(x, y, 0);
      const Rgb c = v > 0 && std::isfinite(v) ? colour[std::size_t(band_of(v))] : Rgb(0, 0, 0);
      for (int ch = 0; ch < 3; ++ch) out.at(x, y, ch) = float(c[ch]);
    }
  // Legend background: dark grey, so that black (no surface) stays distinct.
  for (int y = H; y < H + legend_h; ++y)
    for (int x = 0; x < W; ++x)
      for (int ch = 0; ch < 3; ++ch) out.at(x, y, ch) = 0.12f;
  const int x0 = pad, x1 = W - pad;  // the bar spans [x0, x1)
  const int title_y = H + pad, bar_y = title_y + line, text_y = bar_y + bar_h + tick;
  auto edge_x = [&](int b) { return x0 + int(std::lround(double(x1 - x0) * b / bands)); };
  for (int b = 0; b < bands; ++b)
    for (int y = bar_y; y < bar_y + bar_h; ++y)
      for (int x = edge_x(b); x < edge_x(b + 1); ++x)
        for (int ch = 0; ch < 3; ++ch) out.at(x, y, ch) = float(colour[std::size_t(b)][ch]);
  OIIO::ImageBuf buf(OIIO::ImageSpec(W, H + legend_h, 3, OIIO::TypeDesc::FLOAT), out.pixels.data());
  draw_text(buf, x0, title_y, false_color_title(scale), fs);
  // Band edges: a tick each; numbers where they fit, the first and the last always.
  const int edges = std::min(bands + 1, int(scale.bounds.size()));
  std::vector<int> left(static_cast<std::size_t>(edges)), width(static_cast<std::size_t>(edges));
  std::vector<std::string> text(static_cast<std::size_t>(edges));
  for (int b = 0; b < edges; ++b) {
    const int ex = std::min(edge_x(b), W - tick);
    for (int y = bar_y + bar_h; y < text_y; ++y)
      for (int x = ex; x < std::min(W, ex + std::max(1, fs / 8)); ++x)
        for (int ch = 0; ch < 3; ++ch) out.at(x, y, ch) = 1.0f;
    text[std::size_t(b)] = label(scale.bounds[std::size_t(b)]);
    width[std::size_t(b)] = text_width(text[std::size_t(b)], fs);
    left[std::size_t(b)] = std::clamp(ex - width[std::size_t(b)] / 2, 0, std::max(0, W - width[std::size_t(b)] - 1));
  }
  const int gap = fs / 2;
  int last_end = -W;
  for (int b = 0; b < edges; ++b) {
    const std::size_t i = std::size_t(b);
    const bool end = b == 0 || b == edges - 1;
    const bool clear_right = b == edges - 1 || left[i] + width[i] + gap <= left[std::size_t(edges - 1)];
    if (!end && (left[i] < last_end + gap || !clear_right)) continue;
    draw_text(buf, left[i], text_y, text[i], fs);
    last_end = left[i] + width[i];
  }
  return out;
}

void write_display_image(const std::string &path, const Image &srgb, const ImageAttributes &attributes) {
  std::vector<unsigned char> bytes(srgb.pixels.size());
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(double(srgb.pixels[i]), 0.0, 1.0) * 255.0));
  Image shape = srgb;
  shape.channel_names.clear();
  write_atomic(path, shape, OIIO::TypeDesc::UINT8, bytes.data(), attributes, false);
}

}  // namespace lw
