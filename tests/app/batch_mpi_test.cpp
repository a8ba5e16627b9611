// `lightwell batch` under `mpirun -np 3` on this machine, over loopback (docs/batch.md,
// Clusters): ten variants of a small lit room give the single-process batch's summary, with
// a shared file system and without; a crashed solve fails its scene only; a job stopped by
// SIGTERM, then killed with SIGKILL, is finished by the next run, each scene solved once.
#include "cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using lwtest::CliRun;
using lwtest::read_text;
using Clock = std::chrono::steady_clock;

json read_json(const fs::path &p) { return json::parse(read_text(p)); }

// mpirun with three ranks on this machine, as root too, talking TCP over the loopback
// interface as ranks on separate machines would (not shared memory, whose single-copy
// transfers need ptrace rights that containers often withhold).
// Under AddressSanitizer the ranks unwind each allocation's stack fully: Open MPI unloads
// its components at MPI_Finalize, and the blocks they keep until exit then end, by frame
// pointers, in an "<unknown module>" that no suppression can name. Unwound whole, every
// such stack runs through Open MPI's libraries, which tests/sanitizers/lsan.supp names.
// Other builds ignore the variable.
const std::string kRankEnv = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0\"";
const std::string kMpirun =
    std::string(LIGHTWELL_MPIEXEC) +
    " --oversubscribe --allow-run-as-root --mca btl self,tcp --mca btl_tcp_if_include lo --mca oob_tcp_if_include lo"
    " -np 3 ";

CliRun mpirun(const std::string &args, const fs::path &log, const std::string &env = "") {
  const std::string cmd =
      env + " " + kRankEnv + " " + kMpirun + LIGHTWELL_BINARY + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_text(log)};
}

// Starts mpirun in a session of its own (so that a test can kill the whole job), without
// waiting.
pid_t spawn_mpirun(const std::string &args, const fs::path &log) {
  const pid_t pid = fork();
  if (pid == 0) {
    setsid();
    const std::string cmd =
        kRankEnv + " exec " + kMpirun + LIGHTWELL_BINARY + " " + args + " > " + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char *>(nullptr));
    _exit(127);
  }
  return pid;
}

// The pids of the processes whose command line holds `needle`.
std::vector<pid_t> processes_with(const std::string &needle) {
  std::vector<pid_t> out;
  for (const auto &e : fs::directory_iterator("/proc")) {
    const std::string n = e.path().filename().string();
    if (n.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = read_text(e.path() / "cmdline");
    for (char &c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle) != std::string::npos) out.push_back(pid_t(std::stol(n)));
  }
  return out;
}

template <class F> bool wait_until(F done, int seconds) {
  const auto deadline = Clock::now() + std::chrono::seconds(seconds);
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

std::vector<std::vector<std::string>> read_csv(const fs::path &p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) row.push_back(c);
    if (!line.empty() && line.back() == ',') row.push_back("");
    rows.push_back(row);
  }
  return rows;
}

// The summary's rows but for the measured time and memory (columns 4 and 5).
std::vector<std::vector<std::string>> figures(const fs::path &csv) {
  auto rows = read_csv(csv);
  for (auto &r : rows)
    if (r.size() > 5) r[4] = r[5] = "";
  return rows;
}

