// `lightwell batch` under mpirun or srun (batch_cluster.h). Rank 0 resolves every scene,
// skips those whose result is up to date, estimates the others' patch counts and hands
// them out largest first, one at a time, to whichever worker has a free lane (--jobs per
// rank). A worker solves its scene as the batch on one machine does, in a child process of
// its own, so that a crash, an abort or a blown memory limit fails that scene and not the
// rank, and commits the result to OUTROOT/<name> atomically. Without a shared file system
// (--no-shared-fs) it solves into its node's temporary folder instead and sends the result's
// files to rank 0, which commits them. Rank 0 alone writes the summary, with each scene's
// rank and host; a scene being solved when the job died is listed "running", and solved
// again by the next run with the same arguments, as is everything else that has no result.
#include "batch_cluster.h"
#include "batch_run.h"

#include "lightwell/meshing.h"
#include "lightwell/scene.h"

#include <nlohmann/json.hpp>

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <deque>
#include <fstream>
#include <map>

namespace lw::app::batch_run {

using nlohmann::json;

namespace {

enum Tag : int { kHello = 1, kJob = 2, kDone = 3, kStop = 4, kQuit = 5 };

// How long rank 0 waits, after a stop request, for the workers to report their scenes
// (their children get SIGTERM, then SIGKILL after 5 s), and a stopped worker for rank 0.
constexpr auto kStopWait = std::chrono::seconds(30);

std::string dump(const json &j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json to_json(const InputFile &f) {
  return {{"path", f.path.string()}, {"relative", f.relative}, {"sha256", f.sha256}, {"bytes", f.bytes}};
}

json to_json(const Resolved &r) {
  json files = json::array();
  for (const auto &f : r.files) files.push_back(to_json(f));
  return {{"scene", r.scene},     {"scene_name", r.scene_name},     {"scene_sha256", r.scene_sha256},
          {"files", files},       {"render_views", r.render_views}, {"inputs_hash", r.inputs_hash}};
}

Resolved resolved_from(const json &j) {
  Resolved r;
  r.scene = j.at("scene");
  r.scene_name = j.at("scene_name").get<std::string>();
  r.scene_sha256 = j.at("scene_sha256").get<std::string>();
  for (const auto &f : j.at("files")) {
    InputFile x;
    x.path = f.at("path").get<std::string>();
    x.relative = f.at("relative").get<std::string>();
    x.sha256 = f.at("sha256").get<std::string>();
    x.bytes = f.at("bytes").get<std::uintmax_t>();
    r.files.push_back(x);
  }
  r.render_views = j.at("render_views").get<std::vector<std::string>>();
  r.inputs_hash = j.at("inputs_hash").get<std::string>();
  return r;
}

// A message: a JSON header, a NUL, then the bytes of the files that the header lists.
std::string message(const json &header, const std::string &blob = {}) { return dump(header) + '\0' + blob; }

json header_of(const std::string &m, std::string_view *blob) {
  const auto nul = m.find('\0');
  if (blob) *blob = nul == std::string::npos ? std::string_view() : std::string_view(m).substr(nul + 1);
  return json::parse(m.substr(0, nul));
}

// Every file under `dir`, by its path relative to `base`, appended to `blob`.
void pack(const fs::path &dir, const fs::path &base, json &files, std::string &blob) {
  std::vector<fs::path> paths;
  for (const auto &e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  for (const auto &p : paths) {
    const std::string bytes = read_file(p);
    files.push_back({{"path", p.lexically_relative(base).string()}, {"bytes", bytes.size()}});
    blob += bytes;
  }
}

// The files of a message, written under `base`.
void unpack(const json &files, std::string_view blob, const fs::path &base) {
  std::size_t at = 0;
  for (const auto &f : files) {
    const fs::path rel = f.at("path").get<std::string>();
    const std::size_t n = f.at("bytes").get<std::size_t>();
    if (rel.is_absolute() || rel.lexically_normal().string().rfind("..", 0) == 0 || at + n > blob.size())
      throw std::runtime_error("a worker sent a malformed result (" + rel.string() + ")");
    const fs::path p = base / rel;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out.write(blob.data() + at, std::streamsize(n));
    if (!out) throw std::runtime_error("cannot write " + p.string());
    at += n;
  }
}

// The patches a resolved scene would make (estimate_patches), by its geometry, meshing and
// materials: variants that change only the lights or the solver share one estimate.
class PatchEstimates {
public:
  explicit PatchEstimates(fs::path scratch) : scratch_(std::move(scratch)) {}
  double operator()(const Resolved &r) {
    json key = json::array();
    for (const char *k : {"geometry", "meshing", "materials", "surfaces", "up", "units"})
      key.push_back(r.scene.contains(k) ? r.scene[k] : json());
    for (const auto &f : r.files) key.push_back(f.sha256);
    const std::string k = dump(key);
    const auto it = cache_.find(k);
    if (it != cache_.end()) return it->second;
    double n = 0;
    const fs::path file = scratch_ / (".estimate.tmp-" + random_suffix() + ".json");
    try {
      write_file_atomic(file.string(), dump(r.scene));
      n = estimate_patches(load_scene(file));
    } catch (const std::exception &) {
      n = 0;  // the worker's solve will say what is wrong with it
    }
    std::error_code ec;
    fs::remove(file, ec);
    return cache_[k] = n;
  }

private:
  fs::path scratch_;
  std::map<std::string, double> cache_;
};

}  // namespace

int BatchRun::run_scheduler() {
  begin();
  const int size = cluster_->size();
  struct Worker {
    std::string host;
    std::size_t lanes = 0, busy = 0;
  };
  std::vector<Worker> workers(static_cast<std::size_t>(size));
  cluster_meta_ = {{"ranks", size}, {"shared_file_system", o_.shared_fs}, {"workers", json::array()}};
  write_summary_now(false);

  // The scenes to solve, largest first (ties in the order given).
  std::map<std::size_t, Resolved> todo;
  std::vector<std::pair<double, std::size_t>> order;
  PatchEstimates estimate(outroot_);
  for (std::size_t i = 0; i < jobs_.size() && !g_stop_signal; ++i) {
    Resolved res;
    if (!needs_solving(i, res)) continue;
    order.push_back({estimate(res), i});
    todo[i] = std::move(res);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto &a, const auto &b) { return a.first > b.first; });

  std::size_t next = 0;
  bool stop_sent = false;
  Clock::time_point stop_deadline;
  while (true) {
    int from = 0, tag = 0;
    std::string bytes;
    while (cluster_->receive(from, tag, bytes)) {
      Worker &w = workers[std::size_t(from)];
      if (tag == kHello) {
        const json h = header_of(bytes, nullptr);
        w.host = h.at("host").get<std::string>();
        w.lanes = h.at("lanes").get<std::size_t>();
        cluster_meta_["workers"].push_back({{"rank", from}, {"host", w.host}, {"lanes", w.lanes}});
      } else if (tag == kDone) {
        --w.busy;
        --in_flight_;
        scheduler_received(from, bytes);
      }
    }
    if (!g_stop_signal) {
      for (int r = 1; r < size; ++r)
        for (Worker &w = workers[std::size_t(r)]; w.busy < w.lanes && next < order.size(); ++w.busy) {
          const std::size_t i = order[next++].second;
          cluster_->send(r, kJob, message({{"job", i}, {"resolved", to_json(todo.at(i))}}));
          todo.erase(i);
          ++in_flight_;
          SceneOutcome &out = outcomes_[i];
          out.status = "running";
          out.rank = r;
          out.host = w.host;
          out.dispatched = int(next - 1);
          write_summary_now(false);
        }
    } else if (!stop_sent) {
      for (int r = 1; r < size; ++r) cluster_->send(r, kStop, message(json::object()));
      stop_sent = true;
      stop_deadline = Clock::now() + kStopWait;
    }
    if (in_flight_ == 0 && (next >= order.size() || g_stop_signal)) break;
    if (stop_sent && Clock::now() > stop_deadline) break;
    service_children(20);  // none of its own: waits for a signal, or 20 ms
    draw_progress(false);
  }
  for (int r = 1; r < size; ++r) cluster_->send(r, kQuit, message(json::object()));
  return finish();
}

// Rank 0: a worker's report on scene i, recorded as if solved here.
void BatchRun::scheduler_received(int from, const std::string &bytes) {
  std::string_view blob;
  const json m = header_of(bytes, &blob);
  const std::size_t i = m.at("job").get<std::size_t>();
  const Job &job = jobs_.at(i);
  SceneOutcome &out = outcomes_[i];
  // The scene and where it was solved; the rest comes from the report.
  auto where = [&] {
    SceneOutcome o;
    o.name = out.name;
    o.scene = out.scene;
    o.rank = out.rank;
    o.host = out.host;
    o.dispatched = out.dispatched;
    return o;
  };
  SceneOutcome fresh = where();
  fresh.inputs_hash = m.at("inputs_hash").get<std::string>();
  fresh.status = m.at("status").get<std::string>();
  fresh.error = m.value("error", "");
  std::string line = m.value("line", "");
  const fs::path final_dir = outroot_ / job.name;
  std::error_code ec;
  try {
    if (fresh.status == "ok") {
      json report = m.at("report");
      if (!o_.shared_fs) {
        // The worker's result, committed here as it would have been there.
        const fs::path tmp = outroot_ / (job.name + ".tmp-" + random_suffix());
        fs::create_directory(tmp);
        unpack(m.at("files"), blob, tmp);
        report["scene"]["file"] = (final_dir / "scene.resolved.json").string();
        write_file_atomic((tmp / "report.json").string(), report.dump(2) + "\n");
        json inputs = read_json_file(tmp / "inputs.json");
        inputs["solve_count"] = next_solve_count(final_dir);
        write_file_atomic((tmp / "inputs.json").string(), inputs.dump(2) + "\n");
        commit_result(tmp, final_dir);
        fs::remove(outroot_ / (job.name + ".failed.log"), ec);
      }
      read_report(report, fresh);
      if (m.contains("timings")) {
        fresh.time_s = m["timings"].value("total_seconds", 0.0);
        fresh.peak_memory_mib = m["timings"].value("peak_memory_mib", 0.0);
      }
      solve_seconds_.push_back(fresh.time_s);
    } else if (!o_.shared_fs && m.contains("files")) {
      unpack(m.at("files"), blob, outroot_);  // its <name>.failed.log
    }
  } catch (const std::exception &e) {
    fresh = where();
    fresh.status = "failed";
    fresh.error = std::string("solved on rank ") + std::to_string(from) + ", but its result could not be written here: " + e.what();
    line = fresh.error;
  }
  out = fresh;
  record(i, line);
}

int BatchRun::run_worker() {
  worker_ = true;
  started_ = Clock::now();
  command_ = child_command(o_);
  jobs_ = expand_inputs(o_.inputs, o_.render);
  fs::path staging;
  if (o_.shared_fs) {
    outroot_ = fs::absolute(o_.outroot).lexically_normal();
  } else {
    staging = fs::temp_directory_path() /
              ("lightwell-batch-rank" + std::to_string(cluster_->rank()) + "-" + random_suffix());
    fs::create_directories(staging);
    outroot_ = staging;
  }
  exe_ = self_executable();
  outcomes_.resize(jobs_.size());
  for (std::size_t i = 0; i < jobs_.size(); ++i) {
    outcomes_[i].name = jobs_[i].name;
    outcomes_[i].scene = jobs_[i].scene.string();
  }
  show_progress_ = false;  // rank 0 shows the batch's progress
  install_signals();
  cluster_->send(0, kHello, message({{"host", cluster_->host()}, {"lanes", o_.jobs}}));

  std::deque<std::pair<std::size_t, Resolved>> queue;
  Clock::time_point stopped{};
  while (true) {
    int from = 0, tag = 0;
    std::string bytes;
    while (cluster_->receive(from, tag, bytes)) {
      if (tag == kJob) {
        const json m = header_of(bytes, nullptr);
        queue.emplace_back(m.at("job").get<std::size_t>(), resolved_from(m.at("resolved")));
      } else if (tag == kStop && !g_stop_signal) {
        g_stop_signal = SIGTERM;
      } else if (tag == kQuit) {
        quit_ = true;
      }
    }
    while (!g_stop_signal && running_.size() < std::size_t(o_.jobs) && !queue.empty()) {
      auto [i, res] = std::move(queue.front());
      queue.pop_front();
      outcomes_[i].inputs_hash = res.inputs_hash;
      try {
        launch(i, std::move(res));
      } catch (const std::exception &e) {
        outcomes_[i].status = "failed";
        outcomes_[i].error = std::string("cannot start the solve: ") + e.what();
        record(i, outcomes_[i].error);
      }
    }
    if (g_stop_signal)
      for (; !queue.empty(); queue.pop_front()) {
        const std::size_t i = queue.front().first;
        outcomes_[i].status = "failed";
        outcomes_[i].inputs_hash = queue.front().second.inputs_hash;
        outcomes_[i].error = std::string("not started: the batch was interrupted by ") + signal_name(g_stop_signal);
        record(i, outcomes_[i].error);
      }
    if (running_.empty() && quit_) break;
    if (running_.empty() && g_stop_signal) {
      // Rank 0 says when the batch is over; if it is gone, do not wait for ever.
      if (stopped == Clock::time_point{}) stopped = Clock::now();
      if (Clock::now() - stopped > kStopWait) break;
    }
    service_children(20);
  }
  restore_signals();
  std::error_code ec;
  if (!staging.empty()) fs::remove_all(staging, ec);
  // Rank 0's exit status is the batch's. A worker that exits non-zero makes mpirun end the
  // job, perhaps before rank 0 has written the summary; what went wrong here, rank 0 knows.
  return 0;
}

// A worker: scene i is done (solved, failed or interrupted); rank 0 records it.
void BatchRun::report_to_scheduler(std::size_t i, const std::string &line) {
  if (quit_) return;  // rank 0 has written the summary and no longer listens
  const SceneOutcome &out = outcomes_[i];
  const std::string &name = jobs_[i].name;
  json m = {{"job", i}, {"status", out.status}, {"error", out.error}, {"line", line}, {"inputs_hash", out.inputs_hash}};
  std::string blob;
  std::error_code ec;
  try {
    if (out.status == "ok") {
      m["report"] = read_json_file(outroot_ / name / "report.json");
      SceneOutcome t;
      read_timings(outroot_ / name, t);
      m["timings"] = {{"total_seconds", t.time_s}, {"peak_memory_mib", t.peak_memory_mib}};
      if (!o_.shared_fs) {
        json files = json::array();
        pack(outroot_ / name, outroot_ / name, files, blob);
        m["files"] = files;
      }
    } else if (!o_.shared_fs && fs::exists(outroot_ / (name + ".failed.log"), ec)) {
      const std::string log = read_file(outroot_ / (name + ".failed.log"));
      m["files"] = json::array({{{"path", name + ".failed.log"}, {"bytes", log.size()}}});
      blob = log;
    }
  } catch (const std::exception &e) {
    m["status"] = "failed";
    m["error"] = m["line"] = std::string("solved, but its result could not be sent to rank 0: ") + e.what();
    m.erase("report");
    m.erase("timings");
    m.erase("files");
    blob.clear();
  }
  cluster_->send(0, kDone, message(m, blob));
  if (!o_.shared_fs) {
    fs::remove_all(outroot_ / name, ec);
    fs::remove(outroot_ / (name + ".failed.log"), ec);
  }
}

}  // namespace lw::app::batch_run
