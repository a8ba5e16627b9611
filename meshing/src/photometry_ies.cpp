// IES LM-63 files (1986, 1991, 1995, 2002 and 2019), photometric type C, every horizontal
// symmetry, TILT=NONE, INCLUDE or a tilt file.
#include "lightwell/photometry.h"

#include "photometry_text.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace lw {

namespace fs = std::filesystem;
using detail::PhotometryText;

namespace {

constexpr double kFeetToM = 0.3048;

// Angles that must rise strictly: returns them, naming the line of the first bad one.
std::vector<double> read_angles(PhotometryText &in, std::size_t n, const char *what) {
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = in.number(what);
    if (i > 0 && !(a[i] > a[i - 1]))
      in.fail_at(in.line_of_last(), std::string(what) + " must increase: " + std::to_string(a[i]) + " follows " +
                                        std::to_string(a[i - 1]));
  }
  return a;
}

// The tilt block (after TILT=INCLUDE, or a tilt file's whole text).
void read_tilt(PhotometryText &in, Photometry &p) {
  p.tilt_geometry = int(in.integer("the lamp-to-luminaire geometry (1, 2 or 3)", 1, 3));
  const auto n = std::size_t(in.integer("the number of tilt angles", 1, 1000));
  p.tilt_deg = read_angles(in, n, "tilt angles");
  if (p.tilt_deg.front() < 0 || p.tilt_deg.back() > 180)
    in.fail_at(in.line_of_last(), "tilt angles must lie within [0, 180] degrees");
  p.tilt_factor.resize(n);
  for (auto &f : p.tilt_factor) {
    f = in.number("a tilt multiplying factor");
    if (f < 0) in.fail_at(in.line_of_last(), "a tilt multiplying factor cannot be negative");
  }
}

}  // namespace

