// A batch run's child processes (batch_run.h): starting one on a pseudo-terminal, reading
// its progress, and saying why it failed.
#include "batch_run.h"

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
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

namespace lw::app::batch_run {

const char *signal_name(int sig) {
  switch (sig) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    case SIGHUP: return "SIGHUP";
    case SIGKILL: return "SIGKILL";
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGXCPU: return "SIGXCPU";
  }
  return "a signal";
}

// Removes ANSI escape sequences (the progress line's "\033[K") and collapses blanks.
std::string clean_progress(const std::string &s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\033') {
      if (i + 1 < s.size() && s[i + 1] == '[') {
        i += 2;
        while (i < s.size() && !std::isalpha(static_cast<unsigned char>(s[i]))) ++i;
      }
      continue;
    }
    const bool blank = std::isspace(static_cast<unsigned char>(s[i]));
    if (blank && (out.empty() || out.back() == ' ')) continue;
    out += blank ? ' ' : s[i];
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// Starts r.argv as a child of its own, its output appended to `log`.
void BatchRun::spawn(Running &r, const fs::path &log) {
  r.log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (r.log_fd < 0) throw std::runtime_error("cannot create " + log.string());
  int slave = -1;
  if (show_progress_) {
    // The child's stderr is a pseudo-terminal, so that it draws its progress (stage,
    // percentage, ETA), which this loop reads and shows beside the batch's own.
    r.pty = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    char name[128];
    if (r.pty >= 0 && grantpt(r.pty) == 0 && unlockpt(r.pty) == 0 && ptsname_r(r.pty, name, sizeof name) == 0)
      slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave >= 0) {
      termios t{};
      if (tcgetattr(slave, &t) == 0) {
        cfmakeraw(&t);  // no "\n" to "\r\n", so that lines arrive as written
        tcsetattr(slave, TCSANOW, &t);
      }
      fcntl(r.pty, F_SETFL, fcntl(r.pty, F_GETFL) | O_NONBLOCK);
    } else if (r.pty >= 0) {
      ::close(r.pty);
      r.pty = -1;
    }
  }
  std::vector<char *> argv;
  for (auto &a : r.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const int log_fd = r.log_fd;

  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {slave, devnull, r.pty, r.log_fd})
      if (fd >= 0) ::close(fd);
    r.pty = r.log_fd = -1;
    throw std::runtime_error(std::string("fork: ") + std::strerror(e));
  }
  if (pid == 0) {
    // The child: its own process group (a terminal's ^C goes to the batch, which decides),
    // killed if the batch dies, signals back to their defaults.
    ::setpgid(0, 0);
#ifdef __linux__
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) _exit(127);
#endif
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGCHLD, SIGPIPE}) sigaction(sig, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(log_fd, 1);
    ::dup2(slave >= 0 ? slave : log_fd, 2);
    ::execv(argv[0], argv.data());
    const char msg[] = "lightwell: error: cannot run the lightwell executable\n";
    if (::write(2, msg, sizeof msg - 1) < 0) _exit(127);
    _exit(127);
  }
  ::setpgid(pid, pid);  // also here, so that a signal right after fork finds the group
  if (slave >= 0) ::close(slave);
  if (devnull >= 0) ::close(devnull);
  r.pid = pid;
  r.line.clear();
  r.stage.clear();
}

void BatchRun::read_pty(Running &r) {
  if (r.pty < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(r.pty, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0 || errno != EAGAIN) {  // EIO: the child has closed its end
        if (!r.line.empty() && r.log_fd >= 0) {
          const std::string l = clean_progress(r.line) + "\n";
          if (::write(r.log_fd, l.data(), l.size()) < 0) {
          }
        }
        r.line.clear();
        ::close(r.pty);
        r.pty = -1;
      }
      return;
    }
    // Progress redraws start with '\r'; finished lines (final progress lines, warnings and
    // errors) end with '\n' and go to the log.
    for (ssize_t k = 0; k < n; ++k) {
      const char c = buf[k];
      if (c == '\r' || c == '\n') {
        const std::string l = clean_progress(r.line);
        if (!l.empty()) r.stage = l;
        if (c == '\n' && r.log_fd >= 0) {
          const std::string w = l + "\n";
          if (::write(r.log_fd, w.data(), w.size()) < 0) {
          }
        }
        r.line.clear();
      } else {
        r.line += c;
      }
    }
    if (!r.line.empty()) {
      const std::string l = clean_progress(r.line);
      if (!l.empty()) r.stage = l;
    }
  }
}

