// The viewer's VTK scene: the patch mesh with point colours computed in view_colour.cpp,
// the measurement grids as points, the false-colour legends and the on-screen text.
#include "view_internal.h"

#include <vtkActor.h>
#include <vtkAutoInit.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

// The object factories of the VTK modules the viewer needs: the OpenGL render window and
// mappers, the X interactor, the interactor styles, and FreeType for the text and legends.
VTK_MODULE_INIT(vtkRenderingOpenGL2);
VTK_MODULE_INIT(vtkRenderingUI);
VTK_MODULE_INIT(vtkInteractionStyle);
VTK_MODULE_INIT(vtkRenderingFreeType);

namespace lw::viewer {

namespace {

const char *kHelp =
    "lightwell view: keys\n"
    "\n"
    "  mouse        orbit: left drag turns, middle pans, right/wheel zooms\n"
    "               walk:  left drag looks around, wheel steps\n"
    "  m            switch orbit / walk mode\n"
    "  w a s d      move forward / left / back / right (arrow keys too)\n"
    "  r f          move up / down (PageUp / PageDown too)\n"
    "  [ ]          halve / double the step\n"
    "  + -          exposure up / down half a stop\n"
    "  e            automatic exposure (log-average luminance)\n"
    "  c            colour: radiance, illuminance (lx), luminance (cd/m\xc2\xb2)\n"
    "  p            patch edges\n"
    "  g            measurement grids (lx)\n"
    "  b            back faces\n"
    "  v V          next / previous named view\n"
    "  1-9          named view 1-9;  0  the whole scene\n"
    "  h            this list\n"
    "  q Esc        quit";

vtkSmartPointer<vtkLookupTable> ramp_table(const std::array<double, 2> &range) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  const int n = 256;
  lut->SetNumberOfTableValues(n);
  for (int i = 0; i < n; ++i) {
    const Srgb8 c = false_colour_ramp(double(i) / (n - 1));
    lut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  lut->SetTableRange(range[0], range[1]);
  lut->SetAboveRangeColor(kAboveRangeColour[0] / 255.0, kAboveRangeColour[1] / 255.0,
                          kAboveRangeColour[2] / 255.0, 1.0);
  lut->UseAboveRangeColorOn();
  return lut;
}

vtkSmartPointer<vtkScalarBarActor> legend(vtkLookupTable *lut, const char *title) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(title);
  bar->SetNumberOfLabels(6);
  bar->SetLabelFormat("%.3g");
  bar->SetBarRatio(0.25);
  bar->DrawAboveRangeSwatchOn();  // white, above the ramp: values above the range (docs/viewer.md)
  bar->SetAboveRangeAnnotation("");
  bar->DrawAnnotationsOff();
  bar->DrawBackgroundOn();
  bar->GetBackgroundProperty()->SetColor(0.0, 0.0, 0.0);
  bar->GetBackgroundProperty()->SetOpacity(0.55);
  for (vtkTextProperty *t : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty(),
                             bar->GetAnnotationTextProperty()}) {
    t->SetColor(1, 1, 1);
    t->ShadowOff();
    t->BoldOff();
    t->ItalicOff();
    t->SetFontSize(14);
  }
  bar->GetTitleTextProperty()->SetFontSize(15);
  bar->UnconstrainedFontSizeOn();  // the sizes place_legend sets, not VTK's fit to the box
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  return bar;
}

// A legend sized to the viewport of w × h pixels: its labels 1/40 of the smaller side (7 to
// 14 px), its width nine label heights (72 px of a 320 px window, 126 px of 1024 × 768),
// 80% of the height, at the left or right edge.
void place_legend(vtkScalarBarActor *bar, bool left, int w, int h) {
  w = std::max(w, 1);
  h = std::max(h, 1);
  const int label_px = std::clamp(int(std::lround(std::min(w, h) / 40.0)), 7, 14);
  bar->GetLabelTextProperty()->SetFontSize(label_px);
  bar->GetAnnotationTextProperty()->SetFontSize(label_px);
  bar->GetTitleTextProperty()->SetFontSize(label_px + 1);
  const double width = std::min(9.0 * label_px / w, 0.45), margin = std::min(10.0 / w, 0.02);
  bar->GetPositionCoordinate()->SetValue(left ? margin : 1 - width - margin, 0.1);
  bar->SetWidth(width);
  bar->SetHeight(0.8);
}

