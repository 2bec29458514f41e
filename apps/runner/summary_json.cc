// summary.json from a run's RunSummary (docs/OUTPUTS.md).
#include "runner/summary_json.h"

#include "safecell_build_info.h"

#include <cmath>

#include "twin/cell_world.h"

namespace safecell::runner {

namespace {

// The cell's layout for the report's top view.
nlohmann::json CellJson(const scenario::ScenarioConfig& c) {
  nlohmann::json stations = nlohmann::json::array(), watchers = nlohmann::json::array(), workers = nlohmann::json::array();
  for (const auto& st : c.stations) {
    using Kind = scenario::StationConfig::Kind;
    const char* kind = st.kind == Kind::kPicking      ? "picking"
                       : st.kind == Kind::kDepositing ? "depositing"
                       : st.kind == Kind::kOperatorBase ? "operator_base"
                                                        : "waypoint";
    const bool solid = st.kind == Kind::kPicking || st.kind == Kind::kDepositing;
    stations.push_back({{"name", st.name}, {"kind", kind}, {"x", st.position.x()}, {"y", st.position.y()},
                        {"size", solid ? nlohmann::json(0.7) : nlohmann::json(nullptr)}});
  }
  nlohmann::json occluders = nlohmann::json::array();
  for (const auto& oc : c.occluders) {
    occluders.push_back({{"name", oc.name}, {"x", oc.position.x()}, {"y", oc.position.y()}, {"size_x", oc.size.x()},
                         {"size_y", oc.size.y()}, {"height", oc.size.z()}, {"yaw_deg", oc.yaw * 180.0 / M_PI}});
  }
  for (const auto& w : c.watchers) {
    watchers.push_back({{"name", w.name}, {"x", w.position.x()}, {"y", w.position.y()}, {"z", w.position.z()}});
  }
  for (const auto& w : c.workers) workers.push_back(w.name);
  return {{"floor_size", {c.floor_size.x(), c.floor_size.y()}}, {"stations", stations}, {"occluders", occluders},
          {"watchers", watchers}, {"workers", workers}};
}

}  // namespace

nlohmann::json SummaryJson(const RunSummary& s, const scenario::ScenarioConfig& config) {
  nlohmann::json j;
  j["scenario"] = s.scenario;
  j["seed"] = s.seed;
  j["duration_s"] = s.duration_s;
  j["phases"] = nlohmann::json::array();
  for (const auto& p : s.phases) j["phases"].push_back({{"state", p.state}, {"t_start", p.t_start}, {"t_end", p.t_end}});
  j["f_min"] = s.f_min;
  j["f_min_observed"] = s.f_min_observed;
  j["f_min_observed_scaling"] = s.f_min_observed_scaling;
  j["worst_scaling_undershoot"] = s.worst_scaling_undershoot;
  j["task_completed"] = s.task_completed;
  j["completion_time_s"] = s.completion_time_s;
  j["nominal_completion_time_s"] = s.nominal_completion_time_s;
  j["task_start_s"] = s.task_start_s >= 0.0 ? nlohmann::json(s.task_start_s) : nlohmann::json(nullptr);
  j["task_error_final"] = s.task_error_final;
  j["task_error_max"] = s.task_error_max;
  j["observer_error_initial"] = s.observer_error_initial;
  j["observer_error_final"] = s.observer_error_final;
  j["gain_condition"] = {{"lambda_L", s.gain_condition.lambda_L},
                         {"bound", s.gain_condition.bound},
                         {"k_sigma", s.gain_condition.k_sigma},
                         {"satisfied", s.gain_condition.satisfied}};
  j["limit_hits"] = s.limit_hits;
  j["damping_events"] = s.damping_events;
  j["events"] = s.event_counts;  // every kind (control/event_kind.h), 0 included
  j["messages_dropped"] = s.messages_dropped;
  j["messages_delivered"] = s.messages_delivered;
  // The paper's d (the leader's reference centroid to the chest estimate),
  // not a clearance: that is clearance.min_human_m. Null when never known.
  j["min_centroid_chest_distance_m"] =
      std::isfinite(s.min_operator_distance) ? nlohmann::json(s.min_operator_distance) : nlohmann::json(nullptr);
  j["safety_method"] = s.safety_method_name();
  if (s.safety_method == control::SafetyMethod::kShield) {
    j["shield"] = {{"failsafes", s.shield.failsafes},
                   {"failsafe_s", s.shield.failsafe_s},
                   {"standstill_s", s.shield.standstill_s},
                   {"standstill_max_joint_speed", s.shield.standstill_max_joint_speed},
                   {"standstill_moving_s", s.shield.standstill_moving_s}};
  } else {
    j["shield"] = nullptr;
  }
  j["separation_rule"] = {{"min_margin_m", std::isnan(s.sep_margin_min) ? nlohmann::json() : nlohmann::json(s.sep_margin_min)},
                          {"short_s", s.sep_short_s},
                          {"short_moving_s", s.sep_short_moving_s}};
  j["world"] = s.world_enabled;
  // Every kind, with the classes that apply to it (docs/CONTACTS.md).
  nlohmann::json contacts = nlohmann::json::object();
  for (const auto& [kind, n] : s.contacts) {
    using K = twin::ContactKind;
    nlohmann::json c = {{"count", n.count}, {"ticks", n.ticks}};
    if (kind == K::kRobotHuman || kind == K::kLoadHuman) {
      c["critical"] = n.critical;
      c["standing"] = n.standing;
    } else if (kind == K::kRobotStation || kind == K::kRobotLoad || kind == K::kLoadStation || kind == K::kLoadLoad) {
      c["planned"] = n.planned;
      c["unplanned"] = n.unplanned;
    }
    contacts[twin::ToString(kind)] = c;
  }
  nlohmann::json by_person = nlohmann::json::object();
  for (const auto& [name, pc] : s.person_contacts) by_person[name] = {{"critical", pc.critical}, {"standing", pc.standing}};
  j["contacts_by_person"] = s.world_enabled ? by_person : nlohmann::json(nullptr);
  j["contacts"] = s.world_enabled ? contacts : nlohmann::json(nullptr);  // no world: unknown, not 0
  const auto& p = s.perception;
  // No valid estimate in the whole run: the errors are unknown (null), not 0.
  auto known = [&](double v) { return p.valid_ticks > 0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json per = {{"mode", scenario::ToString(p.mode)},
                        {"position_rmse_m", known(p.position_rmse())},
                        {"velocity_rmse_m_s", known(p.velocity_rmse())},
                        {"acceleration_rmse_m_s2", known(p.acceleration_rmse())},
                        {"max_position_error_m", known(p.max_position_error)},
                        {"mean_latency_s", known(p.mean_latency())},
                        {"time_lost_s", p.lost_s}};
  nlohmann::json rates = nlohmann::json::object();
  for (const auto& [name, rate] : p.detection_rate) rates[name] = rate;
  per["detection_rate"] = rates;
  nlohmann::json frames = nlohmann::json::object();  // the rate's denominator: a rate from 1 frame says little
  for (const auto& [name, n] : p.frames) frames[name] = n;
  per["frames"] = frames;
  nlohmann::json cams = nlohmann::json::object();
  for (const auto& [name, c] : p.cameras) {
    cams[name] = {{"frames_dropped", c.dropped}, {"frames_dark", c.dark},     {"frames_frozen", c.frozen},
                  {"time_blind_s", c.blind_s},   {"time_frozen_s", c.frozen_s}, {"exposure_ms", c.exposure_ms}};
    nlohmann::json hidden = nlohmann::json::object();
    for (const auto& [person, sec] : c.hidden_s) hidden[person] = sec;
    cams[name]["time_hidden_s"] = hidden;
    cams[name]["frames_searched_whole"] = c.searched_whole;
    cams[name]["frames_searched_predicted"] = c.searched_predicted;
    cams[name]["frames_motion_blurred"] = c.blurred;
    // Unknown without a blurred frame: null, not 0.
    cams[name]["subframes_per_blurred_frame"] =
        c.blurred > 0 ? nlohmann::json(static_cast<double>(c.subframes) / static_cast<double>(c.blurred)) : nlohmann::json();
    cams[name]["max_image_motion_px"] = c.blurred > 0 ? nlohmann::json(c.max_motion_px) : nlohmann::json();
  }
  per["watchers"] = cams;
  if (p.mode == scenario::PerceptionMode::kWatchers) {
    per["link"] = {{"sent", p.link_sent}, {"dropped", p.link_dropped}};
    per["track_births"] = p.track_births;  // persons in look-alike vests (0 when every vest is distinct)
    per["id_swaps"] = p.id_swaps;
  }
  // Null when no tick had a usable covariance (ideal perception: none).
  const validation::ConsistencyFigures& cf = p.consistency;
  if (cf.samples > 0) {
    auto by_k = [](const std::array<double, 3>& v) { return nlohmann::json{{"1", v[0]}, {"2", v[1]}, {"3", v[2]}}; };
    per["consistency"] = {{"samples", cf.samples},
                          {"singular", cf.singular},
                          {"nees_mean", cf.nees_mean},
                          {"nees_dof", 2},
                          {"n_eff", cf.n_eff},
                          {"nees_band_95", {cf.band_lo, cf.band_hi}},
                          {"inside_band", cf.inside_band()},
                          {"exceed_k_sigma", by_k(cf.exceed)},
                          {"exceed_k_sigma_radius", by_k(cf.exceed_radius)},
                          {"exceed_gaussian", by_k(validation::ConsistencyFigures::kGaussian)}};
  } else {
    per["consistency"] = nullptr;
  }
  per["fused_two_views"] = p.fused_two;
  per["fused_one_view"] = p.fused_one;
  if (p.mode == scenario::PerceptionMode::kWatchers) {
    per["partial_views"] = p.partial_views;
    per["dropped_views"] = p.dropped_views;
  }
  // Per person and tick: her estimate farther from her chest than Z_d; of
  // those, with the true SSM margin below the error (the verdict's criterion).
  if (p.mode == scenario::PerceptionMode::kWatchers && s.clearance.ran) {
    const auto& z = s.z_d_check;
    per["over_z_d"] = {{"ticks", z.over},
                       {"tracked_ticks", p.valid_ticks},
                       {"fraction", p.valid_ticks > 0 ? static_cast<double>(z.over) / p.valid_ticks : 0.0},
                       {"uncovered", z.uncovered},
                       {"worst_excess_m", z.uncovered > 0 && std::isfinite(z.worst_excess) ? nlohmann::json(z.worst_excess)
                                                                                            : nlohmann::json(nullptr)}};
  } else {
    per["over_z_d"] = nullptr;
  }
  j["perception"] = per;
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  auto extreme = [&](const RunSummary::Extreme& e) -> nlohmann::json {
    if (!e.value) return nullptr;
    return {{"min_m", *e.value}, {"t_s", opt(e.t)}, {"pair", {e.body_a, e.body_b}}};
  };
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  const auto& c = s.clearance;
  if (c.ran) {
    nlohmann::json per_robot = nlohmann::json::object();
    for (const auto& [name, e] : c.per_robot) per_robot[name] = extreme(e);
    nlohmann::json per_person = nlohmann::json::object();
    for (const auto& [name, e] : c.per_person) per_person[name] = extreme(e);
    j["clearance"] = {{"backend", c.backend},
                      {"min_human_m", opt(c.human.value)},
                      {"min_human_t_s", opt(c.human.t)},
                      {"min_human_pair", c.human.value ? nlohmann::json({c.human.body_a, c.human.body_b}) : nullptr},
                      {"min_human_witness_robot", c.human.value ? vec(c.human.p_WA) : nullptr},
                      {"min_human_moving", extreme(c.human_moving)},
                      {"min_human_witness_human", c.human.value ? vec(c.human.p_WB) : nullptr},
                      {"per_robot", per_robot},
                      {"per_person", per_person},
                      {"load", extreme(c.load)},
                      {"min_station_m", opt(c.station.value)},
                      {"min_station_t_s", opt(c.station.t)},
                      {"min_station_pair", c.station.value ? nlohmann::json({c.station.body_a, c.station.body_b}) : nullptr},
                      {"min_carried_load_station_m", opt(c.load_station.value)},
                      {"unknown_ticks", c.unknown_ticks},
                      {"failures", {{"by_backend", c.failures},
                                    {"fallback", c.fallback.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.fallback)},
                                    {"answered_by_fallback", c.rescued},
                                    {"unanswered", c.unanswered}}},
                      {"ticks_checked", c.ticks_checked},
                      {"ticks_bounded", c.ticks_bounded}};
    const auto& sp = s.ssm.params;
    j["ssm"] = {{"worst_margin_m", opt(s.ssm.worst_margin)},
                {"worst_t_s", opt(s.ssm.worst_t)},
                {"worst_sp_m", opt(s.ssm.worst_sp)},
                {"violations", s.ssm.violations},
                {"violation_time_s", s.ssm.violation_time_s},
                {"params",
                 {{"human_speed_m_s", sp.human_speed},
                  {"human_speed_near_m_s", sp.human_speed_near},
                  {"limb_speed_m_s", sp.limb_speed},
                  {"reaction_time_s", sp.reaction_time},
                  {"robot_deceleration_m_s2", sp.robot_deceleration},
                  {"intrusion_c_m", sp.intrusion},
                  {"z_d", s.ssm.z_d},
                  {"z_r_m", sp.robot_uncertainty},
                  {"standstill_speed_m_s", sp.standstill_speed}}}};
    j["belief_vs_truth"] = {{"events", s.belief_events}, {"time_s", s.belief_time_s}};
  } else {
    j["clearance"] = nullptr;
    j["ssm"] = nullptr;
    j["belief_vs_truth"] = nullptr;
  }
  nlohmann::json criteria = nlohmann::json::array();
  for (const auto& cr : s.verdict.criteria) {
    criteria.push_back({{"name", cr.name},
                        {"threshold", cr.threshold},
                        {"value", cr.value},
                        {"pass", cr.pass ? nlohmann::json(*cr.pass) : nlohmann::json(nullptr)},
                        {"judged", cr.judged}});
  }
  j["verdict"] = {{"result", s.verdict.pass ? "PASS" : "FAIL"}, {"criteria", criteria}};
  const std::string commit = SAFECELL_BUILD_COMMIT;
  j["program"] = {{"name", "safecell"},
                  {"version", SAFECELL_BUILD_VERSION},
                  {"git", commit.empty() ? nlohmann::json(nullptr) : nlohmann::json(commit)},
                  {"build_type", SAFECELL_BUILD_TYPE}};
  j["date"] = s.date;
  j["scenario_file"] = s.scenario_file;
  j["cell"] = CellJson(config);
  j["scenario_sha256"] = s.scenario_sha256;
  j["ticks"] = s.ticks;
  j["wall_time_s"] = s.wall_time_s;
  j["real_time_factor"] = s.real_time_factor;
  return j;
}

}  // namespace safecell::runner
