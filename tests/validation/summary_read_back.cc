// ExpectReadBack (summary_fixture.h): field by field, every value a
// SummaryRecord holds against the RunSummary and the cell summary.json was
// written from; unknown values (null in the file) must be nullopt.
#include <gtest/gtest.h>

#include "safecell_build_info.h"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/validation/summary_fixture.h"
#include "validation/json_fields.h"
#include "validation/summary_keys.h"

namespace safecell::testing {

namespace {

using runner::RunSummary;
using validation::SummaryRecord;

template <class T>
std::optional<T> Some(T v) {
  return v;
}
std::optional<double> Finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }
std::optional<std::array<std::string, 2>> PairOf(const RunSummary::Extreme& e) {
  return e.value ? Some(std::array<std::string, 2>{e.body_a, e.body_b}) : std::nullopt;
}

void ExpectMinimum(const validation::ClearanceMinimum& got, const RunSummary::Extreme& e, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(got.min_m, e.value);
  EXPECT_EQ(got.t_s, e.value ? e.t : std::nullopt);
  EXPECT_EQ(got.pair, PairOf(e));
}

void ExpectPerception(const RunSummary& s, const SummaryRecord::Perception& r) {
  SCOPED_TRACE("perception");
  const auto& p = s.perception;
  const bool watchers = p.mode == scenario::PerceptionMode::kWatchers;
  const bool known = p.valid_ticks > 0;
  EXPECT_EQ(r.mode, Some(std::string(scenario::ToString(p.mode))));
  EXPECT_EQ(r.position_rmse_m, known ? Finite(p.position_rmse()) : std::nullopt);
  EXPECT_EQ(r.max_position_error_m, known ? Finite(p.max_position_error) : std::nullopt);
  EXPECT_EQ(r.link_sent, watchers ? Some(p.link_sent) : std::nullopt);
  EXPECT_EQ(r.link_dropped, watchers ? Some(p.link_dropped) : std::nullopt);
  EXPECT_EQ(r.id_swaps, watchers ? Some(p.id_swaps) : std::nullopt);
  const auto& cf = p.consistency;
  ASSERT_EQ(r.consistency.has_value(), cf.samples > 0);
  if (r.consistency) {
    EXPECT_EQ(r.consistency->nees_mean, Finite(cf.nees_mean));
    EXPECT_EQ(r.consistency->n_eff, Finite(cf.n_eff));
    EXPECT_EQ(r.consistency->samples, Some(static_cast<double>(cf.samples)));
    EXPECT_EQ(r.consistency->standing_samples, Some(static_cast<double>(cf.standing)));
    const bool standing = cf.standing > 0, moving = cf.moving() > 0;
    EXPECT_EQ(r.consistency->nees_mean_standing, standing ? Finite(cf.nees_mean_standing) : std::nullopt);
    EXPECT_EQ(r.consistency->nees_mean_moving, moving ? Finite(cf.nees_mean_moving) : std::nullopt);
    EXPECT_EQ(r.consistency->n_eff_moving, moving ? Finite(cf.n_eff_moving) : std::nullopt);
    EXPECT_EQ(r.consistency->band_moving,
              moving ? Some(std::array<double, 2>{cf.band_moving_lo, cf.band_moving_hi}) : std::nullopt);
    EXPECT_EQ(r.consistency->inside_band_moving, moving ? Some(cf.moving_inside_band()) : std::nullopt);
    EXPECT_EQ(r.consistency->standing_spots, Some(static_cast<double>(cf.standing_spots)));
    EXPECT_EQ(r.consistency->band, Some(std::array<double, 2>{cf.band_lo, cf.band_hi}));
    EXPECT_EQ(r.consistency->inside_band, Some(cf.inside_band()));
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(r.consistency->exceed[k], Finite(cf.exceed[k])) << "k = " << k + 1;
      EXPECT_EQ(r.consistency->gaussian[k], Some(validation::ConsistencyFigures::kGaussian[k])) << "k = " << k + 1;
    }
  }
  ASSERT_EQ(r.watchers.size(), p.cameras.size());
  for (const auto& [name, c] : p.cameras) {
    SCOPED_TRACE("watcher " + name);
    ASSERT_EQ(r.watchers.count(name), 1u);
    const auto& w = r.watchers.at(name);
    const bool blurred = c.blurred > 0;
    EXPECT_EQ(w.time_blind_s, Finite(c.blind_s));
    EXPECT_EQ(w.time_frozen_s, Finite(c.frozen_s));
    EXPECT_EQ(w.frames_dropped, Some(c.dropped));
    EXPECT_EQ(w.frames_motion_blurred, Some(c.blurred));
    EXPECT_EQ(w.subframes_per_blurred_frame,
              blurred ? Some(static_cast<double>(c.subframes) / static_cast<double>(c.blurred)) : std::nullopt);
    EXPECT_EQ(w.max_image_motion_px, blurred ? Finite(c.max_motion_px) : std::nullopt);
    EXPECT_EQ(w.time_hidden_s, c.hidden_s);
  }
}

