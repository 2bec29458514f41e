// The fixture of summary_fixture.h: a run summary and a cell with every
// section filled, each value distinct (a field read from another's key
// cannot match).
#include "tests/validation/summary_fixture.h"

namespace safecell::testing {

namespace {

// Each call a value no other field has: doubles at k + 1/8, integers from 1000 by 7.
struct Distinct {
  double d = 0.0;
  long l = 1000;
  double D() { return (d += 1.0) + 0.125; }
  long L() { return l += 7; }
  Eigen::Vector3d V() {
    const double x = D(), y = D(), z = D();
    return Eigen::Vector3d(x, y, z);
  }
  Eigen::Vector2d V2() {
    const double x = D(), y = D();
    return Eigen::Vector2d(x, y);
  }
  runner::RunSummary::Extreme E(const std::string& a, const std::string& b) {
    runner::RunSummary::Extreme e;
    e.value = D();
    e.t = D();
    e.body_a = a;
    e.body_b = b;
    e.p_WA = V();
    e.p_WB = V();
    return e;
  }
};

}  // namespace

runner::RunSummary FullSummary() {
  using twin::ContactKind;
  Distinct n;
  runner::RunSummary s;
  s.scenario = "synthetic";
  s.seed = 4242;
  s.duration_s = n.D();
  s.phases = {{"scaling", n.D(), n.D()}, {"standstill", n.D(), n.D()}};
  s.f_min_observed = n.D();
  s.f_min_observed_scaling = n.D();
  s.worst_scaling_undershoot = n.D();
  s.had_scaling = true;
  s.min_operator_distance = n.D();
  s.shield = {n.L(), n.D(), n.D(), n.D(), n.D()};
  s.sep_margin_min = n.D();
  s.sep_short_s = n.D();
  s.sep_short_moving_s = n.D();
  s.task_completed = true;
  s.completion_time_s = n.D();
  s.task_error_final = n.D();
  s.task_error_max = n.D();
  s.observer_error_initial = n.D();
  s.observer_error_final = n.D();
  s.f_min = n.D();
  s.nominal_completion_time_s = n.D();
  s.task_start_s = n.D();
  s.gain_condition = {n.D(), n.D(), n.D(), true};
  s.limit_hits = n.L();
  s.joint_speed_share_max = n.D();
  s.damping_events = n.L();
  s.messages_dropped = n.L();
  s.messages_delivered = n.L();
  s.event_counts = {{"limit_hit", n.L()}, {"damping_on", n.L()}};
  s.safety_method = control::SafetyMethod::kShield;
  for (int k = 0; k < twin::kNumContactKinds; ++k) {
    s.contacts[static_cast<ContactKind>(k)] = {n.L(), n.L(), n.L(), n.L(), n.L(), n.L()};
  }
  s.person_contacts = {{"ana", {n.L(), n.L()}}, {"ben", {n.L(), n.L()}}};
  s.world_enabled = true;

  auto& p = s.perception;
  p.mode = scenario::PerceptionMode::kWatchers;
  p.position_sq = n.D();
  p.velocity_sq = n.D();
  p.acceleration_sq = n.D();
  p.max_position_error = n.D();
  p.age_sum = n.D();
  p.lost_s = n.D();
  p.valid_ticks = n.L();
  p.valid_ticks_on_script = n.L();
  auto& cf = p.consistency;
  cf.samples = n.L();
  cf.singular = n.L();
  cf.band_lo = n.D();
  cf.nees_mean = n.D();  // inside the band
  cf.band_hi = n.D();
  cf.n_eff = n.D();
  cf.standing = cf.samples / 3;  // some of them: both parts known
  cf.standing_spots = n.L();
  cf.nees_mean_standing = n.D();
  cf.band_moving_lo = n.D();
  cf.nees_mean_moving = n.D();  // inside its band
  cf.band_moving_hi = n.D();
  cf.n_eff_moving = n.D();
  cf.exceed = {n.D(), n.D(), n.D()};
  cf.exceed_radius = {n.D(), n.D(), n.D()};
  p.fused_two = n.L();
  p.fused_one = n.L();
  p.partial_views = n.L();
  p.dropped_views = n.L();
  p.bias_excess_dropped = n.L();
  for (const char* w : {"wa1", "wa2"}) {
    p.detection_rate[w] = n.D();
    p.frames[w] = n.L();
    auto& c = p.cameras[w];
    c.dropped = n.L();
    c.dark = n.L();
    c.frozen = n.L();
    c.blind_s = n.D();
    c.frozen_s = n.D();
    c.exposure_ms = n.D();
    c.hidden_s = {{"ana", n.D()}, {"ben", n.D()}};
    c.searched_whole = n.L();
    c.searched_predicted = n.L();
    c.blurred = n.L();
    c.subframes = n.L();
    c.max_motion_px = n.D();
  }
  p.link_sent = n.L();
  p.link_dropped = n.L();
  p.track_births = n.L();
  p.id_swaps = n.L();

  auto& c = s.clearance;
  c.ran = true;
  c.backend = "fcl";
  c.human = n.E("wa1_link3", "ana_torso");
  c.human_moving = n.E("wa2_link2", "ben_hand_l");
  c.load = n.E("load0", "ana_head");
  c.station = n.E("wa1_base", "BS1");
  c.load_station = n.E("load0", "BS2");
  c.per_robot = {{"wa1", n.E("wa1_link4", "ana_arm_r")}, {"wa2", n.E("wa2_link5", "ben_leg_l")}};
  c.per_person = {{"ana", n.E("wa1_link6", "ana_chest")}, {"ben", n.E("load0", "ben_chest")}};
  c.unknown_ticks = n.L();
  c.ticks_checked = n.L();
  c.ticks_bounded = n.L();
  c.failures = {{"fcl", {{"threw", n.L()}, {"bad_pose", n.L()}}}, {"bullet", {{"no_answer", n.L()}}}};
  c.fallback = "bullet";
  c.rescued = n.L();
  c.unanswered = n.L();
  s.ssm.worst_margin = n.D();
  s.ssm.worst_t = n.D();
  s.ssm.worst_sp = n.D();
  s.ssm.violations = n.L();
  s.ssm.violation_time_s = n.D();
  auto& sp = s.ssm.params;
  sp.human_speed = n.D();
  sp.human_speed_near = n.D();
  sp.limb_speed = n.D();
  sp.reaction_time = n.D();
  sp.robot_deceleration = n.D();
  sp.intrusion = n.D();
  sp.robot_uncertainty = n.D();
  sp.standstill_speed = n.D();
  s.ssm.z_d = "3 sigma (declared)";
  s.z_d_check = {n.L(), n.L(), n.L(), n.D()};
  s.belief_events = n.L();
  s.belief_time_s = n.D();
  s.verdict.pass = false;
  s.verdict.criteria = {{"no critical contact", "0", "2", false, true},
                        {"standing contacts", "(reported)", "1", std::nullopt, false},
                        {"min human clearance", "0.1 m", "1.06 m", true, true}};
  s.scenario_file = "scenarios/synthetic.yaml";
  s.scenario_sha256 = "5e1f00d2";
  s.date = "2026-12-24T10:00:00Z";
  s.wall_time_s = n.D();
  s.real_time_factor = n.D();
  s.ticks = n.L();
  return s;
}

scenario::ScenarioConfig FullCell() {
  using Kind = scenario::StationConfig::Kind;
  Distinct n;
  n.d = 500.0;
  scenario::ScenarioConfig c;
  c.floor_size = n.V2();
  c.stations = {{"BS1", Kind::kPicking, n.V()}, {"BS2", Kind::kDepositing, n.V()},
                {"home", Kind::kOperatorBase, n.V()}, {"via", Kind::kWaypoint, n.V()}};
  c.occluders = {{"pillar", n.V2(), n.V(), n.D()}, {"rack", n.V2(), n.V(), n.D()}};
  for (const char* w : {"wa1", "wa2"}) {
    scenario::WatcherConfig wc;
    wc.name = w;
    wc.position = n.V();
    c.watchers.push_back(wc);
  }
  for (const char* w : {"wr1", "wr2", "wr3"}) {
    scenario::WorkerConfig wc;
    wc.name = w;
    c.workers.push_back(wc);
  }
  return c;
}

}  // namespace safecell::testing
