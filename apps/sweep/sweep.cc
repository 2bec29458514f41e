// The sweep: sampling, one run, the folder, the rows (the drivers: sweep_driver.cc, sweep_mpi.cc).
#include "sweep/sweep.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "twin/cell_world.h"
#include "validation/sha256.h"
#include "validation/summary_keys.h"

namespace safecell::sweep {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// SplitMix64: well-mixed 64-bit values from (seed, stream, index), the same
// on every platform (std::uniform_real_distribution is not).
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
std::uint64_t Hash(std::uint64_t seed, std::uint64_t a, std::uint64_t b) { return Mix(Mix(Mix(seed) ^ a) ^ b); }
double Unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }  // [0, 1)

bool IsInteger(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  return i < s.size() && s.find_first_not_of("0123456789", i) == std::string::npos;
}

bool ParseNumber(const std::string& s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(*out);
}

std::string Format(double v, bool integer) {
  char b[40];
  if (integer) {
    std::snprintf(b, sizeof(b), "%lld", static_cast<long long>(std::llround(v)));
  } else {
    std::snprintf(b, sizeof(b), "%.6g", v);
  }
  return b;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "";  // unknown: an empty field
  char b[40];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string Whole(long v) { return v < 0 ? "" : std::to_string(v); }  // -1: unknown, an empty field

// A word for a shell command line: quoted when it holds anything special.
std::string ShellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=.,/:[]@%") ==
                        std::string::npos) {
    return w;
  }
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string CsvField(const std::string& f) {
  if (f.find_first_of(",\"\n\r") == std::string::npos) return f;
  std::string q = "\"";
  for (char c : f) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

bool MentionsSeed(const SweepSpec& spec) {
  for (const std::string& s : spec.sets) {
    if (s.rfind("seed=", 0) == 0) return true;
  }
  for (const VariedField& v : spec.vary) {
    if (v.path == "seed") return true;
  }
  return false;
}

std::string RunDir(const SweepSpec& spec, int index) {
  const int width = std::max<int>(4, static_cast<int>(std::to_string(std::max(spec.runs - 1, 0)).size()));
  char b[32];
  std::snprintf(b, sizeof(b), "%0*d", width, index);
  return (fs::path(spec.out_dir) / "runs" / b).string();
}

// Every field a run sets, in order: the sweep's --set, its options as
// fields (so the recorded scenario and its hash say all of it), the
// sampled values, the run's seed.
std::vector<std::string> RunSets(const SweepSpec& spec, const SweepRun& run) {
  std::vector<std::string> sets = spec.sets;
  if (spec.duration) sets.push_back("duration=" + Format(*spec.duration, false));
  if (spec.perception) sets.push_back("perception.mode=" + *spec.perception);
  for (std::size_t j = 0; j < spec.vary.size(); ++j) sets.push_back(spec.vary[j].path + "=" + run.values[j]);
  if (!MentionsSeed(spec)) sets.push_back("seed=" + std::to_string(run.seed));
  return sets;
}

std::vector<scenario::FieldOverride> Overrides(const std::vector<std::string>& sets) {
  std::vector<scenario::FieldOverride> out;
  for (const std::string& s : sets) out.push_back(scenario::ParseOverride(s));
  return out;
}

nlohmann::json Definition(const SweepSpec& spec) {
  nlohmann::json vary = nlohmann::json::array();
  for (const VariedField& v : spec.vary) {
    vary.push_back({{"path", v.path}, {"lo", v.lo}, {"hi", v.hi}, {"integer", v.integer}});
  }
  nlohmann::json def = {{"scenario", spec.scenario},
          {"sets", spec.sets},
          {"vary", vary},
          {"seed", spec.seed},
          {"design", spec.design},
          {"perception", spec.perception ? nlohmann::json(*spec.perception) : nlohmann::json()},
          {"duration", spec.duration ? nlohmann::json(*spec.duration) : nlohmann::json()}};
  if (spec.error_ratios) def["error_ratios"] = true;  // absent otherwise: earlier sweeps' folders still resume
  return def;
}

std::optional<nlohmann::json> ReadJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

double Real(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : kNaN; }

void ReadFigures(const nlohmann::json& s, SweepRun* run) {
  namespace k = validation::summary_keys;  // summary.json's keys, the writer's own spelling
  const auto at = [&](std::initializer_list<const char*> path) -> nlohmann::json {
    const nlohmann::json* j = &s;
    for (const char* key : path) {
      if (!j->is_object() || !j->contains(key)) return nullptr;
      j = &(*j)[key];
    }
    return *j;
  };
  const nlohmann::json result = at({k::kVerdict, k::verdict::kResult});
  run->verdict = result.is_string() ? result.get<std::string>() : "";
  run->failed_criteria.clear();
  const nlohmann::json criteria = at({k::kVerdict, k::verdict::kCriteria});
  if (criteria.is_array()) {
    namespace c_k = k::verdict::criteria;
    for (const nlohmann::json& c : criteria) {
      // {"name", "threshold", "value", "pass": true | false | null (not evaluated), "judged"}
      if (c.contains(c_k::kPass) && c[c_k::kPass].is_boolean() && !c[c_k::kPass].get<bool>() &&
          c.contains(c_k::kName) && c[c_k::kName].is_string()) {
        run->failed_criteria += (run->failed_criteria.empty() ? "" : "; ") + c[c_k::kName].get<std::string>();
      }
    }
  }
  run->min_clearance = Real(at({k::kClearance, k::clearance::kMinHumanM}));
  run->ssm_margin = Real(at({k::kSsm, k::ssm::kWorstMarginM}));
  const nlohmann::json violations = at({k::kSsm, k::ssm::kViolations});
  run->ssm_violations = violations.is_number() ? violations.get<long>() : 0;
  auto count = [&](twin::ContactKind kind, const char* cls) {
    const nlohmann::json c = at({k::kContacts, twin::ToString(kind), cls});
    return c.is_number() ? c.get<long>() : 0L;
  };
  using K = twin::ContactKind;
  namespace ck = k::contacts;
  run->critical_contacts = count(K::kRobotHuman, ck::kCritical) + count(K::kLoadHuman, ck::kCritical);
  run->standing_contacts = count(K::kRobotHuman, ck::kStanding) + count(K::kLoadHuman, ck::kStanding);
  run->furniture_contacts = count(K::kRobotStation, ck::kUnplanned) + count(K::kRobotLoad, ck::kUnplanned) +
                            count(K::kLoadStation, ck::kUnplanned) + count(K::kLoadLoad, ck::kUnplanned);
  const nlohmann::json unknown = at({k::kClearance, k::clearance::kUnknownTicks});
  run->unknown_clearance_ticks = unknown.is_number() ? unknown.get<long>() : 0;
  const nlohmann::json completed = at({k::kTaskCompleted});
  run->completed = completed.is_boolean() && completed.get<bool>();
  run->completion_time = run->completed ? Real(at({k::kCompletionTimeS})) : kNaN;
  run->completion_delay = run->completed ? run->completion_time - Real(at({k::kNominalCompletionTimeS})) : kNaN;
  run->f_min_observed = Real(at({k::kFMinObserved}));
  const nlohmann::json mode = at({k::kPerception, k::perception::kMode});
  run->perception_rmse = mode.is_string() && mode.get<std::string>() == scenario::ToString(scenario::PerceptionMode::kWatchers)
                             ? Real(at({k::kPerception, k::perception::kPositionRmseM}))
                             : kNaN;
  const auto whole = [&](std::initializer_list<const char*> path) {
    const nlohmann::json v = at(path);
    return v.is_number_integer() ? v.get<long>() : -1L;
  };
  namespace oz = k::perception::over_z_d;
  run->tracked_ticks = whole({k::kPerception, k::perception::kOverZD, oz::kTrackedTicks});
  run->over_z_d = whole({k::kPerception, k::perception::kOverZD, oz::kTicks});
  run->over_z_d_uncovered = whole({k::kPerception, k::perception::kOverZD, oz::kUncovered});
  // The NEES figures; a summary written before the stops were counted by
  // spot (no standing_samples) had an n_eff of another meaning: unknown.
  namespace cs = k::perception::consistency;
  const long standing = whole({k::kPerception, k::perception::kConsistency, cs::kStandingSamples});
  if (standing >= 0) {
    run->nees_samples = whole({k::kPerception, k::perception::kConsistency, cs::kSamples});
    run->nees_mean = Real(at({k::kPerception, k::perception::kConsistency, cs::kNeesMean}));
    run->nees_n_eff = Real(at({k::kPerception, k::perception::kConsistency, cs::kNEff}));
    run->nees_moving_samples = run->nees_samples >= 0 ? run->nees_samples - standing : -1;
    run->nees_moving_mean = Real(at({k::kPerception, k::perception::kConsistency, cs::kNeesMeanMoving}));
    run->nees_moving_n_eff = Real(at({k::kPerception, k::perception::kConsistency, cs::kNEffMoving}));
  } else {
    run->nees_samples = run->nees_moving_samples = -1;
    run->nees_mean = run->nees_n_eff = run->nees_moving_mean = run->nees_moving_n_eff = kNaN;
  }
  run->wall_time = Real(at({k::kWallTimeS}));
}

}  // namespace

