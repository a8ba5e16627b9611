// lightwell batch SCENES... -o OUTROOT: many scenes in one command. Each scene is solved
// by a child process (this executable's own `solve`), so that a crash, an abort or a
// memory blow-up ends that scene only. A scene is solved into OUTROOT/<name>.tmp-XXXXXX
// and renamed to OUTROOT/<name> once complete; a re-run skips scenes whose inputs hash is
// unchanged. docs/batch.md describes the command, the manifest and the outputs.
#include "batch_run.h"
#include "batch_cluster.h"
#include "batch.h"
#include "commands.h"

#include "lightwell/meshing.h"
#include "lightwell/progress.h"
#include "lightwell/scene.h"
#include "lightwell/sky.h"
#include "lightwell/weather.h"

#include "sha256.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

namespace lw::app {

namespace batch_run {

using nlohmann::json;

// Signals reach the main loop through a self-pipe; SIGTERM, SIGINT and SIGHUP also ask it
// to stop (a second one: at once).
volatile sig_atomic_t g_stop_signal = 0;

namespace {

volatile sig_atomic_t g_stop_count = 0;
int g_wake[2] = {-1, -1};
const int kSignals[5] = {SIGTERM, SIGINT, SIGHUP, SIGCHLD, SIGPIPE};

extern "C" void on_signal(int sig) {
  const int saved = errno;
  if (sig != SIGCHLD) {
    g_stop_signal = sig;
    g_stop_count = g_stop_count + 1;
  }
  const char c = 0;
  if (write(g_wake[1], &c, 1) < 0) {
    // The pipe is full: the loop is awake anyway.
  }
  errno = saved;
}

}  // namespace

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the lightwell executable (/proc/self/exe): " + ec.message());
  return p.string();
}

std::string random_suffix() {
  static std::mt19937_64 rng(std::random_device{}() ^ std::uint64_t(::getpid()) << 32);
  static const char *digits = "0123456789abcdefghijklmnopqrstuvwxyz";
  std::string s;
  for (int i = 0; i < 6; ++i) s += digits[rng() % 36];
  return s;
}

std::string read_file(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The seconds of an "ETA 12 s" in a child's progress line; 0 if none.
double stage_eta(const std::string &stage) {
  const auto at = stage.find("ETA ");
  if (at == std::string::npos) return 0;
  return std::atof(stage.c_str() + at + 4);
}

std::string format_seconds(double s) {
  char buf[32];
  if (s < 90) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 5400) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

int BatchRun::threads_per_job() const {
  if (o_.threads_per_job > 0) return o_.threads_per_job;
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, cores / std::max(1, o_.jobs));
}

void BatchRun::clear_progress() {
  if (progress_drawn_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    progress_drawn_ = false;
  }
}

void BatchRun::draw_progress(bool force) {
  if (!show_progress_) return;
  const auto now = Clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(250)) return;
  last_draw_ = now;
  std::size_t done = 0, failed = 0;
  for (const auto &s : outcomes_) {
    done += s.status != "pending" && s.status != "running";
    failed += s.status == "failed";
  }
  std::string text = "batch " + std::to_string(done) + "/" + std::to_string(outcomes_.size());
  if (failed) text += " (" + std::to_string(failed) + " failed)";
  for (const auto &r : running_)
    text += " | " + jobs_[r->job].name + ": " + (r->stage.empty() ? std::string("starting") : r->stage);
  // ETA: the mean solve time so far, spread over the parallel jobs.
  std::string eta = "ETA --";
  if (!solve_seconds_.empty()) {
    double mean = 0;
    for (double s : solve_seconds_) mean += s;
    mean /= double(solve_seconds_.size());
    // Under MPI, rank 0 has no children of its own: its scenes run on the workers.
    std::size_t remote = 0;
    for (const auto &s : outcomes_) remote += s.status == "running";
    const std::size_t running = running_.size() + remote;
    const std::size_t pending = outcomes_.size() - done - running;
    double work = double(pending + remote) * mean;
    // A running scene has the mean left to go, less its time so far, but no less than
    // its own current stage says (a scene larger than the mean).
    for (const auto &r : running_)
      work += std::max({0.0, mean - std::chrono::duration<double>(now - r->start).count(), stage_eta(r->stage)});
    const std::size_t ranks = cluster_ && cluster_->size() > 1 ? std::size_t(cluster_->size() - 1) : 1;
    const double lanes = double(std::max<std::size_t>(1, std::min<std::size_t>(o_.jobs * ranks, pending + running)));
    eta = "ETA " + format_seconds(work / lanes);
  }
  std::size_t width = 100;
  winsize ws{};
  if (ioctl(fileno(stderr), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 20) width = ws.ws_col - 1;
  const std::string tail = "  " + eta;
  if (text.size() + tail.size() > width) text = text.substr(0, width > tail.size() + 3 ? width - tail.size() - 3 : 0) + "...";
  std::fprintf(stderr, "\r\033[K%s%s", text.c_str(), tail.c_str());
  std::fflush(stderr);
  progress_drawn_ = true;
}

// One line per finished scene on standard output, for logs and terminals alike.
void BatchRun::record(std::size_t i, const std::string &line) {
  if (worker_) {
    report_to_scheduler(i, line);
    return;
  }
  clear_progress();
  static const char *pad = "          ";
  const std::string &st = outcomes_[i].status;
  const std::string where =
      outcomes_[i].rank >= 0 ? " [rank " + std::to_string(outcomes_[i].rank) + ", " + outcomes_[i].host + "]" : "";
  std::printf("%s%s%s: %s%s\n", st.c_str(), pad + std::min<std::size_t>(10, st.size()), jobs_[i].name.c_str(),
              line.c_str(), where.c_str());
  std::fflush(stdout);
  write_summary_now(false);
  draw_progress(true);
}

void BatchRun::write_summary_now(bool complete) {
  json meta = {{"format", "lightwell batch summary 1"},
               {"outroot", outroot_.string()},
               {"started", started_utc_},
               {"complete", complete},
               {"jobs", o_.jobs},
               {"threads_per_job", threads_per_job()},
               {"command", command_.name}};
  if (!command_.options.empty()) meta["command_options"] = command_.options;
  if (!cluster_meta_.is_null()) meta["mpi"] = cluster_meta_;
  if (complete) {
    meta["finished"] = utc_now();
    meta["seconds"] = std::chrono::duration<double>(Clock::now() - started_).count();
  }
  if (g_stop_signal) meta["interrupted_by"] = signal_name(g_stop_signal);
  write_summary(outroot_, outcomes_, meta);
}

namespace {

bool up_to_date(const fs::path &final_dir, const std::string &hash, json *report) {
  std::error_code ec;
  if (!fs::is_regular_file(final_dir / "report.json", ec) || !fs::is_regular_file(final_dir / "inputs.json", ec))
    return false;
  try {
    const json inputs = read_json_file(final_dir / "inputs.json");
    if (inputs.value("inputs_hash", "") != hash) return false;
    *report = read_json_file(final_dir / "report.json");
    SceneOutcome probe;
    read_report(*report, probe);  // a report that cannot be read is no result
    return true;
  } catch (const std::exception &) {
    return false;
  }
}

}  // namespace

bool BatchRun::needs_solving(std::size_t i, Resolved &res) {
  const Job &job = jobs_[i];
  SceneOutcome &out = outcomes_[i];
  std::error_code ec;
  try {
    res = resolve(job, command_);
  } catch (const std::exception &e) {
    fs::remove(outroot_ / (job.name + ".failed.log"), ec);  // an older attempt's
    out.status = "failed";
    out.error = e.what();
    record(i, out.error);
    return false;
  }
  out.inputs_hash = res.inputs_hash;
  json report;
  if (!o_.force && up_to_date(outroot_ / job.name, res.inputs_hash, &report)) {
    fs::remove(outroot_ / (job.name + ".failed.log"), ec);
    read_report(report, out);
    read_timings(outroot_ / job.name, out);
    out.status = "skipped";
    record(i, "up to date (inputs unchanged since its last result)");
    return false;
  }
  return true;
}

void BatchRun::start_next() {
  const std::size_t i = next_++;
  SceneOutcome &out = outcomes_[i];
  Resolved res;
  if (!needs_solving(i, res)) return;
  try {
    launch(i, std::move(res));
  } catch (const std::exception &e) {
    out.status = "failed";
    out.error = std::string("cannot start the solve: ") + e.what();
    record(i, out.error);
  }
}

void BatchRun::launch(std::size_t i, Resolved res) {
  const Job &job = jobs_[i];
  auto r = std::make_unique<Running>();
  r->job = i;
  std::error_code ec;
  do {
    r->tmp = outroot_ / (job.name + ".tmp-" + random_suffix());
  } while (fs::exists(r->tmp, ec));
  fs::create_directory(r->tmp);
  const fs::path resolved_file = r->tmp / "scene.resolved.json";
  write_file_atomic(resolved_file.string(), res.scene.dump(1) + "\n");
  r->resolved = std::move(res);
  r->argv = {exe_, "--threads", std::to_string(threads_per_job())};
  if (!show_progress_) r->argv.push_back("--quiet");
  r->argv.insert(r->argv.end(), {command_.name, resolved_file.string(), "-o", r->tmp.string()});
  r->argv.insert(r->argv.end(), command_.options.begin(), command_.options.end());
  r->solve_argv = r->argv;
  r->start = Clock::now();
  Running &ref = *r;
  running_.push_back(std::move(r));
  try {
    spawn(ref, ref.tmp / "solve.log");
  } catch (...) {
    std::unique_ptr<Running> gone = std::move(running_.back());
    running_.pop_back();
    fs::remove_all(gone->tmp, ec);
    throw;
  }
  draw_progress(true);
}

int next_solve_count(const fs::path &final_dir) {
  std::error_code ec;
  try {
    if (fs::exists(final_dir / "inputs.json", ec))
      return read_json_file(final_dir / "inputs.json").value("solve_count", 0) + 1;
  } catch (const std::exception &) {
  }
  return 1;
}

void commit_result(const fs::path &tmp, const fs::path &final_dir) {
  std::error_code ec;
  if (!fs::exists(final_dir, ec)) {
    fs::rename(tmp, final_dir);
    return;
  }
#ifdef RENAME_EXCHANGE
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, final_dir.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);  // now the previous result
    return;
  }
