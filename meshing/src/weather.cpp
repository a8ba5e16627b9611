// EnergyPlus weather files (weather.h). The format: EnergyPlus "Auxiliary Programs", chapter
// "Weather Converter Program", section "EnergyPlus Weather File (EPW) Data Dictionary".
#include "lightwell/weather.h"

#include "lightwell/scene.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace lw {

namespace {

constexpr int kHeaderLines = 8;
constexpr int kFields = 35;  // fields of a data record (some files end after field 32; see below)
constexpr int kMinFields = 22;  // through the diffuse horizontal illuminance (lx)

std::vector<std::string> split_csv(const std::string &line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

class Reader {
public:
  explicit Reader(const std::string &path) : path_(path) {}

  [[noreturn]] void fail(int line, const std::string &what) const {
    throw InputError(path_, "line " + std::to_string(line), what);
  }

  double number(const std::vector<std::string> &f, std::size_t i, int line, const char *name) const {
    if (i >= f.size()) fail(line, std::string("no field ") + std::to_string(i + 1) + " (" + name + ")");
    const std::string &s = f[i];
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
      fail(line, std::string("field ") + std::to_string(i + 1) + " (" + name + "): \"" + s + "\" is not a number");
    return v;
  }

  int integer(const std::vector<std::string> &f, std::size_t i, int line, const char *name, int lo, int hi) const {
    const double v = number(f, i, line, name);
    if (v != std::floor(v) || v < lo || v > hi)
      fail(line, std::string("field ") + std::to_string(i + 1) + " (" + name + "): " + f[i] + " is not an integer in " +
                     std::to_string(lo) + "…" + std::to_string(hi));
    return int(v);
  }

private:
  std::string path_;
};

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int year, int month) {
  static const int d[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return month == 2 && leap(year) ? 29 : d[month - 1];
}

}  // namespace

int day_of_year(int year, int month, int day) {
  int n = day;
  for (int m = 1; m < month; ++m) n += days_in_month(year, m);
  return n;
}

Weather read_epw(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the weather file");
  const Reader r(path);
  Weather w;
  w.file = path;
  std::string line;
  int ln = 0;
  // LOCATION,City,State,Country,Source,WMO,Latitude,Longitude,TimeZone,Elevation
  if (!std::getline(in, line)) r.fail(1, "empty file: an EPW starts with its LOCATION line");
  ln = 1;
  {
    const auto f = split_csv(line);
    if (f.empty() || f[0] != "LOCATION") r.fail(1, "expected the LOCATION line of an EnergyPlus weather file");
    if (f.size() < 10) r.fail(1, "LOCATION has " + std::to_string(f.size()) + " fields, not 10");
    w.city = f[1];
    w.region = f[2];
    w.country = f[3];
    w.source = f[4];
    w.latitude_deg = r.number(f, 6, 1, "latitude");
    w.longitude_deg = r.number(f, 7, 1, "longitude");
    w.utc_offset_h = r.number(f, 8, 1, "time zone");
    w.elevation_m = r.number(f, 9, 1, "elevation");
    if (std::abs(w.latitude_deg) > 90) r.fail(1, "latitude " + f[6] + "° is outside −90…90°");
    if (std::abs(w.longitude_deg) > 180) r.fail(1, "longitude " + f[7] + "° is outside −180…180°");
    if (std::abs(w.utc_offset_h) > 14) r.fail(1, "time zone " + f[8] + " h is outside −14…14 h");
    if (w.elevation_m < -1000 || w.elevation_m > 9999.9) r.fail(1, "elevation " + f[9] + " m is outside −1000…9999.9 m");
  }
  for (int k = 1; k < kHeaderLines; ++k) {
    if (!std::getline(in, line)) r.fail(ln + 1, "the file ends in its header (eight lines before the hourly data)");
    ++ln;
  }
  std::set<std::pair<int, int>> seen;  // (day of year, hour)
  std::set<int> years;
  while (std::getline(in, line)) {
    ++ln;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = split_csv(line);
    if (f.size() < std::size_t(kMinFields) || f.size() > std::size_t(kFields + 1))
      r.fail(ln, "a record has " + std::to_string(kFields) + " fields, this one " + std::to_string(f.size()));
    WeatherHour h;
    const int year = r.integer(f, 0, ln, "year", 1, 9999);
    h.month = r.integer(f, 1, ln, "month", 1, 12);
    h.day = r.integer(f, 2, ln, "day", 1, 31);
    h.hour = r.integer(f, 3, ln, "hour", 1, 24);
    if (h.day > days_in_month(2000, h.month))
      r.fail(ln, "day " + std::to_string(h.day) + " is not in month " + std::to_string(h.month));
    h.dry_bulb_c = r.number(f, 6, ln, "dry bulb temperature");
    const double dew = r.number(f, 7, ln, "dew point temperature");
    h.dew_point_c = dew >= 99.9 ? 11.0 : dew;  // 99.9: missing
    if (h.dew_point_c < -90 || h.dew_point_c > 70) r.fail(ln, "dew point " + f[7] + " °C is outside −90…70 °C");
    auto radiation = [&](std::size_t i, const char *name) {
      const double v = r.number(f, i, ln, name);
      if (v >= 9999) return 0.0;  // missing
      if (v < 0 || v > 2000) r.fail(ln, std::string(name) + " " + f[i] + " W/m² is outside 0…2000 W/m²");
      return v;
    };
    h.global_horizontal_w_m2 = radiation(13, "global horizontal radiation");
    h.direct_normal_w_m2 = radiation(14, "direct normal radiation");
    h.diffuse_horizontal_w_m2 = radiation(15, "diffuse horizontal radiation");
    if (!seen.insert({day_of_year(2000, h.month, h.day), h.hour}).second)
      r.fail(ln, "a second record for month " + std::to_string(h.month) + ", day " + std::to_string(h.day) + ", hour " +
                     std::to_string(h.hour));
    years.insert(year);
    w.hours.push_back(h);
    if (w.hours.size() > 8784) r.fail(ln, "more than a leap year's 8784 hours");
  }
  if (w.hours.size() != 8760 && w.hours.size() != 8784)
    r.fail(ln, "the file has " + std::to_string(w.hours.size()) + " hourly records, not a year's 8760 (or 8784)");
  // The calendar of the sun's position: the file's own year if it has one, else a common year
  // (a typical-year file mixes years by month), or a leap year for 8784 hours.
  const bool has_feb29 = seen.count({60, 1}) > 0;
  if (years.size() == 1 && leap(*years.begin()) == has_feb29) w.year = *years.begin();
  else w.year = has_feb29 ? 2020 : 2019;
  if (w.year < 1901 || w.year > 2099) w.year = has_feb29 ? 2020 : 2019;
  return w;
}

}  // namespace lw