std::string FormatValue(const VariedField& field, double v) { return Format(v, field.integer); }

VariedField ParseVary(const std::string& text) {
  const std::size_t eq = text.find('=');
  const std::size_t colon = text.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || eq == 0 || colon == std::string::npos) {
    throw SweepError("--vary '" + text + "': write PATH=LO:HI, e.g. --vary operator.script[5].speed=0.8:2.0");
  }
  VariedField v;
  v.path = text.substr(0, eq);
  const std::string lo = text.substr(eq + 1, colon - eq - 1), hi = text.substr(colon + 1);
  if (!ParseNumber(lo, &v.lo) || !ParseNumber(hi, &v.hi)) {
    throw SweepError("--vary '" + text + "': LO and HI must be finite numbers");
  }
  if (!(v.lo <= v.hi)) throw SweepError("--vary '" + text + "': LO must not exceed HI");
  v.integer = IsInteger(lo) && IsInteger(hi);
  return v;
}

void CheckSweepLoads(const SweepSpec& spec) {
  std::vector<scenario::FieldOverride> probe;
  for (const std::string& s : spec.sets) probe.push_back(scenario::ParseOverride(s));
  for (const auto& v : spec.vary) probe.push_back({v.path, FormatValue(v, v.lo)});
  scenario::LoadScenario(spec.scenario, probe);
}