void ExpectCell(const scenario::ScenarioConfig& c, const SummaryRecord::Cell& r) {
  SCOPED_TRACE("cell");
  using Kind = scenario::StationConfig::Kind;
  EXPECT_TRUE(r.recorded);
  EXPECT_EQ(r.floor_size, Some(std::array<double, 2>{c.floor_size.x(), c.floor_size.y()}));
  ASSERT_EQ(r.stations.size(), c.stations.size());
  for (size_t i = 0; i < c.stations.size(); ++i) {
    const auto& st = c.stations[i];
    const auto& got = r.stations[i];
    const bool solid = st.kind == Kind::kPicking || st.kind == Kind::kDepositing;
    EXPECT_EQ(got.name, st.name);
    EXPECT_EQ(got.kind, st.kind == Kind::kPicking        ? "picking"
                        : st.kind == Kind::kDepositing   ? "depositing"
                        : st.kind == Kind::kOperatorBase ? "operator_base"
                                                         : "waypoint");
    EXPECT_EQ(got.x, st.position.x());
    EXPECT_EQ(got.y, st.position.y());
    EXPECT_EQ(got.size, solid ? Some(0.7) : std::nullopt);
  }
  ASSERT_EQ(r.occluders.size(), c.occluders.size());
  for (size_t i = 0; i < c.occluders.size(); ++i) {
    const auto& oc = c.occluders[i];
    const auto& got = r.occluders[i];
    EXPECT_EQ(got.name, oc.name);
    EXPECT_EQ(got.x, oc.position.x());
    EXPECT_EQ(got.y, oc.position.y());
    EXPECT_EQ(got.size_x, oc.size.x());
    EXPECT_EQ(got.size_y, oc.size.y());
    EXPECT_EQ(got.yaw_deg, oc.yaw * 180.0 / M_PI);
  }
  ASSERT_EQ(r.watchers.size(), c.watchers.size());
  for (size_t i = 0; i < c.watchers.size(); ++i) {
    EXPECT_EQ(r.watchers[i].name, c.watchers[i].name);
    EXPECT_EQ(r.watchers[i].x, c.watchers[i].position.x());
    EXPECT_EQ(r.watchers[i].y, c.watchers[i].position.y());
    EXPECT_EQ(r.watchers[i].z, c.watchers[i].position.z());
  }
  ASSERT_EQ(r.workers.size(), c.workers.size());
  for (size_t i = 0; i < c.workers.size(); ++i) EXPECT_EQ(r.workers[i], c.workers[i].name);
}

