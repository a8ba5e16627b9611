// Daylight sources: the CIE standard general skies (CIE S 011/E:2003, ISO 15469:2004), the
// classic Moon–Spencer overcast sky, the ground beyond the scene, and the sun's position
// (NOAA's solar position equations). docs/daylight.md has the formulas and conventions.
//
// Units: luminance in cd/m², illuminance in lx, angles in degrees unless named _rad.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace lw {

using Vec3 = Eigen::Vector3d;

// One of the 15 CIE general skies: relative luminance L/L_z = f(χ) φ(Z) / (f(Z_s) φ(0)), with
// the gradation φ(Z) = 1 + a exp(b / cos Z) (φ = 1 at the horizon) and the scattering
// indicatrix f(χ) = 1 + c (exp(d χ) − exp(d π/2)) + e cos² χ.
struct CieSkyType {
  int type = 1;
  double a = 0, b = 0, c = 0, d = 0, e = 0;
  const char *description = "";
  bool needs_sun() const { return c != 0 || e != 0; }  // its indicatrix depends on the sun
};

// Type 1…15 (CIE S 011/E:2003, table 1); throws std::out_of_range for any other.
const CieSkyType &cie_sky_type(int type);

// L(Z, χ)/L_z of a CIE general sky at zenith angle Z, angular distance χ from the sun, with
// the sun at zenith angle Z_s (rad). 0 below the horizon (Z ≥ π/2).
double cie_relative_luminance(const CieSkyType &t, double zenith_rad, double chi_rad, double sun_zenith_rad);

// Where the sun is: altitude above the horizon, azimuth from north, clockwise (east 90°).
struct SunPosition {
  double altitude_deg = 0;
  double azimuth_deg = 0;
};

// NOAA's solar position equations (the NOAA Solar Calculator's, after Meeus, "Astronomical
// Algorithms"), with atmospheric refraction: within about 0.02° of the sun's true position
// for the years 1901–2099. `utc_offset_h` is the local clock's offset from UTC (hours, east
// positive: +1 for Paris in winter); `hour` the local clock time (0 ≤ hour < 24).
SunPosition sun_position(double latitude_deg, double longitude_deg, double utc_offset_h, int year, int month,
                         int day, double hour);

// The five parameters of the Perez all-weather sky (Perez, Seals and Michalsky 1993, eq. 1):
// L/L_z ∝ (1 + a exp(b / cos Z)) (1 + c exp(d γ) + e cos² γ), γ the angle from the sun. From
// the sky clearness ε, brightness Δ and the sun's zenith angle (table 1 and eqs. 6–8, with
// Radiance gendaymtx's floor Δ ≥ 0.2 for 1.065 < ε < 2.8, where the model goes negative).
struct PerezParameters {
  double a = 0, b = 0, c = 0, d = 0, e = 0;
};
PerezParameters perez_parameters(double epsilon, double delta, double sun_zenith_rad);
int perez_category(double epsilon);  // ε's bin, 0 (1 ≤ ε < 1.065, overcast) … 7 (ε ≥ 6.2, clear)

// The sky and sun of a scene ("sky" in the scene file; docs/scene-format.md), or of an hour
// of a weather file (weather.h).
struct Sky {
  enum class Model { Cie, MoonSpencer, Perez };
  Model model = Model::Cie;
  int cie_type = 1;                         // with Model::Cie: 1…15
  double perez_epsilon = 1, perez_delta = 0.2;  // with Model::Perez: clearness ε and brightness Δ
  std::optional<SunPosition> sun;           // required by the CIE types with a sun term, and by sunlight
  double diffuse_horizontal_lx = 10000;     // the sky's unobstructed horizontal illuminance (lx)
  double direct_normal_lx = 0;              // the sun's direct normal illuminance (lx); 0: no sunlight
  double ground_reflectance = 0.2;          // of the ground beyond the scene, below the horizon
  // True north, counter-clockwise seen from above, from the scene's own north: +y in a z-up
  // scene, −z in a y-up one (east is north × up: +x in both).
  double north_deg = 0;
  std::string name() const;  // "CIE type 1 (standard overcast)", "Moon-Spencer overcast", …
};

// Sets sky.model and sky.cie_type from a name: "overcast", "uniform", "clear", "clear-turbid",
// "moon-spencer", "cie-1" … "cie-15". False, with the reason in *why, for any other.
bool set_sky_type(Sky &sky, const std::string &name, std::string *why);

// A sky in a scene's frame, ready to look up.
class SkyDistribution {
public:
  SkyDistribution(const Sky &sky, const Vec3 &up);

