// `lightwell batch`: jobs from arguments, resolved scenes, input hashes, summaries.
#include "batch.h"
#include "sha256.h"

#include "lightwell/meshing.h"
#include "lightwell/scene.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <set>
#include <sstream>

namespace lw::app::batch {

using nlohmann::json;

namespace {

// What a manifest's "overrides" may change: the scene's own top-level fields, except its
// geometry (whose paths are relative to the scene file, not to the manifest).
const char *const kOverridable[] = {"materials", "solver", "meshing", "lights", "grids", "views", "comment"};
// Names that would collide with the batch's own files in OUTROOT.
const char *const kReserved[] = {"summary.csv", "summary.json"};

std::string read_text(const fs::path &path, const char *what) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec))
    throw InputError(path.string(), "", std::string("cannot open ") + what + " (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}


json parse_json(const std::string &text, const std::string &file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error &e) {
    std::string msg = e.what();
    const auto colon = msg.find(": ", msg.find("parse error"));
    throw InputError(file, text_position(text, e.byte > 0 ? e.byte - 1 : 0),
                     "malformed JSON: " + (colon == std::string::npos ? msg : msg.substr(colon + 2)));
  } catch (const json::exception &e) {
    throw InputError(file, "", std::string("malformed JSON: ") + e.what());
  }
}

std::string lower_ext(const fs::path &p) {
  std::string ext = p.extension().string();
  for (auto &c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// A scene's default job name: the folder's name for DIR/scene.json, else the file's stem.
std::string default_name(const fs::path &scene) {
  std::string n = scene.filename() == "scene.json" && scene.has_parent_path() && !scene.parent_path().filename().empty()
                      ? scene.parent_path().filename().string()
                      : scene.stem().string();
  for (auto &c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  while (!n.empty() && n[0] == '.') n.erase(0, 1);
  return n.empty() ? "scene" : n;
}

// Empty if `name` can name a result folder, else why not.
std::string bad_name(const std::string &name) {
  if (name.empty()) return "a name cannot be empty";
  if (name.size() > 120) return "a name can have at most 120 characters";
  if (!std::isalnum(static_cast<unsigned char>(name[0]))) return "a name must start with a letter or digit";
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
      return "a name may hold only letters, digits, '-', '_' and '.'";
  if (name.find(".tmp-") != std::string::npos) return "\".tmp-\" is reserved for unfinished results";
  if (name.size() >= 11 && name.compare(name.size() - 11, 11, ".failed.log") == 0)
    return "\".failed.log\" is reserved for failure logs";
  for (const char *r : kReserved)
    if (name == r) return "\"" + name + "\" is the batch's own file";
  return "";
}

void expect_keys(const json &j, std::initializer_list<const char *> known, const std::string &file,
                 const std::string &path) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::none_of(known.begin(), known.end(), [&](const char *k) { return it.key() == k; }))
      throw InputError(file, path + "/" + it.key(), "unknown field \"" + it.key() + "\"");
}

json check_overrides(const json &o, const std::string &file, const std::string &path) {
  if (!o.is_object()) throw InputError(file, path, "expected an object of overrides (a JSON merge patch)");
  for (auto it = o.begin(); it != o.end(); ++it)
    if (std::none_of(std::begin(kOverridable), std::end(kOverridable), [&](const char *k) { return it.key() == k; }))
      throw InputError(file, path + "/" + it.key(),
                       "\"" + it.key() +
                           "\" cannot be overridden (materials, solver, meshing, lights, grids, views, comment)");
  return o;
}

std::optional<std::vector<std::string>> read_render(const json &r, const std::string &file, const std::string &path) {
  if (r.is_boolean()) return r.get<bool>() ? std::optional<std::vector<std::string>>(std::vector<std::string>{})
                                           : std::nullopt;
  if (r.is_array()) {
    std::vector<std::string> v;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!r[i].is_string()) throw InputError(file, path + "/" + std::to_string(i), "expected a view name");
      v.push_back(r[i].get<std::string>());
    }
    if (v.empty()) throw InputError(file, path, "an empty list renders nothing: use false, or true for every view");
    return v;
  }
  throw InputError(file, path, "expected true (every view), false, or a list of view names");
}

