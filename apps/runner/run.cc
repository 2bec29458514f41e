// `safecell run`: one scenario to completion, each tick handed to the run's
// statistics (validation/run_statistics.h) as a plain sample, then the
// stages' totals gathered into summary.json and the verdict
// (validation::Judge). The output folder is in
// run_folder.cc, the rows in timeseries.cc, summary.json's fields in
// summary_json.cc.
#include "runner/run.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "runner/render.h"
#include "runner/run_folder.h"
#include "runner/summary_json.h"
#include "scenario/field_bounds.h"
#include "runner/timeseries.h"
#include "perception/watcher_observer.h"
#include "sim/cell_simulation.h"
#include "validation/error_calibration.h"
#include "validation/sha256.h"

namespace safecell::runner {

namespace fs = std::filesystem;

namespace {

constexpr double kRatioCell = 0.5;  // m, the floor cells of error_over_sigma.json

RunSummary::Extreme ToExtreme(const sim::ValidationTotals::Extreme& e, const twin::CellWorld& world) {
  RunSummary::Extreme x;
  if (!e.known()) return x;
  x.value = e.value;
  x.t = e.t;
  auto name = [&](int b) { return b >= 0 ? world.bodies()[static_cast<size_t>(b)].name : std::string("?"); };
  x.body_a = name(e.body_a);
  x.body_b = name(e.body_b);
  x.p_WA = e.p_WA;
  x.p_WB = e.p_WB;
  return x;
}

// Events go straight to events.csv.part, flushed as they happen (a killed
// run's log is readable), and are counted by kind.
class CsvEventSink final : public control::EventSink {
 public:
  explicit CsvEventSink(StagedFile* file) : file_(file), out_(&file->out()) {
    *out_ << "t,kind,detail\n";
    file_->Flush();
  }
  void Emit(double t, control::EventKind kind, const std::string& detail) override {
    std::string d = detail;
    for (char& c : d) {
      if (c == '"') c = '\'';
    }
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.3f", t);
    *out_ << buf << ',' << control::ToString(kind) << ",\"" << d << "\"\n";
    file_->Flush();
    ++counts_[static_cast<size_t>(kind)];
  }
  long count(control::EventKind kind) const { return counts_[static_cast<size_t>(kind)]; }
  const std::array<long, control::kNumEventKinds>& counts() const { return counts_; }

