// A tiny 5 × 7 bitmap font for the false-colour legend's numbers and units: no font file,
// so legends look the same on every machine.
#pragma once

#include "lightwell/render.h"

#include <cstdint>
#include <string>

namespace lw::render_font {

constexpr int kWidth = 5, kHeight = 7, kAdvance = 6;

// Rows top to bottom, bit 4 the leftmost column; nullptr for a character it lacks.
inline const std::uint8_t *glyph(char ch) {
  static const std::uint8_t digits[10][7] = {
      {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}, {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e},
      {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}, {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e},
      {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}, {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e},
      {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}, {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},
      {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}, {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}};
  static const std::uint8_t dot[7] = {0, 0, 0, 0, 0, 0x0c, 0x0c};
  static const std::uint8_t minus[7] = {0, 0, 0, 0x1f, 0, 0, 0};
  static const std::uint8_t plus[7] = {0, 0x04, 0x04, 0x1f, 0x04, 0x04, 0};
  static const std::uint8_t slash[7] = {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0};
  static const std::uint8_t space[7] = {0, 0, 0, 0, 0, 0, 0};
  static const std::uint8_t c[7] = {0, 0, 0x0e, 0x10, 0x10, 0x11, 0x0e};
  static const std::uint8_t d[7] = {0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f};
  static const std::uint8_t e[7] = {0, 0, 0x0e, 0x11, 0x1f, 0x10, 0x0e};
  static const std::uint8_t g[7] = {0, 0x0f, 0x11, 0x11, 0x0f, 0x01, 0x0e};
  static const std::uint8_t k[7] = {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12};
  static const std::uint8_t l[7] = {0x10, 0x10, 0x10, 0x10, 0x10, 0x12, 0x0c};
  static const std::uint8_t m[7] = {0, 0, 0x1a, 0x15, 0x15, 0x11, 0x11};
  static const std::uint8_t o[7] = {0, 0, 0x0e, 0x11, 0x11, 0x11, 0x0e};
  static const std::uint8_t x[7] = {0, 0, 0x11, 0x0a, 0x04, 0x0a, 0x11};
  if (ch >= '0' && ch <= '9') return digits[ch - '0'];
  switch (ch) {
    case '.': return dot;
    case '-': return minus;
    case '+': return plus;
    case '/': return slash;
    case ' ': return space;
    case 'c': return c;
    case 'd': return d;
    case 'e': return e;
    case 'g': return g;
    case 'k': return k;
    case 'l': return l;
    case 'm': return m;
    case 'o': return o;
    case 'x': return x;
    default: return nullptr;
  }
}

// Width in pixels of `s` at scale k.
inline int width(const std::string &s, int k) { return s.empty() ? 0 : (int(s.size()) * kAdvance - 1) * k; }

// Draws `s` with its top-left corner at (x, y), each font pixel a k × k square; clipped.
inline void draw(Image &img, const std::string &s, int x, int y, int k, const Rgb &colour) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::uint8_t *g = glyph(s[i]);
    if (!g) continue;
    const int gx = x + int(i) * kAdvance * k;
    for (int row = 0; row < kHeight; ++row)
      for (int col = 0; col < kWidth; ++col) {
        if (!(g[row] & (0x10 >> col))) continue;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) {
            const int px = gx + col * k + dx, py = y + row * k + dy;
            if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
            for (int c = 0; c < 3 && c < img.channels; ++c) img.at(px, py, c) = float(colour[c]);
          }
      }
  }
}

}  // namespace lw::render_font