void ExpectValidation(const RunSummary& s, const SummaryRecord& r) {
  SCOPED_TRACE("clearance, ssm, belief_vs_truth");
  const auto& c = s.clearance;
  EXPECT_EQ(r.clearance.recorded, c.ran);
  EXPECT_EQ(r.ssm.recorded, c.ran);
  EXPECT_EQ(r.belief_vs_truth.recorded, c.ran);
  if (!c.ran) return;
  auto vec = [](const RunSummary::Extreme& e, const Eigen::Vector3d& v) {
    return e.value ? Some(std::array<double, 3>{v.x(), v.y(), v.z()}) : std::nullopt;
  };
  EXPECT_EQ(r.clearance.backend, Some(c.backend));
  ExpectMinimum(r.clearance.human, c.human, "human");
  EXPECT_EQ(r.clearance.witness_robot_W, vec(c.human, c.human.p_WA));
  EXPECT_EQ(r.clearance.witness_human_W, vec(c.human, c.human.p_WB));
  ASSERT_EQ(r.clearance.per_robot.size(), c.per_robot.size());
  for (const auto& [name, e] : c.per_robot) ExpectMinimum(r.clearance.per_robot.at(name), e, "per_robot " + name);
  ASSERT_EQ(r.clearance.per_person.size(), c.per_person.size());
  for (const auto& [name, e] : c.per_person) ExpectMinimum(r.clearance.per_person.at(name), e, "per_person " + name);
  ASSERT_EQ(r.clearance.load.has_value(), c.load.value.has_value());
  if (r.clearance.load) ExpectMinimum(*r.clearance.load, c.load, "load");
  ExpectMinimum(r.clearance.station, c.station, "station");
  EXPECT_EQ(r.clearance.unknown_ticks, Some(c.unknown_ticks));
  EXPECT_EQ(r.clearance.ticks_checked, Some(c.ticks_checked));

  EXPECT_EQ(r.ssm.worst_margin_m, s.ssm.worst_margin);
  EXPECT_EQ(r.ssm.worst_t_s, s.ssm.worst_t);
  EXPECT_EQ(r.ssm.worst_sp_m, s.ssm.worst_sp);
  EXPECT_EQ(r.ssm.violations, Some(s.ssm.violations));
  EXPECT_EQ(r.ssm.violation_time_s, Finite(s.ssm.violation_time_s));
  // Every parameter by its name, as text the way the reader shows it.
  namespace k = validation::summary_keys::ssm::params;
  const auto& sp = s.ssm.params;
  auto text = [](const nlohmann::json& v) { return validation::JsonFields::AsText(v); };
  const std::map<std::string, std::string> want = {
      {k::kHumanSpeedMS, text(sp.human_speed)},     {k::kHumanSpeedNearMS, text(sp.human_speed_near)},
      {k::kLimbSpeedMS, text(sp.limb_speed)},       {k::kReactionTimeS, text(sp.reaction_time)},
      {k::kRobotDecelerationMS2, text(sp.robot_deceleration)}, {k::kIntrusionCM, text(sp.intrusion)},
      {k::kZD, s.ssm.z_d},                          {k::kZRM, text(sp.robot_uncertainty)},
      {k::kStandstillSpeedMS, text(sp.standstill_speed)}};
  const std::map<std::string, std::string> got(r.ssm.params.begin(), r.ssm.params.end());
  EXPECT_EQ(got, want);
  EXPECT_EQ(got.size(), r.ssm.params.size());  // no name twice

  EXPECT_EQ(r.belief_vs_truth.events, Some(s.belief_events));
  EXPECT_EQ(r.belief_vs_truth.time_s, Finite(s.belief_time_s));
}

}  // namespace