  // Luminance seen looking along `dir` (unit): the sky above the horizon; below it, the
  // ground beyond the scene, uniform, ρ_g (E_sky,h + E_sun,h) / π.
  double luminance_cd_m2(const Vec3 &dir) const;
  double zenith_luminance_cd_m2() const { return zenith_cd_m2_; }
  double ground_luminance_cd_m2() const { return ground_cd_m2_; }
  // The sun, if it shines: its direction (unit, towards it) and direct normal illuminance.
  bool has_sun() const { return sun_normal_lx_ > 0; }
  const Vec3 &sun_direction() const { return sun_dir_; }
  double sun_normal_lx() const { return sun_normal_lx_; }
  const Vec3 &up() const { return up_; }
  const Vec3 &north() const { return north_; }
  const Vec3 &east() const { return east_; }
  const Sky &sky() const { return sky_; }

  // A direction from altitude and azimuth (from north, clockwise), in the scene's frame.
  Vec3 direction(double altitude_deg, double azimuth_deg) const;

private:
  double relative(const Vec3 &dir) const;  // L / L_z above the horizon
  Sky sky_;
  CieSkyType cie_;
  PerezParameters perez_;
  Vec3 up_, north_, east_, sun_dir_{0, 0, 1};
  double sun_zenith_rad_ = 0, f_sun_ = 1, phi0_ = 1;
  double zenith_cd_m2_ = 0, ground_cd_m2_ = 0, sun_normal_lx_ = 0;
};

// A subdivision of the sky into patches for daylight coefficients: Tregenza's 145 (Reinhart's
// MF:1) and Reinhart's finer MF:m, m² patches for each of Tregenza's but the zenith cap, as
// Radiance's gendaymtx and reinhart.cal number them. Patch 0 is the ground (the lower
// hemisphere); patches 1… go by rows from the horizon up, each row from north clockwise
// (east second), a patch centred on its azimuth; the last is the zenith cap. Rows are
// 90° / (7 m + ½) tall, the cap half a row.
class SkyPatches {
public:
  explicit SkyPatches(int subdivisions = 1);  // MF:m, 1 ≤ m ≤ 12
  int subdivisions() const { return m_; }
  int size() const { return int(alt_.size()); }  // 146 for m = 1 (the ground included)
  // The patch that a direction (altitude, azimuth from north clockwise, degrees) falls in.
  int patch(double altitude_deg, double azimuth_deg) const;
  double altitude_deg(int p) const { return alt_[std::size_t(p)]; }  // of the centre; −90 for the ground
  double azimuth_deg(int p) const { return az_[std::size_t(p)]; }
  double solid_angle_sr(int p) const { return omega_[std::size_t(p)]; }
  // The patch's bounds: altitude from lo to hi, azimuth centre ± half width (degrees).
  void bounds(int p, double *alt_lo, double *alt_hi, double *az_half_width) const;

private:
  int m_;
  double row_deg_;
  std::vector<int> row_first_, row_count_;
  std::vector<double> alt_, az_, omega_;
};

// The mean luminance of each patch (cd/m²): the sky's over the patch's solid angle by a k × k
// midpoint rule (in sin(altitude) and azimuth), and the ground's for patch 0. With daylight
// coefficients, each patch's value times its coefficient is the patch's share. The sample
// directions are computed once, for many skies in the same frame (up and north).
// Patches below 6° altitude take k_horizon × k_horizon samples: a sun at or just below the
// horizon puts its circumsolar peak there.
// With `gradient`, also each patch's least-squares slope in sin(altitude) and in azimuth
// (cd/m² per unit, per rad; 2 per patch), about its centre: with sky_coefficients' moments,
// the luminance's variation over a patch counts to first order.
class PatchMeans {
public:
  PatchMeans(const SkyPatches &patches, const SkyDistribution &frame, int k = 4, int k_horizon = 8);
  std::vector<double> operator()(const SkyDistribution &sky, std::vector<double> *gradient = nullptr) const;

private:
  std::vector<std::size_t> begin_;  // patch p's samples: [begin_[p − 1], begin_[p])
  std::vector<Vec3> dirs_;
  std::vector<double> ds_, dphi_;     // each sample's offsets from its patch's centre
  std::vector<double> ss_, pp_;       // per patch: Σ ds², Σ dφ²
};
std::vector<double> patch_mean_luminance_cd_m2(const SkyDistribution &sky, const SkyPatches &patches, int k = 4);

}  // namespace lw
