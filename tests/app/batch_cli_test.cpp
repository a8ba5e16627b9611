// `lightwell batch` end to end, in temporary folders: the bundled building variants
// (data/buildings/variants/manifest.json), broken scenes, a batch killed mid-run and
// restarted, and an edited OBJ.
#include "cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <map>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kData = LIGHTWELL_DATA_DIR;
const fs::path kVariants = kData / "buildings" / "variants";

using lwtest::CliRun;
using lwtest::lightwell;
using lwtest::read_text;

json read_json(const fs::path &p) { return json::parse(read_text(p)); }

void write_text(const fs::path &p, const std::string &text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

using lwtest::spawn;

using TempDir = lwtest::CliTempDir;

std::vector<std::vector<std::string>> read_csv(const fs::path &p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::string cell;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cell += '"', ++i;
        else if (c == '"') quoted = false;
        else cell += c;
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        row.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

// A scene's summary entry by name.
const json &entry(const json &summary, const std::string &name) {
  for (const auto &s : summary.at("scenes"))
    if (s.at("name") == name) return s;
  throw std::runtime_error("no scene " + name + " in the summary");
}

// The figures of a summary entry that are results, not measurements of this run (time
// and memory) or of its bookkeeping (status).
json results_of(json e) {
  for (const char *k : {"status", "time_s", "peak_memory_mib"}) e.erase(k);
  return e;
}

// Expects the summary entry `e` to hold exactly the figures of report.json `r`.
void expect_same_figures(const json &e, const json &r, const std::string &what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(e.at("patches"), r.at("mesh").at("patches"));
  EXPECT_EQ(e.at("method"), r.at("solver").at("method"));
  EXPECT_EQ(e.at("iterations"), r.at("solver").at("iterations"));
  EXPECT_EQ(e.at("residual").get<double>(), r.at("solver").at("residual").get<double>());
  EXPECT_EQ(e.at("energy_balance_error").get<double>(),
            r.at("energy_lm").at("balance_relative_error").get<double>());
  ASSERT_EQ(e.at("grids").size(), r.at("grids").size());
  for (std::size_t g = 0; g < r.at("grids").size(); ++g) {
    const json &a = e.at("grids")[g], &b = r.at("grids")[g];
    EXPECT_EQ(a.at("name"), b.at("name"));
    for (const char *k : {"E_avg_lx", "E_min_lx", "E_max_lx", "U0"})
      EXPECT_EQ(a.at(k).get<double>(), b.at(k).get<double>()) << k << " of grid " << b.at("name");
  }
}

std::vector<std::string> tmp_leftovers(const fs::path &outroot) {
  std::vector<std::string> left;
  for (const auto &e : fs::directory_iterator(outroot))
    if (e.path().filename().string().find(".tmp") != std::string::npos) left.push_back(e.path().string());
  return left;
}

struct Stamp {
  long long mtime_ns;
  ino_t inode;
  bool operator==(const Stamp &o) const { return mtime_ns == o.mtime_ns && inode == o.inode; }
};

Stamp stamp(const fs::path &p) {
  struct stat st {};
  stat(p.c_str(), &st);
  return {st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec, st.st_ino};
}

}  // namespace

// The ten bundled variants: the summary's rows, the numbers against solving each scene
// alone, a re-run that skips everything, and an edited OBJ that re-solves exactly the
// scenes that read it.
TEST(BatchVariants, SummaryMatchesSoloSolvesAndOnlyChangedInputsAreSolvedAgain) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out";
  const json manifest = read_json(kVariants / "manifest.json");
  const std::size_t n = manifest.at("scenes").size();
  ASSERT_EQ(n, 10u);

  CliRun r = lightwell("batch " + (kVariants / "manifest.json").string() + " -o " + out.string() +
                        " --jobs 2 --threads-per-job 1",
                    tmp.path() / "batch.log");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(tmp_leftovers(out).empty());

  // summary.json: every scene, in manifest order, solved.
  const json summary = read_json(out / "summary.json");
  EXPECT_TRUE(summary.at("complete").get<bool>());
  ASSERT_EQ(summary.at("scenes").size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const json &e = summary.at("scenes")[i];
    EXPECT_EQ(e.at("name"), manifest["scenes"][i]["name"]);
    EXPECT_EQ(e.at("status"), "ok") << e.dump();
    EXPECT_GT(e.at("patches").get<int>(), 1000);
    EXPECT_LT(e.at("patches").get<int>(), 3000);
    EXPECT_EQ(e.at("grids").size(), 2u);
  }

  // summary.csv: one row per scene and grid, the same numbers.
  const auto rows = read_csv(out / "summary.csv");
  ASSERT_EQ(rows.size(), 1 + 2 * n);
  const std::vector<std::string> header = {"scene", "grid", "status", "patches", "time_s", "peak_memory_mib",
                                           "method", "iterations", "residual", "energy_balance_error", "points",
                                           "E_avg_lx", "E_min_lx", "E_max_lx", "U0", "DF_mean_percent",
                                           "DF_median_percent", "DF_share_at_or_above_2_percent", "mean_DA_percent",
                                           "sDA_percent", "ASE_percent", "error"};
  EXPECT_EQ(rows[0], header);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), header.size()) << k;
    const json &e = entry(summary, rows[k][0]);
    const json &g = e.at("grids")[(k - 1) % 2];
    EXPECT_EQ(rows[k][1], g.at("name"));
    EXPECT_EQ(rows[k][2], "ok");
    EXPECT_EQ(std::stoi(rows[k][3]), e.at("patches").get<int>());
    EXPECT_EQ(std::stod(rows[k][8]), e.at("residual").get<double>());  // CSV numbers read back exactly
    EXPECT_EQ(std::stod(rows[k][11]), g.at("E_avg_lx").get<double>());
    EXPECT_EQ(std::stod(rows[k][14]), g.at("U0").get<double>());
    for (std::size_t c = 15; c < 21; ++c) EXPECT_EQ(rows[k][c], "") << header[c] << ": the variants are lit, not daylit";
    EXPECT_EQ(rows[k][21], "");
  }

  // Each result folder: complete, with what was solved and from what.
  for (const auto &e : summary.at("scenes")) {
    const fs::path dir = out / e.at("name").get<std::string>();
    for (const char *f : {"report.json", "inputs.json", "scene.resolved.json", "solution.vtp", "solution.lwb"})
      EXPECT_TRUE(fs::exists(dir / f)) << dir / f;
    const json inputs = read_json(dir / "inputs.json");
    EXPECT_EQ(inputs.at("solve_count"), 1);
    // The version that solved it, which the inputs hash holds too.
    EXPECT_NE(lightwell("--version", tmp.path() / "version.log").output.find("lightwell " + inputs.value("lightwell_version", "?") + " "),
              std::string::npos);
    EXPECT_EQ(inputs.at("inputs_hash"), e.at("inputs_hash"));
    // building.obj and building.mtl, and the luminaires' photometry file if any.
    const json resolved = read_json(dir / "scene.resolved.json");
    std::set<std::string> photometry;
    for (const auto &l : resolved.value("lights", json::array()))
      if (l.contains("photometry")) photometry.insert(l.at("photometry").get<std::string>());
    EXPECT_EQ(inputs.at("files").size(), 2u + photometry.size()) << dir;
    expect_same_figures(e, read_json(dir / "report.json"), "report.json of " + dir.string());
  }
  // The recorded hash of a file is its SHA-256.
  {
    const json files = read_json(out / "panel-base" / "inputs.json").at("files");
    const fs::path obj = files[0].at("path").get<std::string>();
    FILE *p = popen(("sha256sum " + obj.string()).c_str(), "r");
    ASSERT_NE(p, nullptr);
    char digest[65] = {};
    ASSERT_EQ(std::fread(digest, 1, 64, p), 64u);
    pclose(p);
    EXPECT_EQ(std::string(digest), files[0].at("sha256").get<std::string>());
  }
  // The overrides are applied and recorded.
  {
    const json resolved = read_json(out / "panel-ceiling-70" / "scene.resolved.json");
    EXPECT_EQ(resolved.at("materials").at("ceiling").at("diffuse"), 0.7);
    EXPECT_EQ(read_json(out / "panel-ceiling-70" / "inputs.json").at("overrides"),
              manifest["scenes"][3]["overrides"]);
  }

  // Solving a scene alone, with every core, gives bit-identical figures. The two base scenes
  // are solved from their own files, panel-ceiling-70 from a scene written here by hand, and
  // point-two-luminaires (its lights replaced) from the resolved scene the batch recorded.
  std::map<std::string, fs::path> alone;
  alone["point-two-luminaires"] = out / "point-two-luminaires" / "scene.resolved.json";
  alone["panel-base"] = kVariants / "office-panel" / "scene.json";
  alone["point-base"] = kVariants / "office-point" / "scene.json";
  {
    json s = read_json(kVariants / "office-panel" / "scene.json");
    s["geometry"][0]["file"] = (kVariants / "office-panel" / "building.obj").string();
    s["materials"]["ceiling"] = {{"diffuse", 0.7}};
    write_text(tmp.path() / "ceiling70.json", s.dump(1));
    alone["panel-ceiling-70"] = tmp.path() / "ceiling70.json";
  }
  std::vector<std::string> names;
  for (const auto &[name, scene] : alone) names.push_back(name);
  std::vector<CliRun> solo(names.size());
  for (std::size_t i = 0; i < names.size(); i += 2) {  // two at a time
    std::vector<std::thread> pair;
    for (std::size_t j = i; j < std::min(i + 2, names.size()); ++j)
      pair.emplace_back([&, j] {
        solo[j] = lightwell("--quiet solve " + alone[names[j]].string() + " -o " + (tmp.path() / "alone" / names[j]).string(),
                            tmp.path() / ("alone_" + names[j] + ".log"));
      });
    for (auto &t : pair) t.join();
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    ASSERT_EQ(solo[i].status, 0) << names[i] << ": " << solo[i].output;
    expect_same_figures(entry(summary, names[i]), read_json(tmp.path() / "alone" / names[i] / "report.json"),
                        "solved alone: " + names[i]);
  }

  // A second run skips every scene and changes no result.
  std::map<std::string, Stamp> before;
  for (const auto &e : summary.at("scenes")) {
    const std::string name = e.at("name");
    before[name] = stamp(out / name / "report.json");
  }
  r = lightwell("-q batch " + (kVariants / "manifest.json").string() + " -o " + out.string(), tmp.path() / "again.log");
  ASSERT_EQ(r.status, 0) << r.output;
  json again = read_json(out / "summary.json");
  for (const auto &e : again.at("scenes")) {
    EXPECT_EQ(e.at("status"), "skipped") << e.dump();
    EXPECT_EQ(results_of(e), results_of(entry(summary, e.at("name"))));
    EXPECT_TRUE(stamp(out / e.at("name").get<std::string>() / "report.json") == before[e.at("name")]);
  }

  // A copy of the inputs elsewhere is the same input (hashes are of contents); editing
  // the point-light scene's OBJ re-solves exactly the four variants that read it.
  const fs::path copy = tmp.path() / "variants";
  fs::copy(kVariants, copy, fs::copy_options::recursive);
  r = lightwell("-q batch " + (copy / "manifest.json").string() + " -o " + out.string(), tmp.path() / "copy.log");
  ASSERT_EQ(r.status, 0) << r.output;
  // The document is named: a range-for over read_json(...).at(...) reads a freed temporary.
  const json copied = read_json(out / "summary.json");
  for (const auto &e : copied.at("scenes")) EXPECT_EQ(e.at("status"), "skipped") << e.dump();

  {
    std::ofstream obj(copy / "office-point" / "building.obj", std::ios::app);
    obj << "# edited by the batch test\n";
  }
  r = lightwell("-q batch " + (copy / "manifest.json").string() + " -o " + out.string() + " --jobs 2",
                tmp.path() / "edited.log");
  ASSERT_EQ(r.status, 0) << r.output;
  const json edited = read_json(out / "summary.json");
  int resolved_again = 0;
  for (const auto &e : edited.at("scenes")) {
    const std::string name = e.at("name");
    const bool point = name.rfind("point-", 0) == 0;
    EXPECT_EQ(e.at("status"), point ? "ok" : "skipped") << name;
    EXPECT_EQ(read_json(out / name / "inputs.json").at("solve_count"), point ? 2 : 1) << name;
    EXPECT_EQ(stamp(out / name / "report.json") == before[name], !point) << name;
    // A comment changes no face: the same figures.
    EXPECT_EQ(results_of(e).at("grids"), results_of(entry(summary, name)).at("grids")) << name;
    resolved_again += point;
  }
  EXPECT_EQ(resolved_again, 4);
}

