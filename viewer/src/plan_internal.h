// An isolux plan laid out in picture coordinates (px, y down), shared by its two writers:
// SVG (plan_svg.cpp) and PNG through VTK (plan_png.cpp). The geometry comes from VTK's
// filters in plan.cpp: Delaunay triangulation of the grid's points, banded contours for the
// false-colour field, contour lines for the isolux curves.
#pragma once

#include "lightwell/plan.h"

#include <array>
#include <string>
#include <vector>

namespace lw::plan {

struct Pt {
  double x = 0, y = 0;  // px, from the top-left corner
};

struct Colour {
  unsigned char r = 0, g = 0, b = 0;
};

struct Text {
  enum class Anchor { Start, Middle, End };
  Pt at;  // the baseline's start, middle or end
  std::string text;
  double size_px = 12;
  bool bold = false;
  Anchor anchor = Anchor::Start;
  double angle_deg = 0;  // counter-clockwise on the page
  bool halo = false;     // a white outline behind it (contour labels)
  std::string role;      // the SVG element's class: "label", "title", "legend", …
};

struct Layout {
  int width = 0, height = 0;  // px

  // The plan's frame: the point at plan coordinates (a, b) (m) is origin_m + a u + b v, drawn
  // at x = origin_px.x + a px_per_m, y = origin_px.y − b px_per_m.
  Vec3 origin_m{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0}, normal{0, 0, 1};
  double px_per_m = 1;
  Pt origin_px;
  std::array<double, 4> plan_box{};  // x, y, w, h (px): where the plan is drawn

  // The false-colour field: polygons, each in one band; band b lies between
  // band_edges_lx[b] and band_edges_lx[b + 1].
  struct Polygon {
    std::vector<Pt> pts;
    int band = 0;
  };
  std::vector<Polygon> bands;
  std::vector<double> band_edges_lx;
  std::vector<Colour> band_colour;

  struct Isoline {
    double level_lx = 0;
    std::vector<Pt> pts;
  };
  std::vector<Isoline> isolines;
  std::vector<std::array<Pt, 2>> outline;  // where the surfaces cut the grid's plane
  std::vector<std::array<Pt, 2>> emitters;  // the outline of emitting surfaces, projected
  std::vector<Pt> luminaires;              // point sources, projected
  std::vector<Pt> luminaire_keys;          // the legend's luminaire symbol
  std::vector<Pt> grid_points;

  struct Swatch {
    std::array<double, 4> box;  // x, y, w, h (px)
    Colour colour;
  };
  std::vector<Swatch> swatches;                 // the legend's bands
  std::vector<std::array<Pt, 2>> rules;         // the legend's ticks, the scale bar, frames
  std::vector<Text> texts;                      // labels, legend, title block
  // The title block's figures, for the SVG's data- attributes.
  double e_avg_lx = 0, e_min_lx = 0, e_max_lx = 0, u0 = 0;
};

Layout layout(const BakedSolution &baked, const GridResult &grid, const PlanSettings &settings);

// Google's Turbo colour map, the viewer's and the renderer's (false_colour_ramp); x in [0, 1].
Colour turbo8(double x);

void write_svg(const Layout &l, const BakedSolution &baked, const GridResult &grid, const std::string &path);
void write_png(const Layout &l, const std::string &path);

}  // namespace lw::plan
