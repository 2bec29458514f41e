// summary.json read back (ParseSummary, run_reader.h): section by section,
// every key spelt as validation/summary_keys.h has it (the writer's
// spelling, apps/runner/summary_json.cc), each field typed and tolerant
// (json_fields.h): missing, null or mistyped is "not recorded".
#include <string>
#include <vector>

#include "validation/json_fields.h"
#include "validation/run_reader.h"
#include "validation/summary_keys.h"

namespace safecell::validation {

namespace {

using nlohmann::json;
namespace keys = summary_keys;

// An item of the list `list` of `f`, with its path ("cell.stations[2]").
JsonFields Item(const JsonFields& f, const char* list, const json& a, size_t i) {
  return JsonFields(&a[i], f.Path(std::string(list) + "[" + std::to_string(i) + "]"), f.problems());
}

ClearanceMinimum ReadMinimum(const JsonFields& f, const char* min_key, const char* t_key, const char* pair_key) {
  ClearanceMinimum m;
  m.min_m = f.Number(min_key);
  m.t_s = f.Number(t_key);
  m.pair = f.Pair(pair_key);
  return m;
}

// clearance.per_robot.NAME and the like: an object of minima by name (null: unknown).
std::map<std::string, ClearanceMinimum> ReadMinima(const JsonFields& by_name) {
  namespace k = keys::clearance::minimum;
  std::map<std::string, ClearanceMinimum> out;
  for (const auto& [name, value] : by_name.Items()) {
    const JsonFields m(value, by_name.Path(name), by_name.problems());
    out[name] = ReadMinimum(m, k::kMinM, k::kTS, k::kPair);
  }
  return out;
}

std::optional<std::vector<PhaseRecord>> ReadPhases(const JsonFields& f) {
  namespace k = keys::phases;
  const json* a = f.Array(keys::kPhases);
  if (!a) return std::nullopt;
  std::vector<PhaseRecord> phases;
  for (size_t i = 0; i < a->size(); ++i) {
    const JsonFields p = Item(f, keys::kPhases, *a, i);
    const auto state = p.String(k::kState);
    const auto t0 = p.Number(k::kTStart), t1 = p.Number(k::kTEnd);
    if (state && t0 && t1) phases.push_back({*state, *t0, *t1});
  }
  return phases;
}

std::optional<std::map<std::string, SummaryRecord::ContactCount>> ReadContacts(const JsonFields& f) {
  namespace k = keys::contacts;
  if (!f.present()) return std::nullopt;
  std::map<std::string, SummaryRecord::ContactCount> counts;
  for (const auto& [kind, value] : f.Items()) {
    const JsonFields c(value, f.Path(kind), f.problems());
    counts[kind] = {c.Integer(k::kCount), c.Integer(k::kTicks), c.Integer(k::kCritical), c.Integer(k::kStanding),
                    c.Integer(k::kUnplanned)};
  }
  return counts;
}

void ReadWatcher(const JsonFields& w, SummaryRecord::Perception::Watcher* rec) {
  namespace k = keys::perception::watchers;
  rec->time_blind_s = w.Number(k::kTimeBlindS);
  rec->time_frozen_s = w.Number(k::kTimeFrozenS);
  rec->frames_dropped = w.Integer(k::kFramesDropped);
  rec->frames_motion_blurred = w.Integer(k::kFramesMotionBlurred);
  rec->subframes_per_blurred_frame = w.Number(k::kSubframesPerBlurredFrame);
  rec->max_image_motion_px = w.Number(k::kMaxImageMotionPx);
  for (const auto& [person, sec] : w.Object(k::kTimeHiddenS).Items()) {
    if (sec->is_number()) rec->time_hidden_s[person] = sec->get<double>();
  }
}

SummaryRecord::Perception::Consistency ReadConsistency(const JsonFields& c) {
  namespace k = keys::perception::consistency;
  SummaryRecord::Perception::Consistency rec;
  rec.nees_mean = c.Number(k::kNeesMean);
  rec.n_eff = c.Number(k::kNEff);
  rec.samples = c.Number(k::kSamples);
  rec.standing_samples = c.Number(k::kStandingSamples);
  rec.standing_spots = c.Number(k::kStandingSpots);
  rec.nees_mean_standing = c.Number(k::kNeesMeanStanding);
  rec.nees_mean_moving = c.Number(k::kNeesMeanMoving);
  rec.n_eff_moving = c.Number(k::kNEffMoving);
  rec.band_moving = c.Vec2(k::kNeesBand95Moving);
  rec.inside_band_moving = c.Bool(k::kInsideBandMoving);
  rec.band = c.Vec2(k::kNeesBand95);
  rec.inside_band = c.Bool(k::kInsideBand);
  const JsonFields ex = c.Object(k::kExceedKSigma), ga = c.Object(k::kExceedGaussian);
  for (size_t i = 0; i < 3; ++i) {
    rec.exceed[i] = ex.Number(k::kByK[i]);
    rec.gaussian[i] = ga.Number(k::kByK[i]);
  }
  return rec;
}

void ReadPerception(const JsonFields& f, SummaryRecord::Perception* p) {
  namespace k = keys::perception;
  p->mode = f.String(k::kMode);
  p->position_rmse_m = f.Number(k::kPositionRmseM);
  p->max_position_error_m = f.Number(k::kMaxPositionErrorM);
  p->id_swaps = f.Integer(k::kIdSwaps);
  if (const JsonFields c = f.Object(k::kConsistency); c.present()) p->consistency = ReadConsistency(c);
  const JsonFields link = f.Object(k::kLink);
  p->link_sent = link.Integer(k::link::kSent);
  p->link_dropped = link.Integer(k::link::kDropped);
  const JsonFields cams = f.Object(k::kWatchers);
  for (const auto& [name, value] : cams.Items()) {
    ReadWatcher(JsonFields(value, cams.Path(name), f.problems()), &p->watchers[name]);
  }
}

void ReadCell(const JsonFields& f, SummaryRecord::Cell* cell) {
  namespace k = keys::cell;
  cell->recorded = f.present();
  cell->floor_size = f.Vec2(k::kFloorSize);
  if (const json* a = f.Array(k::kStations)) {
    namespace sk = k::stations;
    for (size_t i = 0; i < a->size(); ++i) {
      const JsonFields s = Item(f, k::kStations, *a, i);
      const auto name = s.String(sk::kName);
      const auto x = s.Number(sk::kX), y = s.Number(sk::kY);
      if (!x || !y) continue;  // a station without a position cannot be drawn
      cell->stations.push_back({name.value_or("?"), s.String(sk::kKind).value_or(""), *x, *y, s.Number(sk::kSize)});
    }
  }
  if (const json* a = f.Array(k::kOccluders)) {
    namespace ok = k::occluders;
    for (size_t i = 0; i < a->size(); ++i) {
      const JsonFields o = Item(f, k::kOccluders, *a, i);
      const auto x = o.Number(ok::kX), y = o.Number(ok::kY), sx = o.Number(ok::kSizeX), sy = o.Number(ok::kSizeY);
      if (!x || !y || !sx || !sy) continue;  // an occluder without a footprint cannot be drawn
      cell->occluders.push_back(
          {o.String(ok::kName).value_or("?"), *x, *y, *sx, *sy, o.Number(ok::kYawDeg).value_or(0.0)});
    }
  }
  if (const json* a = f.Array(k::kWatchers)) {
    namespace wk = k::watchers;
    for (size_t i = 0; i < a->size(); ++i) {
      const JsonFields w = Item(f, k::kWatchers, *a, i);
      const auto x = w.Number(wk::kX), y = w.Number(wk::kY);
      if (!x || !y) continue;
      cell->watchers.push_back({w.String(wk::kName).value_or("?"), *x, *y, w.Number(wk::kZ).value_or(0.0)});
    }
  }
  if (const json* a = f.Array(k::kWorkers)) {
    for (const auto& w : *a) {
      if (w.is_string()) cell->workers.push_back(w.get<std::string>());
    }
  }
}

void ReadClearance(const JsonFields& f, SummaryRecord::Clearance* c) {
  namespace k = keys::clearance;
  c->recorded = f.present();
  c->backend = f.String(k::kBackend);
  c->human = ReadMinimum(f, k::kMinHumanM, k::kMinHumanTS, k::kMinHumanPair);
  c->witness_robot_W = f.Vec3(k::kMinHumanWitnessRobot);
  c->witness_human_W = f.Vec3(k::kMinHumanWitnessHuman);
  c->per_robot = ReadMinima(f.Object(k::kPerRobot));
  // Each person's own minimum (absent in runs before several persons; null: unknown).
  c->per_person = ReadMinima(f.Object(k::kPerPerson));
  const JsonFields load = f.Object(k::kLoad);
  if (load.present()) c->load = ReadMinimum(load, k::minimum::kMinM, k::minimum::kTS, k::minimum::kPair);
  c->station = ReadMinimum(f, k::kMinStationM, k::kMinStationTS, k::kMinStationPair);
  c->unknown_ticks = f.Integer(k::kUnknownTicks);
  c->ticks_checked = f.Integer(k::kTicksChecked);
}

void ReadSsm(const JsonFields& f, SummaryRecord::Ssm* s) {
  namespace k = keys::ssm;
  s->recorded = f.present();
  s->worst_margin_m = f.Number(k::kWorstMarginM);
  s->worst_t_s = f.Number(k::kWorstTS);
  s->worst_sp_m = f.Number(k::kWorstSpM);
  s->violations = f.Integer(k::kViolations);
  s->violation_time_s = f.Number(k::kViolationTimeS);
  // Every parameter as recorded, by its name in the file (the report's table).
  for (const auto& [name, value] : f.Object(k::kParams).Items()) {
    if (!value->is_null()) s->params.emplace_back(name, JsonFields::AsText(*value));
  }
}

void ReadBeliefVsTruth(const JsonFields& f, SummaryRecord::BeliefVsTruth* b) {
  namespace k = keys::belief_vs_truth;
  b->recorded = f.present();
  b->events = f.Integer(k::kEvents);
  b->time_s = f.Number(k::kTimeS);
}

void ReadVerdict(const JsonFields& f, SummaryRecord::Verdict* v) {
  namespace k = keys::verdict;
  v->recorded = f.present();
  v->result = f.String(k::kResult);
  if (const json* a = f.Array(k::kCriteria)) {
    namespace ck = k::criteria;
    for (size_t i = 0; i < a->size(); ++i) {
      const JsonFields c = Item(f, k::kCriteria, *a, i);
      if (!c.present()) continue;
      // Runs from before reported rows have no "judged": every row was a criterion.
      v->criteria.push_back({c.Text(ck::kName).value_or("(unnamed criterion)"), c.Text(ck::kThreshold).value_or(""),
                             c.Text(ck::kValue).value_or(""), c.Bool(ck::kPass), c.Bool(ck::kJudged).value_or(true)});
    }
  }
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
  const JsonFields f(&j, "", &s.problems);
  s.scenario = f.String(keys::kScenario);
  s.scenario_file = f.String(keys::kScenarioFile);
  s.scenario_sha256 = f.String(keys::kScenarioSha256);
  const JsonFields program = f.Object(keys::kProgram);
  s.program_name = program.String(keys::program::kName);
  s.program_version = program.String(keys::program::kVersion);
  s.program_git = program.String(keys::program::kGit);
  s.date = f.String(keys::kDate);
  if (const auto seed = f.Integer(keys::kSeed); seed && *seed >= 0) s.seed = static_cast<std::uint64_t>(*seed);
  s.duration_s = f.Number(keys::kDurationS);
  s.ticks = f.Integer(keys::kTicks);
  s.wall_time_s = f.Number(keys::kWallTimeS);
  s.real_time_factor = f.Number(keys::kRealTimeFactor);

  s.phases = ReadPhases(f);
  s.f_min = f.Number(keys::kFMin);
  s.f_min_observed_scaling = f.Number(keys::kFMinObservedScaling);
  s.worst_scaling_undershoot = f.Number(keys::kWorstScalingUndershoot);
  s.task_completed = f.Bool(keys::kTaskCompleted);
  s.completion_time_s = f.Number(keys::kCompletionTimeS);
  s.nominal_completion_time_s = f.Number(keys::kNominalCompletionTimeS);
  s.task_start_s = f.Number(keys::kTaskStartS);
  s.task_error_final = f.Number(keys::kTaskErrorFinal);
  s.observer_error_final = f.Number(keys::kObserverErrorFinal);

  s.contacts = ReadContacts(f.Object(keys::kContacts));
  ReadPerception(f.Object(keys::kPerception), &s.perception);
  ReadCell(f.Object(keys::kCell), &s.cell);
  ReadClearance(f.Object(keys::kClearance), &s.clearance);
  ReadSsm(f.Object(keys::kSsm), &s.ssm);
  ReadBeliefVsTruth(f.Object(keys::kBeliefVsTruth), &s.belief_vs_truth);
  ReadVerdict(f.Object(keys::kVerdict), &s.verdict);
  return s;
}

}  // namespace safecell::validation
