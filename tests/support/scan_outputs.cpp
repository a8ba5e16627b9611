// lightwell_scan_outputs [--keep] FOLDER: reads every output the test suite kept (keep_outputs.h) and
// fails if any number in any of them is NaN or infinite. The suite's last test; it then
// removes FOLDER (unless --keep). By format:
// - .json: every number (nlohmann writes a NaN as null, so a null is a finding too);
// - .csv: every cell that reads as a number;
// - .svg: every nan/inf token;
// - .vtp/.vtu: the points and every point and cell array (VTK's XML reader);
// - .lwb: the baked vertices, radiosities, emission and irradiance (read_baked);
// - .exr/.hdr: every pixel's every channel (OpenImageIO);
// - .npy: every float32 (the annual hourly matrices).
// PNG holds 8-bit values, which cannot be NaN; other files are counted as not scanned.
#include "lightwell/radiosity.h"

#include <OpenImageIO/imagebuf.h>
#include <nlohmann/json.hpp>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPointSet.h>
#include <vtkXMLGenericDataObjectReader.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Tally {
  std::size_t files = 0, numbers = 0;
};

struct Scan {
  std::map<std::string, Tally> by_format;
  std::vector<std::string> findings;
  std::size_t not_scanned = 0;

  void finding(const fs::path &f, const std::string &what) {
    if (findings.size() < 50) findings.push_back(f.string() + ": " + what);
  }
};

std::string read_file(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void walk_json(const nlohmann::json &j, const std::string &at, const fs::path &f, Scan &s, Tally &t) {
  if (j.is_object()) {
    for (const auto &[k, v] : j.items()) walk_json(v, at + "/" + k, f, s, t);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) walk_json(j[i], at + "/" + std::to_string(i), f, s, t);
  } else if (j.is_null()) {
    s.finding(f, at + " is null (a NaN or an infinity, as nlohmann::json writes them)");
  } else if (j.is_number()) {
    ++t.numbers;
    if (!std::isfinite(j.get<double>())) s.finding(f, at + " is not finite");
  }
}

void scan_csv(const fs::path &f, Scan &s, Tally &t) {
  std::istringstream in(read_file(f));
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
      if (c.empty()) continue;
      char *end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end) continue;  // text
      ++t.numbers;
      if (!std::isfinite(v)) s.finding(f, "line " + std::to_string(line_no) + ": " + c);
    }
  }
}

void scan_svg(const fs::path &f, Scan &s, Tally &t) {
  const std::string text = read_file(f);
  static const std::regex number(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)"), bad(R"(\b[-+]?(nan|inf|infinity)\b)", std::regex::icase);
  t.numbers += std::size_t(std::distance(std::sregex_iterator(text.begin(), text.end(), number), std::sregex_iterator()));
  std::smatch m;
  if (std::regex_search(text, m, bad)) s.finding(f, "\"" + m.str() + "\" at byte " + std::to_string(m.position()));
}

void scan_vtk(const fs::path &f, Scan &s, Tally &t) {
  vtkNew<vtkXMLGenericDataObjectReader> reader;
  reader->SetFileName(f.c_str());
  reader->Update();
  vtkDataSet *data = vtkDataSet::SafeDownCast(reader->GetOutput());
  if (!data) return s.finding(f, "VTK cannot read it");
  auto array = [&](vtkDataArray *a, const std::string &what) {
    if (!a) return;
    const vtkIdType n = a->GetNumberOfTuples() * a->GetNumberOfComponents();
    for (vtkIdType i = 0; i < n; ++i) {
      const double v = a->GetComponent(i / a->GetNumberOfComponents(), int(i % a->GetNumberOfComponents()));
      if (!std::isfinite(v)) return s.finding(f, what + " value " + std::to_string(i) + " is not finite");
    }
    t.numbers += std::size_t(n);
  };
  if (auto *ps = vtkPointSet::SafeDownCast(data); ps && ps->GetPoints()) array(ps->GetPoints()->GetData(), "points");
  for (int i = 0; i < data->GetPointData()->GetNumberOfArrays(); ++i)
    array(data->GetPointData()->GetArray(i), std::string("point array ") + data->GetPointData()->GetArrayName(i));
  for (int i = 0; i < data->GetCellData()->GetNumberOfArrays(); ++i)
    array(data->GetCellData()->GetArray(i), std::string("cell array ") + data->GetCellData()->GetArrayName(i));
}

template <class V> void check_vectors(const std::vector<V> &v, const char *what, const fs::path &f, Scan &s, Tally &t) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!v[i].allFinite()) return s.finding(f, std::string(what) + " " + std::to_string(i) + " is not finite");
  t.numbers += v.size() * 3;
}

