// Private to app/: a batch run (cmd_batch.cpp) and its child processes
// (batch_process.cpp): the options, a running child, and the run's state.
#pragma once

#include "batch.h"

#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace lw::app {

namespace batch_run {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace batch;

// The signal that asked the run to stop (0: none), set by the handler.
extern volatile sig_atomic_t g_stop_signal;

const char *signal_name(int sig);
std::string read_file(const fs::path &p);
// Removes ANSI escape sequences (the progress line's "\033[K") and collapses blanks.
std::string clean_progress(const std::string &s);
std::string format_seconds(double s);

struct BatchOptions {
  std::vector<std::string> inputs;
  std::string outroot;
  int jobs = 1;
  int threads_per_job = 0;  // 0: the cores shared out among the jobs
  bool force = false, quiet = false, render = false;
  bool plot = false;  // each solve draws its grids' isolux plans (solve --plot)
  double memory_limit_gib = 0;  // per job, resident memory (polled); 0: none
  double timeout_s = 0;         // per job; 0: none
  // `lightwell daylight` for every scene: its own sky, --sky's, or the year of --epw.
  bool daylight = false;
  std::string sky, epw;
  double sky_lx = 0;
  double blinds = -1;  // with --epw: the closed blinds' transmittance; < 0: none
  // Under MPI: whether every rank sees OUTROOT (each writes its scenes there), or the
  // results travel back to rank 0 as messages (--no-shared-fs).
  bool shared_fs = true;
};

class Cluster;

// Puts a finished result in place of OUTROOT/<name>, atomically: an exchange of the two
// folders where the file system can, else two renames.
void commit_result(const fs::path &tmp, const fs::path &final_dir);
// The solve_count of the next result in final_dir: one more than its inputs.json says, or 1.
int next_solve_count(const fs::path &final_dir);
std::string random_suffix();
std::string utc_now();
std::string self_executable();
// What the children run: `solve`, or `daylight` under --sky or through the year of --epw,
// checked here so that a bad sky or weather file fails the batch before anything is written.
Command child_command(const BatchOptions &o);

// A child solving one scene.
struct Running {
  std::size_t job = 0;
  pid_t pid = -1;
  fs::path tmp;
  int log_fd = -1;
  int pty = -1;             // the child's stderr, when its progress is shown
  std::string line, stage;  // the pty's current line, and its last progress text
  Clock::time_point start;
  Clock::time_point term_sent;
  bool term = false, killed = false, timed_out = false, interrupted = false;
  bool over_memory = false;  // killed for its resident memory (--memory-limit)
  double resident_gib = 0;   // the child's resident memory when it was last looked at
  Resolved resolved;
  std::vector<std::string> argv;    // the running child's command
  std::vector<std::string> solve_argv;
  std::size_t renders_done = 0;     // after the solve: one render child per view, in turn
  bool rendering = false;
};

class BatchRun {
public:
  // `cluster`: the ranks of an MPI job, or null for a batch on this machine alone.
  BatchRun(const BatchOptions &o, Cluster *cluster) : o_(o), cluster_(cluster) {}
  int run();

private:
  void begin();
  void report_unfinished_run() const;
  int finish();
  void install_signals();
  void restore_signals();
  void service_children(int wait_ms);
  void enforce_memory_limit();
  // An MPI batch (batch_ranks.cpp): rank 0 schedules the scenes, largest first, and writes
  // the summary; the other ranks solve them.
  int run_scheduler();
  int run_worker();
  void scheduler_received(int from, const std::string &bytes);
  void report_to_scheduler(std::size_t i, const std::string &line);

  void start_next();
  // Resolves job i and returns whether it must be solved; records it failed (a scene that
  // cannot be read) or skipped (up to date) otherwise.
  bool needs_solving(std::size_t i, Resolved &res);
  void launch(std::size_t i, Resolved res);
  void spawn(Running &r, const fs::path &log);
  void start_render(Running &r);
  void child_exited(std::unique_ptr<Running> r, int wait_status);
  void commit(Running &r);
  void fail(Running &r, const std::string &error, bool keep_log);
  void record(std::size_t i, const std::string &line);
  void read_pty(Running &r);
  void stop_children();
  void draw_progress(bool force);
  void clear_progress();
  void write_summary_now(bool complete);
  std::string failure_message(const Running &r, int wait_status) const;
  int threads_per_job() const;

  const BatchOptions &o_;
  fs::path outroot_;
  std::string exe_;
  Command command_;
  std::vector<Job> jobs_;
  std::vector<SceneOutcome> outcomes_;
  std::vector<std::unique_ptr<Running>> running_;
  std::size_t next_ = 0;
  bool show_progress_ = false, progress_drawn_ = false;
  Clock::time_point started_, last_draw_;
  std::vector<double> solve_seconds_;  // wall time of the scenes solved in this run
  std::string started_utc_;
  int lock_fd_ = -1;
  struct sigaction old_actions_[5] = {};
  Cluster *cluster_ = nullptr;
  bool worker_ = false;             // a rank other than 0: reports to rank 0, writes no summary
  bool quit_ = false;               // a worker told by rank 0 that the batch is over
  std::size_t in_flight_ = 0;       // rank 0: scenes sent to the workers and not yet reported
  nlohmann::json cluster_meta_;     // rank 0: the ranks and hosts, for the summary
};

}  // namespace batch_run

}  // namespace lw::app
