// Isolux plans (plan.h, docs/plans.md): the grid's frame, the isolux values, the field's
// triangulation, bands and contours by VTK's filters, the room's outline, the luminaires,
// and the page's layout; `lightwell plot`'s reading of a solved folder.
#include "plan_internal.h"

#include "lightwell/solve_job.h"
#include "lightwell/view.h"

#include <vtkBandedPolyDataContourFilter.h>
#include <vtkCellArray.h>
#include <vtkContourFilter.h>
#include <vtkDataArray.h>
#include <vtkDelaunay2D.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkCellData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStripper.h>


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

namespace lw {

namespace fs = std::filesystem;

std::vector<double> plan_levels(double lo, double hi) {
  std::vector<double> out;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || !(hi > lo)) return out;
  const double span = hi - lo;
  // From coarse to fine: the first step with four or more values inside (lo, hi).
  for (int k = int(std::ceil(std::log10(span))); k > int(std::ceil(std::log10(span))) - 4; --k) {
    for (double m : {5.0, 2.5, 2.0, 1.0}) {
      // n m 10^(k−1), divided by 10^(1−k) below 1 so that 3 × 0.1 is 0.3 exactly.
      const double p10 = std::pow(10.0, std::abs(k - 1));
      auto value = [&](double n) { return k - 1 >= 0 ? n * m * p10 : n * m / p10; };
      const double step = value(1);
      std::vector<double> v;
      for (double n = std::floor(lo / step + 1); value(n) < hi && v.size() <= 10; ++n)
        if (value(n) > lo) v.push_back(value(n));
      if (v.size() >= 4 && v.size() <= 10) return v;
      if (v.size() > 10) return out = std::vector<double>(v.begin(), v.begin() + 10);
    }
  }
  return out;
}

GridResult read_grid_result(const std::string &csv_path) {
  const MeasurementGrid g = read_grid_csv(csv_path);
  GridResult r;
  r.name = g.name;
  double sum = 0;
  r.e_min_lx = std::numeric_limits<double>::infinity();
  r.e_max_lx = -r.e_min_lx;
  for (std::size_t i = 0; i < g.position_m.size(); ++i) {
    PointIlluminance p;
    p.position_m = g.position_m[i];
    p.normal = g.normal[i];
    p.direct_lx = g.e_direct_lx[i];
    p.indirect_lx = g.e_lx[i] - g.e_direct_lx[i];
    r.points.push_back(p);
    sum += g.e_lx[i];
    r.e_min_lx = std::min(r.e_min_lx, g.e_lx[i]);
    r.e_max_lx = std::max(r.e_max_lx, g.e_lx[i]);
  }
  if (r.points.empty()) throw InputError(csv_path, "", "the grid has no points");
  r.e_avg_lx = sum / double(r.points.size());
  return r;
}