std::vector<SweepRun> PlanSweep(const SweepSpec& spec) {
  const int k = spec.runs;
  std::vector<SweepRun> runs(static_cast<std::size_t>(k));
  // Latin hypercube: per field, one run in each of K equal strata, the
  // strata shuffled (Fisher-Yates on the field's own stream).
  std::vector<std::vector<int>> strata(spec.vary.size());
  if (spec.design == "lhs") {
    for (std::size_t j = 0; j < spec.vary.size(); ++j) {
      strata[j].resize(static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) strata[j][static_cast<std::size_t>(i)] = i;
      for (int i = k - 1; i > 0; --i) {
        const int r = static_cast<int>(Unit(Hash(spec.seed, 1000 + j, static_cast<std::uint64_t>(i))) * (i + 1));
        std::swap(strata[j][static_cast<std::size_t>(i)], strata[j][static_cast<std::size_t>(r)]);
      }
    }
  }
  for (int i = 0; i < k; ++i) {
    SweepRun& r = runs[static_cast<std::size_t>(i)];
    r.index = i;
    r.seed = Hash(spec.seed, 0, static_cast<std::uint64_t>(i)) >> 33;  // a 31-bit run seed, easy to type
    for (std::size_t j = 0; j < spec.vary.size(); ++j) {
      const VariedField& v = spec.vary[j];
      double u = Unit(Hash(spec.seed, 1 + j, static_cast<std::uint64_t>(i)));
      if (spec.design == "lhs") u = (strata[j][static_cast<std::size_t>(i)] + u) / k;
      double x = v.integer ? std::floor(v.lo + u * (v.hi - v.lo + 1.0)) : v.lo + u * (v.hi - v.lo);
      x = std::min(std::max(x, v.lo), v.hi);
      r.values.push_back(FormatValue(v, x));
    }
    std::string cmd = "safecell run " + ShellWord(spec.scenario) + " --out " + ShellWord(RunDir(spec, i));
    for (const std::string& s : RunSets(spec, r)) cmd += " --set " + ShellWord(s);
    r.command = cmd;
  }
  return runs;
}