// A batch with broken scenes finishes the good one, records each error, leaves no
// folder for a failure, and exits non-zero.
TEST(BatchFailures, BrokenScenesAreRecordedAndTheRestFinish) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out";
  const std::string cornell = (kData / "cornell-box" / "scene.json").string();
  write_text(tmp.path() / "malformed.json", "{ \"geometry\": [ {\"file\": \"x.obj\"} ],\n  \"materials\": {\n");
  write_text(tmp.path() / "missing-obj.json", R"({"geometry": [{"file": "gone.obj"}]})");
  const json coarse = {{"max_edge_m", 0.15}};
  json m = {{"scenes",
             {{{"name", "cornell"}, {"scene", cornell}, {"overrides", {{"meshing", coarse}}}},
              {{"name", "malformed"}, {"scene", "malformed.json"}},
              {{"name", "missing-scene"}, {"scene", "nope.json"}},
              {{"name", "missing-obj"}, {"scene", "missing-obj.json"}},
              {{"name", "white-walls"},
               {"scene", cornell},
               {"overrides", {{"meshing", coarse}, {"materials", {{"white", {{"diffuse", 1.0}}}}}}}},
              {{"name", "over-budget"},
               {"scene", cornell},
               {"overrides",
                {{"meshing", coarse}, {"solver", {{"method", "gauss-seidel"}, {"memory_budget_gib", 1e-6}}}}}},
              {{"name", "no-convergence"},
               {"scene", cornell},
               {"overrides", {{"meshing", coarse}, {"solver", {{"method", "jacobi"}, {"max_iterations", 1}}}}}}}}};
  write_text(tmp.path() / "manifest.json", m.dump(1));

  const CliRun r = lightwell("-q batch " + (tmp.path() / "manifest.json").string() + " -o " + out.string() + " --jobs 2",
                          tmp.path() / "batch.log");
  EXPECT_EQ(r.status, 1) << r.output;
  const json summary = read_json(out / "summary.json");
  EXPECT_EQ(summary.at("counts").at("ok"), 1);
  EXPECT_EQ(summary.at("counts").at("failed"), 6);
  EXPECT_EQ(entry(summary, "cornell").at("status"), "ok");
  EXPECT_TRUE(fs::exists(out / "cornell" / "report.json"));
  const std::map<std::string, std::string> expected = {
      {"malformed", "line 3, column 1: malformed JSON"},
      {"missing-scene", "nope.json: cannot open scene file"},
      {"missing-obj", "/geometry/0/file: cannot open geometry file"},
      {"white-walls", "scene.json (with its overrides): /materials/white/diffuse: diffuse reflectance channel 0 is 1"},
      {"over-budget", "over the memory budget"},
      {"no-convergence", "did not converge"}};
  for (const auto &[name, text] : expected) {
    const json &e = entry(summary, name);
    EXPECT_EQ(e.at("status"), "failed") << name;
    EXPECT_NE(e.value("error", "").find(text), std::string::npos) << name << ": " << e.value("error", "");
    EXPECT_FALSE(e.contains("patches")) << name;
    EXPECT_FALSE(fs::exists(out / name)) << name;
    EXPECT_NE(r.output.find("failed    " + name + ": "), std::string::npos) << r.output;
  }
  // Failures the solve itself reported keep its log.
  for (const char *name : {"white-walls", "over-budget", "no-convergence"})
    EXPECT_TRUE(fs::exists(out / (std::string(name) + ".failed.log"))) << name;
  EXPECT_TRUE(tmp_leftovers(out).empty());
  // The CSV: one row per failure, the message in the last column.
  const auto rows = read_csv(out / "summary.csv");
  ASSERT_EQ(rows.size(), 1u + 1u + 6u);  // cornell has one grid
  for (std::size_t k = 2; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 22u);
    EXPECT_EQ(rows[k][2], "failed");
    EXPECT_EQ(rows[k][3], "");
    EXPECT_EQ(rows[k].back(), entry(summary, rows[k][0]).at("error").get<std::string>());
  }

  // A job past its time limit is stopped and recorded; nothing half-done remains.
  const CliRun t = lightwell("-q batch " + cornell + " -o " + (tmp.path() / "slow").string() + " --timeout 0.5",
                          tmp.path() / "slow.log");
  EXPECT_EQ(t.status, 1) << t.output;
  const json slow = read_json(tmp.path() / "slow" / "summary.json");
  EXPECT_NE(entry(slow, "cornell-box").value("error", "").find("timed out"), std::string::npos) << slow.dump();
  EXPECT_FALSE(fs::exists(tmp.path() / "slow" / "cornell-box"));
  EXPECT_TRUE(tmp_leftovers(tmp.path() / "slow").empty());

  // A solve that crashes (here: SIGSEGV from outside) fails that scene only.
  const fs::path crash = tmp.path() / "crash";
  const pid_t pid = spawn({"-q", "batch", cornell, "-o", crash.string()}, tmp.path() / "crash.log");
  pid_t child = 0;
  const std::string children = "/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children";
  for (int k = 0; k < 500 && child == 0; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::istringstream(read_text(children)) >> child;
  }
  ASSERT_GT(child, 0) << "no solve process appeared";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(child, SIGSEGV);
  int st = 0;
  waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << read_text(tmp.path() / "crash.log");
  const json crashed = read_json(crash / "summary.json");
  EXPECT_NE(entry(crashed, "cornell-box").value("error", "").find("killed by signal 11 (SIGSEGV"), std::string::npos)
      << crashed.dump();
  EXPECT_FALSE(fs::exists(crash / "cornell-box"));
  EXPECT_TRUE(tmp_leftovers(crash).empty());
}