void expand_manifest(const fs::path &file, const json &m, bool render_all, std::vector<Job> &jobs) {
  const std::string f = file.string();
  if (!m.is_object() || !m.contains("scenes"))
    throw InputError(f, "", "a batch manifest is an object with a \"scenes\" list");
  expect_keys(m, {"scenes", "overrides", "render", "comment"}, f, "");
  const json common = m.contains("overrides") ? check_overrides(m["overrides"], f, "/overrides") : json::object();
  std::optional<std::vector<std::string>> common_render;
  if (m.contains("render")) common_render = read_render(m["render"], f, "/render");
  const json &scenes = m["scenes"];
  if (!scenes.is_array() || scenes.empty()) throw InputError(f, "/scenes", "expected a non-empty list of scenes");
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const std::string at = "/scenes/" + std::to_string(i);
    const json &e = scenes[i];
    Job job;
    job.origin = f + ": " + at;
    std::string scene;
    if (e.is_string()) {
      scene = e.get<std::string>();
    } else if (e.is_object()) {
      expect_keys(e, {"name", "scene", "overrides", "render", "comment"}, f, at);
      if (!e.contains("scene") || !e["scene"].is_string())
        throw InputError(f, at + "/scene", "expected the scene file's path (relative to the manifest)");
      scene = e["scene"].get<std::string>();
      if (e.contains("name")) {
        if (!e["name"].is_string()) throw InputError(f, at + "/name", "expected a string");
        job.name = e["name"].get<std::string>();
        if (const std::string why = bad_name(job.name); !why.empty()) throw InputError(f, at + "/name", why);
      }
    } else {
      throw InputError(f, at, "expected a scene file's path or an object {\"name\", \"scene\", \"overrides\"}");
    }
    const fs::path rel(scene);
    job.scene = (rel.is_absolute() ? rel : file.parent_path() / rel).lexically_normal();
    if (job.name.empty()) job.name = default_name(job.scene);
    job.overrides = common;
    if (e.is_object() && e.contains("overrides"))
      job.overrides.merge_patch(check_overrides(e["overrides"], f, at + "/overrides"));
    job.render = common_render;
    if (e.is_object() && e.contains("render")) job.render = read_render(e["render"], f, at + "/render");
    if (!job.render && render_all) job.render = std::vector<std::string>{};
    jobs.push_back(std::move(job));
  }
}

Job scene_job(const fs::path &scene, const std::string &origin, bool render_all) {
  Job job;
  job.scene = scene;
  job.name = default_name(scene);
  job.origin = origin;
  if (render_all) job.render = std::vector<std::string>{};
  return job;
}

// A JSON file is a manifest if it is an object with "scenes", or named manifest.json.
// Returns the parsed manifest, or nothing for a scene (broken scenes included).
std::optional<json> as_manifest(const fs::path &file) {
  std::string text;
  try {
    text = read_text(file, "file");
  } catch (const InputError &) {
    return std::nullopt;  // a scene that cannot be read: it fails as a job
  }
  if (file.filename() == "manifest.json") return parse_json(text, file.string());
  try {
    json j = json::parse(text);
    if (j.is_object() && j.contains("scenes") && !j.contains("geometry")) return j;
  } catch (const json::exception &) {
  }
  return std::nullopt;
}

bool is_scene_json(const fs::path &file) {
  try {
    const json j = json::parse(read_text(file, "file"));
    return j.is_object() && j.contains("geometry");
  } catch (const std::exception &) {
    return true;  // a broken scene is still a scene: it fails, and the summary says why
  }
}

}  // namespace

json read_json_file(const fs::path &path) { return parse_json(read_text(path, "file"), path.string()); }

std::vector<Job> expand_inputs(const std::vector<std::string> &args, bool render_all) {
  std::vector<Job> jobs;
  for (const std::string &arg : args) {
    const fs::path p = fs::absolute(arg).lexically_normal();
    std::error_code ec;
    // A path on the command line that does not exist is a typo: nothing is solved. (A
    // manifest's missing scene is a job that fails.)
    if (!fs::exists(p, ec)) throw InputError(arg, "", "no such file or folder");
    if (fs::is_directory(p, ec)) {
      if (fs::is_regular_file(p / "manifest.json", ec)) {
        expand_manifest(p / "manifest.json", read_json_file(p / "manifest.json"), render_all, jobs);
        continue;
      }
      std::vector<fs::path> found;
      for (const auto &e : fs::directory_iterator(p)) {
        if (e.is_regular_file() && lower_ext(e.path()) == ".json" && is_scene_json(e.path())) found.push_back(e.path());
        else if (e.is_directory() && fs::is_regular_file(e.path() / "scene.json", ec))
          found.push_back(e.path() / "scene.json");
      }
      if (found.empty())
        throw InputError(p.string(), "",
                         "no scenes in this folder (a manifest.json, *.json scenes, or subfolders with a scene.json)");
      std::sort(found.begin(), found.end());
      for (const auto &s : found) jobs.push_back(scene_job(s, p.string(), render_all));
      continue;
    }
    const std::string ext = lower_ext(p);
    if (ext == ".json") {
      if (auto m = as_manifest(p)) expand_manifest(p, *m, render_all, jobs);
      else jobs.push_back(scene_job(p, arg, render_all));
    } else if (ext == ".obj") {
      jobs.push_back(scene_job(p, arg, render_all));
    } else {
      throw InputError(arg, "", "not a scene (.json, .obj), a manifest or a folder");
    }
  }
  std::map<std::string, const Job *> by_name;
  for (const Job &j : jobs) {
    auto [it, fresh] = by_name.emplace(j.name, &j);
    if (!fresh)
      throw InputError(j.origin, "", "two scenes are named \"" + j.name + "\" (the other: " + it->second->origin +
                                         "); give them distinct names in a manifest");
  }
  return jobs;
}