#endif
  const fs::path old = final_dir.string() + ".tmp-old" + random_suffix();
  fs::rename(final_dir, old);
  fs::rename(tmp, final_dir);
  fs::remove_all(old, ec);
}

// The next view of a solved scene, rendered by `lightwell render` (the render pass of
// lightwell/render.h) from the solution in the unfinished folder: images/<view>.exr
// (linear radiance, cd/m² per channel) and images/<view>.png (tone-mapped).
void BatchRun::start_render(Running &r) {
  const std::string &view = r.resolved.render_views[r.renders_done];
  fs::create_directories(r.tmp / "images");
  r.rendering = true;
  r.argv = {exe_, "--threads", std::to_string(threads_per_job())};
  if (!show_progress_) r.argv.push_back("--quiet");
  r.argv.insert(r.argv.end(), {"render", r.tmp.string(), "--view", view, "-o",
                               (r.tmp / "images" / (view + ".exr")).string(), "-o",
                               (r.tmp / "images" / (view + ".png")).string()});
  spawn(r, r.tmp / "render.log");
  r.stage = "render " + view;
}

void BatchRun::child_exited(std::unique_ptr<Running> rp, int st) {
  Running &r = *rp;
  read_pty(r);
  if (r.pty >= 0) ::close(r.pty);
  r.pty = -1;
  if (r.log_fd >= 0) ::close(r.log_fd);
  r.log_fd = -1;
  // A child that exited 0 is complete, even if a stop request crossed its exit.
  if (r.timed_out || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    fail(r, failure_message(r, st), !r.interrupted);
    return;
  }
  try {
    if (r.rendering) ++r.renders_done;
    if (r.renders_done < r.resolved.render_views.size() && !g_stop_signal) {
      start_render(r);
      running_.push_back(std::move(rp));  // the same job goes on
      return;
    }
    if (r.renders_done < r.resolved.render_views.size()) {
      r.interrupted = true;
      fail(r, std::string("interrupted by ") + signal_name(g_stop_signal) + " before its views were rendered", false);
      return;
    }
    commit(r);
  } catch (const std::exception &e) {
    fail(r, std::string("the solve finished, but its result could not be completed: ") + e.what(), true);
  }
}