vtkSmartPointer<vtkTextActor> text_actor(double x, double y, bool top) {
  auto t = vtkSmartPointer<vtkTextActor>::New();
  t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  t->GetPositionCoordinate()->SetValue(x, y);
  vtkTextProperty *p = t->GetTextProperty();
  p->SetFontFamilyToCourier();
  p->SetFontSize(14);
  p->SetColor(1, 1, 1);
  p->SetBackgroundColor(0, 0, 0);
  p->SetBackgroundOpacity(0.6);
  p->SetVerticalJustification(top ? VTK_TEXT_TOP : VTK_TEXT_BOTTOM);
  p->SetJustificationToLeft();
  return t;
}

void fill(vtkUnsignedCharArray *a, const std::vector<Srgb8> &colours) {
  a->SetNumberOfTuples(vtkIdType(colours.size()));
  for (std::size_t i = 0; i < colours.size(); ++i)
    for (int k = 0; k < 3; ++k) a->SetTypedComponent(vtkIdType(i), k, colours[i][std::size_t(k)]);
  a->Modified();
}

}  // namespace

vtkSmartPointer<vtkPolyData> patch_polydata(const BakedSolution &b) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(b.vertices_m.size()));
  for (std::size_t i = 0; i < b.vertices_m.size(); ++i)
    pts->SetPoint(vtkIdType(i), b.vertices_m[i].x(), b.vertices_m[i].y(), b.vertices_m[i].z());
  vtkNew<vtkCellArray> tris;
  tris->AllocateExact(vtkIdType(b.faces.size()), vtkIdType(3 * b.faces.size()));
  for (const auto &f : b.faces) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    tris->InsertNextCell(3, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(pts);
  poly->SetPolys(tris);
  return poly;
}

