// `lightwell daylight` end to end: a 4 × 4 × 3 m room with a 1 × 1 m roof opening under the
// CIE overcast sky writes the solution, each grid's points with their daylight factors, and
// daylight_factors.csv with each grid's mean, median and share at 2 % or more; bad skies fail
// with a message and write nothing.
#include "cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using lwtest::CliRun;
using lwtest::lightwell;
using lwtest::read_text;

// The room, z up: every face facing in, the roof as four rectangles around the opening.
std::string room_obj() {
  std::ostringstream o;
  int v = 0;
  auto quad = [&](std::vector<std::array<double, 3>> p) {
    for (auto &q : p) o << "v " << q[0] << ' ' << q[1] << ' ' << q[2] << '\n';
    o << "f " << v + 1 << ' ' << v + 2 << ' ' << v + 3 << ' ' << v + 4 << '\n';
    v += 4;
  };
  o << "usemtl wall\n";
  quad({{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}});  // floor, facing +z
  quad({{0, 0, 0}, {0, 0, 3}, {4, 0, 3}, {4, 0, 0}});  // south, facing +y
  quad({{0, 4, 0}, {4, 4, 0}, {4, 4, 3}, {0, 4, 3}});  // north, facing -y
  quad({{0, 0, 0}, {0, 4, 0}, {0, 4, 3}, {0, 0, 3}});  // west, facing +x
  quad({{4, 0, 0}, {4, 0, 3}, {4, 4, 3}, {4, 4, 0}});  // east, facing -x
  // roof at z = 3, facing -z, around the opening [1.5, 2.5]²
  quad({{0, 0, 3}, {0, 1.5, 3}, {4, 1.5, 3}, {4, 0, 3}});
  quad({{0, 2.5, 3}, {0, 4, 3}, {4, 4, 3}, {4, 2.5, 3}});
  quad({{0, 1.5, 3}, {0, 2.5, 3}, {1.5, 2.5, 3}, {1.5, 1.5, 3}});
  quad({{2.5, 1.5, 3}, {2.5, 2.5, 3}, {4, 2.5, 3}, {4, 1.5, 3}});
  return o.str();
}

