// Benchmark of the hierarchical solver against the dense methods (issue 11), as a user runs
// them: each case is a `lightwell solve` child process, timed from outside (wall clock and
// the child's peak resident memory from wait4), and its report.json and grid CSVs read back.
//
//   bench_hierarchical [tc58] [home] [floor] [building] [--lightwell PATH] [--keep DIR]
//
//   tc58      CIE 171 TC 5.8 cube, ρ = 0.95, 0.25 m patches: Gauss-Seidel against hierarchical.
//   home      the single-family home (data/single-family-home): progressive against
//             hierarchical, and their grids.
//   floor     a generated 2 × 8-office floor (about 52,000 patches): progressive against
//             hierarchical, and their work-plane grids (Eavg per office, and per point).
//   building  a generated 10-floor building (about 1.5 million patches), hierarchical, with
//             its time split into refinement, visibility and solve.
//
// Without a case named, all four run (the floor's progressive solve alone takes 5 minutes and
// the building 10 on two cores). Generated scenes go under the system's temporary folder.
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Run {
  double wall_s = 0;
  double peak_mib = 0;  // the child's maximum resident set
  json report, timings;  // report.json, timings.json
  fs::path outdir;
};

// `lightwell -q solve SCENE -o OUTDIR --method METHOD [extra]`, timed from here.
Run solve(const std::string &lightwell, const fs::path &scene, const fs::path &outdir, const std::string &method,
          const std::vector<std::string> &extra = {}) {
  fs::remove_all(outdir);
  std::vector<std::string> args{lightwell, "-q", "solve", scene.string(), "-o", outdir.string(), "--method", method};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char *> argv;
  for (auto &a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);  // its summary; report.json has it all
    if (null >= 0) dup2(null, STDOUT_FILENO);
    execv(argv[0], argv.data());
    std::perror("bench_hierarchical: execv");
    std::_Exit(127);
  }
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) < 0) throw std::runtime_error("wait4 failed");
  Run r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peak_mib = double(ru.ru_maxrss) / 1024.0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("lightwell solve " + scene.string() + " --method " + method + " failed");
  std::ifstream in(outdir / "report.json");
  r.report = json::parse(in);
  std::ifstream tin(outdir / "timings.json");
  r.timings = json::parse(tin);
  r.outdir = outdir;
  return r;
}

double stage_seconds(const json &timings, const std::string &prefix) {
  double s = 0;
  for (const auto &st : timings["stages"])
    if (st["stage"].get<std::string>().rfind(prefix, 0) == 0) s += st["seconds"].get<double>();
  return s;
}

void print_run(const char *label, const Run &r) {
  const json &rep = r.report;
  std::printf("  %-13s %8.2f s wall, %7.0f MiB peak, %s, %zu patches", label, r.wall_s, r.peak_mib,
              rep["solver"]["method"].get<std::string>().c_str(), rep["mesh"]["patches"].get<std::size_t>());
  std::printf(", energy balance %.4f %%\n", 100 * rep["energy_lm"]["balance_relative_error"].get<double>());
  if (rep.contains("hierarchy")) {
    const json &h = rep["hierarchy"];
    std::printf("  %-13s %zu links (%.0f MiB), %zu leaves, %d passes, %llu pairs found hidden\n", "",
                h["links"].get<std::size_t>(), h["link_bytes"].get<double>() / (1 << 20), h["leaves"].get<std::size_t>(),
                h["passes"].get<int>(), (unsigned long long)h["pairs_found_hidden"].get<std::uint64_t>());
    std::printf("  %-13s time: refinement %.1f s (visibility %.1f thread-s of it), solve %.1f s, grids %.1f s, "
                "outputs %.1f s\n",
                "", r.timings["hierarchy"]["refine_seconds"].get<double>() + stage_seconds(r.timings, "estimate"),
                r.timings["hierarchy"]["visibility_thread_seconds"].get<double>(),
                r.timings["hierarchy"]["solve_seconds"].get<double>(), stage_seconds(r.timings, "grids"),
                stage_seconds(r.timings, "output"));
  }
}

// Each grid's points' E_lx from its CSV (column 7).
std::map<std::string, std::vector<double>> grid_points(const fs::path &outdir) {
  std::map<std::string, std::vector<double>> out;
  for (const auto &f : fs::directory_iterator(outdir / "grids")) {
    if (f.path().extension() != ".csv") continue;
    std::ifstream in(f.path());
    std::string line;
    std::getline(in, line);
    auto &v = out[f.path().stem().string()];
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string cell;
      for (int c = 0; c <= 6 && std::getline(ss, cell, ','); ++c)
        if (c == 6) v.push_back(std::stod(cell));
    }
  }
  return out;
}

