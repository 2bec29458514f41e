// summary.json from a run's RunSummary (docs/OUTPUTS.md); every key spelt
// as validation/summary_keys.h has it, which the report's reader shares.
#include "runner/summary_json.h"

#include "safecell_build_info.h"

#include <cmath>

#include "twin/cell_world.h"
#include "validation/summary_keys.h"

namespace safecell::runner {

namespace {

namespace keys = validation::summary_keys;

// The cell's layout for the report's top view.
nlohmann::json CellJson(const scenario::ScenarioConfig& c) {
  namespace k = keys::cell;
  nlohmann::json stations = nlohmann::json::array(), watchers = nlohmann::json::array(), workers = nlohmann::json::array();
  for (const auto& st : c.stations) {
    using Kind = scenario::StationConfig::Kind;
    const char* kind = st.kind == Kind::kPicking      ? "picking"
                       : st.kind == Kind::kDepositing ? "depositing"
                       : st.kind == Kind::kOperatorBase ? "operator_base"
                                                        : "waypoint";
    const bool solid = st.kind == Kind::kPicking || st.kind == Kind::kDepositing;
    stations.push_back({{k::stations::kName, st.name}, {k::stations::kKind, kind}, {k::stations::kX, st.position.x()},
                        {k::stations::kY, st.position.y()},
                        {k::stations::kSize, solid ? nlohmann::json(0.7) : nlohmann::json(nullptr)}});
  }
  nlohmann::json occluders = nlohmann::json::array();
  for (const auto& oc : c.occluders) {
    namespace o = k::occluders;
    occluders.push_back({{o::kName, oc.name}, {o::kX, oc.position.x()}, {o::kY, oc.position.y()},
                         {o::kSizeX, oc.size.x()}, {o::kSizeY, oc.size.y()}, {o::kHeight, oc.size.z()},
                         {o::kYawDeg, oc.yaw * 180.0 / M_PI}});
  }
  for (const auto& w : c.watchers) {
    namespace wk = k::watchers;
    watchers.push_back(
        {{wk::kName, w.name}, {wk::kX, w.position.x()}, {wk::kY, w.position.y()}, {wk::kZ, w.position.z()}});
  }
  for (const auto& w : c.workers) workers.push_back(w.name);
  return {{k::kFloorSize, {c.floor_size.x(), c.floor_size.y()}}, {k::kStations, stations}, {k::kOccluders, occluders},
          {k::kWatchers, watchers}, {k::kWorkers, workers}};
}

// perception: the estimates' error against the truth and the watchers' figures.
nlohmann::json PerceptionJson(const RunSummary& s) {
  namespace k = keys::perception;
  const auto& p = s.perception;
  const bool watchers = p.mode == scenario::PerceptionMode::kWatchers;
  // No valid estimate in the whole run: the errors are unknown (null), not 0.
  auto known = [&](double v) { return p.valid_ticks > 0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json per = {{k::kMode, scenario::ToString(p.mode)},
                        {k::kPositionRmseM, known(p.position_rmse())},
                        {k::kVelocityRmseMS, known(p.velocity_rmse())},
                        {k::kAccelerationRmseMS2, known(p.acceleration_rmse())},
                        {k::kMaxPositionErrorM, known(p.max_position_error)},
                        {k::kMeanLatencyS, known(p.mean_latency())},
                        {k::kTimeLostS, p.lost_s}};
  nlohmann::json rates = nlohmann::json::object();
  for (const auto& [name, rate] : p.detection_rate) rates[name] = rate;
  per[k::kDetectionRate] = rates;
  nlohmann::json frames = nlohmann::json::object();  // the rate's denominator: a rate from 1 frame says little
  for (const auto& [name, n] : p.frames) frames[name] = n;
  per[k::kFrames] = frames;
  nlohmann::json cams = nlohmann::json::object();
  for (const auto& [name, c] : p.cameras) {
    namespace w = k::watchers;
    nlohmann::json cam = {{w::kFramesDropped, c.dropped}, {w::kFramesDark, c.dark},   {w::kFramesFrozen, c.frozen},
                          {w::kTimeBlindS, c.blind_s},    {w::kTimeFrozenS, c.frozen_s},
                          {w::kExposureMs, c.exposure_ms}};
    nlohmann::json hidden = nlohmann::json::object();
    for (const auto& [person, sec] : c.hidden_s) hidden[person] = sec;
    cam[w::kTimeHiddenS] = hidden;
    cam[w::kFramesSearchedWhole] = c.searched_whole;
    cam[w::kFramesSearchedPredicted] = c.searched_predicted;
    cam[w::kFramesMotionBlurred] = c.blurred;
    // Unknown without a blurred frame: null, not 0.
    cam[w::kSubframesPerBlurredFrame] =
        c.blurred > 0 ? nlohmann::json(static_cast<double>(c.subframes) / static_cast<double>(c.blurred))
                      : nlohmann::json();
    cam[w::kMaxImageMotionPx] = c.blurred > 0 ? nlohmann::json(c.max_motion_px) : nlohmann::json();
    cams[name] = cam;
  }
  per[k::kWatchers] = cams;
  if (watchers) {
    per[k::kLink] = {{k::link::kSent, p.link_sent}, {k::link::kDropped, p.link_dropped}};
    per[k::kTrackBirths] = p.track_births;  // persons in look-alike vests (0 when every vest is distinct)
    per[k::kIdSwaps] = p.id_swaps;
  }
  // Null when no tick had a usable covariance (ideal perception: none).
  const validation::ConsistencyFigures& cf = p.consistency;
  if (cf.samples > 0) {
    namespace ck = k::consistency;
    auto by_k = [](const std::array<double, 3>& v) {
      return nlohmann::json{{ck::kByK[0], v[0]}, {ck::kByK[1], v[1]}, {ck::kByK[2], v[2]}};
    };
    per[k::kConsistency] = {{ck::kSamples, cf.samples},
                            {ck::kSingular, cf.singular},
                            {ck::kNeesMean, cf.nees_mean},
                            {ck::kNeesDof, 2},
                            {ck::kNEff, cf.n_eff},
                            {ck::kStandingSamples, cf.standing},
                            {ck::kStandingSpots, cf.standing_spots},
                            {ck::kNeesMeanStanding, cf.standing > 0 ? nlohmann::json(cf.nees_mean_standing) : nlohmann::json()},
                            {ck::kNeesMeanMoving, cf.moving() > 0 ? nlohmann::json(cf.nees_mean_moving) : nlohmann::json()},
                            {ck::kNEffMoving, cf.moving() > 0 ? nlohmann::json(cf.n_eff_moving) : nlohmann::json()},
                            {ck::kNeesBand95Moving, cf.moving() > 0 ? nlohmann::json({cf.band_moving_lo, cf.band_moving_hi})
                                                                   : nlohmann::json()},
                            {ck::kInsideBandMoving, cf.moving() > 0 ? nlohmann::json(cf.moving_inside_band()) : nlohmann::json()},
                            {ck::kNeesBand95, {cf.band_lo, cf.band_hi}},
                            {ck::kInsideBand, cf.inside_band()},
                            {ck::kExceedKSigma, by_k(cf.exceed)},
                            {ck::kExceedKSigmaRadius, by_k(cf.exceed_radius)},
                            {ck::kExceedGaussian, by_k(validation::ConsistencyFigures::kGaussian)}};
  } else {
    per[k::kConsistency] = nullptr;
  }
  per[k::kFusedTwoViews] = p.fused_two;
  per[k::kFusedOneView] = p.fused_one;
  if (watchers) {
    per[k::kPartialViews] = p.partial_views;
    per[k::kDroppedViews] = p.dropped_views;
    per[k::kBiasExcessDropped] = p.bias_excess_dropped;
  }
  // Per person and tick: her estimate farther from her chest than Z_d; of
  // those, with the true SSM margin below the error (the verdict's criterion).
  if (watchers && s.clearance.ran) {
    namespace z = k::over_z_d;
    const auto& zc = s.z_d_check;
    per[k::kOverZD] = {{z::kTicks, zc.over},
                       {z::kTrackedTicks, p.valid_ticks},
                       {z::kFraction, p.valid_ticks > 0 ? static_cast<double>(zc.over) / p.valid_ticks : 0.0},
                       {z::kUncovered, zc.uncovered},
                       {z::kWorstExcessM, zc.uncovered > 0 && std::isfinite(zc.worst_excess)
                                              ? nlohmann::json(zc.worst_excess)
                                              : nlohmann::json(nullptr)},
                       {z::kTicksOnScript, zc.over_on_script},
                       {z::kTrackedTicksOnScript, p.valid_ticks_on_script},
                       {z::kFractionOnScript, p.valid_ticks_on_script > 0
                                                  ? static_cast<double>(zc.over_on_script) / p.valid_ticks_on_script
                                                  : 0.0}};
  } else {
    per[k::kOverZD] = nullptr;
  }
  return per;
}

nlohmann::json Opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

// clearance: the true clearances of the validation stage (it ran).
nlohmann::json ClearanceJson(const RunSummary::Clearance& c) {
  namespace k = keys::clearance;
  auto extreme = [&](const RunSummary::Extreme& e) -> nlohmann::json {
    if (!e.value) return nullptr;
    return {{k::minimum::kMinM, *e.value}, {k::minimum::kTS, Opt(e.t)}, {k::minimum::kPair, {e.body_a, e.body_b}}};
  };
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json per_robot = nlohmann::json::object();
  for (const auto& [name, e] : c.per_robot) per_robot[name] = extreme(e);
  nlohmann::json per_person = nlohmann::json::object();
  for (const auto& [name, e] : c.per_person) per_person[name] = extreme(e);
  namespace f = k::failures;
  return {{k::kBackend, c.backend},
          {k::kMinHumanM, Opt(c.human.value)},
          {k::kMinHumanTS, Opt(c.human.t)},
          {k::kMinHumanPair, c.human.value ? nlohmann::json({c.human.body_a, c.human.body_b}) : nullptr},
          {k::kMinHumanWitnessRobot, c.human.value ? vec(c.human.p_WA) : nullptr},
          {k::kMinHumanMoving, extreme(c.human_moving)},
          {k::kMinHumanWitnessHuman, c.human.value ? vec(c.human.p_WB) : nullptr},
          {k::kPerRobot, per_robot},
          {k::kPerPerson, per_person},
          {k::kLoad, extreme(c.load)},
          {k::kMinStationM, Opt(c.station.value)},
          {k::kMinStationTS, Opt(c.station.t)},
          {k::kMinStationPair, c.station.value ? nlohmann::json({c.station.body_a, c.station.body_b}) : nullptr},
          {k::kMinCarriedLoadStationM, Opt(c.load_station.value)},
          {k::kUnknownTicks, c.unknown_ticks},
          {k::kFailures, {{f::kByBackend, c.failures},
                          {f::kFallback, c.fallback.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.fallback)},
                          {f::kAnsweredByFallback, c.rescued},
                          {f::kUnanswered, c.unanswered}}},
          {k::kTicksChecked, c.ticks_checked},
          {k::kTicksBounded, c.ticks_bounded}};
}

// ssm: speed and separation monitoring (the validation stage ran).
nlohmann::json SsmJson(const RunSummary::Ssm& ssm) {
  namespace k = keys::ssm;
  namespace pk = k::params;
  const auto& sp = ssm.params;
  return {{k::kWorstMarginM, Opt(ssm.worst_margin)},
          {k::kWorstTS, Opt(ssm.worst_t)},
          {k::kWorstSpM, Opt(ssm.worst_sp)},
          {k::kViolations, ssm.violations},
          {k::kViolationTimeS, ssm.violation_time_s},
          {k::kParams,
           {{pk::kHumanSpeedMS, sp.human_speed},
            {pk::kHumanSpeedNearMS, sp.human_speed_near},
            {pk::kLimbSpeedMS, sp.limb_speed},
            {pk::kReactionTimeS, sp.reaction_time},
            {pk::kRobotDecelerationMS2, sp.robot_deceleration},
            {pk::kIntrusionCM, sp.intrusion},
            {pk::kZD, ssm.z_d},
            {pk::kZRM, sp.robot_uncertainty},
            {pk::kStandstillSpeedMS, sp.standstill_speed}}}};
}

}  // namespace

nlohmann::json SummaryJson(const RunSummary& s, const scenario::ScenarioConfig& config) {
  nlohmann::json j;
  j[keys::kScenario] = s.scenario;
  j[keys::kSeed] = s.seed;
  j[keys::kDurationS] = s.duration_s;
  j[keys::kPhases] = nlohmann::json::array();
  for (const auto& p : s.phases) {
    namespace k = keys::phases;
    j[keys::kPhases].push_back({{k::kState, p.state}, {k::kTStart, p.t_start}, {k::kTEnd, p.t_end}});
  }
  j[keys::kFMin] = s.f_min;
  j[keys::kFMinObserved] = s.f_min_observed;
  j[keys::kFMinObservedScaling] = s.f_min_observed_scaling;
  j[keys::kWorstScalingUndershoot] = s.worst_scaling_undershoot;
  j[keys::kTaskCompleted] = s.task_completed;
  j[keys::kCompletionTimeS] = s.completion_time_s;
  j[keys::kNominalCompletionTimeS] = s.nominal_completion_time_s;
  j[keys::kTaskStartS] = s.task_start_s >= 0.0 ? nlohmann::json(s.task_start_s) : nlohmann::json(nullptr);
  j[keys::kTaskErrorFinal] = s.task_error_final;
  j[keys::kTaskErrorMax] = s.task_error_max;
  j[keys::kObserverErrorInitial] = s.observer_error_initial;
  j[keys::kObserverErrorFinal] = s.observer_error_final;
  namespace gc = keys::gain_condition;
  j[keys::kGainCondition] = {{gc::kLambdaL, s.gain_condition.lambda_L},
                             {gc::kBound, s.gain_condition.bound},
                             {gc::kKSigma, s.gain_condition.k_sigma},
                             {gc::kSatisfied, s.gain_condition.satisfied}};
  j[keys::kLimitHits] = s.limit_hits;
  j[keys::kJointSpeedShareMax] = s.joint_speed_share_max;
  j[keys::kDampingEvents] = s.damping_events;
  j[keys::kEvents] = s.event_counts;  // every kind (control/event_kind.h), 0 included
  j[keys::kMessagesDropped] = s.messages_dropped;
  j[keys::kMessagesDelivered] = s.messages_delivered;
  // The paper's d (the leader's reference centroid to the chest estimate),
  // not a clearance: that is clearance.min_human_m. Null when never known.
  j[keys::kMinCentroidChestDistanceM] =
      std::isfinite(s.min_operator_distance) ? nlohmann::json(s.min_operator_distance) : nlohmann::json(nullptr);
  j[keys::kSafetyMethod] = s.safety_method_name();
  if (s.safety_method == control::SafetyMethod::kShield) {
    namespace k = keys::shield;
    j[keys::kShield] = {{k::kFailsafes, s.shield.failsafes},
                        {k::kFailsafeS, s.shield.failsafe_s},
                        {k::kStandstillS, s.shield.standstill_s},
                        {k::kStandstillMaxJointSpeed, s.shield.standstill_max_joint_speed},
                        {k::kStandstillMovingS, s.shield.standstill_moving_s}};
  } else {
    j[keys::kShield] = nullptr;
  }
  namespace sr = keys::separation_rule;
  j[keys::kSeparationRule] = {
      {sr::kMinMarginM, std::isnan(s.sep_margin_min) ? nlohmann::json() : nlohmann::json(s.sep_margin_min)},
      {sr::kShortS, s.sep_short_s},
      {sr::kShortMovingS, s.sep_short_moving_s}};
  j[keys::kWorld] = s.world_enabled;
  // Every kind, with the classes that apply to it (docs/CONTACTS.md).
  nlohmann::json contacts = nlohmann::json::object();
  for (const auto& [kind, n] : s.contacts) {
    namespace k = keys::contacts;
    using K = twin::ContactKind;
    nlohmann::json c = {{k::kCount, n.count}, {k::kTicks, n.ticks}};
    if (kind == K::kRobotHuman || kind == K::kLoadHuman) {
      c[k::kCritical] = n.critical;
      c[k::kStanding] = n.standing;
    } else if (kind == K::kRobotStation || kind == K::kRobotLoad || kind == K::kLoadStation || kind == K::kLoadLoad) {
      c[k::kPlanned] = n.planned;
      c[k::kUnplanned] = n.unplanned;
    }
    contacts[twin::ToString(kind)] = c;
  }
  nlohmann::json by_person = nlohmann::json::object();
  for (const auto& [name, pc] : s.person_contacts) {
    namespace k = keys::contacts_by_person;
    by_person[name] = {{k::kCritical, pc.critical}, {k::kStanding, pc.standing}};
  }
  j[keys::kContactsByPerson] = s.world_enabled ? by_person : nlohmann::json(nullptr);
  j[keys::kContacts] = s.world_enabled ? contacts : nlohmann::json(nullptr);  // no world: unknown, not 0
  j[keys::kPerception] = PerceptionJson(s);
  if (s.clearance.ran) {
    j[keys::kClearance] = ClearanceJson(s.clearance);
    j[keys::kSsm] = SsmJson(s.ssm);
    namespace k = keys::belief_vs_truth;
    j[keys::kBeliefVsTruth] = {{k::kEvents, s.belief_events}, {k::kTimeS, s.belief_time_s}};
  } else {
    j[keys::kClearance] = nullptr;
    j[keys::kSsm] = nullptr;
    j[keys::kBeliefVsTruth] = nullptr;
  }
  nlohmann::json criteria = nlohmann::json::array();
  for (const auto& cr : s.verdict.criteria) {
    namespace k = keys::verdict::criteria;
    criteria.push_back({{k::kName, cr.name},
                        {k::kThreshold, cr.threshold},
                        {k::kValue, cr.value},
                        {k::kPass, cr.pass ? nlohmann::json(*cr.pass) : nlohmann::json(nullptr)},
                        {k::kJudged, cr.judged}});
  }
  j[keys::kVerdict] = {{keys::verdict::kResult, s.verdict.pass ? "PASS" : "FAIL"},
                       {keys::verdict::kCriteria, criteria}};
  const std::string commit = SAFECELL_BUILD_COMMIT;
  namespace pg = keys::program;
  j[keys::kProgram] = {{pg::kName, "safecell"},
                       {pg::kVersion, SAFECELL_BUILD_VERSION},
                       {pg::kGit, commit.empty() ? nlohmann::json(nullptr) : nlohmann::json(commit)},
                       {pg::kBuildType, SAFECELL_BUILD_TYPE}};
  j[keys::kDate] = s.date;
  j[keys::kScenarioFile] = s.scenario_file;
  j[keys::kCell] = CellJson(config);
  j[keys::kScenarioSha256] = s.scenario_sha256;
  j[keys::kTicks] = s.ticks;
  j[keys::kWallTimeS] = s.wall_time_s;
  j[keys::kRealTimeFactor] = s.real_time_factor;
  return j;
}

}  // namespace safecell::runner