class DaylightCli : public ::testing::Test {
protected:
  void SetUp() override {
    std::random_device rd;
    dir = fs::temp_directory_path() / ("lightwell-daylight-cli-" + std::to_string(rd()));
    fs::create_directories(dir);
    std::ofstream(dir / "room.obj") << room_obj();
    const json scene = {
        {"name", "roof-lit room"},
        {"up", "z"},
        {"geometry", json::array({{{"file", "room.obj"}}})},
        {"materials", {{"wall", {{"diffuse", 0.5}}}}},
        {"meshing", {{"max_edge_m", 1.0}}},
        {"grids", json::array({{{"name", "work plane"},
                                {"origin_m", {0.25, 0.25, 0.85}},
                                {"u_m", {3.5, 0, 0}},
                                {"v_m", {0, 3.5, 0}},
                                {"counts", {8, 8}},
                                {"normal", {0, 0, 1}}}})}};
    std::ofstream(dir / "scene.json") << scene.dump(2);
  }
  void TearDown() override {
    lwtest::keep_outputs(dir);  // for the suite's NaN/Inf scan
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path dir;
};

TEST_F(DaylightCli, WritesDaylightFactors) {
  const fs::path out = dir / "out";
  const CliRun r = lightwell("daylight " + (dir / "scene.json").string() + " --sky overcast -o " + out.string(),
                             dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("daylight   work plane: DF mean"), std::string::npos) << r.output;
  // Per point: DF = 100 E / 10,000 lx.
  std::istringstream csv(read_text(out / "grids" / "work plane.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "x,y,z,nx,ny,nz,E_lx,E_direct_lx,E_indirect_lx,DF_percent");
  std::vector<double> df;
  while (std::getline(csv, line)) {
    std::vector<double> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(std::stod(c));
    ASSERT_EQ(f.size(), 10u);
    EXPECT_NEAR(f[9], 100 * f[6] / 10000, 1e-6 * f[9]);
    df.push_back(f[9]);
  }
  ASSERT_EQ(df.size(), 64u);
  std::sort(df.begin(), df.end());
  double mean = 0;
  for (double d : df) mean += d / 64;
  const double median = (df[31] + df[32]) / 2;
  const double above = double(std::count_if(df.begin(), df.end(), [](double d) { return d >= 2; })) / 64;
  EXPECT_GT(mean, 1.0);  // a roof opening of 1/16 of the floor: a few percent
  EXPECT_LT(mean, 10.0);
  // The summary says the same.
  std::istringstream sum(read_text(out / "daylight_factors.csv"));
  std::getline(sum, line);
  EXPECT_EQ(line, "grid,points,area_m2,DF_mean_percent,DF_median_percent,DF_min_percent,DF_max_percent,"
                  "share_at_or_above_2_percent,area_at_or_above_2_percent_m2");
  std::getline(sum, line);
  std::vector<std::string> f;
  std::stringstream ls(line);
  for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
  ASSERT_EQ(f.size(), 9u);
  EXPECT_EQ(f[0], "work plane");
  EXPECT_EQ(f[1], "64");
  EXPECT_NEAR(std::stod(f[2]), 3.5 * 3.5, 1e-3);
  EXPECT_NEAR(std::stod(f[3]), mean, 1e-4 * mean);
  EXPECT_NEAR(std::stod(f[4]), median, 1e-4 * median);
  EXPECT_NEAR(std::stod(f[5]), df.front(), 1e-4 * df.front());
  EXPECT_NEAR(std::stod(f[7]), above, 1e-9);
  EXPECT_NEAR(std::stod(f[8]), above * 3.5 * 3.5, 1e-3);
  const json report = json::parse(read_text(out / "report.json"));
  EXPECT_EQ(report["sky"]["name"], "CIE type 1 (standard overcast, steep gradation towards the zenith, azimuthal uniformity)");
  EXPECT_NEAR(report["grids"][0]["daylight_factor"]["mean_percent"].get<double>(), mean, 1e-4 * mean);
}

TEST_F(DaylightCli, BadSkiesFailAndWriteNothing) {
  const fs::path out = dir / "out";
  CliRun r = lightwell("daylight " + (dir / "scene.json").string() + " --sky cie-16 -o " + out.string(), dir / "log.txt");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--sky: unknown sky \"cie-16\": CIE S 011 defines types cie-1 to cie-15"), std::string::npos)
      << r.output;
  r = lightwell("daylight " + (dir / "scene.json").string() + " --sky clear -o " + out.string(), dir / "log.txt");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("brightens towards the sun"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// A year of the bundled weather: each grid's hourly matrix (.npy, points × hours), its points'
// DA and sun hours, the summary's sDA and ASE from them, and the report, last.
TEST_F(DaylightCli, AnnualFromAWeatherFile) {
  const fs::path out = dir / "out";
  const std::string epw = std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw";
  const CliRun r = lightwell("--quiet daylight " + (dir / "scene.json").string() + " --epw " + epw + " -o " +
                                 out.string() + " --blinds 0.2",
                             dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("grid       work plane: sDA(300 lx, 50 %)"), std::string::npos) << r.output;
  // The sun through the roof opening reaches more than 2 % of the points in some hours.
  const auto closed_at = r.output.find(", blinds closed ");
  ASSERT_NE(closed_at, std::string::npos) << r.output;
  const int closed = std::atoi(r.output.c_str() + closed_at + 16);
  EXPECT_GT(closed, 0);
  EXPECT_LT(closed, 3650);
  const std::string npy = read_text(out / "annual" / "work plane.npy");
  ASSERT_GT(npy.size(), 128u);
  EXPECT_EQ(npy.substr(0, 6), "\x93NUMPY");
  const std::size_t header = std::size_t(std::uint8_t(npy[8])) | std::size_t(std::uint8_t(npy[9])) << 8;
  EXPECT_EQ((10 + header) % 64, 0u);
  EXPECT_NE(npy.find("'descr': '<f4', 'fortran_order': False, 'shape': (64, 8760)"), std::string::npos);
  EXPECT_EQ(npy.size(), 10 + header + 64u * 8760u * 4u);
  // Noon of 21 June at the middle of the room, under the opening: some thousands of lux.
  float e = 0;
  const std::size_t hour = (31 + 28 + 31 + 30 + 31 + 20) * 24 + 12;  // the record ending 13:00
  std::memcpy(&e, npy.data() + 10 + header + (std::size_t(4 * 8 + 4) * 8760 + hour) * 4, 4);
  EXPECT_GT(e, 500.0f);
  std::istringstream pts(read_text(out / "annual" / "work plane_points.csv"));
  std::string line;
  std::getline(pts, line);
  EXPECT_EQ(line, "x_m,y_m,z_m,DA_percent,cDA_percent,direct_sun_hours");
  int n = 0, sda = 0, ase = 0;
  while (std::getline(pts, line)) {
    std::vector<double> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(std::stod(c));
    ASSERT_EQ(f.size(), 6u);
    EXPECT_GE(f[4], f[3]);  // continuous DA counts the dim hours in part
    ++n, sda += f[3] >= 50, ase += f[5] > 250;
  }
  EXPECT_EQ(n, 64);
  std::istringstream sum(read_text(out / "annual" / "summary.csv"));
  std::getline(sum, line);
  EXPECT_EQ(line, "grid,points,occupied_hours,mean_DA_percent,sDA_percent,ASE_percent,blinds_closed_hours");
  std::getline(sum, line);
  std::vector<std::string> f;
  std::stringstream ls(line);
  for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
  ASSERT_EQ(f.size(), 7u);
  EXPECT_EQ(std::stoi(f[6]), closed);
  EXPECT_EQ(f[0], "work plane");
  EXPECT_EQ(f[2], "3650");  // 10 hours a day, 365 days
  EXPECT_NEAR(std::stod(f[4]), 100.0 * sda / 64, 0.01);  // 4 significant digits
  EXPECT_NEAR(std::stod(f[5]), 100.0 * ase / 64, 0.01);
  EXPECT_GT(ase, 0);  // the sun falls through the opening onto the plane below it
  EXPECT_LT(ase, 64);
  EXPECT_TRUE(fs::exists(out / "annual" / "work plane_da.svg"));
  EXPECT_TRUE(fs::exists(out / "annual" / "work plane.vtp"));
  const json report = json::parse(read_text(out / "report.json"));
  EXPECT_EQ(report["weather"]["hours"], 8760);
  EXPECT_EQ(report["method"]["sky_patches"], 578);
  EXPECT_NEAR(report["grids"][0]["sda_percent"].get<double>(), 100.0 * sda / 64, 1e-9);
  EXPECT_EQ(report["grids"][0]["blinds_closed_hours"].get<int>(), closed);
  EXPECT_EQ(report["metrics"]["blind_transmittance"].get<double>(), 0.2);
}

TEST_F(DaylightCli, BadWeatherFailsAndWritesNothing) {
  const fs::path out = dir / "out";
  std::ifstream in(std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw");
  std::ofstream bad(dir / "bad.epw");
  std::string line;
  std::getline(in, line);
  bad << "LOCATION,unknown,-,unknown,ECMWF/ERA,unknown,95.000000,8.000000,1,250\n";
  while (std::getline(in, line)) bad << line << '\n';
  bad.close();
  CliRun r = lightwell("daylight " + (dir / "scene.json").string() + " --epw " + (dir / "bad.epw").string() + " -o " +
                           out.string(),
                       dir / "log.txt");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.epw: line 1: latitude 95.000000° is outside −90…90°"), std::string::npos) << r.output;
  r = lightwell("daylight " + (dir / "scene.json").string() + " --epw " + (dir / "bad.epw").string() +
                    " --sky overcast -o " + out.string(),
                dir / "log.txt");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("give --sky or --epw, not both"), std::string::npos) << r.output;
  r = lightwell("daylight " + (dir / "scene.json").string() + " --sky overcast --blinds 0.2 -o " + out.string(),
                dir / "log.txt");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--blinds: operable blinds need a year of weather (--epw)"), std::string::npos) << r.output;
  r = lightwell("daylight " + (dir / "scene.json").string() + " --epw x.epw --blinds 1.5 -o " + out.string(),
                dir / "log.txt");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--blinds"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The rows of a CSV file without quoted fields, split at commas (empty fields kept).
std::vector<std::vector<std::string>> csv_rows(const fs::path &p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::size_t at = 0;
    for (std::size_t c; (c = line.find(',', at)) != std::string::npos; at = c + 1) f.push_back(line.substr(at, c - at));
    f.push_back(line.substr(at));
    rows.push_back(f);
  }
  return rows;
}

// `batch --sky`: two variants of the room (walls 0.5 and 0.3) as `daylight` solves them. The
// summary's daylight-factor columns are each scene's daylight_factors.csv; a re-run skips
// both; another sky is another input, so both are solved again, and darker.
TEST_F(DaylightCli, BatchUnderOneSky) {
  const json manifest = {{"scenes", json::array({{{"name", "walls-50"}, {"scene", "scene.json"}},
                                                 {{"name", "walls-30"},
                                                  {"scene", "scene.json"},
                                                  {"overrides", {{"materials", {{"wall", {{"diffuse", 0.3}}}}}}}}})}};
  std::ofstream(dir / "manifest.json") << manifest.dump(2);
  const fs::path out = dir / "out";
  const std::string batch = "--quiet batch " + (dir / "manifest.json").string() + " -o " + out.string();
  CliRun r = lightwell(batch + " --sky overcast", dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = csv_rows(out / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> &h = rows[0];
  auto col = [&](const std::string &name) {
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return std::size_t(it - h.begin());
  };
  std::map<std::string, double> df_mean;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto &row = rows[k];
    ASSERT_EQ(row.size(), h.size());
    EXPECT_EQ(row[col("status")], "ok");
    EXPECT_EQ(row[col("grid")], "work plane");
    EXPECT_EQ(row[col("sDA_percent")], "");
    // The scene's own daylight_factors.csv: grid, points, area, mean, median, min, max, share, area.
    const auto df = csv_rows(out / row[0] / "daylight_factors.csv");
    ASSERT_EQ(df.size(), 2u);
    EXPECT_NEAR(std::stod(row[col("DF_mean_percent")]), std::stod(df[1][3]), 1e-5 * std::stod(df[1][3]));
    EXPECT_NEAR(std::stod(row[col("DF_median_percent")]), std::stod(df[1][4]), 1e-5 * std::stod(df[1][4]));
    EXPECT_NEAR(std::stod(row[col("DF_share_at_or_above_2_percent")]), std::stod(df[1][7]), 1e-5);
    df_mean[row[0]] = std::stod(row[col("DF_mean_percent")]);
    const json inputs = json::parse(read_text(out / row[0] / "inputs.json"));
    EXPECT_EQ(inputs.at("command").at(inputs.at("command").size() - 1), "overcast");
  }
  EXPECT_GT(df_mean["walls-50"], df_mean["walls-30"]);

  r = lightwell(batch + " --sky overcast", dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("0 solved, 2 up to date"), std::string::npos) << r.output;

  r = lightwell(batch + " --sky overcast --sky-lx 5000", dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 solved, 0 up to date"), std::string::npos) << r.output;
  const auto half = csv_rows(out / "summary.csv");
  // The daylight factor does not depend on the sky's brightness; the illuminance halves.
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_NEAR(std::stod(half[k][col("DF_mean_percent")]), std::stod(rows[k][col("DF_mean_percent")]),
                1e-6 * std::stod(rows[k][col("DF_mean_percent")]));
    EXPECT_NEAR(std::stod(half[k][col("E_avg_lx")]), 0.5 * std::stod(rows[k][col("E_avg_lx")]),
                1e-6 * std::stod(rows[k][col("E_avg_lx")]));
  }

  // A bad sky fails at once and writes nothing.
  const fs::path none = dir / "none";
  r = lightwell("batch " + (dir / "manifest.json").string() + " -o " + none.string() + " --sky cie-16", dir / "log.txt");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--sky: unknown sky \"cie-16\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(none));
}

// `batch --epw`: the year for a scene, its sDA and ASE in the summary as its own
// annual/summary.csv has them, and the weather file among the inputs, by content.
TEST_F(DaylightCli, BatchThroughAYearOfWeather) {
  const fs::path out = dir / "out";
  const std::string epw = std::string(LIGHTWELL_DATA_DIR) + "/weather/tmy_45.000_8.000_2005_2016.epw";
  CliRun r = lightwell("--quiet batch " + (dir / "scene.json").string() + " -o " + out.string() + " --epw " + epw,
                       dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = csv_rows(out / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  const auto &h = rows[0], &row = rows[1];
  ASSERT_EQ(row.size(), h.size());
  auto at = [&](const std::string &name) { return row[std::size_t(std::find(h.begin(), h.end(), name) - h.begin())]; };
  EXPECT_EQ(at("status"), "ok");
  EXPECT_EQ(at("method"), "annual");
  EXPECT_EQ(at("iterations"), "");
  EXPECT_EQ(at("E_avg_lx"), "");
  EXPECT_EQ(at("DF_mean_percent"), "");
  EXPECT_GT(std::stoi(at("patches")), 50);
  // annual/summary.csv: grid, points, occupied hours, mean DA, sDA, ASE (4 significant digits).
  const auto own = csv_rows(out / row[0] / "annual" / "summary.csv");
  ASSERT_EQ(own.size(), 2u);
  EXPECT_NEAR(std::stod(at("mean_DA_percent")), std::stod(own[1][3]), 1e-3 * std::stod(own[1][3]));
  EXPECT_NEAR(std::stod(at("sDA_percent")), std::stod(own[1][4]), 1e-3 * std::stod(own[1][4]));
  EXPECT_NEAR(std::stod(at("ASE_percent")), std::stod(own[1][5]), 1e-3 * std::stod(own[1][5]) + 1e-9);
  const json inputs = json::parse(read_text(out / row[0] / "inputs.json"));
  bool listed = false;
  for (const auto &f : inputs.at("files")) listed |= f.at("path").get<std::string>().find("tmy_45.000") != std::string::npos;
  EXPECT_TRUE(listed) << inputs.dump(1);
  // Without --epw it is another job: solved again.
  r = lightwell("--quiet batch " + (dir / "scene.json").string() + " -o " + out.string() + " --daylight",
                dir / "log.txt");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("1 solved, 0 up to date"), std::string::npos) << r.output;
}

}  // namespace