// A batch killed by SIGTERM mid-run, then run again, ends with the summary of one
// uninterrupted run, and solves each scene it had finished only once.
// --memory-limit counts resident memory: the coarse Cornell Box (about 150 MiB resident,
// though Embree and TBB reserve several times that in address space) solves under 0.5 GiB;
// a dense solve at 0.025 m patches (15,308 of them: 1.03 GiB resident 3 s in) is killed.
// Under AddressSanitizer, which reserves terabytes for its shadow, the limit is 0.9 GiB:
// its quarantine, redzones and shadow took the coarse box to 0.50 GiB resident, and the
// dense one levelled off at 1.18 GiB (at 1.25 GiB it was never killed, and solved for 40
// minutes).
#if defined(__SANITIZE_ADDRESS__)
constexpr const char *kMemoryLimitGiB = "0.9";
#else
constexpr const char *kMemoryLimitGiB = "0.5";
#endif
TEST(BatchFailures, TheMemoryLimitIsOnResidentMemory) {
  TempDir tmp;
  const std::string cornell = (kData / "cornell-box" / "scene.json").string();
  json m = {{"scenes",
             {{{"name", "coarse"}, {"scene", cornell}, {"overrides", {{"meshing", {{"max_edge_m", 0.15}}}}}},
              {{"name", "dense"},
               {"scene", cornell},
               {"overrides", {{"meshing", {{"max_edge_m", 0.025}}}, {"solver", {{"method", "gauss-seidel"}}}}}}}}};
  write_text(tmp.path() / "manifest.json", m.dump(1));
  const fs::path out = tmp.path() / "out";
  const CliRun r = lightwell("-q batch " + (tmp.path() / "manifest.json").string() + " -o " + out.string() +
                                 " --jobs 2 --threads-per-job 1 --memory-limit " + kMemoryLimitGiB,
                             tmp.path() / "log");
  EXPECT_EQ(r.status, 1) << r.output;
  const json s = read_json(out / "summary.json");
  const double limit_gib = std::stod(kMemoryLimitGiB);
  ASSERT_EQ(entry(s, "coarse").at("status"), "ok") << r.output;
  EXPECT_LT(entry(s, "coarse").at("peak_memory_mib").get<double>(), 1024 * limit_gib);
  const json &dense = entry(s, "dense");
  EXPECT_EQ(dense.at("status"), "failed");
  const std::string error = dense.value("error", "");
  EXPECT_NE(error.find("used more than its memory limit: "), std::string::npos) << error;
  EXPECT_NE(error.find(std::string("GiB resident, over --memory-limit ") + kMemoryLimitGiB + " GiB"), std::string::npos)
      << error;
  EXPECT_GT(std::stod(error.substr(error.find("limit: ") + 7)), limit_gib) << error;
  EXPECT_FALSE(fs::exists(out / "dense"));
}

