// An isolux plan as SVG: vector shapes and text as text (plan_internal.h's layout). VTK 9.1's
// GL2PS exporter, as Debian builds it, writes a scene's text but none of its geometry, so
// the SVG is written here from the same layout that VTK renders to PNG.
#include "plan_internal.h"

#include "lightwell/meshing.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace lw::plan {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string precise(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string hex(const Colour &c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

std::string escape(const std::string &s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string points(const std::vector<Pt> &p) {
  std::string o;
  for (const Pt &q : p) o += (o.empty() ? "" : " ") + num(q.x) + "," + num(q.y);
  return o;
}

std::string vec(const Vec3 &v) { return precise(v.x()) + " " + precise(v.y()) + " " + precise(v.z()); }

}  // namespace

void write_svg(const Layout &l, const BakedSolution &baked, const GridResult &grid, const std::string &path) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << l.width << "\" height=\"" << l.height
    << "\" viewBox=\"0 0 " << l.width << " " << l.height << "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n";
  o << "<title>" << escape(baked.scene_name + ": " + grid.name + ", isolux plan") << "</title>\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // The frame, for readers that map the picture back to the scene: (x, y) px is
  // origin_m + ((x − ox) u + (oy − y) v) / px_per_m.
  o << "<g id=\"plan\" data-origin-m=\"" << vec(l.origin_m) << "\" data-u=\"" << vec(l.u) << "\" data-v=\"" << vec(l.v)
    << "\" data-normal=\"" << vec(l.normal) << "\" data-px-per-m=\"" << precise(l.px_per_m) << "\" data-origin-px=\""
    << precise(l.origin_px.x) << " " << precise(l.origin_px.y) << "\" data-e-avg-lx=\"" << precise(l.e_avg_lx)
    << "\" data-e-min-lx=\"" << precise(l.e_min_lx) << "\" data-e-max-lx=\"" << precise(l.e_max_lx) << "\" data-u0=\""
    << precise(l.u0) << "\">\n";
  o << "<g id=\"field\" stroke-width=\"0.6\" stroke-linejoin=\"round\">\n";
  for (const auto &p : l.bands) {
    const std::string c = hex(l.band_colour[std::size_t(p.band)]);
    o << "<polygon class=\"band\" data-band=\"" << p.band << "\" fill=\"" << c << "\" stroke=\"" << c << "\" points=\""
      << points(p.pts) << "\"/>\n";
  }
  o << "</g>\n<g id=\"emitters\" stroke=\"#000000\" stroke-width=\"1.5\" stroke-dasharray=\"6 3\">\n";
  for (const auto &s : l.emitters)
    o << "<line x1=\"" << num(s[0].x) << "\" y1=\"" << num(s[0].y) << "\" x2=\"" << num(s[1].x) << "\" y2=\""
      << num(s[1].y) << "\"/>\n";
  o << "</g>\n<g id=\"points\" fill=\"#000000\" fill-opacity=\"0.35\">\n";
  for (const auto &p : l.grid_points) o << "<circle cx=\"" << num(p.x) << "\" cy=\"" << num(p.y) << "\" r=\"1.5\"/>\n";
  o << "</g>\n<g id=\"isolux\" fill=\"none\" stroke=\"#202020\" stroke-width=\"1.4\" stroke-linejoin=\"round\">\n";
  for (const auto &line : l.isolines)
    o << "<polyline class=\"isolux\" data-lx=\"" << precise(line.level_lx) << "\" points=\"" << points(line.pts)
      << "\"/>\n";
  o << "</g>\n<g id=\"outline\" stroke=\"#000000\" stroke-width=\"3\" stroke-linecap=\"round\">\n";
  for (const auto &s : l.outline)
    o << "<line x1=\"" << num(s[0].x) << "\" y1=\"" << num(s[0].y) << "\" x2=\"" << num(s[1].x) << "\" y2=\""
      << num(s[1].y) << "\"/>\n";
  o << "</g>\n";
  const double r = 0.45 * l.width / 70.0;
  o << "<g id=\"luminaires\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.5\">\n";
  for (const auto *set : {&l.luminaires, &l.luminaire_keys})
    for (const auto &p : *set)
      o << "<g class=\"" << (set == &l.luminaires ? "luminaire" : "key") << "\"><circle cx=\"" << num(p.x) << "\" cy=\""
        << num(p.y) << "\" r=\"" << num(r) << "\"/><path d=\"M" << num(p.x - r) << "," << num(p.y) << "H"
        << num(p.x + r) << "M" << num(p.x) << "," << num(p.y - r) << "V" << num(p.y + r) << "\"/></g>\n";
  o << "</g>\n</g>\n";
  o << "<g id=\"legend\">\n";
  for (const auto &s : l.swatches)
    o << "<rect x=\"" << num(s.box[0]) << "\" y=\"" << num(s.box[1]) << "\" width=\"" << num(s.box[2])
      << "\" height=\"" << num(s.box[3]) << "\" fill=\"" << hex(s.colour) << "\"/>\n";
  o << "</g>\n<g id=\"rules\" stroke=\"#000000\" stroke-width=\"1.2\">\n";
  for (const auto &s : l.rules)
    o << "<line x1=\"" << num(s[0].x) << "\" y1=\"" << num(s[0].y) << "\" x2=\"" << num(s[1].x) << "\" y2=\""
      << num(s[1].y) << "\"/>\n";
  o << "</g>\n<g id=\"text\" fill=\"#000000\">\n";
  for (const Text &t : l.texts) {
    const char *anchor = t.anchor == Text::Anchor::Middle ? "middle" : t.anchor == Text::Anchor::End ? "end" : "start";
    o << "<text class=\"" << t.role << "\" x=\"" << num(t.at.x) << "\" y=\"" << num(t.at.y) << "\" font-size=\""
      << num(t.size_px) << "\" text-anchor=\"" << anchor << "\"";
    if (t.role == "label") o << " dominant-baseline=\"central\"";
    if (t.bold) o << " font-weight=\"bold\"";
    if (t.angle_deg != 0)
      o << " transform=\"rotate(" << num(-t.angle_deg) << " " << num(t.at.x) << " " << num(t.at.y) << ")\"";
    if (t.halo) o << " stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"";
    o << ">" << escape(t.text) << "</text>\n";
  }
  o << "</g>\n</svg>\n";
  write_file_atomic(path, o.str());  // meshing.h
}

}  // namespace lw::plan
