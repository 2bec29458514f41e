// A run folder read back (summary.json field by field, the CSV tables,
// the images): what the report and the sweep read. The CSV table itself
// is csv_table.cc.
#include "validation/run_reader.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace safecell::validation {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::optional<std::string> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- summary.json: typed, tolerant reads ----

// Reads fields of one JSON object; a missing or null field is "not
// recorded" (nullopt), a field of the wrong type too, and is noted.
class Fields {
 public:
  Fields(const json* j, std::string path, std::vector<std::string>* problems)
      : j_(j && j->is_object() ? j : nullptr), path_(std::move(path)), problems_(problems) {
    if (j && !j->is_null() && !j->is_object()) Problem("", "an object", *j);
  }
  bool present() const { return j_ != nullptr; }

  const json* Get(const std::string& key) const {
    if (!j_) return nullptr;
    const auto it = j_->find(key);
    if (it == j_->end() || it->is_null()) return nullptr;
    return &*it;
  }
  Fields Object(const std::string& key) const { return Fields(Get(key), Path(key), problems_); }

  std::optional<double> Number(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (v->is_number()) return v->get<double>();
    Problem(key, "a number", *v);
    return std::nullopt;
  }
  std::optional<long> Integer(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (v->is_number_integer()) return v->get<long>();
    if (v->is_number() && std::floor(v->get<double>()) == v->get<double>()) return std::lround(v->get<double>());
    Problem(key, "an integer", *v);
    return std::nullopt;
  }
  std::optional<std::string> String(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (v->is_string()) return v->get<std::string>();
    Problem(key, "a string", *v);
    return std::nullopt;
  }
  std::optional<bool> Bool(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (v->is_boolean()) return v->get<bool>();
    Problem(key, "true or false", *v);
    return std::nullopt;
  }
  // A number or a string, as text (criteria's thresholds and values, parameters).
  std::optional<std::string> Text(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    return AsText(*v);
  }
  std::optional<std::array<double, 2>> Vec2(const std::string& key) const { return Vec<2>(key); }
  std::optional<std::array<double, 3>> Vec3(const std::string& key) const { return Vec<3>(key); }
  std::optional<std::array<std::string, 2>> Pair(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (v->is_array() && v->size() == 2 && (*v)[0].is_string() && (*v)[1].is_string()) {
      return std::array<std::string, 2>{(*v)[0].get<std::string>(), (*v)[1].get<std::string>()};
    }
    Problem(key, "two names [a, b]", *v);
    return std::nullopt;
  }
  const json* Array(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return nullptr;
    if (v->is_array()) return v;
    Problem(key, "a list", *v);
    return nullptr;
  }

  static std::string AsText(const json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_float()) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.6g", v.get<double>());
      return buf;
    }
    return v.dump();
  }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  void Problem(const std::string& key, const char* expected, const json& got) const {
    std::string shown = got.dump();
    if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
    problems_->push_back(Path(key) + ": expected " + expected + ", got " + shown);
  }
  std::vector<std::string>* problems() const { return problems_; }

 private:
  template <size_t N>
  std::optional<std::array<double, N>> Vec(const std::string& key) const {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (v->is_array() && v->size() == N) {
      std::array<double, N> out{};
      bool ok = true;
      for (size_t i = 0; i < N; ++i) {
        ok = ok && (*v)[i].is_number();
        if (ok) out[i] = (*v)[i].get<double>();
      }
      if (ok) return out;
    }
    Problem(key, N == 2 ? "[x, y] numbers" : "[x, y, z] numbers", *v);
    return std::nullopt;
  }

  const json* j_;
  std::string path_;
  std::vector<std::string>* problems_;
};

ClearanceMinimum ReadMinimum(const Fields& f, const std::string& min_key, const std::string& t_key,
                             const std::string& pair_key) {
  ClearanceMinimum m;
  m.min_m = f.Number(min_key);
  m.t_s = f.Number(t_key);
  m.pair = f.Pair(pair_key);
  return m;
}