namespace plan {

Colour turbo8(double x) {
  const Srgb8 c = false_colour_ramp(x);
  return {c[0], c[1], c[2]};
}

namespace {

std::string fmt(const char *f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Illuminance for the title block: three significant figures, no exponent.
std::string lux(double v) {
  if (v >= 100) return fmt("%.0f", v);
  if (v >= 10) return fmt("%.1f", v);
  return fmt("%.2f", v);
}

// The frame: the grid's normal n (the mean of its points'), and on the page u to the right,
// v up, u × v = n, so that the plan is seen from the side the grid faces. A horizontal
// grid has u along the scene's x; a vertical one has v along the scene's up.
void frame(const BakedSolution &b, const GridResult &g, Layout &l) {
  Vec3 n(0, 0, 0);
  for (const auto &p : g.points) n += p.normal;
  if (!(n.norm() > 1e-9 * double(g.points.size())))
    throw InputError(g.name, "", "a plan needs the grid's points to face one way; their normals cancel");
  n.normalize();
  for (const auto &p : g.points)
    if (p.normal.dot(n) < std::cos(1.0 * M_PI / 180))
      throw InputError(g.name, "", "a plan needs a planar grid: its points' normals differ by more than 1°");
  const Vec3 up = b.up.norm() > 0 ? Vec3(b.up.normalized()) : Vec3(0, 1, 0);
  Vec3 u;
  if (std::abs(n.dot(up)) > 0.9) {
    const Vec3 x = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    u = (x - x.dot(n) * n).normalized();
  } else {
    u = up.cross(n).normalized();
  }
  l.normal = n;
  l.u = u;
  l.v = n.cross(u);
  l.origin_m = g.points.front().position_m;
}

struct Plane2 {
  double a, b;
};

}  // namespace

Layout layout(const BakedSolution &baked, const GridResult &grid, const PlanSettings &settings) {
  if (grid.points.size() < 3) throw InputError(grid.name, "", "a plan needs three grid points or more");
  Layout l;
  frame(baked, grid, l);
  auto to2 = [&](const Vec3 &p) { return Plane2{(p - l.origin_m).dot(l.u), (p - l.origin_m).dot(l.v)}; };

  // The field: the points in plan coordinates, triangulated (Delaunay), E at the points.
  vtkNew<vtkPoints> pts;
  vtkNew<vtkDoubleArray> e;
  e->SetName("E_lx");
  double a0 = std::numeric_limits<double>::infinity(), a1 = -a0, b0 = a0, b1 = -a0, offplane = 0;
  for (const auto &p : grid.points) {
    const Plane2 q = to2(p.position_m);
    pts->InsertNextPoint(q.a, q.b, 0);
    e->InsertNextValue(p.total_lx());
    a0 = std::min(a0, q.a), a1 = std::max(a1, q.a), b0 = std::min(b0, q.b), b1 = std::max(b1, q.b);
    offplane = std::max(offplane, std::abs((p.position_m - l.origin_m).dot(l.normal)));
  }
  const double extent = std::max(a1 - a0, b1 - b0);
  if (!(extent > 0) || !(std::min(a1 - a0, b1 - b0) > 1e-6 * extent))
    throw InputError(grid.name, "", "a plan needs grid points that span an area, not a line");
  if (offplane > 1e-3 * extent + 1e-6)
    throw InputError(grid.name, "", "a plan needs a planar grid: a point lies " + fmt("%.3g", offplane) +
                                        " m off the plane of the first");
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(pts);
  cloud->GetPointData()->SetScalars(e);
  vtkNew<vtkDelaunay2D> delaunay;
  delaunay->SetInputData(cloud);
  delaunay->SetTolerance(1e-9);
  delaunay->Update();
  vtkPolyData *tri = delaunay->GetOutput();
  if (tri->GetNumberOfPolys() == 0) throw InputError(grid.name, "", "the grid's points could not be triangulated");

  std::vector<double> levels = settings.levels_lx.empty() ? plan_levels(grid.e_min_lx, grid.e_max_lx) : settings.levels_lx;
  levels.erase(std::remove_if(levels.begin(), levels.end(), [](double v) { return !std::isfinite(v); }), levels.end());
  std::sort(levels.begin(), levels.end());  // the bands need them ascending, given in any order
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  l.e_avg_lx = grid.e_avg_lx;
  l.e_min_lx = grid.e_min_lx;
  l.e_max_lx = grid.e_max_lx;
  l.u0 = grid.uniformity_u0();

  // What the plan shows: the grid, and the outline and luminaires around it within a margin.
  const double margin = std::max(1.0, 0.1 * extent);
  auto near = [&](const Plane2 &q) {
    return q.a > a0 - margin && q.a < a1 + margin && q.b > b0 - margin && q.b < b1 + margin;
  };
  double x0 = a0, x1 = a1, y0 = b0, y1 = b1;
  auto grow = [&](const Plane2 &q) {
    x0 = std::min(x0, q.a), x1 = std::max(x1, q.a), y0 = std::min(y0, q.b), y1 = std::max(y1, q.b);
  };
  // The outline: each patch's crossing of the grid's plane, raised 1 mm along its normal so
  // that walls standing on a grid laid on the floor are cut just above their foot.
  std::vector<std::array<Plane2, 2>> cuts;
  for (std::size_t f = 0; f < baked.faces.size(); ++f) {
    Vec3 p[3];
    double d[3];
    for (int c = 0; c < 3; ++c) {
      p[c] = baked.vertices_m[std::size_t(baked.faces[f][std::size_t(c)])];
      d[c] = (p[c] - l.origin_m).dot(l.normal) - 1e-3;
    }
    std::vector<Vec3> hits;
    for (int c = 0; c < 3; ++c) {
      const int k = (c + 1) % 3;
      if ((d[c] < 0) != (d[k] < 0)) hits.push_back(p[c] + (d[c] / (d[c] - d[k])) * (p[k] - p[c]));
    }
    if (hits.size() != 2) continue;
    const Plane2 q0 = to2(hits[0]), q1 = to2(hits[1]);
    if (!near(q0) && !near(q1)) continue;
    cuts.push_back({q0, q1});
    grow(q0), grow(q1);
  }
  // What lights the grid's room: a luminaire, or an emitting patch, counts when no surface
  // facing the grid lies between the grid's plane and it, straight below it. So a storey's
  // plan does not show the luminaires of the storeys above, behind their floor slabs.
  auto height = [&](const Vec3 &p) { return (p - l.origin_m).dot(l.normal); };
  std::vector<std::size_t> facing;  // patches above the plane that face it
  for (std::size_t f = 0; f < baked.faces.size(); ++f) {
    const Vec3 &p0 = baked.vertices_m[std::size_t(baked.faces[f][0])], &p1 = baked.vertices_m[std::size_t(baked.faces[f][1])],
               &p2 = baked.vertices_m[std::size_t(baked.faces[f][2])];
    const Vec3 nf = (p1 - p0).cross(p2 - p0);
    if (nf.dot(l.normal) < -0.5 * nf.norm() && height((p0 + p1 + p2) / 3) > 0.05 && near(to2(p0))) facing.push_back(f);
  }
  auto in_room = [&](const Vec3 &p) {
    const double h = height(p);
    if (!(h > 0)) return false;
    const Plane2 q = to2(p);
    for (std::size_t f : facing) {
      Plane2 t[3];
      double hmax = 0;
      for (int c = 0; c < 3; ++c) {
        const Vec3 &v = baked.vertices_m[std::size_t(baked.faces[f][std::size_t(c)])];
        t[c] = to2(v);
        hmax = std::max(hmax, height(v));
      }
      if (hmax > h - 0.05) continue;  // at the light's height or above it: its own ceiling
      const double d = (t[1].a - t[0].a) * (t[2].b - t[0].b) - (t[2].a - t[0].a) * (t[1].b - t[0].b);
      if (d == 0) continue;
      const double u = ((q.a - t[0].a) * (t[2].b - t[0].b) - (t[2].a - t[0].a) * (q.b - t[0].b)) / d;
      const double w = ((t[1].a - t[0].a) * (q.b - t[0].b) - (q.a - t[0].a) * (t[1].b - t[0].b)) / d;
      if (u >= 0 && w >= 0 && u + w <= 1) return false;  // a slab between the grid and the light
    }
    return true;
  };
  // Emitting surfaces: the outline of their patches (the edges that only one emitting patch
  // has), projected.
  std::vector<std::array<Plane2, 2>> emitter_edges;
  {
    std::map<std::pair<int, int>, int> count;
    for (std::size_t f = 0; f < baked.faces.size(); ++f) {
      if (!(luminance_y(baked.face_emission[f]) > 0)) continue;
      if (!in_room(baked.vertices_m[std::size_t(baked.faces[f][0])])) continue;
      for (int c = 0; c < 3; ++c) {
        const int a = baked.faces[f][std::size_t(c)], b = baked.faces[f][std::size_t((c + 1) % 3)];
        ++count[{std::min(a, b), std::max(a, b)}];
      }
    }
    for (const auto &[e, n] : count) {
      if (n != 1) continue;
      const Plane2 q0 = to2(baked.vertices_m[std::size_t(e.first)]), q1 = to2(baked.vertices_m[std::size_t(e.second)]);
      if (near(q0) || near(q1)) emitter_edges.push_back({q0, q1});
    }
  }
  std::vector<Plane2> lums;
  for (const PointLight &pl : baked.lights) {
    const Plane2 q = to2(pl.position_m);
    if (near(q) && in_room(pl.position_m)) lums.push_back(q), grow(q);
  }

  // The page: the plan at the left, the legend at its right, the scale bar and the title
  // block below. Text sizes follow the width.
  const int W = std::clamp(settings.width_px, 400, 8000);
  const double fs = W / 70.0, pad = 1.5 * fs, legend_w = 9 * fs;
  const double plan_w = W - 3 * pad - legend_w;
  double s = plan_w / std::max(x1 - x0, 1e-9);
  const double max_plan_h = 1.2 * W;
  if ((y1 - y0) * s > max_plan_h) s = max_plan_h / (y1 - y0);
  const double plan_h = (y1 - y0) * s;
  const double title_h = 5.2 * fs, scale_h = 2.2 * fs;
  l.width = W;
  l.height = int(std::ceil(pad + std::max(plan_h, 14 * fs) + scale_h + title_h + pad));
  l.px_per_m = s;
  l.origin_px = {pad - x0 * s, pad + y1 * s};
  l.plan_box = {pad, pad, (x1 - x0) * s, plan_h};
  auto px = [&](const Plane2 &q) { return Pt{l.origin_px.x + q.a * s, l.origin_px.y - q.b * s}; };

  // A VTK cell's points (plan coordinates in x, y) on the page.
  auto pixels_of = [&](vtkPolyData *data, vtkIdList *ids) {
    std::vector<Pt> p;
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      double x[3];
      data->GetPoint(ids->GetId(k), x);
      p.push_back(px({x[0], x[1]}));
    }
    return p;
  };

