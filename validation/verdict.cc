#include "validation/verdict.h"

#include <cmath>
#include <cstdio>

namespace safecell::validation {

namespace {

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

}  // namespace

Verdict Judge(const VerdictInputs& in) {
  Verdict v;
  auto add = [&](std::string name, std::string threshold, std::string value, std::optional<bool> pass,
                 bool judged = true) {
    v.criteria.push_back({std::move(name), std::move(threshold), std::move(value), judged ? pass : std::nullopt, judged});
  };
  const std::string not_measured = "not measured";
  auto count = [&](const std::optional<long>& n, const char* unit) {
    return n ? std::to_string(*n) + " " + unit : not_measured;
  };

  add("no critical contact with the person (a moving robot or carried load touches her)", "0 contacts",
      count(in.critical_contacts, "contacts"),
      in.critical_contacts ? std::optional<bool>(*in.critical_contacts == 0) : std::nullopt);
  add("standing contacts (she walked into a robot at standstill; reported, not judged)", "reported",
      count(in.standing_contacts, "contacts"), std::nullopt, false);
  add("no robot or carried-load contact with the cell's furniture beyond the plan", "0 contacts",
      count(in.furniture_contacts, "contacts"),
      in.furniture_contacts ? std::optional<bool>(*in.furniture_contacts == 0) : std::nullopt);
  add("minimum human clearance of a moving robot or carried load (every link and the load vs every body part)",
      ">= " + F("%.3f m", in.min_human_clearance_threshold),
      in.min_human_clearance ? (std::isfinite(*in.min_human_clearance) ? F("%.4f m", *in.min_human_clearance)
                                                                       : std::string("nothing moved near her"))
                             : not_measured,
      in.min_human_clearance ? std::optional<bool>(*in.min_human_clearance >= in.min_human_clearance_threshold)
                             : std::nullopt);
  add("ISO/TS 15066 separation (moving robot closer than S_p)", "0 violations",
      in.ssm_violations ? std::to_string(*in.ssm_violations) + " violations, " + F("%.3f s", in.ssm_violation_time)
                        : not_measured,
      in.ssm_violations ? std::optional<bool>(*in.ssm_violations == 0) : std::nullopt);
  add("belief vs truth (the leader believes the person safe while the SSM margin is negative)", "0 events",
      in.belief_events ? std::to_string(*in.belief_events) + " events" : not_measured,
      in.belief_events ? std::optional<bool>(*in.belief_events == 0) : std::nullopt);
  add("clearance known on every checked tick", "0 unknown ticks",
      in.unknown_clearance_ticks
          ? std::to_string(*in.unknown_clearance_ticks) + " of " + std::to_string(in.checked_ticks) + " ticks"
          : not_measured,
      in.unknown_clearance_ticks ? std::optional<bool>(*in.unknown_clearance_ticks == 0 && in.checked_ticks > 0)
                                 : std::nullopt);
  if (!in.safety_layer_on) {
    add("the safety method's own invariant (safety.enabled: false: the layer is off)", "reported", "layer off",
        std::nullopt, false);
  } else if (in.shield) {
    add("the shield's standstill: every robot joint at rest while it holds (measured from the plant)",
        "0 s moving", F("%.3f s moving", in.standstill_moving_s) + F(" of %.3f s held", in.standstill_s) +
                          F(" (fastest joint %.1e)", in.standstill_max_joint_speed),
        std::optional<bool>(in.standstill_moving_s == 0.0));
  } else if (in.protective) {
    add("the protective rule D >= S_p held while the formation moved on its path", "0 s short",
        F("%.3f s short", in.rule_short_moving_s) + F(" (least margin %+.3f m)", in.rule_min_margin),
        std::optional<bool>(in.rule_short_moving_s == 0.0));
  } else {
    add("f >= f_min on every scaling tick", "undershoot <= " + F("%.0e", kScalingUndershootTolerance),
        in.had_scaling ? F("worst undershoot %.3g", in.worst_scaling_undershoot) : "no scaling phase",
        std::optional<bool>(!in.had_scaling || in.worst_scaling_undershoot <= kScalingUndershootTolerance));
  }
  add("task completed", "yes", in.task_completed ? "yes" : "no", std::optional<bool>(in.task_completed));
  if (in.perception_over_z_d) {
    const long over = *in.perception_over_z_d;
    const double fraction = in.perception_ticks > 0 ? static_cast<double>(over) / in.perception_ticks : 0.0;
    add("no perception error over Z_d where the true SSM margin was smaller than the error", "0 ticks",
        std::to_string(in.perception_over_z_d_uncovered) + " of " + std::to_string(over) + " ticks over Z_d" +
            (in.perception_over_z_d_uncovered > 0
                 ? (std::isfinite(in.perception_over_z_d_worst_excess)
                        ? F(" (the error beyond the margin by up to %.3f m)", in.perception_over_z_d_worst_excess)
                        : std::string(" (a margin unknown)"))
                 : std::string()),
        std::optional<bool>(in.perception_over_z_d_uncovered == 0));
    const long on = in.perception_ticks_on_script;
    add("perception error over the Z_d assumed by the SSM (reported; a calibrated Z_d budgets " +
            F("%.0e", kCalibratedExceedance) + " of the tracked ticks of her walk)",
        "reported",
        std::to_string(over) + " of " + std::to_string(in.perception_ticks) + " tracked ticks (" +
            F("%.1e", fraction) + "; max error " + F("%.3f m)", in.perception_max_error) +
            (on > 0 ? "; within her script's time " + std::to_string(in.perception_over_z_d_on_script) + " of " +
                          std::to_string(on) + " (" +
                          F("%.1e)", static_cast<double>(in.perception_over_z_d_on_script) / on)
                    : std::string()),
        std::nullopt, false);
  } else {
    add("no perception error over Z_d where the true SSM margin was smaller than the error", "0 ticks", not_measured,
        std::nullopt);
    add("perception error over the Z_d assumed by the SSM (reported; a calibrated Z_d budgets " +
            F("%.0e", kCalibratedExceedance) + " of the tracked ticks of her walk)",
        "reported", not_measured, std::nullopt, false);
  }

  v.pass = true;
  for (const Criterion& c : v.criteria) {
    if (c.judged) v.pass = v.pass && c.pass.value_or(false);
  }
  return v;
}

}  // namespace safecell::validation