TEST(BatchInterrupt, KilledBatchResumesWithoutSolvingFinishedScenesAgain) {
  TempDir tmp;
  const json all = read_json(kVariants / "manifest.json");
  json m = {{"scenes", json::array()}};
  for (const auto &e : all.at("scenes")) {
    const std::string name = e.at("name");
    if (name != "panel-base" && name != "panel-walls-dark" && name != "point-two-luminaires") continue;
    json s = e;
    s["scene"] = (kVariants / e.at("scene").get<std::string>()).string();
    m["scenes"].push_back(s);
  }
  ASSERT_EQ(m["scenes"].size(), 3u);
  const fs::path manifest = tmp.path() / "manifest.json";
  write_text(manifest, m.dump(1));

  const fs::path whole = tmp.path() / "whole", killed = tmp.path() / "killed";
  CliRun r = lightwell("-q batch " + manifest.string() + " -o " + whole.string() + " --jobs 2 --threads-per-job 1",
                       tmp.path() / "whole.log");
  ASSERT_EQ(r.status, 0) << r.output;

  // Kill the batch once its first scene is finished, while the second is solving.
  const pid_t pid = spawn({"-q", "batch", manifest.string(), "-o", killed.string(), "--jobs", "1",
                           "--threads-per-job", "2"},
                          tmp.path() / "killed.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(killed / "panel-base" / "report.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(killed / "panel-base" / "report.json"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_FALSE(fs::exists(killed / "panel-walls-dark")) << "the second scene finished too soon to be interrupted";
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st)) << read_text(tmp.path() / "killed.log");
  EXPECT_EQ(WEXITSTATUS(st), 128 + SIGTERM) << read_text(tmp.path() / "killed.log");
  EXPECT_TRUE(tmp_leftovers(killed).empty());
  EXPECT_FALSE(fs::exists(killed / "panel-walls-dark"));
  {
    const json s = read_json(killed / "summary.json");
    EXPECT_EQ(s.at("interrupted_by"), "SIGTERM");
    EXPECT_EQ(entry(s, "panel-base").at("status"), "ok");
    EXPECT_NE(entry(s, "panel-walls-dark").value("error", "").find("interrupted"), std::string::npos);
    EXPECT_NE(entry(s, "point-two-luminaires").value("error", "").find("not started"), std::string::npos);
  }
  const Stamp first = stamp(killed / "panel-base" / "report.json");

  r = lightwell("-q batch " + manifest.string() + " -o " + killed.string() + " --jobs 1 --threads-per-job 2",
                tmp.path() / "resumed.log");
  ASSERT_EQ(r.status, 0) << r.output;
  const json a = read_json(whole / "summary.json"), b = read_json(killed / "summary.json");
  ASSERT_EQ(a.at("scenes").size(), b.at("scenes").size());
  for (std::size_t i = 0; i < a.at("scenes").size(); ++i)
    EXPECT_EQ(results_of(a["scenes"][i]), results_of(b["scenes"][i])) << i;
  EXPECT_EQ(entry(b, "panel-base").at("status"), "skipped");
  EXPECT_TRUE(stamp(killed / "panel-base" / "report.json") == first);
  for (const auto &e : b.at("scenes"))
    EXPECT_EQ(read_json(killed / e.at("name").get<std::string>() / "inputs.json").at("solve_count"), 1);
  // The CSVs agree too, but for the status and the measured time and memory.
  auto strip = [](std::vector<std::vector<std::string>> rows) {
    for (auto &row : rows) row[2] = row[4] = row[5] = "";
    return rows;
  };
  EXPECT_EQ(strip(read_csv(whole / "summary.csv")), strip(read_csv(killed / "summary.csv")));
}