vtkSmartPointer<vtkDoubleArray> value_array(const char *name, const std::vector<double> &values) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfValues(vtkIdType(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(vtkIdType(i), values[i]);
  return a;
}

vtkSmartPointer<vtkUnsignedCharArray> colour_array(const std::vector<Srgb8> &colours) {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName(kColourArray);
  a->SetNumberOfComponents(3);
  fill(a, colours);
  return a;
}

ViewerScene::ViewerScene(BakedSolution baked, std::vector<MeasurementGrid> grids, const ViewOptions &options)
    : baked_(std::move(baked)), grids_(std::move(grids)) {
  if (baked_.vertex_radiosity.size() != baked_.vertices_m.size())
    throw std::logic_error("baked solution: " + std::to_string(baked_.vertex_radiosity.size()) +
                           " vertex radiosities for " + std::to_string(baked_.vertices_m.size()) + " vertices");
  for (const auto &f : baked_.faces)
    for (int v : f)
      if (v < 0 || std::size_t(v) >= baked_.vertices_m.size())
        throw std::logic_error("baked solution: face vertex index " + std::to_string(v) + " out of range");

  // Scene size and up: the walk step and the camera fit scale with the diagonal.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3 &p : baked_.vertices_m) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  diagonal_m_ = baked_.vertices_m.empty() ? 1.0 : std::max(1e-6, (hi - lo).norm());
  up_ = baked_.up;  // the scene's: +z for Honeybee and other architectural models

  vertex_lux_ = vertex_illuminance_lx(baked_);
  vertex_cd_ = vertex_luminance_cd_m2(baked_);
  for (const auto &g : grids_) grid_lux_.insert(grid_lux_.end(), g.e_lx.begin(), g.e_lx.end());
  range_lux_ = false_colour_range(baked_, FalseColour::Illuminance, vertex_lux_, grid_lux_);
  range_cd_ = false_colour_range(baked_, FalseColour::Luminance, vertex_cd_);
  if (options.range) (options.false_colour == FalseColour::Luminance ? range_cd_ : range_lux_) = *options.range;

  lut_lux_ = ramp_table(range_lux_);
  lut_cd_ = ramp_table(range_cd_);

  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0, 0, 0);  // the void emits nothing
  renderer_->AutomaticLightCreationOff();

  // Patches: colours straight from the point array, no lookup table and no lighting, so the
  // pixels are the colours computed here (Gouraud-interpolated between vertices).
  patches_ = patch_polydata(baked_);
  patches_->GetPointData()->SetScalars(colour_array(vertex_display_colours(baked_, 0)));
  // False colour maps the values themselves, interpolated across each patch before the
  // ramp is looked up (a texture), so that the colours between two vertices are the
  // ramp's, not a blend of its two ends.
  patches_->GetPointData()->AddArray(value_array(kLuxArray, vertex_lux_));
  patches_->GetPointData()->AddArray(value_array(kCdArray, vertex_cd_));
  mapper_ = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper_->SetInputData(patches_);
  mapper_->ScalarVisibilityOn();
  mapper_->SetScalarModeToUsePointFieldData();
  patch_actor_ = vtkSmartPointer<vtkActor>::New();
  patch_actor_->SetMapper(mapper_);
  vtkProperty *prop = patch_actor_->GetProperty();
  prop->LightingOff();
  prop->SetAmbient(1);
  prop->SetDiffuse(0);
  prop->SetSpecular(0);
  prop->SetInterpolationToGouraud();
  prop->SetEdgeColor(0.12, 0.12, 0.12);
  prop->SetLineWidth(1);
  renderer_->AddActor(patch_actor_);

  // Grids: points lifted off their surface along the normal, coloured by illuminance.
  if (!grids_.empty()) {
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> verts;
    std::vector<Srgb8> colours;
    const double lift = 0.004 * diagonal_m_;
    for (const auto &g : grids_)
      for (std::size_t i = 0; i < g.position_m.size(); ++i) {
        const Vec3 p = g.position_m[i] + lift * g.normal[i];
        const vtkIdType id = pts->InsertNextPoint(p.x(), p.y(), p.z());
        verts->InsertNextCell(1, &id);
        colours.push_back(lw::false_colour(g.e_lx[i], range_lux_[0], range_lux_[1]));
      }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);
    poly->SetVerts(verts);
    poly->GetPointData()->SetScalars(colour_array(colours));
    vtkNew<vtkPolyDataMapper> gm;
    gm->SetInputData(poly);
    gm->SetScalarModeToUsePointData();
    gm->SetColorModeToDirectScalars();
    grid_actor_ = vtkSmartPointer<vtkActor>::New();
    grid_actor_->SetMapper(gm);
    grid_actor_->GetProperty()->LightingOff();
    grid_actor_->GetProperty()->SetPointSize(10);
    grid_actor_->GetProperty()->RenderPointsAsSpheresOn();
    grid_actor_->VisibilityOff();
    renderer_->AddActor(grid_actor_);
  }


  bar_lux_ = legend(lut_lux_, false_colour_title(FalseColour::Illuminance));
  bar_cd_ = legend(lut_cd_, false_colour_title(FalseColour::Luminance));
  renderer_->AddViewProp(bar_lux_);
  renderer_->AddViewProp(bar_cd_);
  // The legends keep their size in pixels: laid out again before every render.
  layout_observer_ = vtkSmartPointer<vtkCallbackCommand>::New();
  layout_observer_->SetClientData(this);
  layout_observer_->SetCallback(
      [](vtkObject *, unsigned long, void *self, void *) {
        auto *scene = static_cast<ViewerScene *>(self);
        scene->layout_legends();
        scene->update_status();  // the camera may have moved since the last key
      });
  renderer_->AddObserver(vtkCommand::StartEvent, layout_observer_);

  help_ = text_actor(0.01, 0.99, true);
  help_->SetInput(kHelp);
  help_->VisibilityOff();
  status_ = text_actor(0.01, 0.01, false);
  status_->VisibilityOff();
  renderer_->AddViewProp(help_);
  renderer_->AddViewProp(status_);

  false_colour_ = options.false_colour;
  edges_ = options.edges;
  grids_visible_ = options.grids && !grids_.empty();
  if (options.exposure_ev) {
    auto_exposure_ = false;
    exposure_ev_ = *options.exposure_ev;
  } else {
    auto_exposure_ = true;
    exposure_ev_ = auto_exposure_ev(baked_);
  }
  set_edges(edges_);
  set_grids(grids_visible_);
  set_back_faces(false);
  update_colours();

  if (!options.view.empty()) {
    int found = -1;
    std::string names;
    for (std::size_t i = 0; i < baked_.views.size(); ++i) {
      if (baked_.views[i].name == options.view) found = int(i);
      names += (names.empty() ? "" : ", ") + baked_.views[i].name;
    }
    if (found < 0)
      throw InputError((std::filesystem::path(options.outdir) / "solution.lwb").string(), "views",
                       "no view named \"" + options.view + "\" (" +
                           (names.empty() ? std::string("the scene has no named views") : "the views are: " + names) +
                           ")");
    go_to_view(found);
  } else if (!baked_.views.empty()) {
    go_to_view(0);
  } else {
    fit_camera();
  }
}

