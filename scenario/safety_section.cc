// The scenario's `safety:` section: the method (shield | paper |
// protective), the shield's and the protective layer's parameters, the
// paper's safety function, scaling and impedance gains. Every problem named
// by its field path.

#include <sstream>

#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario::internal {

void ReadSafetySection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                     std::vector<std::string>* problems) {
  if (!n) return;
  MapReader m(n, path, problems);
  ScenarioConfig& cfg = *config;
  auto& s = cfg.controller.safety;
  m.Bool("enabled", &s.enabled, false);
  std::string method = "shield";
  if (m.String("method", &method, false)) {
    if (method != "paper" && method != "protective" && method != "shield") {
      m.Problem("method", "must be 'shield' (the default: verify, then act, docs/SHIELD.md), 'paper' (the "
                          "paper's law, eqs. (17)-(32)) or 'protective' (the separation rule on the formation's "
                          "extent, kept as a comparison), got '" + method + "'");
    }
  }
  cfg.controller.method = method == "paper"        ? control::SafetyMethod::kPaper
                          : method == "protective" ? control::SafetyMethod::kProtective
                                                   : control::SafetyMethod::kShield;
  const bool paper = cfg.controller.method == control::SafetyMethod::kPaper;
  const bool shield = cfg.controller.method == control::SafetyMethod::kShield;
  // A method's own sections are refused under the other: nothing would read
  // them (docs/SCENARIO_FIELDS.md). Weights, scaling and f_min serve both
  // (the protective layer's path limits and its f for comparison).
  YAML::Node pr = m.Child("protective", false);
  YAML::Node im = m.Child("impedance", false);
  YAML::Node sh = m.Child("shield", false);
  if (pr && cfg.controller.method != control::SafetyMethod::kProtective) {
    m.Problem("protective", "is read only under method: protective (the separation rule's parameters); under "
                            "method: " + method + " nothing reads it: remove it, or set method: protective "
                            "(in a scenario with a base, `protective: ~` removes the base's)");
    pr = YAML::Node(YAML::NodeType::Undefined);
  }
  if (!paper && im) {
    m.Problem("impedance", "is read only under method: paper (the paper's impedance avoidance, (30)-(32)); the "
                           "other methods do not leave the path by it: remove it, or set method: paper (in a "
                           "scenario with a base, `impedance: ~` removes the base's)");
    im = YAML::Node(YAML::NodeType::Undefined);
  }
  if (!shield && sh) {
    m.Problem("shield", "is read only under method: shield (the verified stop's parameters); under method: " +
                            method + " nothing reads it: remove it, or set method: shield (in a scenario with a "
                            "base, `shield: ~` removes the base's)");
    sh = YAML::Node(YAML::NodeType::Undefined);
  }
  if (sh) {
    MapReader r(sh, m.PathOf("shield"), problems);
    auto& p = s.shield;
    if (r.Number("human_speed", &p.reach.body_speed, false) && !(p.reach.body_speed >= 1.6))
      r.Problem("human_speed", "must be >= 1.6 m/s (ISO 13855's walking speed is the least speed the shield may assume)");
    if (r.Number("human_speed_near", &p.reach.body_speed_near, false) && !(p.reach.body_speed_near >= 2.0))
      r.Problem("human_speed_near", "must be >= 2.0 m/s (ISO 13855's speed within 0.5 m)");
    if (r.Number("limb_speed", &p.reach.limb_speed, false) && !(p.reach.limb_speed >= 1.6))
      r.Problem("limb_speed", "must be >= 1.6 m/s (ISO/TS 15066's least hand speed)");
    NonNegative(r, "reach_radius", &p.reach_radius);
    cfg.shield_sigma_k_declared = r.Has("sigma_k");
    cfg.shield_z_d_min_declared = r.Has("z_d_min");
    NonNegative(r, "sigma_k", &p.sigma_k);
    NonNegative(r, "z_d_min", &p.z_d_min);
    NonNegative(r, "t_reaction", &p.t_reaction);
    NonNegative(r, "intrusion", &p.intrusion);
    Positive(r, "stop_decel", &p.stop_decel, false);
    Positive(r, "stop_time_min", &p.stop_time_min, false);
    Positive(r, "brake_accel", &p.brake_accel, false);
    Positive(r, "interval", &p.interval, false);
    NonNegative(r, "reserve_margin", &p.reserve_margin);
    NonNegative(r, "crawl_rate", &p.crawl_rate);
    NonNegative(r, "resume_margin", &p.resume_margin);
    NonNegative(r, "resume_hold", &p.resume_hold);
    if (r.Number("catch_up_rate", &p.catch_up.top_rate, false) && !(p.catch_up.top_rate >= 1.0))
      r.Problem("catch_up_rate", "must be >= 1 (the nominal rate; 1 = no catch-up faster than the nominal program)");
    if (r.Number("catch_up_joint_fraction", &p.catch_up.joint_fraction, false) &&
        !(p.catch_up.joint_fraction > 0.0 && p.catch_up.joint_fraction <= 1.0))
      r.Problem("catch_up_joint_fraction", "must be in (0, 1]: the share of each joint's URDF velocity limit the "
                                           "catch-up may use");
    Positive(r, "catch_up_accel", &p.catch_up.accel, false);
    NonNegative(r, "envelope_margin", &cfg.envelope_margin);
    NonNegative(r, "base_drift_margin", &cfg.base_drift_margin);
    if (p.brake_accel > p.stop_decel)
      r.Problem("brake_accel", "must be <= stop_decel (the shield brakes no harder than its failsafe before it "
                               "commits to the failsafe)");
  }
  if (pr) {
    MapReader r(pr, m.PathOf("protective"), problems);
    auto& p = s.protective;
    if (r.Number("v_human", &p.separation.v_human, false) && !(p.separation.v_human >= 1.6))
      r.Problem("v_human", "must be >= 1.6 m/s (ISO 13855's walking speed is the least speed the rule may assume)");
    Positive(r, "t_reaction", &p.separation.t_reaction, false);
    Positive(r, "brake_accel", &p.separation.brake_accel, false);
    NonNegative(r, "intrusion", &p.separation.intrusion);
    NonNegative(r, "body_radius", &p.body_radius);
    NonNegative(r, "sigma_k", &p.sigma_k);
    NonNegative(r, "z_d_min", &p.z_d_min);
    NonNegative(r, "switch_margin", &p.switch_margin);
    NonNegative(r, "release_margin", &p.release_margin);
    NonNegative(r, "release_hold", &p.release_hold);
    NonNegative(r, "release_horizon", &p.release_horizon);
    Positive(r, "evade_speed", &p.evade_speed, false);
    Positive(r, "evade_accel", &p.evade_accel, false);
    Positive(r, "evade_gain", &p.evade_gain, false);
    Positive(r, "response_time", &p.response_time, false);
    Positive(r, "return_speed", &p.return_speed, false);
    Positive(r, "return_gain", &p.return_gain, false);
    Positive(r, "return_tol", &p.return_tol, false);
    NonNegative(r, "obstacle_clearance", &p.obstacle_clearance);
    Positive(r, "obstacle_rate", &p.obstacle_rate, false);
    NonNegative(r, "envelope_margin", &cfg.envelope_margin);
    NonNegative(r, "base_drift_margin", &cfg.base_drift_margin);
    if (p.release_margin < p.switch_margin)
      r.Problem("release_margin", "must be >= switch_margin (the hysteresis between leaving and returning to the path)");
  }
  if (m.Number("f_min", &s.f_min, true) && s.f_min < 0.0) {
    std::ostringstream os;
    os << "must be >= 0 (the paper requires 0 <= f_min), got " << s.f_min;
    m.Problem("f_min", os.str());
  }
  YAML::Node w = m.Child("weights", true);
  if (w) {
    MapReader r(w, m.PathOf("weights"), problems);
    Positive(r, "g1", &s.f.g1, true);
    Positive(r, "g2", &s.f.g2, true);
    Positive(r, "g3", &s.f.g3, true);
    Positive(r, "k_a1", &s.f.k_a1, true);
    Positive(r, "k_a2", &s.f.k_a2, true);
    if (r.Number("a0", &s.f.a0, true) && s.f.a0 < 0.0) r.Problem("a0", "must be >= 0");
  }
  YAML::Node sc = m.Child("scaling", true);
  if (sc) {
    MapReader r(sc, m.PathOf("scaling"), problems);
    Positive(r, "k_d", &s.k_d, true);
    Positive(r, "k_p", &s.k_p, true);
    if (r.Number("max_rate", &s.max_rate, false) && !(s.max_rate >= 1.0))
      r.Problem("max_rate", "must be >= 1 (the nominal rate); the catch-up bound on s_r_dot");
    Positive(r, "max_accel", &s.max_accel, false);
    Positive(r, "max_path_accel", &s.max_path_accel, false);
    Positive(r, "return_tol", &s.ds_return_tol, false);
  }
  // The shield's catch-up brakes ahead of a falling bound at catch_up_accel;
  // the path may brake no harder than max_path_accel.
  if (shield && sh && s.shield.catch_up.accel > s.max_path_accel) {
    m.Problem("shield", "catch_up_accel (" + std::to_string(s.shield.catch_up.accel) +
                            ") must be <= scaling.max_path_accel (" + std::to_string(s.max_path_accel) +
                            "): the catch-up brakes ahead of its bound at catch_up_accel, and the path brakes no "
                            "harder than max_path_accel");
  }
  // Under the paper's method; its defaults are the paper's gains (control/impedance_avoidance.h).
  if (im) {
    MapReader r(im, m.PathOf("impedance"), problems);
    auto& ip = s.impedance;
    Diagonal(r, "M", &ip.M);
    Diagonal(r, "D", &ip.D);
    Diagonal(r, "K", &ip.K);
    Positive(r, "k_r1", &ip.k_r1, true);
    Positive(r, "k_r2", &ip.k_r2, true);
    if (r.Number("delta_d", &ip.delta_d, true) && ip.delta_d < 0.0) r.Problem("delta_d", "must be >= 0 (m)");
    Positive(r, "beta1_width", &ip.beta1_width, false);
    Positive(r, "beta2_width", &ip.beta2_width, false);
    Positive(r, "return_tol_p", &ip.return_tol_p, false);
    Positive(r, "return_tol_v", &ip.return_tol_v, false);
  }
}

}  // namespace safecell::scenario::internal