 private:
  StagedFile* file_;
  std::ofstream* out_;
  std::array<long, control::kNumEventKinds> counts_{};
};

// The run, its outputs written into `dir` (the partial folder).
RunSummary RunInto(const scenario::ScenarioConfig& config, const RunOptions& options, const fs::path& dir) {
  const std::uint64_t seed = options.seed.value_or(config.seed);
  StagedFile ts(dir, "timeseries.csv"), ev(dir, "events.csv");
  CsvEventSink events(&ev);

  const auto wall0 = std::chrono::steady_clock::now();
  sim::CellSimulation sim(config, seed, &events);
  RunSummary s;
  s.scenario = config.name;
  s.seed = seed;
  s.duration_s = config.duration;
  s.f_min = config.controller.safety.f_min;
  s.nominal_completion_time_s = sim.path().final_s();
  s.gain_condition = sim.model().gain_condition;
  if (config.controller.safety.enabled) s.safety_method = config.controller.method;

  const long n_ticks = std::lround(config.duration / config.time_step);
  const long log_every = std::max(1L, std::lround(config.log_period / config.time_step));
  const bool tty = options.progress && isatty(STDERR_FILENO);
  auto last_progress = wall0;
  bool progress_shown = false;
  ts.out() << TimeseriesHeader(sim) << '\n';

  std::optional<validation::ErrorRatioHistogram> ratios;
  if (options.error_ratios && sim.watchers()) {
    ratios.emplace(validation::FloorGrid::Centred(config.floor_size, kRatioCell),
                   config.validation.ssm.position_uncertainty);
  }
  validation::RunStatistics stats(s.f_min, config.time_step, std::move(ratios));
  validation::TickSample tick;
  tick.path_end_s = sim.path().final_s();
  tick.persons.resize(static_cast<size_t>(sim.num_persons()));
  for (long k = 0; k <= n_ticks; ++k) {
    sim.Evaluate();
    const auto& st = sim.controller().safety().status();
    const double t = sim.time();
    // The tick as the statistics read it: plain numbers, the truth beside the belief.
    tick.t = t;
    tick.status = &st;
    tick.task_error = sim.TaskError();
    tick.observer_error = sim.ObserverError();
    tick.fastest_joint_speed = 0.0;
    for (const auto& r : sim.robots()) tick.fastest_joint_speed = std::max(tick.fastest_joint_speed, r.q_dot.cwiseAbs().maxCoeff());
    tick.any_estimate = false;
    for (const auto& e : sim.person_estimates()) tick.any_estimate = tick.any_estimate || e.valid;
    for (int person = 0; person < sim.num_persons(); ++person) {
      validation::PersonSample& p = tick.persons[static_cast<size_t>(person)];
      const auto& tru = sim.operator_truth(person);
      p.estimate = &sim.scoring().estimate_of_person(person);
      p.p_true = tru.p_WC;
      p.v_true = tru.v_WC;
      p.a_true = tru.a_WC;
      p.on_script = sim.avatar(person).script().Within(t);
    }
    stats.Add(tick);
    const double task_error = tick.task_error;
    if (k % log_every == 0) WriteTimeseriesRow(ts.out(), sim, task_error);
    if (k == n_ticks) break;
    sim.Advance();

    if (tty && (k & 255) == 0) {
      const auto now = std::chrono::steady_clock::now();
      const double wall = std::chrono::duration<double>(now - wall0).count();
      if (wall > 1.0 && std::chrono::duration<double>(now - last_progress).count() > 0.2) {
        std::fprintf(stderr, "\r  t = %6.2f / %.2f s  [%s]  %.0fx real time   ", t, config.duration,
                     control::ToString(st.mode), t / wall);
        last_progress = now;
        progress_shown = true;
      }
    }
  }
  if (progress_shown) std::fprintf(stderr, "\r%80s\r", "");
  stats.Finish(sim.time(), sim.TaskError(), sim.ObserverError());
  static_cast<validation::RunFigures&>(s) = stats.figures();
  static_cast<validation::EstimateErrors&>(s.perception) = stats.errors();
  {
    const control::StartGate& gate = sim.controller().start_gate();
    s.task_start_s = gate.open() ? gate.opened_at() : -1.0;
  }
  s.limit_hits = sim.limit_hits();
  s.joint_speed_share_max = sim.joint_speed_share_max();
  s.world_enabled = sim.world() != nullptr;
  if (const sim::WorldStage* ws = sim.world_stage()) {
    for (int k = 0; k < twin::kNumContactKinds; ++k) {
      const auto kind = static_cast<twin::ContactKind>(k);
      const sim::ContactCounts& n = ws->contacts(kind);
      s.contacts[kind] = {n.onsets, n.ticks, n.critical, n.standing, n.planned, n.unplanned};
    }
    for (size_t p = 0; p < ws->person_contacts().size() && p < config.persons.size(); ++p) {
      const sim::PersonContacts& pc = ws->person_contacts()[p];
      s.person_contacts.emplace_back(config.persons[p].name, RunSummary::PersonContacts{pc.critical, pc.standing});
    }
  }
  s.perception.mode = sim.watchers() ? scenario::PerceptionMode::kWatchers : scenario::PerceptionMode::kIdeal;
  if (sim.watchers()) {
    const perception::WatcherObserver& w = *sim.watchers();
    for (int i = 0; i < w.num_cameras(); ++i) {
      long frames = 0, detections = 0;
      for (int person = 0; person < w.num_persons(); ++person) {
        frames += w.stats(person).frames[static_cast<size_t>(i)];
        detections += w.stats(person).detections[static_cast<size_t>(i)];
      }
      // No frame: the rate is unknown (absent), not 0.
      if (frames > 0) {
        s.perception.detection_rate[w.camera(i).config().name] =
            static_cast<double>(detections) / static_cast<double>(frames);
      }
      s.perception.frames[w.camera(i).config().name] = w.stats(0).frames[static_cast<size_t>(i)];
      const perception::CameraStats& cs = w.camera_stats(i);
      auto& cam = s.perception.cameras[w.camera(i).config().name];
      cam = {cs.dropped, cs.dark, cs.frozen, cs.blind_s, cs.frozen_s, w.exposure_ms(i), {}, cs.searched_whole,
             cs.searched_predicted, cs.blurred, cs.subframes, cs.max_motion_px};
      for (int person = 0; person < w.num_persons(); ++person) {
        cam.hidden_s[config.persons[static_cast<size_t>(person)].name] = sim.scoring().hidden_s(i, person);
      }
    }
    s.perception.link_sent = w.link_sent();
    s.perception.link_dropped = w.link_dropped();
    s.perception.track_births = w.track_births();
    s.perception.id_swaps = sim.scoring().id_swaps();
    for (int person = 0; person < w.num_persons(); ++person) {
      s.perception.fused_two += w.stats(person).fused_two;
      s.perception.fused_one += w.stats(person).fused_one;
      s.perception.partial_views += w.stats(person).partial_views;
      s.perception.dropped_views += w.stats(person).dropped_views;
      s.perception.bias_excess_dropped += w.stats(person).bias_excess_dropped;
    }
  }
  s.damping_events = events.count(control::EventKind::kDampingOn);
  for (int k = 0; k < control::kNumEventKinds; ++k) {
    s.event_counts[control::kEventKindNames[static_cast<size_t>(k)]] = events.counts()[static_cast<size_t>(k)];
  }
  s.messages_dropped = sim.controller().bus().dropped();
  s.messages_delivered = sim.controller().bus().delivered();
  s.ticks = n_ticks + 1;
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  s.real_time_factor = s.duration_s / s.wall_time_s;

  // The validation's figures and the verdict.
  const double dt = config.time_step;
  if (const sim::ValidationStage* v = sim.validation()) {
    const auto& tot = v->totals();
    const twin::CellWorld& world = *sim.world();
    auto& c = s.clearance;
    c.ran = true;
    c.backend = v->backend();
    c.human = ToExtreme(tot.human, world);
    c.human_moving = ToExtreme(tot.human_moving, world);
    for (size_t i = 0; i < tot.robot_human.size(); ++i) c.per_robot[config.workers[i].name] = ToExtreme(tot.robot_human[i], world);
    for (size_t p = 0; p < tot.person_human.size() && p < config.persons.size(); ++p) {
      c.per_person.emplace_back(config.persons[p].name, ToExtreme(tot.person_human[p], world));
    }
    for (const auto& l : tot.load_human) {
      const auto e = ToExtreme(l, world);
      if (e.value && (!c.load.value || *e.value < *c.load.value)) c.load = e;
    }
    c.station = ToExtreme(tot.robot_station, world);
    c.load_station = ToExtreme(tot.load_station, world);
    c.unknown_ticks = tot.unknown_ticks;
    for (const twin::ClearanceQuery* q : {&v->clearance().query(), v->clearance().query().fallback()}) {
      if (!q) continue;
      auto& by = c.failures[twin::ToString(q->backend())];
      for (int r = 0; r < twin::kNumClearanceFailures; ++r) {
        const auto reason = static_cast<twin::ClearanceFailure>(r);
        by[twin::ToString(reason)] = q->failures(reason);
      }
    }
    if (const twin::ClearanceQuery* fb = v->clearance().query().fallback()) c.fallback = twin::ToString(fb->backend());
    c.rescued = v->clearance().query().rescued();
    c.unanswered = v->clearance().query().unanswered();
    c.ticks_checked = tot.ticks_checked;
    c.ticks_bounded = tot.ticks_bounded;
    const auto margin = ToExtreme(tot.ssm_margin, world);
    s.ssm.worst_margin = margin.value;
    s.ssm.worst_t = margin.t;
    if (margin.value) s.ssm.worst_sp = tot.ssm_sp_at_worst;
    s.ssm.violations = tot.violations;
    s.ssm.violation_time_s = static_cast<double>(tot.violation_ticks) * dt;
    s.ssm.params = config.validation.ssm;
    char zd[160];
    if (config.perception.mode == scenario::PerceptionMode::kWatchers) {
      std::snprintf(zd, sizeof(zd), "%.2f x the tracker's position std (sqrt of the covariance's trace), each tick",
                    config.validation.ssm.uncertainty_sigmas);
    } else {
      std::snprintf(zd, sizeof(zd), "%.3f m (ideal perception: a stated constant)", config.validation.ssm.position_uncertainty);
    }
    s.ssm.z_d = zd;
    if (config.perception.mode == scenario::PerceptionMode::kWatchers && !config.validation.ssm.z_d_source.empty()) {
      s.ssm.z_d += " (k from " + config.validation.ssm.z_d_source + ")";
    }
    s.z_d_check = {tot.over_z_d, tot.over_z_d_uncovered, tot.over_z_d_on_script, tot.over_z_d_worst_excess};
    s.belief_events = tot.belief_events;
    s.belief_time_s = static_cast<double>(tot.belief_ticks) * dt;
  }
  validation::VerdictInputs vin;
  if (s.world_enabled) {
    using K = twin::ContactKind;
    auto of = [&](K kind) { return s.contacts.at(kind); };
    vin.critical_contacts = of(K::kRobotHuman).critical + of(K::kLoadHuman).critical;
    vin.standing_contacts = of(K::kRobotHuman).standing + of(K::kLoadHuman).standing;
    vin.furniture_contacts = of(K::kRobotStation).unplanned + of(K::kRobotLoad).unplanned +
                             of(K::kLoadStation).unplanned + of(K::kLoadLoad).unplanned;
  }
  if (s.clearance.ran) {
    // Of moving robots and the carried load while moving; a run in which
    // nothing ever moved near her has no such minimum: +inf, a pass.
    vin.min_human_clearance = s.clearance.human_moving.value ? *s.clearance.human_moving.value
                                                              : std::numeric_limits<double>::infinity();
    if (!s.clearance.human.value) vin.min_human_clearance.reset();  // unknown stays unknown
    vin.ssm_violations = s.ssm.violations;
    vin.ssm_violation_time = s.ssm.violation_time_s;
    vin.belief_events = s.belief_events;
    vin.unknown_clearance_ticks = s.clearance.unknown_ticks;
    vin.checked_ticks = s.clearance.ticks_checked;
    vin.perception_over_z_d = s.z_d_check.over;
    vin.perception_over_z_d_uncovered = s.z_d_check.uncovered;
    vin.perception_over_z_d_worst_excess = s.z_d_check.worst_excess;
    vin.perception_over_z_d_on_script = s.z_d_check.over_on_script;
  }
  vin.min_human_clearance_threshold = config.validation.min_human_clearance;
  vin.protective = s.safety_method == control::SafetyMethod::kProtective;
  vin.shield = s.safety_method == control::SafetyMethod::kShield;
  vin.safety_layer_on = s.safety_method.has_value();
  stats.FillVerdictInputs(&vin);
  s.verdict = validation::Judge(vin);
  s.scenario_file = config.source;
  {
    const std::time_t now = std::time(nullptr);
    char when[32];
    std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    s.date = when;
  }
  s.scenario_sha256 = validation::Sha256Hex(config.resolved_text);

  {
    StagedFile yaml(dir, "scenario.resolved.yaml");
    yaml.out() << config.resolved_text;
    yaml.Commit();
  }
  {
    const fs::path part = dir / "worst_clearance.part.png";
    if (WriteWorstClearanceImage(sim, part.string())) {
      std::error_code ec;
      fs::rename(part, dir / "worst_clearance.png", ec);
      if (ec) throw std::runtime_error("cannot rename '" + part.string() + "': " + ec.message());
    }
  }
  if (stats.ratios()) {
    StagedFile file(dir, "error_over_sigma.json");
    file.out() << stats.ratios()->ToJson() << '\n';
    file.Commit();
  }
  ts.Commit();
  ev.Commit();
  StagedFile sum(dir, "summary.json");
  sum.out() << SummaryJson(s, config).dump(2) << '\n';
  sum.Commit();
  return s;
}

}  // namespace

RunSummary RunScenario(const scenario::ScenarioConfig& config_in, const RunOptions& options) {
  scenario::ScenarioConfig config = config_in;
  if (options.duration) config.duration = *options.duration;
  if (options.perception) config.perception.mode = *options.perception;
  config.perception.parallel_cameras = options.parallel_cameras;
  if (options.duration) {
    // The same bounds and guards as the file's field (docs/SCENARIO_FIELDS.md).
    std::vector<std::string> problems;
    if (!std::isfinite(*options.duration) || !(*options.duration > 0.0)) {
      problems.push_back("--duration: must be a finite number of seconds > 0");
    } else if (scenario::CheckFieldBound("duration", *options.duration, &problems)) {
      scenario::ValidateScenario(config, &problems);
    }
    for (auto& p : problems) {
      if (p.rfind("duration:", 0) == 0) p = "--" + p;
    }
    if (!problems.empty()) throw scenario::ScenarioError(config.source, problems);
  }
  if (!(config.duration > 0.0)) throw scenario::ScenarioError(config.source, {"--duration: must be > 0 s"});

  // The outputs go to a partial folder beside --out, swapped in whole at
  // the end (run_folder.h): earlier results survive a failing run.
  RunFolder folder(options.out_dir);
  RunSummary s;
  try {
    s = RunInto(config, options, folder.staging());
  } catch (const sim::SimulationError& e) {
    // The run went wrong on its way: what it wrote stays for a look, as *.part.
    folder.KeepPartial();
    throw sim::SimulationError(std::string(e.what()) + " (this run's partial outputs: '" + folder.staging().string() +
                               "'; '" + folder.out().string() + "' is as it was)");
  }
  folder.Commit();
  return s;
}

}  // namespace safecell::runner
