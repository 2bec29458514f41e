// The sweep's rows: a run's figures read from its summary.json, sweep.csv,
// the rows between MPI ranks, and the files written from them (sweep.cc
// samples and runs; sweep_html.cc draws).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scenario/scenario.h"
#include "sweep/sweep.h"
#include "twin/cell_world.h"
#include "validation/summary_keys.h"

namespace safecell::sweep {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Num(double v) {
  if (!std::isfinite(v)) return "";  // unknown: an empty field
  char b[40];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string Whole(long v) { return v < 0 ? "" : std::to_string(v); }  // -1: unknown, an empty field

std::string CsvField(const std::string& f) {
  if (f.find_first_of(",\"\n\r") == std::string::npos) return f;
  std::string q = "\"";
  for (char c : f) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

double Real(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : kNaN; }

}  // namespace

void ReadRunFigures(const nlohmann::json& s, SweepRun* run) {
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
  run->efficiency = run->completed && run->completion_time > 0.0
                        ? Real(at({k::kNominalCompletionTimeS})) / run->completion_time
                        : kNaN;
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
  run->tracked_ticks_on_script = whole({k::kPerception, k::perception::kOverZD, oz::kTrackedTicksOnScript});
  run->over_z_d_on_script = whole({k::kPerception, k::perception::kOverZD, oz::kTicksOnScript});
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


std::string SweepCsv(const SweepSpec& spec, const std::vector<SweepRun>& runs, bool with_wall_time) {
  std::ostringstream os;
  os << "run,seed";
  for (const VariedField& v : spec.vary) os << ',' << CsvField(v.path);
  os << ",status,verdict,failed_criteria,min_human_clearance_m,ssm_worst_margin_m,ssm_violations,critical_contacts,"
        "standing_contacts,furniture_contacts,unknown_clearance_ticks,"
        "task_completed,completion_time_s,completion_delay_s,efficiency,f_min_observed,perception_rmse_m,"
        "tracked_ticks,over_z_d_ticks,over_z_d_uncovered,tracked_ticks_on_script,over_z_d_ticks_on_script,"
        "nees_mean,nees_n_eff,nees_moving_mean,nees_moving_n_eff";
  if (with_wall_time) os << ",wall_time_s";
  os << ",error,command\n";
  for (const SweepRun& r : runs) {
    os << r.index << ',' << r.seed;
    for (const std::string& v : r.values) os << ',' << CsvField(v);
    if (r.ok) {
      os << ",ok," << r.verdict << ',' << CsvField(r.failed_criteria) << ',' << Num(r.min_clearance) << ',' << Num(r.ssm_margin) << ',' << r.ssm_violations
         << ',' << r.critical_contacts << ',' << r.standing_contacts << ',' << r.furniture_contacts << ','
         << r.unknown_clearance_ticks << ',' << (r.completed ? "true" : "false") << ','
         << Num(r.completion_time) << ',' << Num(r.completion_delay) << ',' << Num(r.efficiency) << ','
         << Num(r.f_min_observed) << ','
         << Num(r.perception_rmse) << ',' << Whole(r.tracked_ticks) << ',' << Whole(r.over_z_d) << ','
         << Whole(r.over_z_d_uncovered) << ',' << Whole(r.tracked_ticks_on_script) << ',' << Whole(r.over_z_d_on_script)
         << ',' << Num(r.nees_mean) << ',' << Num(r.nees_n_eff) << ',' << Num(r.nees_moving_mean) << ','
         << Num(r.nees_moving_n_eff);
    } else {
      os << ",error,,,,,,,,,,,,,,,,,,,,,,,,";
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
                        {"efficiency", real(r.efficiency)},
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
                        {"tracked_ticks_on_script", r.tracked_ticks_on_script},
                        {"over_z_d_on_script", r.over_z_d_on_script},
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
  r.efficiency = Real(j.at("efficiency"));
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
  r.tracked_ticks_on_script = j.at("tracked_ticks_on_script").get<long>();
  r.over_z_d_on_script = j.at("over_z_d_on_script").get<long>();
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