void PrepareSweepFolder(const SweepSpec& spec) {
  const fs::path dir(spec.out_dir);
  std::error_code ec;
  const nlohmann::json def = Definition(spec);
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw SweepError("--out '" + spec.out_dir + "' exists and is not a folder");
    const auto old = ReadJson(dir / "sweep.json");
    if (old) {
      if (*old != def) {
        std::string what;
        for (const auto& [key, value] : def.items()) {
          if (!old->contains(key) || (*old)[key] != value) what += (what.empty() ? "" : ", ") + key;
        }
        throw SweepError("--out '" + spec.out_dir + "' holds another sweep (its sweep.json differs in: " + what +
                         "); give a new --out, or the same command to resume it");
      }
    } else if (!fs::is_empty(dir, ec)) {
      throw SweepError("--out '" + spec.out_dir + "' exists, is not empty and is not a sweep's folder (no sweep.json): "
                       "give a new or empty folder");
    }
  }
  fs::create_directories(dir / "runs", ec);
  if (ec) throw SweepError("cannot create '" + (dir / "runs").string() + "': " + ec.message());
  const fs::path part = dir / "sweep.json.part";
  {
    std::ofstream out(part);
    out << def.dump(2) << '\n';
    if (!out.flush()) throw std::runtime_error("cannot write '" + part.string() + "'");
  }
  fs::rename(part, dir / "sweep.json", ec);
  if (ec) throw std::runtime_error("cannot rename '" + part.string() + "': " + ec.message());
}

void ExecuteRun(const SweepSpec& spec, SweepRun* run) {
  const fs::path dir = RunDir(spec, run->index);
  try {
    const scenario::ScenarioConfig config = scenario::LoadScenario(spec.scenario, Overrides(RunSets(spec, *run)));
    const auto done = ReadJson(dir / "summary.json");
    const bool complete = done && done->contains("scenario_sha256") && (*done)["scenario_sha256"].is_string() &&
                          (*done)["scenario_sha256"].get<std::string>() == validation::Sha256Hex(config.resolved_text) &&
                          (!spec.error_ratios || fs::exists(dir / "error_over_sigma.json"));
    if (complete) {
      run->resumed = true;
    } else {
      runner::RunOptions opt;
      opt.out_dir = dir.string();
      opt.parallel_cameras = false;  // the sweep's parallelism is its runs
      opt.error_ratios = spec.error_ratios;
      runner::RunScenario(config, opt);
    }
    if (!spec.keep_series) {
      std::error_code ec;
      fs::remove(dir / "timeseries.csv", ec);
    }
    const auto summary = ReadJson(dir / "summary.json");
    if (!summary) throw std::runtime_error("the run left no readable summary.json in " + dir.string());
    ReadFigures(*summary, run);
    run->ok = true;
  } catch (const std::exception& e) {
    run->ok = false;
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    run->error = what;
  }
}

std::string SweepCsv(const SweepSpec& spec, const std::vector<SweepRun>& runs, bool with_wall_time) {
  std::ostringstream os;
  os << "run,seed";
  for (const VariedField& v : spec.vary) os << ',' << CsvField(v.path);
  os << ",status,verdict,failed_criteria,min_human_clearance_m,ssm_worst_margin_m,ssm_violations,critical_contacts,"
        "standing_contacts,furniture_contacts,unknown_clearance_ticks,"
        "task_completed,completion_time_s,completion_delay_s,f_min_observed,perception_rmse_m,"
        "tracked_ticks,over_z_d_ticks,over_z_d_uncovered,nees_mean,nees_n_eff,nees_moving_mean,nees_moving_n_eff";
  if (with_wall_time) os << ",wall_time_s";
  os << ",error,command\n";
  for (const SweepRun& r : runs) {
    os << r.index << ',' << r.seed;
    for (const std::string& v : r.values) os << ',' << CsvField(v);
    if (r.ok) {
      os << ",ok," << r.verdict << ',' << CsvField(r.failed_criteria) << ',' << Num(r.min_clearance) << ',' << Num(r.ssm_margin) << ',' << r.ssm_violations
         << ',' << r.critical_contacts << ',' << r.standing_contacts << ',' << r.furniture_contacts << ','
         << r.unknown_clearance_ticks << ',' << (r.completed ? "true" : "false") << ','
         << Num(r.completion_time) << ',' << Num(r.completion_delay) << ',' << Num(r.f_min_observed) << ','
         << Num(r.perception_rmse) << ',' << Whole(r.tracked_ticks) << ',' << Whole(r.over_z_d) << ','
         << Whole(r.over_z_d_uncovered) << ',' << Num(r.nees_mean) << ',' << Num(r.nees_n_eff) << ','
         << Num(r.nees_moving_mean) << ',' << Num(r.nees_moving_n_eff);
    } else {
      os << ",error,,,,,,,,,,,,,,,,,,,,,";
    }
    if (with_wall_time) os << ',' << (r.ok ? Num(r.wall_time) : "");
    os << ',' << CsvField(r.error) << ',' << CsvField(r.command) << '\n';
  }
  return os.str();
}