void ReadCell(const Fields& f, SummaryRecord::Cell* cell) {
  cell->recorded = f.present();
  cell->floor_size = f.Vec2("floor_size");
  if (const json* a = f.Array("stations")) {
    for (size_t i = 0; i < a->size(); ++i) {
      Fields s(&(*a)[i], f.Path("stations[" + std::to_string(i) + "]"), f.problems());
      const auto name = s.String("name");
      const auto x = s.Number("x"), y = s.Number("y");
      if (!x || !y) continue;  // a station without a position cannot be drawn
      cell->stations.push_back({name.value_or("?"), s.String("kind").value_or(""), *x, *y, s.Number("size")});
    }
  }
  if (const json* a = f.Array("occluders")) {
    for (size_t i = 0; i < a->size(); ++i) {
      Fields o(&(*a)[i], f.Path("occluders[" + std::to_string(i) + "]"), f.problems());
      const auto x = o.Number("x"), y = o.Number("y"), sx = o.Number("size_x"), sy = o.Number("size_y");
      if (!x || !y || !sx || !sy) continue;  // an occluder without a footprint cannot be drawn
      cell->occluders.push_back({o.String("name").value_or("?"), *x, *y, *sx, *sy, o.Number("yaw_deg").value_or(0.0)});
    }
  }
  if (const json* a = f.Array("watchers")) {
    for (size_t i = 0; i < a->size(); ++i) {
      Fields w(&(*a)[i], f.Path("watchers[" + std::to_string(i) + "]"), f.problems());
      const auto x = w.Number("x"), y = w.Number("y");
      if (!x || !y) continue;
      cell->watchers.push_back({w.String("name").value_or("?"), *x, *y, w.Number("z").value_or(0.0)});
    }
  }
  if (const json* a = f.Array("workers")) {
    for (const auto& w : *a) {
      if (w.is_string()) cell->workers.push_back(w.get<std::string>());
    }
  }
}

void ReadClearance(const Fields& f, SummaryRecord::Clearance* c) {
  c->recorded = f.present();
  c->backend = f.String("backend");
  c->human = ReadMinimum(f, "min_human_m", "min_human_t_s", "min_human_pair");
  c->witness_robot_W = f.Vec3("min_human_witness_robot");
  c->witness_human_W = f.Vec3("min_human_witness_human");
  const Fields per = f.Object("per_robot");
  if (const json* pr = per.present() ? f.Get("per_robot") : nullptr) {
    for (const auto& [name, value] : pr->items()) {
      Fields r(&value, per.Path(name), f.problems());
      c->per_robot[name] = ReadMinimum(r, "min_m", "t_s", "pair");
    }
  }
  // Each person's own minimum (absent in runs before several persons; null: unknown).
  const Fields persons = f.Object("per_person");
  if (const json* pp = persons.present() ? f.Get("per_person") : nullptr) {
    for (const auto& [name, value] : pp->items()) {
      if (value.is_null()) {
        c->per_person[name] = ClearanceMinimum{};
        continue;
      }
      Fields r(&value, persons.Path(name), f.problems());
      c->per_person[name] = ReadMinimum(r, "min_m", "t_s", "pair");
    }
  }
  const Fields load = f.Object("load");
  if (load.present()) c->load = ReadMinimum(load, "min_m", "t_s", "pair");
  c->station = ReadMinimum(f, "min_station_m", "min_station_t_s", "min_station_pair");
  c->unknown_ticks = f.Integer("unknown_ticks");
  c->ticks_checked = f.Integer("ticks_checked");
}

void ReadSsm(const Fields& f, SummaryRecord::Ssm* s) {
  s->recorded = f.present();
  s->worst_margin_m = f.Number("worst_margin_m");
  s->worst_t_s = f.Number("worst_t_s");
  s->worst_sp_m = f.Number("worst_sp_m");
  s->violations = f.Integer("violations");
  s->violation_time_s = f.Number("violation_time_s");
  const Fields params = f.Object("params");
  if (const json* p = params.present() ? f.Get("params") : nullptr) {
    for (const auto& [name, value] : p->items()) {
      if (!value.is_null()) s->params.emplace_back(name, Fields::AsText(value));
    }
  }
}

