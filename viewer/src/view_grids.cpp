// Measurement grids for the viewer: the baked file holds none, so they are read back from
// the CSV files that `lightwell solve` writes (OUTDIR/grids/NAME.csv).
#include "lightwell/view.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace lw {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_csv(const std::string &line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

MeasurementGrid read_grid_csv(const fs::path &path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, "", "cannot open the grid file");
  MeasurementGrid g;
  g.name = path.stem().string();

  std::string line;
  if (!std::getline(in, line)) throw InputError(file, "line 1", "empty grid file: expected a header row");
  const std::vector<std::string> header = split_csv(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char *need : {"x", "y", "z", "nx", "ny", "nz", "E_lx"})
    if (!col.count(need))
      throw InputError(file, "line 1",
                       std::string("the header has no column \"") + need +
                           "\" (expected x,y,z,nx,ny,nz,E_lx,E_direct_lx,E_indirect_lx)");

  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = split_csv(line);
    if (cells.size() != header.size())
      throw InputError(file, "line " + std::to_string(line_no),
                       std::to_string(cells.size()) + " columns, the header has " + std::to_string(header.size()));
    auto num = [&](const char *name, double fallback = 0.0) {
      const auto it = col.find(name);
      if (it == col.end()) return fallback;
      const std::string &s = cells[it->second];
      char *end = nullptr;
      errno = 0;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        throw InputError(file, "line " + std::to_string(line_no) + ", column " + name,
                         "\"" + s + "\" is not a number");
      return v;
    };
    g.position_m.emplace_back(num("x"), num("y"), num("z"));
    Vec3 n(num("nx"), num("ny"), num("nz"));
    g.normal.push_back(n.norm() > 0 ? Vec3(n.normalized()) : Vec3(0, 0, 0));
    g.e_lx.push_back(num("E_lx"));
    g.e_direct_lx.push_back(num("E_direct_lx"));
    g.e_indirect_lx.push_back(num("E_indirect_lx"));
  }
  return g;
}

std::vector<MeasurementGrid> read_grids(const std::string &outdir) {
  const fs::path dir = fs::path(outdir) / "grids";
  std::vector<MeasurementGrid> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  std::vector<fs::path> files;
  for (const auto &e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto &f : files) out.push_back(read_grid_csv(f));
  return out;
}

}  // namespace lw