  // Bands: between E_min, the levels and E_max (VTK's banded contours, one band index per
  // polygon), coloured by the renderer's Turbo map from the lowest band to the highest.
  l.band_edges_lx.push_back(grid.e_min_lx);
  for (double v : levels)
    if (v > grid.e_min_lx && v < grid.e_max_lx) l.band_edges_lx.push_back(v);
  l.band_edges_lx.push_back(std::max(grid.e_max_lx, grid.e_min_lx * (1 + 1e-9) + 1e-9));
  const int nb = int(l.band_edges_lx.size()) - 1;
  for (int k = 0; k < nb; ++k) l.band_colour.push_back(turbo8(nb == 1 ? 0.5 : 0.1 + 0.8 * k / (nb - 1)));
  {
    vtkNew<vtkBandedPolyDataContourFilter> banded;
    banded->SetInputData(tri);
    const double span = grid.e_max_lx - grid.e_min_lx + 1e-12;
    for (int k = 0; k <= nb; ++k) {
      double v = l.band_edges_lx[std::size_t(k)];
      if (k == 0) v -= 1e-6 * span + 1e-12;
      if (k == nb) v += 1e-6 * span + 1e-12;
      banded->SetValue(k, v);
    }
    banded->SetScalarModeToIndex();
    banded->GenerateContourEdgesOff();
    banded->Update();
    vtkPolyData *out = banded->GetOutput();
    vtkDataArray *index = out->GetCellData()->GetScalars();
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < out->GetNumberOfCells(); ++c) {
      out->GetCellPoints(c, ids);
      Layout::Polygon poly;
      poly.band = std::clamp(index ? int(std::lround(index->GetTuple1(c))) : 0, 0, nb - 1);
      poly.pts = pixels_of(out, ids);
      if (poly.pts.size() >= 3) l.bands.push_back(std::move(poly));
    }
  }
  // Isolux lines: contours of the same triangulation, joined into polylines.
  if (!levels.empty()) {
    vtkNew<vtkContourFilter> contour;
    contour->SetInputData(tri);
    for (std::size_t k = 0; k < levels.size(); ++k) contour->SetValue(int(k), levels[k]);
    vtkNew<vtkStripper> strip;
    strip->SetInputConnection(contour->GetOutputPort());
    strip->JoinContiguousSegmentsOn();
    strip->Update();
    vtkPolyData *out = strip->GetOutput();
    vtkDataArray *value = out->GetPointData()->GetScalars();
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < out->GetNumberOfCells(); ++c) {
      out->GetCellPoints(c, ids);
      if (ids->GetNumberOfIds() < 2 || !value) continue;
      Layout::Isoline line;
      line.level_lx = value->GetTuple1(ids->GetId(0));
      line.pts = pixels_of(out, ids);
      l.isolines.push_back(std::move(line));
    }
  }
  for (const auto &c : cuts) l.outline.push_back({px(c[0]), px(c[1])});
  for (const auto &e : emitter_edges) l.emitters.push_back({px(e[0]), px(e[1])});
  for (const auto &q : lums) l.luminaires.push_back(px(q));
  for (const auto &p : grid.points) l.grid_points.push_back(px(to2(p.position_m)));

  // Contour labels: the value at the middle of each line long enough to carry it, along it,
  // upright.
  for (const auto &line : l.isolines) {
    std::vector<double> len(1, 0.0);
    for (std::size_t k = 1; k < line.pts.size(); ++k)
      len.push_back(len.back() + std::hypot(line.pts[k].x - line.pts[k - 1].x, line.pts[k].y - line.pts[k - 1].y));
    const std::string text = fmt("%g", line.level_lx);
    if (len.back() < (double(text.size()) + 3) * 0.6 * fs) continue;
    const double mid = len.back() / 2;
    std::size_t k = 1;
    while (k + 1 < len.size() && len[k] < mid) ++k;
    const Pt &p0 = line.pts[k - 1], &p1 = line.pts[k];
    const double t = (mid - len[k - 1]) / std::max(len[k] - len[k - 1], 1e-12);
    double ang = -std::atan2(p1.y - p0.y, p1.x - p0.x) * 180 / M_PI;  // counter-clockwise on the page
    if (ang > 90) ang -= 180;
    if (ang < -90) ang += 180;
    Text lab;
    lab.at = {p0.x + t * (p1.x - p0.x), p0.y + t * (p1.y - p0.y)};
    lab.text = text;
    lab.size_px = 0.8 * fs;
    lab.anchor = Text::Anchor::Middle;
    lab.angle_deg = ang;
    lab.halo = true;
    lab.role = "label";
    l.texts.push_back(lab);
  }

  // The legend: a swatch per band, highest at the top, with the band edges' values.
  const double lx = pad + (x1 - x0) * s + pad, ly = pad;
  l.texts.push_back({{lx, ly + fs}, "E (lx)", fs, true, Text::Anchor::Start, 0, false, "legend"});
  const double sw_h = std::min(2.0 * fs, (std::max(plan_h, 14 * fs) - 3 * fs) / std::max(nb, 1));
  const double top = ly + 2 * fs;
  for (int k = 0; k < nb; ++k) {
    const double y = top + (nb - 1 - k) * sw_h;
    l.swatches.push_back({{lx, y, 2.5 * fs, sw_h}, l.band_colour[std::size_t(k)]});
  }
  for (int k = 0; k <= nb; ++k) {
    const double y = top + (nb - k) * sw_h;
    l.rules.push_back({Pt{lx + 2.5 * fs, y}, Pt{lx + 3.0 * fs, y}});
    const std::string t = k == 0 ? lux(grid.e_min_lx) + " (min)" : k == nb ? lux(grid.e_max_lx) + " (max)"
                                                                           : fmt("%g", l.band_edges_lx[std::size_t(k)]);
    l.texts.push_back({{lx + 3.3 * fs, y + 0.35 * fs}, t, 0.8 * fs, false, Text::Anchor::Start, 0, false, "legend"});
  }
  double ky = top + nb * sw_h + 1.5 * fs;
  if (!l.luminaires.empty()) {
    l.texts.push_back({{lx + 1.2 * fs, ky + 0.35 * fs}, "luminaire", 0.8 * fs, false, Text::Anchor::Start, 0, false,
                       "legend"});
    l.luminaire_keys.push_back({lx + 0.4 * fs, ky});
    ky += 1.5 * fs;
  }

  // The scale bar: a round length near a fifth of the plan's width.
  const double want = (x1 - x0) / 5;
  double bar = std::pow(10.0, std::floor(std::log10(want)));
  for (double m : {2.0, 5.0, 10.0})
    if (bar * m <= want) bar = std::pow(10.0, std::floor(std::log10(want))) * m;
  const double sy = pad + std::max(plan_h, 14 * fs) + 1.2 * fs;
  l.rules.push_back({Pt{pad, sy}, Pt{pad + bar * s, sy}});
  l.rules.push_back({Pt{pad, sy - 0.3 * fs}, Pt{pad, sy + 0.3 * fs}});
  l.rules.push_back({Pt{pad + bar * s, sy - 0.3 * fs}, Pt{pad + bar * s, sy + 0.3 * fs}});
  l.texts.push_back({{pad + bar * s + 0.5 * fs, sy + 0.3 * fs}, fmt("%g m", bar), 0.8 * fs, false, Text::Anchor::Start,
                     0, false, "scale"});

  // The title block, framed.
  const double ty = sy + 1.0 * fs;
  const double tx0 = pad, tx1 = W - pad, ty1 = ty + title_h - 0.6 * fs;
  l.rules.push_back({Pt{tx0, ty}, Pt{tx1, ty}});
  l.rules.push_back({Pt{tx0, ty1}, Pt{tx1, ty1}});
  l.rules.push_back({Pt{tx0, ty}, Pt{tx0, ty1}});
  l.rules.push_back({Pt{tx1, ty}, Pt{tx1, ty1}});
  std::string mf = "n/a (no luminaires)";
  {
    std::set<double> m;
    for (const auto &pl : baked.lights) m.insert(pl.maintenance_factor);
    if (m.size() == 1) mf = fmt("%.2f", *m.begin());
    else if (m.size() > 1) mf = fmt("%.2f", *m.begin()) + " to " + fmt("%.2f", *m.rbegin());
  }
  const double row = 1.35 * fs;
  l.texts.push_back({{tx0 + 0.6 * fs, ty + row}, baked.scene_name + "  \u2014  " + grid.name + " (isolux plan)", fs, true,
                     Text::Anchor::Start, 0, false, "title"});
  l.texts.push_back({{tx0 + 0.6 * fs, ty + 2 * row},
                     "E_avg " + lux(grid.e_avg_lx) + " lx    E_min " + lux(grid.e_min_lx) + " lx    E_max " +
                         lux(grid.e_max_lx) + " lx    U0 = E_min/E_avg " + fmt("%.2f", grid.uniformity_u0()),
                     0.85 * fs, false, Text::Anchor::Start, 0, false, "figures"});
  l.texts.push_back({{tx0 + 0.6 * fs, ty + 3 * row},
                     "maintenance factor " + mf + "    " + std::to_string(grid.points.size()) +
                         " points    isolux values in lx    lightwell " + LIGHTWELL_VERSION,
                     0.85 * fs, false, Text::Anchor::Start, 0, false, "figures"});
  return l;
}

}  // namespace plan