// Every value the record holds against the summary and the cell it was written from.
void ExpectReadBack(const RunSummary& s, const scenario::ScenarioConfig& cell, const SummaryRecord& r) {
  EXPECT_TRUE(r.problems.empty()) << r.problems.size() << " problems, the first: " << r.problems.front();
  EXPECT_EQ(r.scenario, Some(s.scenario));
  EXPECT_EQ(r.scenario_file, Some(s.scenario_file));
  EXPECT_EQ(r.scenario_sha256, Some(s.scenario_sha256));
  EXPECT_EQ(r.program_name, Some(std::string("safecell")));
  EXPECT_EQ(r.program_version, Some(std::string(SAFECELL_BUILD_VERSION)));
  const std::string commit = SAFECELL_BUILD_COMMIT;
  EXPECT_EQ(r.program_git, commit.empty() ? std::nullopt : Some(commit));
  EXPECT_EQ(r.date, Some(s.date));
  EXPECT_EQ(r.seed, Some(s.seed));
  EXPECT_EQ(r.duration_s, Finite(s.duration_s));
  EXPECT_EQ(r.ticks, Some(s.ticks));
  EXPECT_EQ(r.wall_time_s, Finite(s.wall_time_s));
  EXPECT_EQ(r.real_time_factor, Finite(s.real_time_factor));

  ASSERT_TRUE(r.phases.has_value());
  ASSERT_EQ(r.phases->size(), s.phases.size());
  for (size_t i = 0; i < s.phases.size(); ++i) {
    EXPECT_EQ((*r.phases)[i].state, s.phases[i].state);
    EXPECT_EQ((*r.phases)[i].t_start, s.phases[i].t_start);
    EXPECT_EQ((*r.phases)[i].t_end, s.phases[i].t_end);
  }
  EXPECT_EQ(r.f_min, Finite(s.f_min));
  EXPECT_EQ(r.f_min_observed_scaling, Finite(s.f_min_observed_scaling));
  EXPECT_EQ(r.worst_scaling_undershoot, Finite(s.worst_scaling_undershoot));
  EXPECT_EQ(r.task_completed, Some(s.task_completed));
  EXPECT_EQ(r.completion_time_s, Finite(s.completion_time_s));
  EXPECT_EQ(r.nominal_completion_time_s, Finite(s.nominal_completion_time_s));
  EXPECT_EQ(r.task_start_s, s.task_start_s >= 0.0 ? Finite(s.task_start_s) : std::nullopt);
  EXPECT_EQ(r.task_error_final, Finite(s.task_error_final));
  EXPECT_EQ(r.observer_error_final, Finite(s.observer_error_final));

  ASSERT_EQ(r.contacts.has_value(), s.world_enabled);
  if (r.contacts) {
    using K = twin::ContactKind;
    ASSERT_EQ(r.contacts->size(), s.contacts.size());
    for (const auto& [kind, n] : s.contacts) {
      SCOPED_TRACE(std::string("contacts ") + twin::ToString(kind));
      ASSERT_EQ(r.contacts->count(twin::ToString(kind)), 1u);
      const auto& got = r.contacts->at(twin::ToString(kind));
      const bool human = kind == K::kRobotHuman || kind == K::kLoadHuman;
      const bool furniture =
          kind == K::kRobotStation || kind == K::kRobotLoad || kind == K::kLoadStation || kind == K::kLoadLoad;
      EXPECT_EQ(got.count, Some(n.count));
      EXPECT_EQ(got.ticks, Some(n.ticks));
      EXPECT_EQ(got.critical, human ? Some(n.critical) : std::nullopt);
      EXPECT_EQ(got.standing, human ? Some(n.standing) : std::nullopt);
      EXPECT_EQ(got.unplanned, furniture ? Some(n.unplanned) : std::nullopt);
    }
  }
  ExpectPerception(s, r.perception);
  ExpectCell(cell, r.cell);
  ExpectValidation(s, r);

  EXPECT_TRUE(r.verdict.recorded);
  EXPECT_EQ(r.verdict.result, Some(std::string(s.verdict.pass ? "PASS" : "FAIL")));
  ASSERT_EQ(r.verdict.criteria.size(), s.verdict.criteria.size());
  for (size_t i = 0; i < s.verdict.criteria.size(); ++i) {
    const auto& want = s.verdict.criteria[i];
    const auto& got = r.verdict.criteria[i];
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.threshold, want.threshold);
    EXPECT_EQ(got.value, want.value);
    EXPECT_EQ(got.pass, want.pass) << want.name;
    EXPECT_EQ(got.judged, want.judged) << want.name;
  }
}

}  // namespace safecell::testing