Resolved resolve(const Job &job, const Command &command) {
  Resolved r;
  const std::string file = job.scene.string();
  const std::string text = read_text(job.scene, "scene file");
  r.scene_sha256 = sha256_hex(text);
  json doc;
  const bool obj = lower_ext(job.scene) == ".obj";
  if (obj) {
    // A bare OBJ scene is the same as a JSON scene holding only that geometry.
    doc = {{"geometry", json::array({{{"file", job.scene.filename().string()}}})}};
    r.scene_name = job.scene.stem().string();
  } else {
    doc = parse_json(text, file);
    if (!doc.is_object()) throw InputError(file, "/", "a scene file must hold a JSON object");
    if (doc.contains("scenes") && !doc.contains("geometry"))
      throw InputError(file, "", "this is a batch manifest, not a scene");
    r.scene_name = doc.contains("name") && doc["name"].is_string() ? doc["name"].get<std::string>()
                                                                   : job.scene.stem().string();
  }
  doc.merge_patch(job.overrides);

  // Every file the scene reads, and the geometry paths made absolute, so that the resolved
  // scene can be solved from anywhere.
  const fs::path dir = job.scene.parent_path();
  std::set<fs::path> seen;
  auto add_file = [&](const fs::path &p) {
    if (!seen.insert(p).second) return;
    InputFile f;
    f.path = p;
    f.relative = p.lexically_relative(dir).generic_string();
    const std::string content = read_text(p, "file");
    f.sha256 = sha256_hex(content);
    f.bytes = content.size();
    r.files.push_back(f);
  };
  // The file named by `value` (at JSON path `where`), relative to the scene: an input, named
  // by its absolute path in the resolved scene.
  auto resolve_input = [&](json &value, const std::string &where, const char *what) {
    const fs::path rel = value.get<std::string>();
    const fs::path p = (rel.is_absolute() ? rel : dir / rel).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      throw InputError(file, where,
                       "cannot open " + std::string(what) + " file \"" + p.string() + "\" (missing or not a file)");
    add_file(p);
    value = fs::absolute(p).string();
    return p;
  };
  if (!doc.contains("geometry") || !doc["geometry"].is_array() || doc["geometry"].empty())
    throw InputError(file, "/geometry", "expected a non-empty array of geometry files");
  for (std::size_t i = 0; i < doc["geometry"].size(); ++i) {
    json &g = doc["geometry"][i];
    if (!g.is_object() || !g.contains("file") || !g["file"].is_string()) continue;  // the solve says what is wrong
    const fs::path p = resolve_input(g["file"], "/geometry/" + std::to_string(i) + "/file", "geometry");
    std::error_code ec;
    if (lower_ext(p) != ".obj") continue;
    // The MTL files an OBJ names (mtllib, relative to the OBJ's folder) are inputs too.
    std::ifstream in(p);
    std::string line;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
      std::istringstream ls(line);
      std::string kw;
      if (!(ls >> kw) || kw != "mtllib") continue;
      for (std::string t; ls >> t;) {
        const fs::path mtl = (p.parent_path() / t).lexically_normal();
        if (!fs::is_regular_file(mtl, ec))
          throw InputError(p.string(), "line " + std::to_string(n),
                           "material library \"" + t + "\" not found next to the OBJ");
        add_file(mtl);
      }
    }
  }
  // Luminaires' photometry files (relative to the scene), and an IES file's TILT file
  // (relative to it), are inputs too.
  if (doc.contains("lights") && doc["lights"].is_array())
    for (std::size_t i = 0; i < doc["lights"].size(); ++i) {
      json &l = doc["lights"][i];
      if (!l.is_object() || !l.contains("photometry") || !l["photometry"].is_string()) continue;
      const fs::path p = resolve_input(l["photometry"], "/lights/" + std::to_string(i) + "/photometry", "photometry");
      // The reader knows the file's TILT file; a malformed file fails here, naming its line.
      for (const auto &[key, value] : read_photometry(p).keywords)
        if (key == "TILTFILE") add_file((p.parent_path() / value).lexically_normal());
    }
  doc["name"] = job.name;

  if (job.render) {
    std::vector<std::string> names;
    if (doc.contains("views") && doc["views"].is_array())
      for (std::size_t i = 0; i < doc["views"].size(); ++i) {
        const json &v = doc["views"][i];
        names.push_back(v.is_object() && v.contains("name") && v["name"].is_string() ? v["name"].get<std::string>()
                                                                                     : "view" + std::to_string(i));
      }
    if (job.render->empty()) {
      r.render_views = names;
    } else {
      for (const auto &v : *job.render) {
        if (std::find(names.begin(), names.end(), v) == names.end()) {
          std::string list;
          for (const auto &n : names) list += (list.empty() ? "" : ", ") + n;
          throw InputError(job.origin, "render", "the scene has no view \"" + v + "\" (its views: " +
                                                     (list.empty() ? "none" : list) + ")");
        }
        r.render_views.push_back(v);
      }
    }
  }
  r.scene = std::move(doc);

  // The inputs hash: the scene file's bytes, the overrides, the render request and every
  // referenced file, each by its path relative to the scene (so that a moved copy of the
  // same files is the same input).
  Sha256 h;
  h.update("lightwell batch inputs 1\n");
  h.update("lightwell " LIGHTWELL_VERSION "\n");  // another version of the solver: another result
  h.update("scene " + r.scene_sha256 + (obj ? " obj" : " json") + "\n");
  h.update("overrides " + job.overrides.dump() + "\n");
  h.update("render " + (job.render ? json(*job.render).dump() : std::string("null")) + "\n");
  for (const auto &f : r.files) h.update("file " + f.relative + " " + f.sha256 + "\n");
  if (command.name != "solve" || !command.options.empty() || !command.files.empty()) {
    h.update("command " + json(command.name).dump() + " " + json(command.options).dump() + "\n");
    for (const auto &f : command.files) {
      h.update("command file " + f.sha256 + "\n");  // by content: the weather, wherever it lies
      r.files.push_back(f);
    }
  }
  r.inputs_hash = h.hex();
  return r;
}

