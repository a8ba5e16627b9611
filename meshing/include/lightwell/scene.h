// lightwell — the scene: geometry, materials, light sources, measurement grids, views
// and settings, as read from a scene file (docs/scene-format.md).
//
// Units: lengths in m, exitance in lm/m², flux in lm, intensity in cd. Colour is linear
// Rec.709 RGB; photometric Y = 0.2126 R + 0.7152 G + 0.0722 B.
#pragma once

#include "lightwell/photometry.h"
#include "lightwell/sky.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lw {

using Vec3 = Eigen::Vector3d;
using Rgb = Eigen::Array3d;

// Photometric luminance weight of a linear Rec.709 colour.
inline double luminance_y(const Rgb &c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

// Bad user input: names the file, the place in it (line, or JSON path) and what is wrong.
class InputError : public std::runtime_error {
public:
  InputError(std::string file, std::string where, std::string what);
  const std::string &file() const { return file_; }
  const std::string &where() const { return where_; }
  const std::string &reason() const { return reason_; }

private:
  std::string file_, where_, reason_;
};

struct Material {
  std::string name;
  Rgb diffuse{0.5, 0.5, 0.5};         // Lambertian reflectance, each channel in [0, 1)
  Rgb emission_lm_m2{0, 0, 0};        // luminous exitance per channel (lm/m²)
  std::optional<double> emission_flux_lm;  // total flux over all faces of this material (lm)
  Rgb emission_color{1, 1, 1};        // chromaticity of emission_flux_lm, normalised to Y = 1
  // For the final ray-traced pass:
  Rgb specular{0, 0, 0};              // specular reflectance
  double phong_exponent = 50;         // Blinn-Phong exponent of the highlight
  Rgb transmittance{0, 0, 0};         // specular transmittance (at normal incidence)
  double ior = 1.0;                   // index of refraction
  std::optional<double> max_edge_m;   // meshing override for faces of this material (m)

  bool emissive() const { return emission_lm_m2.maxCoeff() > 0 || emission_flux_lm.value_or(0) > 0; }
  // Thin glazing: a transmittance with ior 1, a pane that does not bend light. The solve,
  // the grids and every shadow ray pass light through it, attenuated by
  // glazing_transmittance(); thick refracting objects (ior > 1) stay opaque to the solve.
  bool thin_glazing() const { return transmittance.maxCoeff() > 0 && ior == 1.0; }
};

// Directional transmittance of clear glass relative to its normal transmittance, at an angle
// of incidence of cosine `cos_theta` (either side): CIE 171:2006's polynomial for clear
// glass (Tregenza and Sharples, "Daylighting algorithms", algorithm 2.34), which gives
// 0.8788 at normal incidence, divided by that. It is 1.0015 at most (near 15°), 0.912 at
// 60°, 0.482 at 80° and 0 at grazing incidence.
inline double clear_glass_angular_factor(double cos_theta) {
  const double c = std::min(1.0, std::abs(cos_theta));
  const double p = -0.028378 + c * (3.156075 + c * (-3.058376 + c * (-1.428919 + c * (4.014235 - 1.775827 * c))));
  return std::max(0.0, p / 0.87881);
}

// The luminous transmittance Y(τ) of a thin glazing material at incidence cos θ (0 for any
// other material). The solve carries one transmittance for all three channels: a tinted pane
// passes its luminous transmittance in each (the rendered view through it keeps its tint).
inline double glazing_transmittance(const Material &m, double cos_theta) {
  if (!m.thin_glazing()) return 0.0;
  return std::min(1.0, luminance_y(m.transmittance) * clear_glass_angular_factor(cos_theta));
}

// One input face after transformation to scene space (metres).
struct InputTriangle {
  Vec3 p[3];
  int surface = -1;   // index into Scene::surfaces
  int material = -1;  // index into Scene::materials

  double area_m2() const { return 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm(); }
};

struct Surface {
  std::string name;        // OBJ group/object name, or the geometry entry's "surface"
  std::string file;        // the file it came from
  std::optional<double> max_edge_m;  // meshing override (m)
};

enum class LightDistribution { Isotropic, Lambertian, Photometric };

struct PointLight {
  std::string name;
  Vec3 position_m{0, 0, 0};
  // Luminous intensity along the reference direction (cd). For an isotropic source
  // this is Φ / (4π); for a Lambertian one I(θ) = intensity_cd · cos θ about `axis`.
  // Unused by a photometric luminaire.
  double intensity_cd = 0;
  Rgb color{1, 1, 1};      // chromaticity, normalised to Y = 1
  LightDistribution distribution = LightDistribution::Isotropic;
  Vec3 axis{0, -1, 0};     // reference direction for non-isotropic distributions (unit);
                           // default straight down: -Scene::up

  // A photometric luminaire (distribution == Photometric): its file's distribution, with
  // γ = 0 along `axis` and C = 0 along `c0` (unit, ⟂ axis); C90 lies along c0 × axis.
  std::shared_ptr<const Photometry> photometry;
  std::string photometry_file;  // as the scene names it
  Vec3 c0{1, 0, 0};
  // The file's intensities times this: the scene's flux rescale × maintenance factor ×
  // the tilt factor at the luminaire's aiming.
  double intensity_scale = 1;
  double maintenance_factor = 1;  // EN 12464-1's, included in intensity_scale
  Interpolation interpolation = Interpolation::MonotoneCubic;  // between the file's angles

  double flux_lm() const;  // total luminous flux (lm)
  double intensity_towards_cd(const Vec3 &dir_unit) const;  // I in direction dir (cd)
  // The luminous opening (a photometric luminaire's; otherwise a point).
  const LuminousOpening &opening() const;
  Vec3 c90() const { return c0.cross(axis); }
};

struct GridPoint {
  Vec3 position_m;
  Vec3 normal;  // unit
};

struct Grid {
  std::string name;
  std::vector<GridPoint> points;
  int nu = 0, nv = 0;  // rectangle resolution; 0 for an explicit point list
  double cell_area_m2 = 0;  // a rectangle's area per point (m²); 0 for a point list
};

struct View {
  std::string name;
  Vec3 eye_m{0, 0, 0};
  Vec3 look_at_m{0, 0, 1};
  Vec3 up{0, 1, 0};
  double vfov_deg = 45;
  int width = 512, height = 512;
  int spp = 4;
};

struct MeshingSettings {
  double max_edge_m = 0.25;  // default maximum patch edge length (m)
  // Scenes estimated to make more patches are refused before meshing (estimate_patches).
  std::size_t max_patches = 2'000'000;
  // Corners of input faces closer than this are welded, closing cracks (m); 0: off. A
  // Honeybee model sets it to its own `tolerance` unless the scene gives one.
  double weld_m = 0;
};

struct SolverSettings {
  std::string method = "auto";       // auto | hierarchical | gauss-seidel | jacobi | progressive | direct
  double tolerance = 1e-5;           // relative residual of the gathering methods
  double progressive_tolerance = 1e-3;  // progressive: stop when unshot flux < this × emitted
  int rays_per_pair = 16;            // visibility rays per patch pair, 4..32
  std::uint64_t seed = 1;
  double memory_budget_gib = 2.0;    // dense matrix or hierarchical links budget
  int max_iterations = 1000;
  double link_tolerance = 0.03;      // hierarchical: τ, a link's flux error over a mean patch's flux
  double min_element_m = 0;          // hierarchical: smallest element edge (m); 0: max_edge_m / 4
};

struct Scene {
  std::string name;
  std::filesystem::path source;        // the scene file
  // The scene's up direction (unit): +y (the default, and OBJ's convention) or +z (Honeybee,
  // Rhino, Revit, IFC). Views' default up, lights' default axis (-up), and the viewer's.
  Vec3 up{0, 1, 0};
  std::vector<Material> materials;
  std::vector<Surface> surfaces;
  std::vector<InputTriangle> triangles;
  std::vector<PointLight> lights;
  std::vector<Grid> grids;
  std::vector<View> views;
  std::optional<Sky> sky;              // daylight: the sky and sun, if the scene has them
  MeshingSettings meshing;
  SolverSettings solver;
  std::vector<std::string> warnings;   // what loading noticed but could go on with
  std::size_t dropped_degenerate = 0;  // degenerate input faces dropped on load
  double input_area_m2 = 0;            // area of the kept input faces (m²)

  int find_material(const std::string &name) const;  // -1 if absent
};

// "line L, column C" of byte offset `byte` in `text` (both counted from 1), for messages
// about a parser's error offsets.
std::string text_position(const std::string &text, std::size_t byte);

// Reads a scene file (.json), or a bare model file as a scene: an .obj with its MTL (y-up),
// a Honeybee .hbjson (z-up), or a file Assimp reads (.gltf, .glb, .fbx, .dae, .3ds, .stl,
// .dxf; y-up). Throws InputError.
Scene load_scene(const std::filesystem::path &path);

// A mesh handed over in memory (the Python package's numpy arrays). A scene document's
// geometry entry {"mesh": I, ...} names the I-th of those given with the document; the
// entry's transform, "material" and "surface" apply as to a file's faces.
struct MeshArrays {
  std::vector<Vec3> vertices_m;
  std::vector<std::array<std::int64_t, 3>> faces;  // into vertices_m; counter-clockwise seen from the front
  // Per face, an index into material_names, each a material the document defines; empty:
  // every face has the entry's "material".
  std::vector<std::int64_t> face_material;
  std::vector<std::string> material_names;
};

// A scene document's text, as a scene file (.json) holds it. `path` names the document in
// messages, and relative paths in it start from its folder; it need not exist. Throws
// InputError.
Scene parse_scene(const std::string &json_text, const std::filesystem::path &path,
                  const std::vector<MeshArrays> &meshes = {});

}  // namespace lw