std::size_t count(const std::string &text, const std::string &what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::vector<std::string> leftovers(const fs::path &root) {
  std::vector<std::string> out;
  for (const auto &e : fs::directory_iterator(root))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
  return out;
}

// A 4 × 3 × 4 m room (y up) lit by a 1000 lm lamp, with a work plane, and a manifest of its
// variants.
class BatchMpi : public ::testing::Test {
protected:
  void SetUp() override {
    std::string t = (fs::temp_directory_path() / "lightwell_mpi_XXXXXX").string();
    dir = mkdtemp(t.data());
    std::ostringstream o;
    int v = 0;
    auto quad = [&](const char *mtl, std::vector<std::array<double, 3>> p) {
      o << "usemtl " << mtl << "\n";
      for (const auto &q : p) o << "v " << q[0] << " " << q[1] << " " << q[2] << "\n";
      o << "f " << v + 1 << " " << v + 2 << " " << v + 3 << " " << v + 4 << "\n";
      v += 4;
    };
    quad("floor", {{0, 0, 0}, {0, 0, 4}, {4, 0, 4}, {4, 0, 0}});
    quad("ceiling", {{0, 3, 0}, {4, 3, 0}, {4, 3, 4}, {0, 3, 4}});
    quad("wall", {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}});
    quad("wall", {{0, 0, 4}, {0, 3, 4}, {4, 3, 4}, {4, 0, 4}});
    quad("wall", {{0, 0, 0}, {0, 3, 0}, {0, 3, 4}, {0, 0, 4}});
    quad("wall", {{4, 0, 0}, {4, 0, 4}, {4, 3, 4}, {4, 3, 0}});
    std::ofstream(dir / "room.obj") << o.str();
    const json scene = {
        {"name", "room"},
        {"geometry", json::array({{{"file", "room.obj"}}})},
        {"materials", {{"wall", {{"diffuse", 0.5}}}, {"floor", {{"diffuse", 0.3}}}, {"ceiling", {{"diffuse", 0.8}}}}},
        {"meshing", {{"max_edge_m", 1.5}}},
        {"lights", json::array({{{"name", "lamp"}, {"position_m", {2, 2.5, 2}}, {"flux_lm", 1000}}})},
        {"grids", json::array({{{"name", "work plane"},
                                {"origin_m", {0.25, 0.8, 0.25}},
                                {"u_m", {3.5, 0, 0}},
                                {"v_m", {0, 0, 3.5}},
                                {"counts", {6, 6}},
                                {"normal", {0, 1, 0}}}})}};
    std::ofstream(dir / "scene.json") << scene.dump(1);
  }
  void TearDown() override {
    lwtest::keep_outputs(dir);  // for the suite's NaN/Inf scan
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  // `n` variants: reflectances, lamps, seeds and meshes; the first `slow` of them meshed finely.
  fs::path manifest(const std::string &file, int slow = 0) {
    const std::vector<json> overrides = {
        json::object(),
        {{"materials", {{"wall", {{"diffuse", 0.3}}}}}},
        {{"materials", {{"wall", {{"diffuse", 0.8}}}}}},
        {{"materials", {{"floor", {{"diffuse", 0.1}}}}}},
        {{"lights", json::array({{{"name", "lamp"}, {"position_m", {1, 2.5, 1}}, {"flux_lm", 2000}}})}},
        {{"solver", {{"seed", 7}}}},
        {{"meshing", {{"max_edge_m", 1.0}}}},
        {{"materials", {{"ceiling", {{"diffuse", 0.9}}}}}},
        {{"lights", json::array({{{"name", "a"}, {"position_m", {1, 2.5, 2}}, {"flux_lm", 500}},
                                 {{"name", "b"}, {"position_m", {3, 2.5, 2}}, {"flux_lm", 500}}})}},
        {{"materials", {{"wall", {{"diffuse", json::array({0.6, 0.5, 0.4})}}}}}}};
    json m = {{"scenes", json::array()}};
    for (std::size_t i = 0; i < overrides.size(); ++i) {
      json o = overrides[i];
      if (int(i) < slow) o["meshing"] = {{"max_edge_m", 0.3}};
      m["scenes"].push_back({{"name", "v" + std::to_string(i)}, {"scene", "scene.json"}, {"overrides", o}});
    }
    std::ofstream(dir / file) << m.dump(1);
    return dir / file;
  }
  fs::path dir;
};

TEST_F(BatchMpi, TenVariantsGiveTheSingleProcessSummary) {
  const fs::path m = manifest("manifest.json");
  const std::string common = "-q batch " + m.string() + " --threads-per-job 1 -o ";
  const CliRun one = lwtest::lightwell(common + (dir / "one").string() + " --jobs 2", dir / "one.log");
  ASSERT_EQ(one.status, 0) << one.output;
  const CliRun ranks = mpirun(common + (dir / "mpi").string(), dir / "mpi.log");
  ASSERT_EQ(ranks.status, 0) << ranks.output;
  // Without a shared file system, each rank solves into its node's temporary folder.
  fs::create_directory(dir / "node");
  const CliRun copied =
      mpirun(common + (dir / "copied").string() + " --no-shared-fs", dir / "copied.log", "TMPDIR=" + (dir / "node").string());
  ASSERT_EQ(copied.status, 0) << copied.output;

  ASSERT_EQ(read_csv(dir / "one" / "summary.csv").size(), 11u);
  EXPECT_EQ(figures(dir / "mpi" / "summary.csv"), figures(dir / "one" / "summary.csv"));
  EXPECT_EQ(figures(dir / "copied" / "summary.csv"), figures(dir / "one" / "summary.csv"));
  for (const char *root : {"mpi", "copied"}) {
    const CliRun &r = std::string(root) == "mpi" ? ranks : copied;
    EXPECT_EQ(count(r.output, "ok        v"), 10u) << r.output;
    const json s = read_json(dir / root / "summary.json");
    EXPECT_TRUE(s.at("complete").get<bool>());
    EXPECT_EQ(s.at("mpi").at("ranks"), 3);
    EXPECT_EQ(s.at("mpi").at("shared_file_system"), std::string(root) == "mpi");
    ASSERT_EQ(s.at("mpi").at("workers").size(), 2u);
    std::map<int, int> per_rank;
    for (const auto &e : s.at("scenes")) {
      const std::string name = e.at("name");
      EXPECT_EQ(e.at("status"), "ok") << name;
      const int rank = e.at("rank");
      EXPECT_TRUE(rank == 1 || rank == 2) << name << " on rank " << rank;  // rank 0 only schedules
      EXPECT_FALSE(e.at("host").get<std::string>().empty());
      ++per_rank[rank];
      // Solved exactly once, into a complete folder; the same solution as the single process's.
      const fs::path d = dir / root / name;
      EXPECT_EQ(read_json(d / "inputs.json").at("solve_count"), 1) << d;
      EXPECT_EQ(read_text(d / "solution.lwb"), read_text(dir / "one" / name / "solution.lwb")) << d;
      EXPECT_EQ(read_json(d / "report.json").at("scene").at("file"), (d / "scene.resolved.json").string());
    }
    EXPECT_EQ(per_rank.size(), 2u) << "both workers solve";
    // Largest first: v6, at 1 m patches against the others' 1.5 m, is handed out first;
    // the rest in the manifest's order.
    std::vector<std::string> order(10);
    for (const auto &e : s.at("scenes")) order.at(e.at("dispatched").get<std::size_t>()) = e.at("name");
    EXPECT_EQ(order, (std::vector<std::string>{"v6", "v0", "v1", "v2", "v3", "v4", "v5", "v7", "v8", "v9"}));
    EXPECT_TRUE(leftovers(dir / root).empty());
  }
  // The workers' staging folders are gone.
  for (const auto &e : fs::directory_iterator(dir / "node"))
    EXPECT_EQ(e.path().filename().string().find("lightwell-batch"), std::string::npos) << e.path();
}

TEST_F(BatchMpi, ACrashedSolveFailsItsSceneOnly) {
  const fs::path m = manifest("manifest.json", 1);  // v0, meshed finely, is given out first
  const fs::path out = dir / "out";
  const pid_t pid = spawn_mpirun("-q batch " + m.string() + " --threads-per-job 1 -o " + out.string(), dir / "log");
  const std::string solving_v0 = " solve " + (out / "v0.tmp-").string();
  ASSERT_TRUE(wait_until([&] { return !processes_with(solving_v0).empty(); }, 60)) << read_text(dir / "log");
  for (pid_t p : processes_with(solving_v0)) kill(p, SIGSEGV);
  int st = 0;
  waitpid(pid, &st, 0);
  const std::string log = read_text(dir / "log");
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) != 0) << log;  // a failed scene: exit status 1
  const json s = read_json(out / "summary.json");
  EXPECT_TRUE(s.at("complete").get<bool>()) << log;
  for (const auto &e : s.at("scenes")) {
    if (e.at("name") == "v0") {
      EXPECT_EQ(e.at("status"), "failed");
      EXPECT_NE(e.value("error", "").find("killed by signal 11 (SIGSEGV"), std::string::npos) << e.dump();
      EXPECT_TRUE(fs::exists(out / "v0.failed.log"));
      EXPECT_FALSE(fs::exists(out / "v0"));
    } else {
      EXPECT_EQ(e.at("status"), "ok") << e.dump();
    }
  }
  EXPECT_TRUE(leftovers(out).empty());
}