// The grids of b against a: worst |ΔEavg| / Eavg over the grids, and worst |ΔE| / Eavg over
// all points (a point's difference against its grid's mean, as the tests judge it).
void compare_grids(const Run &a, const Run &b) {
  const auto ga = grid_points(a.outdir), gb = grid_points(b.outdir);
  double worst_avg = 0, worst_point = 0;
  std::string at_avg, at_point;
  std::size_t points = 0;
  for (const auto &[name, pa] : ga) {
    const auto it = gb.find(name);
    if (it == gb.end() || it->second.size() != pa.size() || pa.empty()) {
      std::printf("  grid %s: missing or of another size in the second run\n", name.c_str());
      continue;
    }
    double sa = 0, sb = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) sa += pa[k], sb += it->second[k];
    const double mean = sa / double(pa.size());
    if (!(mean > 0)) continue;
    const double d = std::abs(sb - sa) / sa;
    if (d > worst_avg) worst_avg = d, at_avg = name;
    for (std::size_t k = 0; k < pa.size(); ++k) {
      const double p = std::abs(it->second[k] - pa[k]) / mean;
      if (p > worst_point) worst_point = p, at_point = name;
    }
    points += pa.size();
  }
  std::printf("  grids         %zu grids, %zu points: worst Eavg difference %.2f %% (%s), worst point %.2f %% of "
              "its grid's Eavg (%s)\n",
              ga.size(), points, 100 * worst_avg, at_avg.c_str(), 100 * worst_point, at_point.c_str());
}

fs::path generate(const std::string &args, const std::string &name) {
  const fs::path dir = fs::temp_directory_path() / name;
  if (!fs::exists(dir / "scene.json")) {
    const std::string cmd =
        "python3 " + std::string(LIGHTWELL_DATA_DIR) + "/buildings/make_building.py " + dir.string() + " " + args;
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("could not generate a building: " + cmd);
  }
  return dir / "scene.json";
}

}  // namespace

int main(int argc, char **argv) {
  std::string lightwell = LIGHTWELL_BINARY;
  fs::path keep = fs::temp_directory_path() / "lightwell_bench_hierarchical";
  std::vector<std::string> cases;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--lightwell" && a + 1 < argc) lightwell = argv[++a];
    else if (s == "--keep" && a + 1 < argc) keep = argv[++a];
    else if (s == "tc58" || s == "home" || s == "floor" || s == "building") cases.push_back(s);
    else {
      std::fprintf(stderr, "usage: bench_hierarchical [tc58] [home] [floor] [building] [--lightwell PATH] [--keep DIR]\n");
      return 2;
    }
  }
  if (cases.empty()) cases = {"tc58", "home", "floor", "building"};
  std::printf("bench_hierarchical: %u hardware threads, lightwell %s\n", std::thread::hardware_concurrency(),
              lightwell.c_str());
  const std::string data = LIGHTWELL_DATA_DIR;
  try {
    for (const std::string &c : cases) {
      if (c == "tc58") {
        std::printf("CIE 171 TC 5.8 cube, rho 0.95, 0.25 m patches\n");
        const fs::path scene = data + "/cie171-tc58/scene.json";
        const Run gs = solve(lightwell, scene, keep / "tc58-gs", "gauss-seidel");
        const Run hr = solve(lightwell, scene, keep / "tc58-hr", "hierarchical");
        print_run("gauss-seidel", gs);
        print_run("hierarchical", hr);
        std::printf("  speed-up      %.1f x (in-process: %.2f s against %.2f s)\n", gs.wall_s / hr.wall_s,
                    gs.timings["total_seconds"].get<double>(), hr.timings["total_seconds"].get<double>());
        compare_grids(gs, hr);
      } else if (c == "home") {
        // Before: its dense matrix (2.7 GB) is over the default budget, so `auto` solved it
        // progressively.
        std::printf("Single-family home (data/single-family-home)\n");
        const fs::path scene = data + "/single-family-home/scene.json";
        const Run hr = solve(lightwell, scene, keep / "home-hr", "hierarchical");
        print_run("hierarchical", hr);
        const Run pr = solve(lightwell, scene, keep / "home-progressive", "progressive");
        print_run("progressive", pr);
        std::printf("  speed-up      %.1f x\n", pr.wall_s / hr.wall_s);
        compare_grids(pr, hr);
      } else if (c == "floor") {
        std::printf("Generated floor, 2 x 8 offices, 0.42 m patches\n");
        const fs::path scene = generate("--offices 8 --max-edge 0.42", "lightwell_bench_floor");
        const Run hr = solve(lightwell, scene, keep / "floor-hr", "hierarchical");
        print_run("hierarchical", hr);
        const Run pr = solve(lightwell, scene, keep / "floor-progressive", "progressive");
        print_run("progressive", pr);
        std::printf("  speed-up      %.1f x\n", pr.wall_s / hr.wall_s);
        compare_grids(pr, hr);
      } else if (c == "building") {
        std::printf("Generated building, 10 floors of 2 x 8 offices and a stairwell, 0.25 m patches\n");
        const fs::path scene = generate("--floors 10 --offices 8 --max-edge 0.25", "lightwell_bench_building10");
        print_run("hierarchical", solve(lightwell, scene, keep / "building-hr", "hierarchical"));
      }
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_hierarchical: %s\n", e.what());
    return 1;
  }
  return 0;
}