void ReadVerdict(const Fields& f, SummaryRecord::Verdict* v) {
  v->recorded = f.present();
  v->result = f.String("result");
  if (const json* a = f.Array("criteria")) {
    for (size_t i = 0; i < a->size(); ++i) {
      Fields c(&(*a)[i], f.Path("criteria[" + std::to_string(i) + "]"), f.problems());
      if (!c.present()) continue;
      // Runs from before reported rows have no "judged": every row was a criterion.
      v->criteria.push_back({c.Text("name").value_or("(unnamed criterion)"), c.Text("threshold").value_or(""),
                             c.Text("value").value_or(""), c.Bool("pass"), c.Bool("judged").value_or(true)});
    }
  }
}

std::string FileTimeUtc(const fs::path& path) {
  std::error_code ec;
  const auto ft = fs::last_write_time(path, ec);
  if (ec) return "";
  // file_time_type's clock is not system_clock in C++17: convert by offsets.
  const auto sys = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
      ft - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
  const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[40];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

}  // namespace

SummaryRecord ParseSummary(const std::string& json_text, const std::string& source) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw ReportInputError(source + " is not valid JSON (" + e.what() +
                           "); the run may have been interrupted: run the scenario again");
  }
  if (!j.is_object()) throw ReportInputError(source + " is not a JSON object; is it a safecell run's summary?");

  SummaryRecord s;
  const Fields f(&j, "", &s.problems);
  s.scenario = f.String("scenario");
  s.scenario_file = f.String("scenario_file");
  s.scenario_sha256 = f.String("scenario_sha256");
  const Fields program = f.Object("program");
  s.program_name = program.String("name");
  s.program_version = program.String("version");
  s.program_git = program.String("git");
  s.date = f.String("date");
  if (const auto seed = f.Integer("seed"); seed && *seed >= 0) s.seed = static_cast<std::uint64_t>(*seed);
  s.duration_s = f.Number("duration_s");
  s.ticks = f.Integer("ticks");
  s.wall_time_s = f.Number("wall_time_s");
  s.real_time_factor = f.Number("real_time_factor");

  if (const json* a = f.Array("phases")) {
    std::vector<PhaseRecord> phases;
    for (size_t i = 0; i < a->size(); ++i) {
      Fields p(&(*a)[i], "phases[" + std::to_string(i) + "]", &s.problems);
      const auto state = p.String("state");
      const auto t0 = p.Number("t_start"), t1 = p.Number("t_end");
      if (state && t0 && t1) phases.push_back({*state, *t0, *t1});
    }
    s.phases = phases;
  }
  s.f_min = f.Number("f_min");
  s.f_min_observed_scaling = f.Number("f_min_observed_scaling");
  s.worst_scaling_undershoot = f.Number("worst_scaling_undershoot");
  s.task_completed = f.Bool("task_completed");
  s.completion_time_s = f.Number("completion_time_s");
  s.nominal_completion_time_s = f.Number("nominal_completion_time_s");
  s.task_start_s = f.Number("task_start_s");
  s.task_error_final = f.Number("task_error_final");
  s.observer_error_final = f.Number("observer_error_final");

  const Fields contacts = f.Object("contacts");
  if (contacts.present()) {
    std::map<std::string, SummaryRecord::ContactCount> counts;
    for (const auto& [kind, value] : j["contacts"].items()) {
      Fields c(&value, "contacts." + kind, &s.problems);
      counts[kind] = {c.Integer("count"), c.Integer("ticks"), c.Integer("critical"), c.Integer("standing"),
                      c.Integer("unplanned")};
    }
    s.contacts = counts;
  }
  const Fields per = f.Object("perception");
  s.perception.mode = per.String("mode");
  s.perception.position_rmse_m = per.Number("position_rmse_m");
  s.perception.max_position_error_m = per.Number("max_position_error_m");
  s.perception.id_swaps = per.Integer("id_swaps");
  if (const Fields c = per.Object("consistency"); c.present()) {
    SummaryRecord::Perception::Consistency rec;
    rec.nees_mean = c.Number("nees_mean");
    rec.n_eff = c.Number("n_eff");
    rec.band = c.Vec2("nees_band_95");
    rec.inside_band = c.Bool("inside_band");
    const Fields ex = c.Object("exceed_k_sigma"), ga = c.Object("exceed_gaussian");
    for (int k = 0; k < 3; ++k) {
      rec.exceed[static_cast<size_t>(k)] = ex.Number(std::to_string(k + 1));
      rec.gaussian[static_cast<size_t>(k)] = ga.Number(std::to_string(k + 1));
    }
    s.perception.consistency = rec;
  }
  const Fields link = per.Object("link");
  s.perception.link_sent = link.Integer("sent");
  s.perception.link_dropped = link.Integer("dropped");
  if (const json* p = j.contains("perception") ? &j["perception"] : nullptr; p && p->is_object() && p->contains("watchers") &&
                                                                          (*p)["watchers"].is_object()) {
    for (const auto& [name, value] : (*p)["watchers"].items()) {
      const Fields w(&value, "perception.watchers." + name, &s.problems);
      auto& rec = s.perception.watchers[name];
      rec.time_blind_s = w.Number("time_blind_s");
      rec.time_frozen_s = w.Number("time_frozen_s");
      rec.frames_dropped = w.Integer("frames_dropped");
      rec.frames_motion_blurred = w.Integer("frames_motion_blurred");
      rec.subframes_per_blurred_frame = w.Number("subframes_per_blurred_frame");
      rec.max_image_motion_px = w.Number("max_image_motion_px");
      if (value.is_object() && value.contains("time_hidden_s") && value["time_hidden_s"].is_object()) {
        for (const auto& [person, sec] : value["time_hidden_s"].items()) {
          if (sec.is_number()) rec.time_hidden_s[person] = sec.get<double>();
        }
      }
    }
  }

  ReadCell(f.Object("cell"), &s.cell);
  ReadClearance(f.Object("clearance"), &s.clearance);
  ReadSsm(f.Object("ssm"), &s.ssm);
  const Fields bvt = f.Object("belief_vs_truth");
  s.belief_vs_truth.recorded = bvt.present();
  s.belief_vs_truth.events = bvt.Integer("events");
  s.belief_vs_truth.time_s = bvt.Number("time_s");
  ReadVerdict(f.Object("verdict"), &s.verdict);
  return s;
}