void read_timings(const fs::path &dir, SceneOutcome &out) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "timings.json", ec)) return;
  try {
    const json t = read_json_file(dir / "timings.json");
    out.time_s = t.value("total_seconds", 0.0);
    out.peak_memory_mib = t.value("peak_memory_mib", 0.0);
  } catch (const std::exception &) {
    // Timings are for people; a result stands without them.
  }
}

void read_report(const json &rep, SceneOutcome &out) {
  out.has_figures = true;
  out.patches = rep.at("mesh").at("patches").get<std::size_t>();
  out.annual = rep.contains("weather");
  if (out.annual) {
    // Daylight coefficients: one hierarchy, many right-hand sides; no single solve to report.
    out.method = "annual";
  } else {
    const json &s = rep.at("solver");
    out.method = s.at("method").get<std::string>();
    out.iterations = s.at("iterations").get<long long>();
    out.residual = s.at("residual").get<double>();
    out.converged = s.value("converged", false);
    out.energy_balance_error = rep.at("energy_lm").at("balance_relative_error").get<double>();
  }
  out.grids.clear();
  for (const json &g : rep.at("grids")) {
    GridFigures f;
    f.name = g.at("name").get<std::string>();
    f.points = g.at("points").get<std::size_t>();
    f.has_illuminance = g.contains("E_avg_lx");
    if (f.has_illuminance) {
      f.e_avg_lx = g.at("E_avg_lx").get<double>();
      f.e_min_lx = g.at("E_min_lx").get<double>();
      f.e_max_lx = g.at("E_max_lx").get<double>();
      f.u0 = g.at("U0").get<double>();
    }
    if (g.contains("daylight_factor")) {
      const json &d = g["daylight_factor"];
      f.df_mean_percent = d.at("mean_percent").get<double>();
      f.df_median_percent = d.at("median_percent").get<double>();
      f.df_share_at_2_percent = d.at("share_at_or_above").get<double>();
    }
    if (g.contains("sda_percent")) {
      f.mean_da_percent = g.at("mean_da_percent").get<double>();
      f.sda_percent = g.at("sda_percent").get<double>();
      f.ase_percent = g.at("ase_percent").get<double>();
    }
    out.grids.push_back(f);
  }
}