void write_plan(const BakedSolution &baked, const GridResult &grid, const std::string &path,
                const PlanSettings &settings) {
  const std::string ext = fs::path(path).extension().string();
  if (ext != ".svg" && ext != ".png")
    throw InputError(path, "", "a plan is written as .svg or .png, not \"" + ext + "\"");
  const plan::Layout l = plan::layout(baked, grid, settings);
  if (ext == ".svg") plan::write_svg(l, baked, grid, path);
  else plan::write_png(l, path);
}

std::vector<std::string> plot_solved(const std::string &outdir, const std::string &grid_name, const std::string &out,
                                     const PlanSettings &settings) {
  const SolvedFiles solved = read_solved(outdir);
  const fs::path dir = fs::is_directory(outdir) ? fs::path(outdir) : fs::path(outdir).parent_path();
  std::vector<fs::path> csvs;
  std::error_code ec;
  if (!grid_name.empty()) {
    csvs.push_back(dir / "grids" / (grid_name + ".csv"));
    if (!fs::exists(csvs.back(), ec)) {
      std::string have;
      for (const auto &g : read_grids(dir.string())) have += (have.empty() ? "" : ", ") + g.name;
      throw InputError(csvs.back().string(), "", "no grid named '" + grid_name + "' (the solution has: " +
                                                     (have.empty() ? "none" : have) + ")");
    }
  } else {
    for (const auto &e : fs::directory_iterator(dir / "grids", ec))
      if (e.is_regular_file() && e.path().extension() == ".csv") csvs.push_back(e.path());
    std::sort(csvs.begin(), csvs.end());
    if (csvs.empty()) throw InputError((dir / "grids").string(), "", "the solution has no grids to plot");
  }
  const bool to_folder = out.empty() || fs::is_directory(out, ec) || out.back() == '/';
  if (!to_folder && csvs.size() > 1)
    throw InputError(out, "", "the solution has " + std::to_string(csvs.size()) +
                                  " grids: name one with --grid, or give a folder for -o");
  std::vector<std::string> written;
  for (const auto &csv : csvs) {
    const GridResult g = read_grid_result(csv.string());
    try {
      if (to_folder) {
        const fs::path base = out.empty() ? dir / "grids" : fs::path(out);
        for (const char *ext : {".plan.png", ".plan.svg"}) {
          written.push_back((base / (g.name + ext)).string());
          write_plan(solved.baked, g, written.back(), settings);
        }
      } else {
        write_plan(solved.baked, g, out, settings);
        written.push_back(out);
      }
    } catch (const InputError &e) {
      if (e.file() != g.name) throw;
      throw InputError(csv.string(), e.where(), e.reason());  // the grid's own file, not its name
    }
  }
  return written;
}

}  // namespace lw
