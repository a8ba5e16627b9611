// The viewer's VTK side, private to viewer/src/ (and to the viewer's tests): the scene of
// actors a baked solution becomes, and the interactor style that walks through it.
#pragma once

#include "lightwell/view.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkDoubleArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkUnsignedCharArray.h>

#include <string>
#include <vector>

namespace lw::viewer {

// The patch mesh as VTK PolyData: points (m) and triangles, with no colours yet.
vtkSmartPointer<vtkPolyData> patch_polydata(const BakedSolution &b);

// Point colours (8-bit sRGB, one tuple per vertex), named "display_srgb".
vtkSmartPointer<vtkUnsignedCharArray> colour_array(const std::vector<Srgb8> &colours);

// The values at each vertex, for false colour.
vtkSmartPointer<vtkDoubleArray> value_array(const char *name, const std::vector<double> &values);

// The names of ViewerScene's point arrays: the radiance colours (the active scalars), and
// the vertex illuminance (lx) and luminance (cd/m²) that false colour maps.
inline constexpr const char *kColourArray = "display_srgb";
inline constexpr const char *kLuxArray = "illuminance_lx";
inline constexpr const char *kCdArray = "luminance_cd_m2";

// Everything drawn: the patches, the grids, the legends and the on-screen text, and the
// state the keys change. The renderer is attached to a window by the caller.
class ViewerScene {
public:
  ViewerScene(BakedSolution baked, std::vector<MeasurementGrid> grids, const ViewOptions &options);
  ~ViewerScene();
  ViewerScene(const ViewerScene &) = delete;
  ViewerScene &operator=(const ViewerScene &) = delete;

  vtkRenderer *renderer() const { return renderer_; }
  vtkPolyData *patches() const { return patches_; }  // point scalars: kColourArray
  const BakedSolution &baked() const { return baked_; }

  // Exposure in stops (display = L · 2^EV); `automatic` follows auto_exposure_ev().
  double exposure_ev() const { return exposure_ev_; }
  bool auto_exposure() const { return auto_exposure_; }
  void set_exposure(double ev);
  void set_auto_exposure();
  void step_exposure(double stops) { set_exposure(exposure_ev_ + stops); }

  FalseColour false_colour() const { return false_colour_; }
  void set_false_colour(FalseColour f);
  void cycle_false_colour();
  std::array<double, 2> range(FalseColour f) const;  // lx or cd/m²

  bool edges() const { return edges_; }
  void set_edges(bool on);
  bool grids_visible() const { return grids_visible_; }
  void set_grids(bool on);
  bool has_grids() const { return !grids_.empty(); }
  void set_back_faces(bool on);
  bool back_faces() const { return back_faces_; }

  // Named views (BakedSolution::views); -1 is "the whole scene".
  int view_count() const { return int(baked_.views.size()); }
  int current_view() const { return view_; }
  void go_to_view(int i);
  void fit_camera();  // the whole scene from above one corner

  double diagonal_m() const { return diagonal_m_; }
  const Vec3 &world_up() const { return up_; }

  // The on-screen text: the key list (`h`) and a status line; off for screenshots.
  void set_interactive(bool on);
  void toggle_help();
  bool help_visible() const;
  void set_navigation_status(const std::string &s);  // e.g. "walk, step 0.01 m"

  // Called before every render: legends keep their size in pixels, and the status line
  // follows the camera.
  void layout_legends();
  void update_status();

private:
  void update_colours();
  void update_legends();
  bool at_view(int i) const;  // the camera is where named view i puts it

  BakedSolution baked_;
  std::vector<MeasurementGrid> grids_;
  std::vector<double> vertex_lux_, vertex_cd_, grid_lux_;
  std::array<double, 2> range_lux_{0, 1}, range_cd_{0, 1};
  double exposure_ev_ = 0;
  bool auto_exposure_ = true;
  FalseColour false_colour_ = FalseColour::Off;
  bool edges_ = false, grids_visible_ = false, back_faces_ = false, interactive_ = false;
  int view_ = -1;
  double diagonal_m_ = 1;
  Vec3 up_{0, 1, 0};
  std::string navigation_;

  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> patches_;
  vtkSmartPointer<vtkPolyDataMapper> mapper_;
  vtkSmartPointer<vtkActor> patch_actor_, grid_actor_;
  vtkSmartPointer<vtkLookupTable> lut_lux_, lut_cd_;
  vtkSmartPointer<vtkScalarBarActor> bar_lux_, bar_cd_;
  vtkSmartPointer<vtkTextActor> help_, status_;
  vtkSmartPointer<vtkCallbackCommand> layout_observer_;
};

// Mouse and keys: trackball orbit (VTK's), or walk mode with mouse look; both move with
// WASD and the arrow keys. Every key is ours: VTK's defaults (wireframe, stereo, exit on
// `e`) are switched off.
class ViewerStyle : public vtkInteractorStyleTrackballCamera {
public:
  static ViewerStyle *New();
  vtkTypeMacro(ViewerStyle, vtkInteractorStyleTrackballCamera);

  void set_scene(ViewerScene *scene);
  bool walking() const { return walk_; }

  void OnChar() override {}
  void OnKeyPress() override;
  void OnLeftButtonDown() override;
  void OnLeftButtonUp() override;
  void OnMouseMove() override;
  void OnMouseWheelForward() override;
  void OnMouseWheelBackward() override;

  // Moves the camera (eye and focal point) by `forward`, `right` and `up` steps: forward
  // along the view direction projected level (so walking keeps the eye's height), up
  // along the scene's up.
  void move(double forward, double right, double up);
  // Turns the view direction about the eye: yaw about the scene's up, pitch about the
  // camera's right axis, both in degrees; the pitch stops 1° short of straight up or down.
  void look(double yaw_deg, double pitch_deg);
  double step_m() const;

private:
  void redraw();
  void update_navigation_status();

  ViewerScene *scene_ = nullptr;
  bool walk_ = false, looking_ = false;
  int last_[2] = {0, 0};
  int speed_level_ = 0;  // the walk step is diagonal / 100 × 2^level
};

}  // namespace lw::viewer