std::string EncodeRun(const SweepRun& r) {
  auto real = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return nlohmann::json{{"index", r.index},           {"seed", r.seed},
                        {"values", r.values},         {"command", r.command},
                        {"ok", r.ok},                 {"resumed", r.resumed},
                        {"error", r.error},           {"verdict", r.verdict},
                        {"failed_criteria", r.failed_criteria},
                        {"min_clearance", real(r.min_clearance)},
                        {"ssm_margin", real(r.ssm_margin)},
                        {"completion_time", real(r.completion_time)},
                        {"completion_delay", real(r.completion_delay)},
                        {"f_min_observed", real(r.f_min_observed)},
                        {"perception_rmse", real(r.perception_rmse)},
                        {"wall_time", real(r.wall_time)},
                        {"ssm_violations", r.ssm_violations},
                        {"critical_contacts", r.critical_contacts},
                        {"standing_contacts", r.standing_contacts},
                        {"furniture_contacts", r.furniture_contacts},
                        {"unknown_clearance_ticks", r.unknown_clearance_ticks},
                        {"tracked_ticks", r.tracked_ticks},
                        {"over_z_d", r.over_z_d},
                        {"over_z_d_uncovered", r.over_z_d_uncovered},
                        {"nees_samples", r.nees_samples},
                        {"nees_mean", real(r.nees_mean)},
                        {"nees_n_eff", real(r.nees_n_eff)},
                        {"nees_moving_samples", r.nees_moving_samples},
                        {"nees_moving_mean", real(r.nees_moving_mean)},
                        {"nees_moving_n_eff", real(r.nees_moving_n_eff)},
                        {"completed", r.completed}}
      .dump();
}

SweepRun DecodeRun(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  SweepRun r;
  r.index = j.at("index").get<int>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.values = j.at("values").get<std::vector<std::string>>();
  r.command = j.at("command").get<std::string>();
  r.ok = j.at("ok").get<bool>();
  r.resumed = j.at("resumed").get<bool>();
  r.error = j.at("error").get<std::string>();
  r.verdict = j.at("verdict").get<std::string>();
  r.failed_criteria = j.at("failed_criteria").get<std::string>();
  r.min_clearance = Real(j.at("min_clearance"));
  r.ssm_margin = Real(j.at("ssm_margin"));
  r.completion_time = Real(j.at("completion_time"));
  r.completion_delay = Real(j.at("completion_delay"));
  r.f_min_observed = Real(j.at("f_min_observed"));
  r.perception_rmse = Real(j.at("perception_rmse"));
  r.wall_time = Real(j.at("wall_time"));
  r.ssm_violations = j.at("ssm_violations").get<long>();
  r.critical_contacts = j.at("critical_contacts").get<long>();
  r.standing_contacts = j.at("standing_contacts").get<long>();
  r.furniture_contacts = j.at("furniture_contacts").get<long>();
  r.unknown_clearance_ticks = j.at("unknown_clearance_ticks").get<long>();
  r.tracked_ticks = j.at("tracked_ticks").get<long>();
  r.over_z_d = j.at("over_z_d").get<long>();
  r.over_z_d_uncovered = j.at("over_z_d_uncovered").get<long>();
  r.nees_samples = j.at("nees_samples").get<long>();
  r.nees_mean = Real(j.at("nees_mean"));
  r.nees_n_eff = Real(j.at("nees_n_eff"));
  r.nees_moving_samples = j.at("nees_moving_samples").get<long>();
  r.nees_moving_mean = Real(j.at("nees_moving_mean"));
  r.nees_moving_n_eff = Real(j.at("nees_moving_n_eff"));
  r.completed = j.at("completed").get<bool>();
  return r;
}

void WriteSweepResults(const SweepSpec& spec, const std::vector<SweepRun>& runs) {
  const fs::path dir(spec.out_dir);
  const fs::path part = dir / "sweep.csv.part";
  {
    std::ofstream out(part, std::ios::binary);
    out << SweepCsv(spec, runs);
    if (!out.flush()) throw std::runtime_error("cannot write '" + part.string() + "' (disk full?)");
  }
  std::error_code ec;
  fs::rename(part, dir / "sweep.csv", ec);
  if (ec) throw std::runtime_error("cannot rename '" + part.string() + "': " + ec.message());
  WriteSweepHtml(spec, runs, (dir / "sweep.html").string());
}

}  // namespace safecell::sweep