ViewerScene::~ViewerScene() { renderer_->RemoveObserver(layout_observer_); }

void ViewerScene::set_exposure(double ev) {
  auto_exposure_ = false;
  exposure_ev_ = ev;
  update_colours();
}

void ViewerScene::set_auto_exposure() {
  auto_exposure_ = true;
  exposure_ev_ = auto_exposure_ev(baked_);
  update_colours();
}

void ViewerScene::set_false_colour(FalseColour f) {
  false_colour_ = f;
  update_colours();
}

void ViewerScene::cycle_false_colour() {
  set_false_colour(false_colour_ == FalseColour::Off          ? FalseColour::Illuminance
                   : false_colour_ == FalseColour::Illuminance ? FalseColour::Luminance
                                                               : FalseColour::Off);
}

std::array<double, 2> ViewerScene::range(FalseColour f) const {
  return f == FalseColour::Luminance ? range_cd_ : range_lux_;
}

void ViewerScene::set_edges(bool on) {
  edges_ = on;
  patch_actor_->GetProperty()->SetEdgeVisibility(on);
  update_status();
}

void ViewerScene::set_grids(bool on) {
  grids_visible_ = on && grid_actor_;
  if (grid_actor_) grid_actor_->SetVisibility(grids_visible_);
  update_legends();
  update_status();
}

void ViewerScene::set_back_faces(bool on) {
  back_faces_ = on;
  // A surface's back has no solved light: by default it is not drawn, which also lets
  // one look into a room from outside.
  patch_actor_->GetProperty()->SetBackfaceCulling(!on);
  update_status();
}

void ViewerScene::go_to_view(int i) {
  if (i < 0 || i >= view_count()) return;
  const View &v = baked_.views[std::size_t(i)];
  vtkCamera *cam = renderer_->GetActiveCamera();
  cam->SetPosition(v.eye_m.data());
  cam->SetFocalPoint(v.look_at_m.data());
  cam->SetViewUp(v.up.data());
  cam->SetViewAngle(v.vfov_deg);  // VTK's view angle is vertical, like View::vfov_deg
  cam->OrthogonalizeViewUp();
  renderer_->ResetCameraClippingRange();
  view_ = i;
  update_status();
}

bool ViewerScene::at_view(int i) const {
  const View &v = baked_.views[std::size_t(i)];
  vtkCamera *cam = renderer_->GetActiveCamera();
  const double tol = 1e-9 * diagonal_m_;
  auto same = [&](const double *p, const Vec3 &q) { return (Vec3(p[0], p[1], p[2]) - q).norm() <= tol; };
  return same(cam->GetPosition(), v.eye_m) && same(cam->GetFocalPoint(), v.look_at_m) &&
         std::abs(cam->GetViewAngle() - v.vfov_deg) < 1e-9;
}