Photometry read_ies(const std::string &text, const std::string &name, const fs::path &dir) {
  Photometry p;
  p.file = name;
  PhotometryText in(text, name, false);
  // The header: the format line, then [KEYWORD] lines (1991 on) or free labels (1986), up
  // to the TILT= line.
  std::string first = PhotometryText::trim(in.line("the header"));
  if (first.size() >= 3 && std::equal(first.begin(), first.begin() + 3, "\xEF\xBB\xBF")) first = first.substr(3);
  int version = 1986;
  std::string upper = first;
  for (auto &ch : upper) ch = char(std::toupper(static_cast<unsigned char>(ch)));
  if (upper.rfind("IESNA:LM-63-1995", 0) == 0) version = 1995;
  else if (upper.rfind("IESNA:LM-63-2002", 0) == 0) version = 2002;
  else if (upper.rfind("IES:LM-63-2019", 0) == 0 || upper.rfind("IESNA:LM-63-2019", 0) == 0) version = 2019;
  else if (upper.rfind("IESNA91", 0) == 0) version = 1991;
  else if (upper.rfind("IES", 0) == 0 && upper.find("LM-63") != std::string::npos)
    in.fail_at(1, "unknown LM-63 version \"" + first + "\" (1995, 2002, 2019, IESNA91, or none for 1986)");
  p.format = "IES LM-63-" + std::to_string(version);
  std::string line = version == 1986 ? first : in.line("the TILT= line");
  std::size_t tilt_line = version == 1986 ? 1 : 2;
  for (int guard = 0;; ++guard) {
    const std::string t = PhotometryText::trim(line);
    if (t.rfind("TILT", 0) == 0 && t.find('=') != std::string::npos) break;
    if (!t.empty() && t[0] == '[') {
      const std::size_t close = t.find(']');
      if (close == std::string::npos) in.fail_at(in.line_number() - 1, "a keyword without its closing ']'");
      const std::string key = t.substr(1, close - 1), value = PhotometryText::trim(t.substr(close + 1));
      if (key == "MORE" && !p.keywords.empty()) p.keywords.back().second += "\n" + value;
      else p.keywords.emplace_back(key, value);
    } else if (!t.empty()) {
      p.keywords.emplace_back(version == 1986 ? "LABEL" : "TEXT", t);
    }
    if (guard > 100000) in.fail("no TILT= line");
    tilt_line = in.line_number();
    line = in.line("the TILT= line (every LM-63 file has one)");
  }
  if (version == 2019) {
    bool has_date = false;
    for (const auto &kv : p.keywords) has_date |= kv.first == "ISSUEDATE";
    if (!has_date) p.keywords.emplace_back("NOTE", "LM-63-2019 requires [ISSUEDATE]; this file has none");
  }
  // The value after "TILT=" of the trimmed line (whitespace may come before TILT).
  const std::string trimmed = PhotometryText::trim(line);
  const std::string tilt = PhotometryText::trim(trimmed.substr(trimmed.find('=') + 1));
  if (tilt == "INCLUDE") {
    read_tilt(in, p);
  } else if (tilt != "NONE") {
    const fs::path tilt_path = dir / tilt;
    std::ifstream tf(tilt_path, std::ios::binary);
    if (!tf) in.fail_at(tilt_line, "the tilt file \"" + tilt + "\" is missing (looked for " + tilt_path.string() + ")");
    std::ostringstream ss;
    ss << tf.rdbuf();
    const std::string tilt_text = ss.str();
    PhotometryText tin(tilt_text, tilt_path.string(), false);
    read_tilt(tin, p);
    p.keywords.emplace_back("TILTFILE", tilt);
  }

  const auto lamps = in.integer("the number of lamps", 1, 10000);
  const double lumens = in.number("the lumens per lamp");
  const std::size_t lumens_line = in.line_of_last();
  if (!(lumens > 0) && lumens != -1) in.fail_at(lumens_line, "lumens per lamp must be positive, or -1 for absolute photometry");
  const double multiplier = in.number("the candela multiplier");
  if (!(multiplier > 0)) in.fail_at(in.line_of_last(), "the candela multiplier must be positive");
  const auto nv = std::size_t(in.integer("the number of vertical angles", 1, 100000));
  const auto nh = std::size_t(in.integer("the number of horizontal angles", 1, 100000));
  if (nv * nh > 20'000'000) in.fail_at(in.line_of_last(), "over 20 million candela values");
  const auto type = in.integer("the photometric type (1 C, 2 B, 3 A)", 1, 3);
  if (type != 1)
    in.fail_at(in.line_of_last(), std::string("photometric type ") + (type == 2 ? "B" : "A") +
                                      " is not supported: lightwell reads type C (the C-plane system of "
                                      "architectural luminaires)");
  const auto units = in.integer("the units type (1 feet, 2 metres)", 1, 2);
  const double to_m = units == 1 ? kFeetToM : 1.0;
  const double w = in.number("the luminous width") * to_m, l = in.number("the luminous length") * to_m,
               h = in.number("the luminous height") * to_m;
  const double ballast = in.number("the ballast factor");
  if (!(ballast > 0)) in.fail_at(in.line_of_last(), "the ballast factor must be positive");
  const double third = in.number(version == 2019 ? "the file generation type" : "the ballast-lamp photometric factor");
  const double watts = in.number("the input watts");
  (void)watts;
  // Through 1995 the middle value multiplies the candela ("ballast-lamp photometric
  // factor"); 2002 reserves it, and 2019 makes it the file generation type.
  double bl_factor = 1;
  if (version <= 1995) {
    if (!(third > 0)) in.fail_at(in.line_of_last(), "the ballast-lamp photometric factor must be positive");
    bl_factor = third;
  } else if (version == 2019) {
    p.keywords.emplace_back("FILEGENTYPE", std::to_string(third));
  }

  p.gamma_deg = read_angles(in, nv, "vertical angles");
  const std::size_t v_line = in.line_of_last();
  if (p.gamma_deg.front() < 0 || p.gamma_deg.back() > 180)
    in.fail_at(v_line, "vertical angles of type C must lie within [0, 180] degrees");
  const std::vector<double> hz = read_angles(in, nh, "horizontal angles");
  const std::size_t h_line = in.line_of_last();
  detail::PlaneSymmetry sym;
  const double h0 = hz.front(), h1 = hz.back();
  auto near = [](double a, double b) { return std::abs(a - b) < 1e-6; };
  if (nh == 1 && near(h0, 0)) sym = detail::PlaneSymmetry::Rotational, p.symmetry = "rotational";
  else if (near(h0, 0) && near(h1, 90)) sym = detail::PlaneSymmetry::Quadrant, p.symmetry = "quadrant";
  else if (near(h0, 0) && near(h1, 180)) sym = detail::PlaneSymmetry::C0C180, p.symmetry = "C0-C180";
  else if (near(h0, 90) && near(h1, 270)) sym = detail::PlaneSymmetry::C90C270, p.symmetry = "C90-C270";
  else if (near(h0, 0) && h1 > 180 && h1 <= 360 + 1e-6) sym = detail::PlaneSymmetry::None, p.symmetry = "none";
  else
    in.fail_at(h_line, "horizontal angles from " + std::to_string(h0) + " to " + std::to_string(h1) +
                           " are none of LM-63's type C ranges (0; 0–90; 0–180; 90–270; 0–360)");

  std::vector<double> cd(nv * nh);
  const double scale = multiplier * ballast * bl_factor;
  for (std::size_t i = 0; i < cd.size(); ++i) {
    const double v = in.number("a candela value (the counts say more follow)");
    if (v < 0) in.fail_at(in.line_of_last(), "a candela value cannot be negative (" + std::to_string(v) + ")");
    cd[i] = v * scale;
  }
  if (!in.at_end())
    in.fail("more values than the counts say (" + std::to_string(nv) + " vertical × " + std::to_string(nh) +
            " horizontal angles)");
  p.absolute = lumens == -1;
  p.lamp_flux_lm = p.absolute ? 0 : double(lamps) * lumens;
  p.declared_flux_lm = 0;  // LM-63 states the lamps' lumens, not the luminaire's
  if (w < 0 || l < 0) {
    p.opening = {LuminousOpening::Shape::Ellipse, std::abs(l), std::abs(w), std::abs(h)};
  } else if (w > 0 || l > 0) {
    p.opening = {LuminousOpening::Shape::Rectangle, l, w, std::abs(h)};
  } else {
    p.opening = {LuminousOpening::Shape::Point, 0, 0, std::abs(h)};
  }
  detail::expand_planes(p, sym, hz, cd, in, h_line);
  return p;
}

}  // namespace lw