void BatchRun::commit(Running &r) {
  const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
  const Job &job = jobs_[r.job];
  SceneOutcome &out = outcomes_[r.job];
  const fs::path final_dir = outroot_ / job.name;
  std::error_code ec;

  json report = read_json_file(r.tmp / "report.json");
  SceneOutcome fresh;
  fresh.name = out.name;
  fresh.scene = out.scene;
  fresh.inputs_hash = r.resolved.inputs_hash;
  read_report(report, fresh);
  read_timings(r.tmp, fresh);
  // The report names the scene it solved: the resolved scene, at its final place.
  report["scene"]["file"] = (final_dir / "scene.resolved.json").string();
  write_file_atomic((r.tmp / "report.json").string(), report.dump(2) + "\n");

  const int solve_count = next_solve_count(final_dir);
  json files = json::array();
  for (const auto &f : r.resolved.files)
    files.push_back({{"path", f.path.string()}, {"relative", f.relative}, {"sha256", f.sha256}, {"bytes", f.bytes}});
  json inputs = {{"name", job.name},
                 {"scene", job.scene.string()},
                 {"scene_name", r.resolved.scene_name},
                 {"scene_sha256", r.resolved.scene_sha256},
                 {"origin", job.origin},
                 {"overrides", job.overrides},
                 {"files", files},
                 {"inputs_hash", r.resolved.inputs_hash},
                 {"lightwell_version", LIGHTWELL_VERSION},
                 {"solve_count", solve_count},
                 {"solved_at", utc_now()},
                 {"wall_seconds", seconds},
                 {"threads", threads_per_job()},
                 {"command", r.solve_argv}};
  if (job.render) {
    json images = json::array();
    for (const auto &v : r.resolved.render_views) images.push_back({"images/" + v + ".exr", "images/" + v + ".png"});
    inputs["render"] = {{"views", r.resolved.render_views}, {"images", images}};
  }
  write_file_atomic((r.tmp / "inputs.json").string(), inputs.dump(2) + "\n");
  commit_result(r.tmp, final_dir);
  fs::remove(outroot_ / (job.name + ".failed.log"), ec);
  fresh.status = "ok";
  out = fresh;
  solve_seconds_.push_back(seconds);
  char line[256];
  std::snprintf(line, sizeof line, "%zu patches, %s %lld %s, %.1f s%s", out.patches, out.method.c_str(),
                out.iterations, out.method == "progressive" ? "shots" : "sweeps", out.time_s,
                r.resolved.render_views.empty()
                    ? ""
                    : (", " + std::to_string(r.resolved.render_views.size()) +
                       (r.resolved.render_views.size() == 1 ? " view" : " views") + " rendered")
                          .c_str());
  record(r.job, line);
}