void scan_lwb(const fs::path &f, Scan &s, Tally &t) {
  try {
    const lw::BakedSolution b = lw::read_baked(f.string());
    check_vectors(b.vertices_m, "vertex", f, s, t);
    check_vectors(b.face_radiosity, "face radiosity", f, s, t);
    check_vectors(b.face_emission, "face emission", f, s, t);
    check_vectors(b.face_irradiance_lx, "face irradiance", f, s, t);
    check_vectors(b.vertex_radiosity, "vertex radiosity", f, s, t);
  } catch (const std::exception &e) {
    s.finding(f, std::string("cannot be read: ") + e.what());
  }
}

void scan_image(const fs::path &f, Scan &s, Tally &t) {
  OIIO::ImageBuf img(f.string());
  if (!img.read(0, 0, true, OIIO::TypeDesc::FLOAT)) return s.finding(f, "cannot be read: " + img.geterror());
  const OIIO::ImageSpec &spec = img.spec();
  std::vector<float> px(std::size_t(spec.width) * spec.height * spec.nchannels);
  img.get_pixels(img.roi(), OIIO::TypeDesc::FLOAT, px.data());
  for (std::size_t i = 0; i < px.size(); ++i)
    if (!std::isfinite(px[i]))
      return s.finding(f, "pixel " + std::to_string(i / spec.nchannels) + " channel " +
                              std::to_string(i % spec.nchannels) + " is not finite");
  t.numbers += px.size();
}

void scan_npy(const fs::path &f, Scan &s, Tally &t) {
  const std::string b = read_file(f);
  if (b.size() < 10 || b.compare(0, 6, "\x93NUMPY") != 0) return s.finding(f, "not a .npy file");
  const std::size_t header = b[6] == 1 ? 10 + (unsigned char)b[8] + 256u * (unsigned char)b[9] : 0;
  if (header == 0 || header > b.size() || b.find("'<f4'") == std::string::npos)
    return s.finding(f, "not a version-1 float32 .npy file");
  const std::size_t n = (b.size() - header) / 4;
  for (std::size_t i = 0; i < n; ++i) {
    float v;
    std::memcpy(&v, b.data() + header + 4 * i, 4);
    if (!std::isfinite(v)) return s.finding(f, "value " + std::to_string(i) + " is not finite");
  }
  t.numbers += n;
}

}  // namespace

int main(int argc, char **argv) {
  const bool keep = argc == 3 && std::string(argv[1]) == "--keep";
  if (argc != 2 + int(keep)) {
    std::fprintf(stderr, "usage: %s [--keep] FOLDER\n", argv[0]);
    return 2;
  }
  const fs::path root = argv[1 + int(keep)];
  Scan s;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    std::fprintf(stderr, "%s: %s is not a folder (ctest's outputs.setup makes it)\n", argv[0], root.c_str());
    return 2;
  }
  for (const auto &e : fs::recursive_directory_iterator(root)) {
      if (!e.is_regular_file()) continue;
      const fs::path &f = e.path();
      std::string ext = f.extension().string();
      for (auto &c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
      Tally &t = s.by_format[ext.empty() ? "(none)" : ext];
      ++t.files;
      if (ext == ".json") {
        try {
          walk_json(nlohmann::json::parse(read_file(f)), "", f, s, t);
        } catch (const std::exception &x) {
          s.finding(f, std::string("not JSON: ") + x.what());
        }
      } else if (ext == ".csv") {
        scan_csv(f, s, t);
      } else if (ext == ".svg") {
        scan_svg(f, s, t);
      } else if (ext == ".vtp" || ext == ".vtu") {
        scan_vtk(f, s, t);
      } else if (ext == ".lwb") {
        scan_lwb(f, s, t);
      } else if (ext == ".exr" || ext == ".hdr") {
        scan_image(f, s, t);
      } else if (ext == ".npy") {
        scan_npy(f, s, t);
      } else {
        ++s.not_scanned;
        --t.files;
      }
    }
  std::size_t files = 0;
  for (const auto &[ext, t] : s.by_format)
    if (t.files) {
      std::printf("%-6s %6zu files %12zu numbers\n", ext.c_str(), t.files, t.numbers);
      files += t.files;
    }
  std::printf("scanned %zu output files of the suite (%zu others: PNG, logs, OBJ copies), %zu findings\n", files,
              s.not_scanned, s.findings.size());
  for (const auto &f : s.findings) std::printf("  %s\n", f.c_str());
  if (!keep) fs::remove_all(root, ec);
  return s.findings.empty() ? 0 : 1;
}
