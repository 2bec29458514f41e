// The scenario's `world:` (the Bullet world: on/off, its margin and
// period) and `validation:` sections (the clearance backend, the verdict's
// clearance threshold, the ISO/TS 15066 SSM parameters). Every problem
// named by its field path.

#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario::internal {

void ReadWorldSection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                      std::vector<std::string>* problems) {
  ScenarioConfig& cfg = *config;
  if (!n) return;
  MapReader m(n, path, problems);
  m.Bool("enabled", &cfg.world_enabled, false);
  if (m.Number("margin", &cfg.world_margin, false) && !(cfg.world_margin > 0.0 && cfg.world_margin <= 0.01)) {
    m.Problem("margin", "must be in (0, 0.01] m: Bullet inflates every hull by it");
  }
  Positive(m, "period", &cfg.world_period, false);
}

void ReadValidationSection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                           std::vector<std::string>* problems) {
  ScenarioConfig& cfg = *config;
  if (!n) return;
  MapReader m(n, path, problems);
  auto& v = cfg.validation;
  m.Bool("enabled", &v.enabled, false);
  m.Bool("every_tick", &v.every_tick, false);
  if (m.String("backend", &v.backend, false) && v.backend != "fcl" && v.backend != "bullet") {
    m.Problem("backend", "must be 'fcl' (the reference) or 'bullet' (the cross-check), got '" + v.backend + "'");
  }
  if (m.Number("min_human_clearance", &v.min_human_clearance, false) && v.min_human_clearance < 0.0)
    m.Problem("min_human_clearance", "must be >= 0 (m)");
  YAML::Node ssm = m.Child("ssm", false);
  if (ssm) {
    MapReader r(ssm, m.PathOf("ssm"), problems);
    auto& p = v.ssm;
    Positive(r, "human_speed", &p.human_speed, false);
    // Her reachable occupancy (docs/HUMAN_REACH.md): ISO 13855's close-range speed, a limb's relative speed.
    if (r.Number("human_speed_near", &p.human_speed_near, false) && !(p.human_speed_near >= p.human_speed))
      r.Problem("human_speed_near", "must be >= human_speed (ISO 13855: 2.0 m/s within 0.5 m, 1.6 m/s beyond)");
    Positive(r, "limb_speed", &p.limb_speed, false);
    if (r.Number("reaction_time", &p.reaction_time, false) && p.reaction_time < 0.0)
      r.Problem("reaction_time", "must be >= 0 (s)");
    Positive(r, "robot_deceleration", &p.robot_deceleration, false);
    if (r.Number("intrusion", &p.intrusion, false) && p.intrusion < 0.0) r.Problem("intrusion", "must be >= 0 (m)");
    if (r.Number("position_uncertainty", &p.position_uncertainty, false) && p.position_uncertainty < 0.0)
      r.Problem("position_uncertainty", "must be >= 0 (m)");
    Positive(r, "uncertainty_sigmas", &p.uncertainty_sigmas, false);
    if (r.Number("robot_uncertainty", &p.robot_uncertainty, false) && p.robot_uncertainty < 0.0)
      r.Problem("robot_uncertainty", "must be >= 0 (m)");
  }
}

}  // namespace safecell::scenario::internal
