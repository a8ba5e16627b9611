// Annual daylight's outputs (annual.h, write_annual; docs/outputs.md, "Annual daylight"): the
// hourly matrix of each grid as NumPy .npy, per-point and per-grid CSV, the points as .vtp,
// a false-colour plan of each grid's daylight autonomy as SVG, and report.json last.
#include "lightwell/annual.h"

#include "lightwell/meshing.h"

#include <nlohmann/json.hpp>


#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace lw {

namespace {

namespace fs = std::filesystem;

// NumPy's format 1.0: magic, version, a little-endian header length, a Python dict literal
// padded with spaces to a multiple of 64 bytes and ending in '\n', then the data, C order.
std::string npy_float32(const std::vector<float> &data, std::size_t rows, std::size_t cols) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
                       std::to_string(cols) + "), }";
  const std::size_t preamble = 10;
  while ((preamble + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += char(1);
  out += char(0);
  const std::uint16_t len = std::uint16_t(header.size());
  out += char(len & 0xff);
  out += char(len >> 8);
  out += header;
  const std::size_t at = out.size();
  out.resize(at + data.size() * 4);
  for (std::size_t i = 0; i < data.size(); ++i) {
    std::uint32_t u;
    std::memcpy(&u, &data[i], 4);
    for (int b = 0; b < 4; ++b) out[at + 4 * i + std::size_t(b)] = char((u >> (8 * b)) & 0xff);
  }
  return out;
}

// A perceptually even ramp (viridis, 5 stops), t in [0, 1], as "#rrggbb".
std::string ramp(double t) {
  static const double stops[5][3] = {
      {0.267, 0.005, 0.329}, {0.229, 0.322, 0.546}, {0.128, 0.567, 0.551}, {0.369, 0.789, 0.383}, {0.993, 0.906, 0.144}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, int(t));
  const double f = t - i;
  char buf[8];
  int c[3];
  for (int k = 0; k < 3; ++k) c[k] = int(std::lround(255 * (stops[i][k] * (1 - f) + stops[i + 1][k] * f)));
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

std::string fmt(const char *f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The grid seen from its normal: a cell per point coloured by DA, points with too much sun
// (ASE) outlined, a colour bar and a title with sDA and ASE.
std::string plan_svg(const AnnualGrid &g, const std::string &scene_name, const AnnualSettings &an,
                     const std::string &place) {
  const std::size_t n = g.positions_m.size();
  // The plane's axes as on a plan: u along +x (else +y) in the plane, v = n × u (north up for
  // a floor, z-up or y-up).
  const Vec3 nn = n ? g.normals[0] : Vec3(0, 0, 1);
  Vec3 u = Vec3::UnitX() - Vec3::UnitX().dot(nn) * nn;
  if (u.norm() < 0.3) u = Vec3::UnitY() - Vec3::UnitY().dot(nn) * nn;
  u.normalize();
  const Vec3 v = nn.cross(u).normalized();
  std::vector<double> x(n), y(n);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = g.positions_m[k].dot(u), y[k] = g.positions_m[k].dot(v);
    x0 = std::min(x0, x[k]), x1 = std::max(x1, x[k]), y0 = std::min(y0, y[k]), y1 = std::max(y1, y[k]);
  }
  // A cell's size: the nearest neighbour's distance along each axis (the grid's spacing).
  double du = 0, dv = 0;
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j) {
      if (j == k) continue;
      const double ax = std::abs(x[j] - x[k]), ay = std::abs(y[j] - y[k]);
      if (ay < 1e-6 && ax > 1e-6) du = du > 0 ? std::min(du, ax) : ax;
      if (ax < 1e-6 && ay > 1e-6) dv = dv > 0 ? std::min(dv, ay) : ay;
      if (n > 400 && j > k + 64) break;  // a rectangle's neighbours are near it in order
    }
  if (!(du > 0)) du = dv > 0 ? dv : 0.5;
  if (!(dv > 0)) dv = du;
  x0 -= du / 2, x1 += du / 2, y0 -= dv / 2, y1 += dv / 2;
  const double w_m = std::max(x1 - x0, 1e-3), h_m = std::max(y1 - y0, 1e-3);
  const double scale = std::min(640 / w_m, 480 / h_m);
  const double W = w_m * scale, H = h_m * scale;
  const double left = 20, top = 70, bar = 24;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << int(std::max(W + left + 120, 680.0)) << "\" height=\""
    << int(H + top + 76) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\">" << scene_name << " — " << g.name
    << ": daylight autonomy (" << fmt("%.0f", an.da_threshold_lx) << " lx)</text>\n";
  s << "<text x=\"" << left << "\" y=\"42\">sDA " << fmt("%.0f", an.da_threshold_lx) << "/"
    << fmt("%.0f", 100 * an.sda_time_fraction) << "% = " << fmt("%.1f", 100 * g.sda) << " %, ASE "
    << fmt("%.0f", an.ase_threshold_lx) << "," << fmt("%.0f", an.ase_hours) << " = " << fmt("%.1f", 100 * g.ase)
    << " %, mean DA " << fmt("%.1f", 100 * g.mean_da) << " %</text>\n";
  s << "<text x=\"" << left << "\" y=\"58\" fill=\"#555\">" << place << "</text>\n";
  for (std::size_t k = 0; k < n; ++k) {
    const double px = left + (x[k] - du / 2 - x0) * scale, py = top + (y1 - (y[k] + dv / 2)) * scale;
    s << "<rect x=\"" << fmt("%.2f", px) << "\" y=\"" << fmt("%.2f", py) << "\" width=\"" << fmt("%.2f", du * scale)
      << "\" height=\"" << fmt("%.2f", dv * scale) << "\" fill=\"" << ramp(g.da[k]) << "\"";
    if (g.sun_hours[k] > an.ase_hours) s << " stroke=\"#d00\" stroke-width=\"2\"";
    s << "><title>DA " << fmt("%.1f", 100 * g.da[k]) << " %, " << g.sun_hours[k] << " h of sun</title></rect>\n";
  }
  // The colour bar, 0–100 %.
  const double bx = left + W + 30;
  for (int i = 0; i < 50; ++i)
    s << "<rect x=\"" << bx << "\" y=\"" << fmt("%.2f", top + H * (1 - (i + 1) / 50.0)) << "\" width=\"" << bar
      << "\" height=\"" << fmt("%.2f", H / 50 + 0.5) << "\" fill=\"" << ramp((i + 0.5) / 50) << "\"/>\n";
  for (int p = 0; p <= 100; p += 25)
    s << "<text x=\"" << bx + bar + 4 << "\" y=\"" << fmt("%.1f", top + H * (1 - p / 100.0) + 4) << "\">" << p
      << " %</text>\n";
  s << "<text x=\"" << left << "\" y=\"" << int(top + H + 20) << "\" fill=\"#555\">seen from the grid's normal, +x to "
    << "the right; " << fmt("%.2f", du) << " × " << fmt("%.2f", dv) << " m cells; " << fmt("%.1f", w_m) << " × "
    << fmt("%.1f", h_m) << " m</text>\n";
  s << "<text x=\"" << left << "\" y=\"" << int(top + H + 38) << "\" fill=\"#555\">outlined red: more than "
    << fmt("%.0f", an.ase_hours) << " h of direct sun above " << fmt("%.0f", an.ase_threshold_lx)
    << " lx (occupied hours, no blinds)</text>\n";
  s << "<text x=\"" << left << "\" y=\"" << int(top + H + 56) << "\" fill=\"#555\">"
    << (an.blind_transmittance < 1
            ? "DA with blinds of transmittance " + fmt("%.2f", an.blind_transmittance) + ", closed " +
                  std::to_string(g.blinds_closed_hours) + " occupied hours (more than " +
                  fmt("%.0f", 100 * an.blind_trigger_share) + " % of the points in direct sun)"
            : std::string("DA without operable blinds"))
    << "</text>\n";
  s << "</svg>\n";
  return s.str();
}

}  // namespace

void write_annual(const AnnualResult &r, const Scene &scene, const AnnualSettings &an,
                  const std::string &outdir) {
  begin_outputs(outdir);
  const fs::path dir = fs::path(outdir) / "annual";
  fs::create_directories(dir);
  const Weather &w = r.weather;
  char place[200];
  std::snprintf(place, sizeof place, "%s%s%s, %.2f°, %.2f°, UTC%+.1f h (%s)", w.city.c_str(),
                w.country.empty() ? "" : ", ", w.country.c_str(), w.latitude_deg, w.longitude_deg, w.utc_offset_h,
                fs::path(w.file).filename().string().c_str());
  std::string summary = "grid,points,occupied_hours,mean_DA_percent,sDA_percent,ASE_percent,blinds_closed_hours\n";
  nlohmann::json grids = nlohmann::json::array();
  for (const AnnualGrid &g : r.grids) {
    const std::size_t n = g.positions_m.size();
    write_file_atomic((dir / (g.name + ".npy")).string(), npy_float32(g.hourly_lx, n, g.hours));
    std::string pts = "x_m,y_m,z_m,DA_percent,cDA_percent,direct_sun_hours\n";
    for (std::size_t k = 0; k < n; ++k) {
      char line[200];
      std::snprintf(line, sizeof line, "%.6g,%.6g,%.6g,%.4g,%.4g,%d\n", g.positions_m[k].x(), g.positions_m[k].y(),
                    g.positions_m[k].z(), 100 * g.da[k], 100 * g.cda[k], g.sun_hours[k]);
      pts += line;
    }
    write_file_atomic((dir / (g.name + "_points.csv")).string(), pts);
    std::vector<double> da(g.da.begin(), g.da.end()), cda(g.cda.begin(), g.cda.end()), sun;
    for (int h : g.sun_hours) sun.push_back(h);
    for (double &x : da) x *= 100;
    for (double &x : cda) x *= 100;
    write_points_vtp((dir / (g.name + ".vtp")).string(), g.positions_m, g.normals,
                     {{"DA_percent", 1, da}, {"cDA_percent", 1, cda}, {"direct_sun_hours", 1, sun}});
    write_file_atomic((dir / (g.name + "_da.svg")).string(), plan_svg(g, scene.name, an, place));
    char line[200];
    std::snprintf(line, sizeof line, "%s,%zu,%zu,%.4g,%.4g,%.4g,%zu\n", g.name.c_str(), n, r.stats.occupied_hours,
                  100 * g.mean_da, 100 * g.sda, 100 * g.ase, g.blinds_closed_hours);
    summary += line;
    grids.push_back({{"name", g.name},
                     {"points", n},
                     {"mean_da_percent", 100 * g.mean_da},
                     {"sda_percent", 100 * g.sda},
                     {"ase_percent", 100 * g.ase},
                     {"blinds_closed_hours", g.blinds_closed_hours},
                     {"hourly", "annual/" + g.name + ".npy"}});
  }
  write_file_atomic((dir / "summary.csv").string(), summary);
  nlohmann::json rep;
  rep["scene"] = {{"name", scene.name}, {"file", scene.source.string()}};
  rep["weather"] = {{"file", w.file},         {"city", w.city},   {"country", w.country},
                    {"latitude_deg", w.latitude_deg}, {"longitude_deg", w.longitude_deg},
                    {"utc_offset_h", w.utc_offset_h}, {"hours", w.hours.size()}, {"calendar_year", w.year}};
  rep["method"] = {{"sky_patches", r.stats.sky_patches},
                   {"sky_subdivisions", an.sky_subdivisions},
                   {"direct_sky_patches", r.stats.direct_patches},
                   {"sun_patches", r.stats.sun_patches},
                   {"sun_subdivisions", an.sun_subdivisions},
                   {"right_hand_sides", r.stats.sky_patches + r.stats.sun_patches},
                   {"rays", r.stats.rays},
                   {"coefficient_mib", r.stats.coefficient_bytes / double(1 << 20)}};
  const bool blinds = an.blind_transmittance < 1;
  rep["metrics"] = {{"standard", blinds ? "IES LM-83-12, operable blinds as a neutral screen"
                                        : "IES LM-83-12, without operable blinds"},
                    {"blind_transmittance", an.blind_transmittance},
                    {"blind_trigger_share", an.blind_trigger_share},
                    {"occupied_hours", r.stats.occupied_hours},
                    {"daylit_hours", r.stats.daylit_hours},
                    {"first_hour", an.first_hour},
                    {"last_hour", an.last_hour},
                    {"da_threshold_lx", an.da_threshold_lx},
                    {"sda_time_fraction", an.sda_time_fraction},
                    {"ase_threshold_lx", an.ase_threshold_lx},
                    {"ase_hours", an.ase_hours}};
  rep["mesh"] = {{"patches", r.stats.patches}};
  rep["grids"] = grids;
  double total_s = 0;
  for (const auto &s : r.stats.stages) total_s += s.seconds;
  write_timings(outdir, r.stats.stages, total_s);
  // The report goes last: its presence marks a complete result.
  write_file_atomic((fs::path(outdir) / "report.json").string(), rep.dump(2) + "\n");
}

}  // namespace lw