void BatchRun::fail(Running &r, const std::string &error, bool keep_log) {
  const Job &job = jobs_[r.job];
  SceneOutcome &out = outcomes_[r.job];
  SceneOutcome fresh;
  fresh.name = out.name;
  fresh.scene = out.scene;
  fresh.inputs_hash = r.resolved.inputs_hash;
  fresh.status = "failed";
  fresh.error = error;
  out = fresh;
  if (!r.interrupted) solve_seconds_.push_back(std::chrono::duration<double>(Clock::now() - r.start).count());
  // Keep the logs of a failure beside the results; the unfinished folder goes.
  std::error_code ec;
  if (keep_log) {
    std::string log = read_file(r.tmp / "solve.log");
    if (fs::exists(r.tmp / "render.log", ec)) log += read_file(r.tmp / "render.log");
    try {
      write_file_atomic((outroot_ / (job.name + ".failed.log")).string(), log);
    } catch (const std::exception &) {
    }
  }
  fs::remove_all(r.tmp, ec);
  record(r.job, out.error);
}

void BatchRun::stop_children() {
  const auto now = Clock::now();
  for (auto &r : running_) {
    r->interrupted = r->interrupted || (g_stop_signal != 0 && !r->timed_out);
    if (!r->term) {
      ::kill(-r->pid, SIGTERM);
      r->term = true;
      r->term_sent = now;
    } else if (!r->killed && (g_stop_count >= 2 || now - r->term_sent > std::chrono::seconds(5))) {
      ::kill(-r->pid, SIGKILL);
      r->killed = true;
    }
  }
}

