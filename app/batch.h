// `lightwell batch`: the parts that do not run processes. Turning the command's arguments
// (scene files, folders, manifests) into jobs, resolving a job's scene (overrides applied,
// paths made absolute), hashing its inputs, reading a finished result back, and writing
// the summary. docs/batch.md describes the formats.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace lw::app::batch {

namespace fs = std::filesystem;

// One scene to solve: OUTROOT/<name>/ is its result.
struct Job {
  std::string name;
  fs::path scene;             // the scene file (.json or bare .obj), absolute
  nlohmann::json overrides = nlohmann::json::object();  // a JSON merge patch (RFC 7386) onto the scene
  std::optional<std::vector<std::string>> render;       // views to render; empty: all views
  std::string origin;         // where the job came from, for messages: "manifest.json: /scenes/2"
};

// Expands SCENES... into jobs, in argument order (folders sorted by name). A broken scene
// file, or a manifest's missing one, still becomes a job, which then fails on its own; an
// argument that does not exist, a broken manifest, a bad name or two jobs of one name
// throw InputError.
std::vector<Job> expand_inputs(const std::vector<std::string> &args, bool render_all);

// A file that a scene reads, and its content hash.
struct InputFile {
  fs::path path;             // absolute
  std::string relative;      // relative to the scene file's folder, as hashed
  std::string sha256;
  std::uintmax_t bytes = 0;
};

// A job made ready to run: the scene document that will be solved, and what it depends on.
struct Resolved {
  nlohmann::json scene;      // the scene with the overrides applied and geometry paths absolute
  std::string scene_name;    // the scene's own name (before the job's name replaced it)
  std::string scene_sha256;  // of the scene file's bytes
  std::vector<InputFile> files;  // geometry files and the MTL files their OBJs name
  std::vector<std::string> render_views;  // resolved view names
  std::string inputs_hash;   // of the scene file, the overrides, the render request and every file
};

// What each scene's child runs: `solve`, or `daylight` with its sky or a year of weather.
struct Command {
  std::string name = "solve";
  std::vector<std::string> options;  // after SCENE -o OUTDIR: "--sky", "overcast", "--epw", FILE, …
  std::vector<InputFile> files;      // files the options read (the weather file), hashed with the scene's
};

// Reads the scene file and everything it references. Throws InputError (a malformed
// scene, a missing geometry or MTL file, an override or view that does not fit). The inputs
// hash covers lightwell's version, and `command` unless it is a plain `solve`.
Resolved resolve(const Job &job, const Command &command = {});

// The figures of one grid, and of one scene, as the summary lists them.
struct GridFigures {
  std::string name;
  std::size_t points = 0;
  bool has_illuminance = true;  // false for an annual run, which has no single illuminance
  double e_avg_lx = 0, e_min_lx = 0, e_max_lx = 0, u0 = 0;
  // A daylight solve without sun or electric light: its daylight factors (%, and the share of
  // the grid at 2 % or more, 0…1).
  std::optional<double> df_mean_percent, df_median_percent, df_share_at_2_percent;
  // An annual run (IES LM-83): mean daylight autonomy, sDA and ASE, %.
  std::optional<double> mean_da_percent, sda_percent, ase_percent;
};

struct SceneOutcome {
  std::string name, scene, status = "pending";  // ok | failed | skipped (| pending, running)
  std::string error;
  bool has_figures = false;  // false for failures: no numbers
  std::size_t patches = 0;
  double time_s = 0, peak_memory_mib = 0;
  std::string method;
  long long iterations = 0;
  double residual = 0, energy_balance_error = 0;
  bool converged = false;
  bool annual = false;  // a year of daylight: no iterations, residual or energy balance
  std::vector<GridFigures> grids;
  std::string inputs_hash;
  // Under MPI (batch_ranks.cpp): the rank that solved the scene, or is solving it, and its
  // host; -1 for a batch on one machine.
  int rank = -1;
  std::string host;
  int dispatched = -1;  // under MPI: its place in the order rank 0 handed the scenes out (0: first)
};

// Fills the figures of `out` from a report.json document.
void read_report(const nlohmann::json &report, SceneOutcome &out);
// Its wall time and peak memory from DIR/timings.json; none (0) when the file is missing.
void read_timings(const fs::path &dir, SceneOutcome &out);

// Writes OUTROOT/summary.csv (one row per scene and grid) and summary.json, each atomically.
void write_summary(const fs::path &outroot, const std::vector<SceneOutcome> &scenes, const nlohmann::json &meta);

// The summary's CSV text (header and rows), shared with the tests' expectations.
std::string summary_csv(const std::vector<SceneOutcome> &scenes);

nlohmann::json read_json_file(const fs::path &path);  // throws InputError

}  // namespace lw::app::batch