std::string BatchRun::failure_message(const Running &r, int st) const {
  const Job &job = jobs_[r.job];
  if (r.interrupted)
    return std::string("interrupted by ") + signal_name(g_stop_signal) + " before it finished (solved again next time)";
  if (r.timed_out) return "timed out after " + format_seconds(o_.timeout_s) + " (--timeout)";
  if (r.over_memory) {
    // Rounded up to the hundredth: the figure is over the limit, and a child killed 4 KiB past
    // 0.5 GiB would otherwise read "0.50 GiB resident, over --memory-limit 0.5 GiB".
    const double shown_gib = std::ceil(r.resident_gib * 100) / 100;
    char buf[160];
    std::snprintf(buf, sizeof buf, "used more than its memory limit: %.2f GiB resident, over --memory-limit %g GiB",
                  shown_gib, o_.memory_limit_gib);
    return std::string(r.rendering ? "render of view \"" + r.resolved.render_views[r.renders_done] + "\": " : "") + buf;
  }
  const std::string log = read_file(r.tmp / (r.rendering ? "render.log" : "solve.log"));
  std::string error, last;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (!clean_progress(line).empty()) last = clean_progress(line);
    static const std::string tag = "lightwell: error: ";
    if (line.compare(0, tag.size(), tag) == 0) error = line.substr(tag.size());
  }
  std::string msg;
  if (WIFSIGNALED(st)) {
    const int sig = WTERMSIG(st);
    msg = std::string(r.rendering ? "the render" : "the solve") + " was killed by signal " + std::to_string(sig) + " (" + signal_name(sig) +
          (sig == SIGKILL   ? ": out of memory, or killed from outside"
           : sig == SIGSEGV ? ": a crash"
           : sig == SIGABRT ? ": an abort"
                            : "") +
          ")";
    if (!error.empty()) msg += ": " + error;
  } else if (!error.empty()) {
    msg = error;
  } else {
    msg = std::string(r.rendering ? "the render" : "the solve") + " exited with status " + std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) +
          (last.empty() ? std::string() : ": " + last);
  }
  if (r.rendering) msg = "render of view \"" + r.resolved.render_views[r.renders_done] + "\": " + msg;
  // Messages about the resolved scene name the scene the user wrote.
  const std::string resolved = (r.tmp / "scene.resolved.json").string();
  const std::string named = job.scene.string() + (job.overrides.empty() ? "" : " (with its overrides)");
  for (std::size_t at; (at = msg.find(resolved)) != std::string::npos;) msg.replace(at, resolved.size(), named);
  return msg;
}

// --memory-limit: each child's resident memory (/proc/PID/statm), looked at every pass of
// the loop (10 times a second while a limit is set). A child over it is killed, and its
// scene fails with the figure. Resident, not virtual: Embree and TBB reserve address space
// that they never touch (a 210 MiB solve of the Cornell Box holds 742 MiB of it).
void BatchRun::enforce_memory_limit() {
  if (o_.memory_limit_gib <= 0) return;
  static const double page_gib = double(::sysconf(_SC_PAGESIZE)) / 1073741824.0;
  for (auto &r : running_) {
    if (r->killed) continue;
    std::ifstream statm("/proc/" + std::to_string(r->pid) + "/statm");
    double size = 0, resident = 0;
    if (!(statm >> size >> resident)) continue;  // it has just exited
    r->resident_gib = resident * page_gib;
    if (r->resident_gib > o_.memory_limit_gib) {
      r->over_memory = true;
      ::kill(-r->pid, SIGKILL);
      r->killed = true;
    }
  }
}

}  // namespace lw::app::batch_run
