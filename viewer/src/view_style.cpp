// The viewer's mouse and keys: VTK's trackball orbit, and a walk mode for moving through a
// building (WASD and the arrow keys, mouse look), with the viewer's own keys on top.
#include "view_internal.h"

#include <vtkCamera.h>
#include <vtkObjectFactory.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <string>

namespace lw::viewer {

vtkStandardNewMacro(ViewerStyle);

namespace {

Vec3 vec(const double *p) { return Vec3(p[0], p[1], p[2]); }

constexpr double kDegPerPixel = 0.25;  // mouse look
constexpr double kDeg = M_PI / 180;

}  // namespace

void ViewerStyle::set_scene(ViewerScene *scene) {
  scene_ = scene;
  update_navigation_status();
}

double ViewerStyle::step_m() const {
  return (scene_ ? scene_->diagonal_m() : 1.0) / 100 * std::exp2(speed_level_);
}

void ViewerStyle::update_navigation_status() {
  if (!scene_) return;
  char s[96];
  std::snprintf(s, sizeof s, "%s, step %.3g m", walk_ ? "walk" : "orbit", step_m());
  scene_->set_navigation_status(s);
}

void ViewerStyle::redraw() {
  if (scene_) scene_->renderer()->ResetCameraClippingRange();
  if (this->Interactor) this->Interactor->Render();
}

void ViewerStyle::move(double forward, double right, double up) {
  if (!scene_) return;
  vtkCamera *cam = scene_->renderer()->GetActiveCamera();
  const Vec3 eye = vec(cam->GetPosition()), focal = vec(cam->GetFocalPoint());
  const Vec3 &u = scene_->world_up();
  const Vec3 d = (focal - eye).normalized();
  Vec3 level = d - d.dot(u) * u;  // walking keeps the eye's height...
  if (level.norm() < 1e-3) level = vec(cam->GetViewUp()) - vec(cam->GetViewUp()).dot(u) * u;  // ...looking down: screen up
  level.normalize();
  const Vec3 side = level.cross(u).normalized();
  const Vec3 delta = step_m() * (forward * level + right * side + up * u);
  const Vec3 e2 = eye + delta, f2 = focal + delta;
  cam->SetPosition(e2.data());
  cam->SetFocalPoint(f2.data());
  redraw();
}

void ViewerStyle::look(double yaw_deg, double pitch_deg) {
  if (!scene_) return;
  vtkCamera *cam = scene_->renderer()->GetActiveCamera();
  const Vec3 eye = vec(cam->GetPosition()), focal = vec(cam->GetFocalPoint());
  const Vec3 &u = scene_->world_up();
  const double dist = (focal - eye).norm();
  Vec3 d = (focal - eye).normalized();
  d = Eigen::AngleAxisd(yaw_deg * kDeg, u) * d;
  const double elevation = std::asin(std::clamp(d.dot(u), -1.0, 1.0));
  const double limit = (90 - 1) * kDeg;
  const double pitch = std::clamp(elevation + pitch_deg * kDeg, -limit, limit) - elevation;
  const Vec3 side = d.cross(u);
  if (side.norm() > 1e-9) d = Eigen::AngleAxisd(pitch, side.normalized()) * d;
  const Vec3 f2 = eye + dist * d;
  cam->SetFocalPoint(f2.data());
  cam->SetViewUp(u.data());
  cam->OrthogonalizeViewUp();
  redraw();
}

void ViewerStyle::OnKeyPress() {
  if (!scene_ || !this->Interactor) return;
  const std::string key = this->Interactor->GetKeySym() ? this->Interactor->GetKeySym() : "";
  const char c = this->Interactor->GetKeyCode();
  auto is = [&](std::initializer_list<const char *> names) {
    for (const char *n : names)
      if (key == n) return true;
    return false;
  };
  if (is({"w", "W", "Up", "KP_Up"})) move(1, 0, 0);
  else if (is({"s", "S", "Down", "KP_Down"})) move(-1, 0, 0);
  else if (is({"a", "A", "Left", "KP_Left"})) move(0, -1, 0);
  else if (is({"d", "D", "Right", "KP_Right"})) move(0, 1, 0);
  else if (is({"r", "R", "Prior", "Page_Up", "KP_Prior"})) move(0, 0, 1);
  else if (is({"f", "F", "Next", "Page_Down", "KP_Next"})) move(0, 0, -1);
  else if (is({"bracketleft"}) || c == '[') {
    --speed_level_;
    update_navigation_status();
    redraw();
  } else if (is({"bracketright"}) || c == ']') {
    ++speed_level_;
    update_navigation_status();
    redraw();
  } else if (is({"m", "M"})) {
    walk_ = !walk_;
    looking_ = false;
    update_navigation_status();
    redraw();
  } else if (is({"plus", "equal", "KP_Add"}) || c == '+' || c == '=') {
    scene_->step_exposure(0.5);
    redraw();
  } else if (is({"minus", "underscore", "KP_Subtract"}) || c == '-') {
    scene_->step_exposure(-0.5);
    redraw();
  } else if (is({"e", "E"})) {
    scene_->set_auto_exposure();
    redraw();
  } else if (is({"c", "C"})) {
    scene_->cycle_false_colour();
    redraw();
  } else if (is({"p", "P"})) {
    scene_->set_edges(!scene_->edges());
    redraw();
  } else if (is({"g", "G"})) {
    scene_->set_grids(!scene_->grids_visible());
    redraw();
  } else if (is({"b", "B"})) {
    scene_->set_back_faces(!scene_->back_faces());
    redraw();
  } else if (is({"v", "V"}) && scene_->view_count() > 0) {
    const int n = scene_->view_count(), cur = scene_->current_view();
    const bool back = key == "V" || this->Interactor->GetShiftKey();
    scene_->go_to_view(cur < 0 ? (back ? n - 1 : 0) : (cur + (back ? n - 1 : 1)) % n);
    redraw();
  } else if (c >= '1' && c <= '9') {
    scene_->go_to_view(c - '1');
    redraw();
  } else if (c == '0' || is({"Home"})) {
    scene_->fit_camera();
    redraw();
  } else if (is({"h", "H", "question"})) {
    scene_->toggle_help();
    redraw();
  } else if (is({"q", "Q", "Escape"})) {
    this->Interactor->ExitCallback();
  }
}

void ViewerStyle::OnLeftButtonDown() {
  if (!walk_) return vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  looking_ = true;
  this->Interactor->GetEventPosition(last_);
}

void ViewerStyle::OnLeftButtonUp() {
  if (!walk_) return vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
  looking_ = false;
}

void ViewerStyle::OnMouseMove() {
  if (!walk_ || !looking_) return vtkInteractorStyleTrackballCamera::OnMouseMove();
  int p[2];
  this->Interactor->GetEventPosition(p);
  const int dx = p[0] - last_[0], dy = p[1] - last_[1];
  last_[0] = p[0];
  last_[1] = p[1];
  look(-dx * kDegPerPixel, dy * kDegPerPixel);
}

void ViewerStyle::OnMouseWheelForward() {
  if (!walk_) return vtkInteractorStyleTrackballCamera::OnMouseWheelForward();
  move(1, 0, 0);
}

void ViewerStyle::OnMouseWheelBackward() {
  if (!walk_) return vtkInteractorStyleTrackballCamera::OnMouseWheelBackward();
  move(-1, 0, 0);
}

}  // namespace lw::viewer