void ViewerScene::fit_camera() {
  // From above one corner, in front: for a y-up scene like the Cornell Box, from +x, +y, −z.
  const Vec3 r = std::abs(up_.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitZ();
  const Vec3 a = (r - r.dot(up_) * up_).normalized();  // level "x"
  const Vec3 b = up_.cross(a);                          // level, −z for a y-up scene
  const Vec3 dir = (0.5 * a + 0.8 * b + 0.6 * up_).normalized();
  vtkCamera *cam = renderer_->GetActiveCamera();
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(dir.data());
  cam->SetViewUp(up_.data());
  cam->SetViewAngle(40);
  cam->OrthogonalizeViewUp();
  renderer_->ResetCamera();
  renderer_->ResetCameraClippingRange();
  view_ = -1;
  update_status();
}

void ViewerScene::set_interactive(bool on) {
  interactive_ = on;
  status_->SetVisibility(on);
  if (!on) help_->VisibilityOff();
  update_status();
}

void ViewerScene::toggle_help() { help_->SetVisibility(!help_->GetVisibility()); }

bool ViewerScene::help_visible() const { return help_->GetVisibility() != 0; }

void ViewerScene::set_navigation_status(const std::string &s) {
  navigation_ = s;
  update_status();
}

void ViewerScene::update_colours() {
  if (false_colour_ == FalseColour::Off) {
    // Radiance: the bytes computed here, drawn as they are.
    fill(vtkUnsignedCharArray::SafeDownCast(patches_->GetPointData()->GetArray(kColourArray)),
         vertex_display_colours(baked_, exposure_ev_));
    mapper_->SelectColorArray(kColourArray);
    mapper_->SetColorModeToDirectScalars();
    mapper_->InterpolateScalarsBeforeMappingOff();
  } else {
    const bool lux = false_colour_ == FalseColour::Illuminance;
    mapper_->SelectColorArray(lux ? kLuxArray : kCdArray);
    mapper_->SetLookupTable(lux ? lut_lux_ : lut_cd_);
    mapper_->UseLookupTableScalarRangeOn();
    mapper_->SetColorModeToMapScalars();
    mapper_->InterpolateScalarsBeforeMappingOn();
  }
  patches_->Modified();
  update_legends();
  update_status();
}

void ViewerScene::update_legends() {
  const bool lux = false_colour_ == FalseColour::Illuminance || grids_visible_;
  const bool cd = false_colour_ == FalseColour::Luminance;
  bar_lux_->SetVisibility(lux);
  bar_cd_->SetVisibility(cd);
  layout_legends();
}

void ViewerScene::layout_legends() {
  const int *size = renderer_->GetSize();  // pixels; 0 × 0 before a window holds it
  const bool cd = false_colour_ == FalseColour::Luminance;
  place_legend(bar_cd_, false, size[0], size[1]);
  place_legend(bar_lux_, cd, size[0], size[1]);  // both shown: the grids' legend moves to the left
}

void ViewerScene::update_status() {
  if (!status_ || !interactive_) return;
  char ev[64];
  std::snprintf(ev, sizeof ev, "EV %+.1f%s", exposure_ev_, auto_exposure_ ? " (auto)" : "");
  std::string where = "free camera";
  if (view_ >= 0 && at_view(view_)) where = "view " + baked_.views[std::size_t(view_)].name;
  std::string s = baked_.scene_name + " | " + where +
                  " | " +
                  (false_colour_ == FalseColour::Off ? std::string("radiance, ") + ev
                                                      : std::string(false_colour_title(false_colour_))) +
                  (edges_ ? " | edges" : "") + (grids_visible_ ? " | grids" : "") +
                  (back_faces_ ? " | back faces" : "") + (navigation_.empty() ? "" : " | " + navigation_) +
                  " | h: keys";
  status_->SetInput(s.c_str());
}

}  // namespace lw::viewer