TEST_F(BatchMpi, AStoppedThenKilledJobIsFinishedByTheNextRun) {
  const fs::path m = manifest("manifest.json", 10);  // every variant takes a few seconds
  const fs::path out = dir / "out";
  const std::string args = "-q batch " + m.string() + " --threads-per-job 1 -o " + out.string();
  auto done = [&] {
    try {
      return read_json(out / "summary.json").at("counts").value("ok", 0);
    } catch (const std::exception &) {
      return 0;
    }
  };
  // SIGTERM to mpirun, which passes it to the ranks: a clean stop.
  pid_t pid = spawn_mpirun(args, dir / "term.log");
  ASSERT_TRUE(wait_until([&] { return done() >= 1; }, 120)) << read_text(dir / "term.log");
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(wait_until([&] { return processes_with(out.string()).empty(); }, 30));
  {
    const json s = read_json(out / "summary.json");
    EXPECT_TRUE(s.at("complete").get<bool>()) << read_text(dir / "term.log");
    EXPECT_EQ(s.value("interrupted_by", ""), "SIGTERM");
    EXPECT_TRUE(leftovers(out).empty());
    for (const auto &e : s.at("scenes")) {
      if (e.at("status") != "ok") {
        EXPECT_EQ(e.at("status"), "failed") << e.dump();
      }
    }
  }
  const int after_term = done();

  // SIGKILL to the whole job, mpirun and every rank, while scenes are being solved.
  pid = spawn_mpirun(args, dir / "kill.log");
  ASSERT_TRUE(wait_until([&] { return done() >= after_term + 2; }, 120)) << read_text(dir / "kill.log");
  kill(-pid, SIGKILL);
  waitpid(pid, &st, 0);
  ASSERT_TRUE(wait_until([&] { return processes_with(out.string()).empty(); }, 30)) << "ranks outlived the job";
  std::set<std::string> finished, running;
  {
    const json s = read_json(out / "summary.json");
    EXPECT_FALSE(s.at("complete").get<bool>());
    for (const auto &e : s.at("scenes")) {
      if (e.at("status") == "ok" || e.at("status") == "skipped") finished.insert(e.at("name"));
      if (e.at("status") == "running") running.insert(e.at("name"));
    }
  }
  ASSERT_LT(finished.size(), 10u) << "the job finished before it was killed";
  EXPECT_FALSE(running.empty()) << "nothing was being solved when the job was killed";

  // The same command again: it names what the dead job was solving, and solves the rest.
  const CliRun again = mpirun(args, dir / "again.log");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("stopped before it finished"), std::string::npos) << again.output;
  for (const auto &name : running) EXPECT_NE(again.output.find(name + " (rank "), std::string::npos) << again.output;
  const json s = read_json(out / "summary.json");
  EXPECT_TRUE(s.at("complete").get<bool>());
  for (const auto &e : s.at("scenes")) {
    const std::string name = e.at("name");
    EXPECT_EQ(e.at("status"), finished.count(name) ? "skipped" : "ok") << name;
    EXPECT_EQ(read_json(out / name / "inputs.json").at("solve_count"), 1) << name << " was solved twice";
  }
  EXPECT_TRUE(leftovers(out).empty());
}

}  // namespace