Command child_command(const BatchOptions &o) {
  Command c;
  if (o.plot) c.options.push_back("--plot");  // in the inputs' hash: a plotted result differs
  if (!o.daylight && o.sky.empty() && o.sky_lx <= 0 && o.epw.empty() && o.blinds < 0) return c;
  c.name = "daylight";
  if (!o.epw.empty() && !o.sky.empty()) throw InputError("command line", "--epw", "give --sky or --epw, not both");
  if (!o.epw.empty() && o.sky_lx > 0)
    throw InputError("command line", "--sky-lx", "the weather file gives each hour's illuminance");
  if (!o.sky.empty()) {
    Sky sky;
    std::string why;
    if (!set_sky_type(sky, o.sky, &why)) throw InputError("command line", "--sky", why);
    c.options.insert(c.options.end(), {"--sky", o.sky});
  }
  if (o.sky_lx > 0) {
    char lx[32];
    std::snprintf(lx, sizeof lx, "%.17g", o.sky_lx);
    c.options.insert(c.options.end(), {"--sky-lx", lx});
  }
  if (!o.epw.empty()) {
    const fs::path epw = fs::absolute(o.epw).lexically_normal();
    read_epw(epw.string());  // a malformed file throws InputError, naming its line
    InputFile f;
    f.path = epw;
    f.relative = epw.string();
    const std::string bytes = read_file(epw);
    f.sha256 = sha256_hex(bytes);
    f.bytes = bytes.size();
    c.files.push_back(f);
    c.options.insert(c.options.end(), {"--epw", epw.string()});
  }
  if (o.blinds >= 0) {
    if (o.epw.empty()) throw InputError("command line", "--blinds", "operable blinds need a year of weather (--epw)");
    char t[32];
    std::snprintf(t, sizeof t, "%.17g", o.blinds);
    c.options.insert(c.options.end(), {"--blinds", t});
  }
  return c;
}