namespace {

// The shortest text that reads back as the same double.
std::string num(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string csv_field(const std::string &s) {
  std::string t = s;
  for (auto &c : t)
    if (c == '\n' || c == '\r') c = ' ';
  if (t.find_first_of(",\"") == std::string::npos) return t;
  std::string q = "\"";
  for (char c : t) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string summary_csv(const std::vector<SceneOutcome> &scenes) {
  std::ostringstream out;
  out << "scene,grid,status,patches,time_s,peak_memory_mib,method,iterations,residual,energy_balance_error,"
         "points,E_avg_lx,E_min_lx,E_max_lx,U0,DF_mean_percent,DF_median_percent,DF_share_at_or_above_2_percent,"
         "mean_DA_percent,sDA_percent,ASE_percent,error\n";
  auto opt = [](const std::optional<double> &v) { return v ? num(*v) : std::string(); };
  for (const auto &s : scenes) {
    std::string head = csv_field(s.name) + ",";
    std::string figures = ",,,,,,";  // 7 empty fields
    if (s.has_figures)
      figures = std::to_string(s.patches) + "," + num(s.time_s) + "," + num(s.peak_memory_mib) + "," + s.method + "," +
                (s.annual ? ",," : std::to_string(s.iterations) + "," + num(s.residual) + "," + num(s.energy_balance_error));
    const std::string tail = csv_field(s.error);
    if (!s.has_figures || s.grids.empty()) {
      out << head << "," << s.status << "," << figures << ",,,,,,,,,,,," << tail << "\n";
      continue;
    }
    for (const auto &g : s.grids) {
      out << head << csv_field(g.name) << "," << s.status << "," << figures << "," << g.points << ",";
      if (g.has_illuminance)
        out << num(g.e_avg_lx) << "," << num(g.e_min_lx) << "," << num(g.e_max_lx) << "," << num(g.u0) << ",";
      else
        out << ",,,,";
      out << opt(g.df_mean_percent) << "," << opt(g.df_median_percent) << "," << opt(g.df_share_at_2_percent) << ","
          << opt(g.mean_da_percent) << "," << opt(g.sda_percent) << "," << opt(g.ase_percent) << "," << tail << "\n";
    }
  }
  return out.str();
}

void write_summary(const fs::path &outroot, const std::vector<SceneOutcome> &scenes, const json &meta) {
  json j = meta;
  json counts = {{"ok", 0}, {"failed", 0}, {"skipped", 0}, {"pending", 0}};  // and "running" under MPI
  json list = json::array();
  for (const auto &s : scenes) {
    counts[s.status] = counts.value(s.status, 0) + 1;
    json e = {{"name", s.name}, {"scene", s.scene}, {"status", s.status}};
    if (!s.error.empty()) e["error"] = s.error;
    if (!s.inputs_hash.empty()) e["inputs_hash"] = s.inputs_hash;
    if (s.rank >= 0) e.update({{"rank", s.rank}, {"host", s.host}, {"dispatched", s.dispatched}});
    if (s.has_figures) {
      e["patches"] = s.patches;
      e["time_s"] = s.time_s;
      e["peak_memory_mib"] = s.peak_memory_mib;
      e["method"] = s.method;
      if (!s.annual) {
        e["iterations"] = s.iterations;
        e["residual"] = s.residual;
        e["converged"] = s.converged;
        e["energy_balance_error"] = s.energy_balance_error;
      }
      json grids = json::array();
      for (const auto &g : s.grids) {
        json j = {{"name", g.name}, {"points", g.points}};
        if (g.has_illuminance)
          j.update({{"E_avg_lx", g.e_avg_lx}, {"E_min_lx", g.e_min_lx}, {"E_max_lx", g.e_max_lx}, {"U0", g.u0}});
        if (g.df_mean_percent)
          j["daylight_factor"] = {{"mean_percent", *g.df_mean_percent},
                                  {"median_percent", *g.df_median_percent},
                                  {"share_at_or_above_2_percent", *g.df_share_at_2_percent}};
        if (g.sda_percent)
          j.update({{"mean_da_percent", *g.mean_da_percent}, {"sda_percent", *g.sda_percent}, {"ase_percent", *g.ase_percent}});
        grids.push_back(j);
      }
      e["grids"] = grids;
    }
    list.push_back(e);
  }
  j["counts"] = counts;
  j["scenes"] = list;
  write_file_atomic((outroot / "summary.csv").string(), summary_csv(scenes));
  write_file_atomic((outroot / "summary.json").string(), j.dump(2) + "\n");
}

}  // namespace lw::app::batch