// Scene folders, default names, --force, and the mistakes that stop a batch before it starts.
TEST(BatchInputs, FoldersNamesForceAndManifestErrors) {
  TempDir tmp;
  const fs::path scenes = tmp.path() / "scenes";
  fs::create_directories(scenes / "box");
  json s = read_json(kData / "cornell-box" / "scene.json");
  s["geometry"][0]["file"] = (kData / "cornell-box" / "cornell_box.obj").string();
  s["meshing"] = {{"max_edge_m", 0.3}};
  write_text(scenes / "box" / "scene.json", s.dump(1));
  s["solver"] = {{"seed", 5}};
  write_text(scenes / "seed5.json", s.dump(1));
  write_text(scenes / "notes.json", R"({"not": "a scene"})");

  const fs::path out = tmp.path() / "out";
  CliRun r = lightwell("-q batch " + scenes.string() + " -o " + out.string(), tmp.path() / "a.log");
  ASSERT_EQ(r.status, 0) << r.output;
  json summary = read_json(out / "summary.json");
  ASSERT_EQ(summary.at("scenes").size(), 2u) << summary.dump();
  EXPECT_EQ(summary["scenes"][0].at("name"), "box");  // DIR/scene.json is named after DIR
  EXPECT_EQ(summary["scenes"][1].at("name"), "seed5");
  // The resolved scene takes the job's name.
  EXPECT_EQ(read_json(out / "box" / "scene.resolved.json").at("name"), "box");

  r = lightwell("-q batch " + scenes.string() + " -o " + out.string() + " --force", tmp.path() / "b.log");
  ASSERT_EQ(r.status, 0) << r.output;
  summary = read_json(out / "summary.json");
  for (const auto &e : summary.at("scenes")) {
    EXPECT_EQ(e.at("status"), "ok");
    EXPECT_EQ(read_json(out / e.at("name").get<std::string>() / "inputs.json").at("solve_count"), 2);
  }

  // Mistakes in the batch itself are input errors (status 2), before anything is solved.
  auto expect_input_error = [&](const json &manifest, const std::string &text) {
    write_text(tmp.path() / "bad.json", manifest.dump());
    const CliRun b = lightwell("-q batch " + (tmp.path() / "bad.json").string() + " -o " + (tmp.path() / "bad").string(),
                            tmp.path() / "bad.log");
    EXPECT_EQ(b.status, 2) << b.output;
    EXPECT_NE(b.output.find(text), std::string::npos) << b.output;
    EXPECT_FALSE(fs::exists(tmp.path() / "bad"));
  };
  const std::string box = (scenes / "box" / "scene.json").string();
  expect_input_error({{"scenes", {{{"name", "a"}, {"scene", box}}, {{"name", "a"}, {"scene", box}}}}},
                     "two scenes are named \"a\"");
  expect_input_error({{"scenes", {{{"scene", box}, {"overides", json::object()}}}}},
                     "/scenes/0/overides: unknown field");
  expect_input_error({{"scenes", {{{"scene", box}, {"overrides", {{"geometry", json::array()}}}}}}},
                     "/scenes/0/overrides/geometry: \"geometry\" cannot be overridden");
  expect_input_error({{"scenes", {{{"name", "../up"}, {"scene", box}}}}}, "/scenes/0/name: a name must start");
  // So is a path on the command line that does not exist (a manifest's missing scene is a
  // job that fails, above).
  const CliRun typo = lightwell("-q batch " + (scenes / "typo.json").string() + " -o " + (tmp.path() / "bad").string(),
                                tmp.path() / "typo.log");
  EXPECT_EQ(typo.status, 2) << typo.output;
  EXPECT_NE(typo.output.find("typo.json: no such file or folder"), std::string::npos) << typo.output;
}