// What every batch does first, on one machine or on rank 0: the children's command, the
// jobs, OUTROOT and its lock, what a killed batch left there, and the signal handlers.
void BatchRun::begin() {
  started_ = Clock::now();
  started_utc_ = utc_now();
  command_ = child_command(o_);
  jobs_ = expand_inputs(o_.inputs, o_.render);
  outroot_ = fs::absolute(o_.outroot).lexically_normal();
  fs::create_directories(outroot_);

  // One batch at a time per OUTROOT.
  lock_fd_ = ::open((outroot_ / ".batch.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw std::runtime_error("cannot create " + (outroot_ / ".batch.lock").string());
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw std::runtime_error("another lightwell batch is writing to " + outroot_.string());
  }
  // What a killed batch left unfinished: half-solved folders and half-written summaries.
  for (const auto &e : fs::directory_iterator(outroot_)) {
    const std::string n = e.path().filename().string();
    std::error_code ec;
    if (n.find(".tmp-") != std::string::npos ||
        ((n.rfind("summary.csv.tmp", 0) == 0 || n.rfind("summary.json.tmp", 0) == 0) && e.is_regular_file()))
      fs::remove_all(e.path(), ec);
  }
  exe_ = self_executable();
  outcomes_.resize(jobs_.size());
  for (std::size_t i = 0; i < jobs_.size(); ++i) {
    outcomes_[i].name = jobs_[i].name;
    outcomes_[i].scene = jobs_[i].scene.string();
  }
  show_progress_ = !o_.quiet && Progress::enabled();
  report_unfinished_run();
  install_signals();
}

// A batch that was killed (or whose MPI job died with a worker) left its summary incomplete:
// says which scenes it was solving, and where. They have no result, so this run solves them.
void BatchRun::report_unfinished_run() const {
  json previous;
  try {
    previous = read_json_file(outroot_ / "summary.json");
  } catch (const std::exception &) {
    return;
  }
  if (!previous.is_object() || previous.value("complete", true) || !previous.contains("scenes")) return;
  std::vector<std::string> lost;
  for (const auto &e : previous["scenes"]) {
    if (!e.is_object() || e.value("status", "") != "running") continue;
    std::string where = e.value("name", "?");
    if (e.contains("rank")) where += " (rank " + std::to_string(e.value("rank", -1)) + ", " + e.value("host", "?") + ")";
    lost.push_back(where);
  }
  std::string list;
  for (const auto &l : lost) list += (list.empty() ? "" : ", ") + l;
  std::fprintf(stderr,
               "lightwell: the previous batch into %s stopped before it finished (started %s)%s%s; what has no "
               "result is solved now\n",
               outroot_.string().c_str(), previous.value("started", "?").c_str(),
               lost.empty() ? "" : ", while solving ", list.c_str());
}

void BatchRun::install_signals() {
  if (::pipe2(g_wake, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns at once
  for (int k = 0; k < 4; ++k) sigaction(kSignals[k], &sa, &old_actions_[k]);
  // A closed standard output (`lightwell batch ... | head`) must not kill the batch.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old_actions_[4]);
  g_stop_signal = 0;
  g_stop_count = 0;
}

void BatchRun::restore_signals() {
  for (int k = 0; k < 5; ++k) sigaction(kSignals[k], &old_actions_[k], nullptr);
  ::close(g_wake[0]);
  ::close(g_wake[1]);
  g_wake[0] = g_wake[1] = -1;
}

// Waits up to `wait_ms` for a child's output or a signal, then passes on a stop request,
// enforces the timeouts and takes in the children that exited.
void BatchRun::service_children(int wait_ms) {
  std::vector<pollfd> fds{{g_wake[0], POLLIN, 0}};
  for (const auto &r : running_)
    if (r->pty >= 0) fds.push_back({r->pty, POLLIN, 0});
  ::poll(fds.data(), fds.size(), wait_ms);
  char drain[64];
  while (::read(g_wake[0], drain, sizeof drain) > 0) {
  }
  for (auto &r : running_) read_pty(*r);
  if (g_stop_signal) stop_children();
  enforce_memory_limit();

  // Per-job timeouts: SIGTERM, then SIGKILL after 5 s.
  const auto now = Clock::now();
  for (auto &r : running_) {
    if (o_.timeout_s > 0 && !r->term && now - r->start > std::chrono::duration<double>(o_.timeout_s)) {
      r->timed_out = true;
      ::kill(-r->pid, SIGTERM);
      r->term = true;
      r->term_sent = now;
    } else if (r->timed_out && !r->killed && now - r->term_sent > std::chrono::seconds(5)) {
      ::kill(-r->pid, SIGKILL);
      r->killed = true;
    }
  }

  for (;;) {
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, WNOHANG);
    if (pid <= 0) break;
    auto it = std::find_if(running_.begin(), running_.end(), [&](const auto &r) { return r->pid == pid; });
    if (it == running_.end()) continue;
    std::unique_ptr<Running> r = std::move(*it);
    running_.erase(it);
    child_exited(std::move(r), st);
  }
}

int BatchRun::run() {
  if (cluster_ && cluster_->size() > 1) return cluster_->rank() == 0 ? run_scheduler() : run_worker();
  begin();
  write_summary_now(false);
  while (true) {
    while (!g_stop_signal && running_.size() < std::size_t(o_.jobs) && next_ < jobs_.size()) start_next();
    if (running_.empty() && (g_stop_signal || next_ >= jobs_.size())) break;
    service_children(o_.memory_limit_gib > 0 ? 100 : 250);
    draw_progress(false);
  }
  return finish();
}

// The summary, complete, and the closing lines; the exit status.
int BatchRun::finish() {
  for (auto &out : outcomes_) {
    if (out.status == "pending") {
      out.status = "failed";
      out.error = std::string("not started: the batch was interrupted by ") + signal_name(g_stop_signal);
    } else if (out.status == "running") {  // rank 0, a worker that did not report in time
      out.status = "failed";
      out.error = "unfinished: the batch stopped while rank " + std::to_string(out.rank) + " (" + out.host +
                  ") was solving it (solved again next time)";
    }
  }
  clear_progress();
  write_summary_now(true);
  restore_signals();
  ::close(lock_fd_);
  lock_fd_ = -1;

  std::size_t ok = 0, skipped = 0, failed = 0;
  for (const auto &s : outcomes_) {
    ok += s.status == "ok";
    skipped += s.status == "skipped";
    failed += s.status == "failed";
  }
  std::printf("batch     %zu scenes: %zu solved, %zu up to date, %zu failed, in %.1f s\n", outcomes_.size(), ok,
              skipped, failed, std::chrono::duration<double>(Clock::now() - started_).count());
  std::printf("wrote     %s/{summary.csv, summary.json}\n", outroot_.string().c_str());
  std::fflush(stdout);
  if (g_stop_signal) {
    std::fprintf(stderr, "lightwell: batch interrupted by %s; run it again to finish the rest\n",
                 signal_name(g_stop_signal));
    return 128 + g_stop_signal;
  }
  return failed ? 1 : 0;
}

}  // namespace batch_run

using namespace batch_run;

Action add_batch_command(CLI::App &app) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App *cmd = app.add_subcommand(
      "batch", "Solve many scenes (files, folders, manifests with overrides) into OUTROOT/<name>/, with a summary");
  cmd->add_option("scenes", o->inputs,
                  "Scene files (.json, .obj), folders (their manifest.json, else their *.json scenes and "
                  "subfolders' scene.json) and manifests (docs/batch.md)")
      ->required();
  cmd->add_option("-o,--output", o->outroot, "Output root: one folder per scene, and summary.csv/.json")->required();
  cmd->add_option("-j,--jobs", o->jobs, "Scenes solved at once, each in its own process")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--threads-per-job", o->threads_per_job, "Worker threads of each job (default: the cores / jobs)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--force", o->force, "Solve every scene again, even those whose inputs are unchanged");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line (one line per finished scene still goes to stdout)");
  cmd->add_flag("--render", o->render, "Render every view of every scene (where the manifest does not say)");
  cmd->add_flag("--plot", o->plot, "Draw every grid's isolux plan (grids/NAME.plan.png and .svg), as solve --plot");
  cmd->add_option("--memory-limit", o->memory_limit_gib,
                  "Resident memory each job may use, in GiB; a job over it is killed and its scene failed")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--timeout", o->timeout_s, "Seconds a job may run before it is stopped and failed")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--daylight", o->daylight,
                "Solve each scene as `lightwell daylight` does: under its own sky, the electric light off");
  cmd->add_option("--sky", o->sky,
                  "With daylight: the sky for every scene (overcast, uniform, clear, clear-turbid, moon-spencer, "
                  "cie-1…cie-15; the scene's sun, north and ground kept)");
  cmd->add_option("--sky-lx", o->sky_lx, "With daylight: the sky's unobstructed horizontal illuminance (lx)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--epw", o->epw,
                  "A year of climate-based daylight for every scene from this EnergyPlus weather file (implies "
                  "--daylight)");
  cmd->add_option("--blinds", o->blinds,
                  "With --epw: LM-83's operable blinds as a neutral screen of this transmittance (0…1)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("!--no-shared-fs", o->shared_fs,
                "Under MPI: the ranks do not share OUTROOT's file system; each solves into its node's temporary "
                "folder and sends the results to rank 0, which writes them");
  return [o] {
    const std::unique_ptr<Cluster> cluster = join_cluster();
    BatchRun run(*o, cluster.get());
    return run.run();
  };
}

}  // namespace lw::app
