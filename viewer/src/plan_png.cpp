// An isolux plan as PNG: the layout (plan_internal.h) drawn by VTK's 2D actors and text
// actors (FreeType), offscreen through X (offscreen.h).
#include "plan_internal.h"

#include "offscreen.h"

#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <cmath>

namespace lw::plan {

namespace {

// Shapes in page pixels (y down), turned into VTK's display coordinates (y up).
class Shapes {
public:
  explicit Shapes(int height) : height_(height) {
    data_->SetPoints(points_);
    data_->SetPolys(polys_);
    data_->SetLines(lines_);
    data_->SetVerts(verts_);
    colours_->SetNumberOfComponents(3);
  }
  vtkIdType point(const Pt &p) { return points_->InsertNextPoint(p.x, height_ - p.y, 0); }
  void polygon(const std::vector<Pt> &p, const Colour &c) {
    polys_->InsertNextCell(vtkIdType(p.size()));
    for (const Pt &q : p) polys_->InsertCellPoint(point(q));
    colours_->InsertNextTuple3(c.r, c.g, c.b);
  }
  void polyline(const std::vector<Pt> &p) {
    lines_->InsertNextCell(vtkIdType(p.size()));
    for (const Pt &q : p) lines_->InsertCellPoint(point(q));
  }
  void dot(const Pt &p) {
    verts_->InsertNextCell(1);
    verts_->InsertCellPoint(point(p));
  }
  // An actor of these shapes: per-polygon colours if any were given, else `colour`.
  vtkSmartPointer<vtkActor2D> actor(double r, double g, double b, double width, bool per_cell_colour) {
    if (per_cell_colour) data_->GetCellData()->SetScalars(colours_);
    vtkNew<vtkPolyDataMapper2D> m;
    m->SetInputData(data_);
    if (per_cell_colour) {
      m->ScalarVisibilityOn();
      m->SetScalarModeToUseCellData();
      m->SetColorModeToDirectScalars();
    } else {
      m->ScalarVisibilityOff();
    }
    auto a = vtkSmartPointer<vtkActor2D>::New();
    a->SetMapper(m);
    a->GetProperty()->SetColor(r, g, b);
    a->GetProperty()->SetLineWidth(float(width));
    a->GetProperty()->SetPointSize(float(width));
    return a;
  }

private:
  int height_;
  vtkNew<vtkPoints> points_;
  vtkNew<vtkCellArray> polys_, lines_, verts_;
  vtkNew<vtkUnsignedCharArray> colours_;
  vtkNew<vtkPolyData> data_;
};

std::vector<Pt> circle(const Pt &c, double r) {
  std::vector<Pt> p;
  for (int k = 0; k <= 24; ++k) p.push_back({c.x + r * std::cos(2 * M_PI * k / 24), c.y + r * std::sin(2 * M_PI * k / 24)});
  return p;
}

}  // namespace

void write_png(const Layout &l, const std::string &path) {
  vtkNew<vtkRenderer> ren;
  ren->SetBackground(1, 1, 1);
  const int H = l.height;

  Shapes field(H), emitters(H), points(H), iso(H), outline(H), lum_fill(H), lum_line(H), swatches(H), rules(H);
  for (const auto &p : l.bands) field.polygon(p.pts, l.band_colour[std::size_t(p.band)]);
  for (const auto &e : l.emitters) emitters.polyline({e[0], e[1]});
  for (const auto &p : l.grid_points) points.dot(p);
  for (const auto &line : l.isolines) iso.polyline(line.pts);
  for (const auto &s : l.outline) outline.polyline({s[0], s[1]});
  const double r = 0.45 * l.width / 70.0;
  for (const auto *set : {&l.luminaires, &l.luminaire_keys})
    for (const auto &c : *set) {
      lum_fill.polygon(circle(c, r), {255, 255, 255});
      lum_line.polyline(circle(c, r));
      lum_line.polyline({{c.x - r, c.y}, {c.x + r, c.y}});
      lum_line.polyline({{c.x, c.y - r}, {c.x, c.y + r}});
    }
  for (const auto &s : l.swatches)
    swatches.polygon({{s.box[0], s.box[1]}, {s.box[0] + s.box[2], s.box[1]}, {s.box[0] + s.box[2], s.box[1] + s.box[3]},
                      {s.box[0], s.box[1] + s.box[3]}},
                     s.colour);
  for (const auto &s : l.rules) rules.polyline({s[0], s[1]});
  ren->AddActor2D(field.actor(0, 0, 0, 1, true));
  ren->AddActor2D(emitters.actor(0.1, 0.1, 0.1, 1.5, false));
  ren->AddActor2D(points.actor(0.35, 0.35, 0.35, 3, false));
  ren->AddActor2D(iso.actor(0.125, 0.125, 0.125, 1.6, false));
  ren->AddActor2D(outline.actor(0, 0, 0, 3.5, false));
  ren->AddActor2D(lum_fill.actor(1, 1, 1, 1, false));
  ren->AddActor2D(lum_line.actor(0, 0, 0, 1.6, false));
  ren->AddActor2D(swatches.actor(0, 0, 0, 1, true));
  ren->AddActor2D(rules.actor(0, 0, 0, 1.4, false));

  for (const Text &t : l.texts) {
    vtkNew<vtkTextActor> a;
    a->SetInput(t.text.c_str());
    vtkTextProperty *p = a->GetTextProperty();
    p->SetFontFamilyToArial();
    p->SetFontSize(int(std::lround(t.size_px)));
    p->SetBold(t.bold);
    p->SetColor(0, 0, 0);
    p->SetJustification(t.anchor == Text::Anchor::Middle ? VTK_TEXT_CENTERED
                        : t.anchor == Text::Anchor::End  ? VTK_TEXT_RIGHT
                                                         : VTK_TEXT_LEFT);
    p->SetVerticalJustification(t.role == "label" ? VTK_TEXT_CENTERED : VTK_TEXT_BOTTOM);
    p->SetOrientation(t.angle_deg);
    if (t.halo) {
      p->SetBackgroundColor(1, 1, 1);
      p->SetBackgroundOpacity(0.85);
    }
    // SVG's y is the baseline; VTK's bottom is the descent below it.
    const double y = t.role == "label" ? t.at.y : t.at.y + 0.2 * t.size_px;
    a->SetPosition(t.at.x, H - y);
    ren->AddActor2D(a);
  }

  offscreen::OffscreenDisplay display(l.width, l.height, "a PNG plan");
  vtkNew<vtkRenderWindow> win;
  offscreen::prepare_offscreen_window(win, display);
  win->SetMultiSamples(8);
  win->AddRenderer(ren);
  win->SetSize(l.width, l.height);
  win->Render();
  offscreen::write_png_atomic(win, path);
  win->Finalize();
}

}  // namespace lw::plan