// Views a manifest asks for are rendered by `lightwell render` into the result folder,
// before it is committed; the render request is part of the inputs.
TEST(BatchRender, RendersTheViewsTheManifestAsksFor) {
  TempDir tmp;
  const std::string cornell = (kData / "cornell-box" / "scene.json").string();
  const json views = json::array(
      {{{"name", "camera"}, {"eye_m", {0.278, 0.273, -0.8}}, {"look_at_m", {0.278, 0.273, 0.0}},
        {"vfov_deg", 39.3077}, {"size", {48, 48}}, {"spp", 1}},
       {{"name", "high"}, {"eye_m", {0.278, 0.45, -0.5}}, {"look_at_m", {0.278, 0.2, 0.3}}, {"size", {32, 24}}, {"spp", 1}}});
  const json overrides = {{"meshing", {{"max_edge_m", 0.15}}}, {"views", views}};
  json m = {{"scenes",
             {{{"name", "one"}, {"scene", cornell}, {"render", {"high"}}, {"overrides", overrides}},
              {{"name", "all"}, {"scene", cornell}, {"render", true}, {"overrides", overrides}},
              {{"name", "none"}, {"scene", cornell}, {"overrides", overrides}},
              {{"name", "unknown-view"}, {"scene", cornell}, {"render", {"nope"}}, {"overrides", overrides}}}}};
  write_text(tmp.path() / "manifest.json", m.dump(1));
  const fs::path out = tmp.path() / "out";
  CliRun r = lightwell("-q batch " + (tmp.path() / "manifest.json").string() + " -o " + out.string() + " --jobs 2",
                       tmp.path() / "a.log");
  EXPECT_EQ(r.status, 1) << r.output;  // the unknown view
  const json summary = read_json(out / "summary.json");
  EXPECT_NE(entry(summary, "unknown-view").value("error", "").find("no view \"nope\" (its views: camera, high)"),
            std::string::npos)
      << entry(summary, "unknown-view").dump();
  for (const char *n : {"one", "all", "none"}) EXPECT_EQ(entry(summary, n).at("status"), "ok") << n;
  for (const char *f : {"images/high.exr", "images/high.png"}) EXPECT_TRUE(fs::exists(out / "one" / f)) << f;
  EXPECT_FALSE(fs::exists(out / "one" / "images" / "camera.png"));
  for (const char *f : {"images/high.png", "images/camera.exr", "images/camera.png"})
    EXPECT_TRUE(fs::exists(out / "all" / f)) << f;
  EXPECT_FALSE(fs::exists(out / "none" / "images"));
  EXPECT_EQ(read_json(out / "all" / "inputs.json").at("render").at("views"), json({"camera", "high"}));
  // The same scene and overrides give the same figures whether or not views are rendered.
  EXPECT_EQ(results_of(entry(summary, "one")).at("grids"), results_of(entry(summary, "none")).at("grids"));

  // Asking for another view is a change of inputs: that scene alone is done again.
  m["scenes"][0]["render"] = {"camera"};
  m["scenes"].erase(3);
  write_text(tmp.path() / "manifest.json", m.dump(1));
  r = lightwell("-q batch " + (tmp.path() / "manifest.json").string() + " -o " + out.string(), tmp.path() / "b.log");
  ASSERT_EQ(r.status, 0) << r.output;
  const json again = read_json(out / "summary.json");
  EXPECT_EQ(entry(again, "one").at("status"), "ok");
  EXPECT_EQ(entry(again, "all").at("status"), "skipped");
  EXPECT_EQ(entry(again, "none").at("status"), "skipped");
  EXPECT_TRUE(fs::exists(out / "one" / "images" / "camera.png"));
  EXPECT_FALSE(fs::exists(out / "one" / "images" / "high.png"));
}