RunFolder ReadRunFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ReportInputError("no run folder '" + dir.string() +
                           "': give the folder a run wrote (safecell run SCENARIO --out DIR), or run it first");
  }
  const fs::path summary_path = dir / "summary.json";
  const auto text = ReadBytes(summary_path);
  if (!text) {
    const bool partial = fs::exists(dir / "summary.json.part") || fs::exists(dir / "timeseries.csv.part");
    throw ReportInputError("'" + dir.string() + "' holds no complete run: " + summary_path.string() + " is missing" +
                           (partial ? " (a run was interrupted there)" : "") +
                           "; a run writes summary.json last, when it has finished: (re)run the scenario "
                           "(safecell run SCENARIO --out " + dir.string() + ")");
  }
  RunFolder r;
  r.dir = dir;
  r.summary = ParseSummary(*text, summary_path.string());
  r.timeseries = ReadCsv(dir / "timeseries.csv");
  r.events = ReadCsv(dir / "events.csv");
  r.worst_clearance_png = ReadBytes(dir / "worst_clearance.png");
  r.scenario_yaml = ReadBytes(dir / "scenario.resolved.yaml");
  const std::string written = FileTimeUtc(summary_path);
  if (!written.empty()) r.summary_written_utc = written;
  return r;
}

}  // namespace safecell::validation
