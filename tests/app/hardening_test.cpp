// Determinism and crash safety, end to end (docs/hardening.md):
// - `solve`, `render` and `batch` of the Cornell Box and a building floor give the same bytes
//   with 1 and 2 threads, in every output but timings.json (and the summary's times);
// - `solve` and `batch` killed with SIGKILL at several moments leave no half-written file,
//   and run again they end where an uninterrupted run ends.
#include "cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using lwtest::CliRun;
using lwtest::CliTempDir;
using lwtest::lightwell;
using lwtest::read_text;

const fs::path kData = LIGHTWELL_DATA_DIR;
const fs::path kCornell = kData / "cornell-box" / "scene.json";
const fs::path kFloor = kData / "buildings" / "variants" / "office-panel" / "scene.json";

// Every file under `root`, by its path relative to it, with its bytes.
std::map<std::string, std::string> tree(const fs::path &root) {
  std::map<std::string, std::string> files;
  for (const auto &e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = read_text(e.path());
  return files;
}

// A batch summary without what records the run rather than its results: its times, its
// memory, its clock, its threads, where it wrote, and whether a scene was solved or skipped.
json summary_results(json s) {
  for (auto &e : s.at("scenes"))
    for (const char *k : {"time_s", "peak_memory_mib", "status"}) e.erase(k);
  for (const char *k : {"started", "finished", "seconds", "threads_per_job", "outroot", "counts"}) s.erase(k);
  return s;
}

// A scene's inputs.json without the record of its run (when, how long, how many threads).
json inputs_results(json s) {
  for (const char *k : {"solved_at", "wall_seconds", "threads", "command"}) s.erase(k);
  return s;
}

std::string csv_results(const std::string &csv) {
  // time_s and peak_memory_mib are the 5th and 6th columns of summary.csv.
  std::istringstream in(csv);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() > 5) cells[4] = cells[5] = "";
    for (const auto &c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

// Expects two output trees to hold the same files with the same bytes, but for timings.json
// (which only times the run) and the batch's records of its run (summary_results and
// inputs_results say what they leave out).
void expect_same_outputs(const fs::path &a, const fs::path &b) {
  const auto ta = tree(a), tb = tree(b);
  std::vector<std::string> names_a, names_b;
  for (const auto &[n, _] : ta) names_a.push_back(n);
  for (const auto &[n, _] : tb) names_b.push_back(n);
  ASSERT_EQ(names_a, names_b);
  int compared = 0;
  for (const auto &[name, bytes] : ta) {
    const std::string file = fs::path(name).filename().string();
    // timings.json times the run; a batch's solve.log is its child's console, which names
    // the unfinished folder it wrote to (NAME.tmp-XXXXXX, random).
    if (file == "timings.json" || fs::path(name).extension() == ".log") continue;
    if (file == "summary.json") {
      EXPECT_EQ(summary_results(json::parse(bytes)), summary_results(json::parse(tb.at(name)))) << name;
    } else if (file == "inputs.json") {
      EXPECT_EQ(inputs_results(json::parse(bytes)), inputs_results(json::parse(tb.at(name)))) << name;
    } else if (file == "summary.csv") {
      EXPECT_EQ(csv_results(bytes), csv_results(tb.at(name))) << name;
    } else {
      EXPECT_TRUE(bytes == tb.at(name)) << name << " differs between the runs (" << bytes.size() << " and "
                                        << tb.at(name).size() << " bytes)";
    }
    ++compared;
  }
  EXPECT_GT(compared, 8);
}

// Runs `args` into `out` (a path inside the test's folder), then moves it to `keep`, so that
// the next run writes the same paths (which the outputs name) and can be compared.
void run_into(const std::string &args, const fs::path &out, const fs::path &keep, const fs::path &log) {
  const CliRun r = lightwell(args, log);
  ASSERT_EQ(r.status, 0) << args << "\n" << r.output;
  if (!keep.empty()) fs::rename(out, keep);
}

}  // namespace

// One run with a single thread, one with two: solve, render (interpolated and final
// gather, EXR and PNG) and batch give identical bytes.
TEST(Determinism, SolveRenderAndBatchGiveTheSameBytesOnOneAndTwoThreads) {
  CliTempDir tmp;
  const fs::path out = tmp.path() / "out";
  const fs::path manifest = tmp.path() / "manifest.json";
  {
    std::ofstream m(manifest);
    m << json{{"scenes", {{{"name", "cornell"}, {"scene", kCornell.string()}},
                          {{"name", "floor"}, {"scene", kFloor.string()}}}}}
             .dump(1);
  }
  for (const int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const std::string t = "-q --threads " + std::to_string(threads) + " ";
    for (const auto &[name, scene] : {std::pair{"cornell", kCornell}, std::pair{"floor", kFloor}}) {
      const fs::path dir = out / name;
      run_into(t + "solve " + scene.string() + " -o " + dir.string(), dir, {}, tmp.path() / "log");
      run_into(t + "render " + dir.string() + " --size 96 64 --spp 4 -o " + (dir / "view.exr").string() + " -o " +
                   (dir / "view.png").string(),
               dir, {}, tmp.path() / "log");
      run_into(t + "render " + dir.string() + " --size 48 32 --spp 2 --final-gather -o " +
                   (dir / "gather.exr").string() + " --false-color lux -o " + (dir / "lux.png").string(),
               dir, {}, tmp.path() / "log");
    }
    // A dense solve too: its form-factor diagnostics sum over rows that threads share out.
    const fs::path dense = out / "cornell-dense";
    run_into(t + "solve " + kCornell.string() + " --method jacobi --max-edge 0.15 -o " + dense.string(), dense, {},
             tmp.path() / "log");
    run_into(t + "batch " + manifest.string() + " -o " + (out / "batch").string() + " --threads-per-job " +
                 std::to_string(threads),
             out, tmp.path() / ("threads" + std::to_string(threads)), tmp.path() / "log");
  }
  expect_same_outputs(tmp.path() / "threads1", tmp.path() / "threads2");
}

namespace {

// Waits for `pid` and returns its wait status.
int reap(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return st;
}

// Moments to kill a run that takes about `run_s`: spread over it by a seeded generator, so
// that they fall in every stage over the test's runs but the test is the same each time.
std::vector<double> kill_moments(double run_s, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> t;
  for (int i = 0; i < n; ++i)
    t.push_back(run_s * (double(i) + std::uniform_real_distribution<double>(0.1, 0.9)(rng)) / double(n));
  return t;
}

double seconds_of(const std::function<void()> &f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool is_temp_name(const std::string &name) { return std::regex_search(name, std::regex(R"(\.tmp[-0-9])")); }

}  // namespace

// `solve` into a folder that holds an older result, killed at several moments: every file
// under its final name is then the old one or the new one, whole; report.json, present,
// means the new result is complete. A second run finishes with the uninterrupted bytes
// and leaves no temporary file behind.
TEST(CrashSafety, ASolveKilledAnywhereLeavesNoHalfWrittenFile) {
  CliTempDir tmp;
  const fs::path older = tmp.path() / "older", newer = tmp.path() / "newer";
  const std::string scene = kFloor.string();
  // The kills are spread over the faster of two whole runs: timed on one run slowed by the
  // machine's other work, they fell 3 of 6 after the report in a fresh clone's CI.
  const double run_s = std::min(
      seconds_of([&] { run_into("-q solve " + scene + " --seed 2 -o " + older.string(), older, {}, tmp.path() / "log"); }),
      seconds_of([&] { run_into("-q solve " + scene + " -o " + newer.string(), newer, {}, tmp.path() / "log"); }));
  const auto old_files = tree(older), new_files = tree(newer);

  int killed_with_report = 0, killed_without = 0;
  for (const double at : kill_moments(run_s, 6, 14)) {
    SCOPED_TRACE("killed " + std::to_string(at) + " s in");
    const fs::path dir = tmp.path() / "killed";
    fs::remove_all(dir);
    fs::copy(older, dir, fs::copy_options::recursive);
    const pid_t pid = lwtest::spawn({"-q", "solve", scene, "-o", dir.string()}, tmp.path() / "killed.log");
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    kill(pid, SIGKILL);
    const int st = reap(pid);
    const bool finished = WIFEXITED(st);
    const auto left = tree(dir);
    const bool old_report = left.count("report.json") && left.at("report.json") == old_files.at("report.json");
    for (const auto &[name, bytes] : left) {
      if (is_temp_name(name) || fs::path(name).filename() == "timings.json") continue;
      const bool is_old = old_files.count(name) && old_files.at(name) == bytes;
      const bool is_new = new_files.count(name) && new_files.at(name) == bytes;
      EXPECT_TRUE(is_old || is_new) << name << " is neither the old file nor the new one: half-written";
      // The old report stands only while every output is still the old one.
      if (old_report) {
        EXPECT_TRUE(is_old) << name << " is new beside the old report";
      }
    }
    if (fs::exists(dir / "report.json")) {
      ++killed_with_report;
      for (const auto &[name, bytes] : new_files)
        if (fs::path(name).filename() != "timings.json") {
          EXPECT_EQ(tree(dir).count(name), 1u) << name;
        }
    } else {
      ++killed_without;
      EXPECT_FALSE(finished) << "it finished, yet wrote no report";
    }
    // Run again: the uninterrupted result, and nothing left of the killed run.
    run_into("-q solve " + scene + " -o " + dir.string(), dir, {}, tmp.path() / "log");
    const auto again = tree(dir);
    for (const auto &[name, bytes] : again) {
      EXPECT_FALSE(is_temp_name(name)) << name << " left behind";
      if (fs::path(name).filename() != "timings.json") {
        EXPECT_TRUE(new_files.count(name) && new_files.at(name) == bytes) << name;
      }
    }
  }
  EXPECT_GT(killed_without, 3) << "the kills should fall mostly before the report";
  std::printf("[ solve ] %.2f s a run; killed 6 times: %d before its report, %d after\n", run_s, killed_without,
              killed_with_report);
}

// `batch` of four scenes killed at three moments (children and all: they die with it),
// then run again: every scene solved exactly once over the two runs, and the summary of
// an uninterrupted batch.
TEST(CrashSafety, ABatchKilledAnywhereResumesToTheSameSummary) {
  CliTempDir tmp;
  const fs::path manifest = tmp.path() / "manifest.json";
  {
    std::ofstream m(manifest);
    m << json{{"scenes",
               {{{"name", "cornell"}, {"scene", kCornell.string()}, {"overrides", {{"meshing", {{"max_edge_m", 0.1}}}}}},
                {{"name", "floor"}, {"scene", kFloor.string()}},
                {{"name", "floor-seed"}, {"scene", kFloor.string()}, {"overrides", {{"solver", {{"seed", 3}}}}}},
                {{"name", "cornell-coarse"}, {"scene", kCornell.string()}, {"overrides", {{"meshing", {{"max_edge_m", 0.15}}}}}}}}}
             .dump(1);
  }
  const fs::path whole = tmp.path() / "whole";
  const double run_s = seconds_of([&] {
    run_into("-q batch " + manifest.string() + " -o " + whole.string(), whole, {}, tmp.path() / "log");
  });
  const json reference = summary_results(json::parse(read_text(whole / "summary.json")));

  int n = 0;
  for (const double at : kill_moments(run_s, 3, 16)) {
    SCOPED_TRACE("killed " + std::to_string(at) + " s in");
    const fs::path out = tmp.path() / ("killed" + std::to_string(n++));
    const pid_t pid = lwtest::spawn({"-q", "batch", manifest.string(), "-o", out.string()}, tmp.path() / "killed.log");
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    kill(pid, SIGKILL);
    reap(pid);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // its children follow it (PR_SET_PDEATHSIG)
    // What the kill left: finished scenes whole (report.json last), a summary whole or none.
    std::error_code ec;
    if (fs::exists(out / "summary.json", ec)) {
      EXPECT_TRUE(json::accept(read_text(out / "summary.json"))) << "a half-written summary";
    }
    std::map<std::string, int> solved_before;
    if (fs::exists(out, ec))
      for (const auto &e : fs::directory_iterator(out))
        if (fs::exists(e.path() / "report.json")) {
          EXPECT_TRUE(json::accept(read_text(e.path() / "report.json"))) << e.path();
          solved_before[e.path().filename().string()] = 1;
        }
    const CliRun r = lightwell("-q batch " + manifest.string() + " -o " + out.string(), tmp.path() / "resumed.log");
    ASSERT_EQ(r.status, 0) << r.output;
    const json summary = json::parse(read_text(out / "summary.json"));
    EXPECT_EQ(summary_results(summary).dump(1), reference.dump(1)) << "after a kill " << at << " s in";
    for (const auto &e : summary.at("scenes")) {
      const std::string name = e.at("name");
      EXPECT_EQ(json::parse(read_text(out / name / "inputs.json")).at("solve_count"), 1) << name;
      EXPECT_EQ(e.at("status"), solved_before.count(name) ? "skipped" : "ok") << name;
    }
    for (const auto &e : fs::directory_iterator(out))
      EXPECT_FALSE(is_temp_name(e.path().filename().string())) << e.path() << " left behind";
  }
}
