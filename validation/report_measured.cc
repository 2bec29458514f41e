// The report's "Measured": every figure summary.json holds, as tables
// (validation/report_page.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "validation/html.h"
#include "validation/report_page.h"

namespace safecell::validation::page {

void FiguresTable(const RunFolder& run, Page* p) {
  const SummaryRecord& s = run.summary;
  const auto& cl = s.clearance;
  auto& h = p->html;
  h << "<section id=\"figures-table\">\n<h2>Measured</h2>\n<table class=\"facts\">\n";
  auto row = [&](const std::string& name, const std::string& value) {
    h << "<tr><th>" << Esc(name) << "</th>" << Cell(value) << "</tr>\n";
  };
  auto minimum = [&](const ClearanceMinimum& m) {
    if (!m.min_m) return std::string(kNotRecorded);
    return Meters(m.min_m) + " at " + Seconds(m.t_s) + ", " + PairText(m.pair);
  };
  row("Clearance backend", Text(cl.backend));
  row("Worst clearance, operator", minimum(cl.human));
  for (const auto& [name, m] : cl.per_robot) row("Worst clearance, " + name + " to operator", minimum(m));
  if (cl.per_person.size() > 1) {
    for (const auto& [name, m] : cl.per_person) row("Worst clearance, person " + name, minimum(m));
  }
  row("Worst clearance, load to operator", cl.load ? minimum(*cl.load) : std::string(kNotRecorded));
  row("Worst clearance, robot to station", minimum(cl.station));
  row("Clearance unknown / ticks checked", Count(cl.unknown_ticks) + " / " + Count(cl.ticks_checked));
  row("Worst SSM margin", s.ssm.worst_margin_m ? Meters(s.ssm.worst_margin_m) + " at " + Seconds(s.ssm.worst_t_s) +
                                                     ", S_p " + Meters(s.ssm.worst_sp_m)
                                               : std::string(kNotRecorded));
  row("SSM violations (onsets, time)", s.ssm.violations ? Count(s.ssm.violations) + ", " + Duration(s.ssm.violation_time_s)
                                         : std::string(kNotRecorded));
  row("Belief-vs-truth events (onsets, time)", s.belief_vs_truth.events ? Count(s.belief_vs_truth.events) + ", " +
                                                               Duration(s.belief_vs_truth.time_s)
                                                         : std::string(kNotRecorded));
  if (s.contacts) {
    for (const auto& [kind, n] : *s.contacts) {
      std::string v = Count(n.count) + ", " + Count(n.ticks);
      if (n.critical) v += "; critical " + Count(n.critical) + ", standing " + Count(n.standing);
      if (n.unplanned) v += "; beyond the plan " + Count(n.unplanned);
      row("Contacts " + kind + " (onsets, ticks)", v);
    }
  } else {
    row("Contacts", kNotRecorded);
  }
  row("f_min; lowest f while scaling", General(s.f_min) + "; " + General(s.f_min_observed_scaling));
  row("Worst undershoot of f_min while scaling", General(s.worst_scaling_undershoot));
  row("Task completed", s.task_completed ? std::string(*s.task_completed ? "yes" : "NO") +
                                               (s.completion_time_s && *s.completion_time_s >= 0
                                                    ? ", at " + Seconds(s.completion_time_s)
                                                    : "") +
                                               " (nominal " + Seconds(s.nominal_completion_time_s) +
                                               "; started at " + Seconds(s.task_start_s) + ")"
                                         : std::string(kNotRecorded));
  row("Task error final; observer error final", General(s.task_error_final) + "; " + General(s.observer_error_final));
  row("Operator position error (RMSE; max)", Meters(s.perception.position_rmse_m) + "; " +
                                                 Meters(s.perception.max_position_error_m));
  if (const auto& c = s.perception.consistency) {
    auto pct = [](const std::optional<double>& v) { return v ? Num("%.1f", 100.0 * *v) : std::string("?"); };
    std::string text = "NEES " + General(c->nees_mean);
    if (c->band)
      text += Num(" (95 %% band %.2f", (*c->band)[0]) + Num("-%.2f", (*c->band)[1]) +
              Num(" at %.1f effective samples", c->n_eff.value_or(0.0)) +
              (c->standing_spots && *c->standing_spots > 0
                   ? Num(", %.0f", *c->standing_spots) +
                         (*c->standing_spots == 1 ? " spot" : " spots") + " she stood still at counted once each" +
                         (c->standing_samples && c->samples ? Num(" (%.0f %% of the ticks)", 100.0 * *c->standing_samples /
                                                                              std::max(1.0, c->samples.value_or(0.0)))
                                              : std::string())
                   : std::string()) +
              (c->inside_band.value_or(false)
                   ? (c->n_eff.value_or(0.0) < 10.0 ? ": inside, a weak test at so few draws)" : ": inside)")
                   : ": <strong>outside</strong>)");
    if (c->nees_mean_moving && c->band_moving)
      text += Num("; while she moves %.2f", *c->nees_mean_moving) + Num(" (band %.2f", (*c->band_moving)[0]) +
              Num("-%.2f", (*c->band_moving)[1]) + Num(" at %.0f", c->n_eff_moving.value_or(0.0)) +
              (c->inside_band_moving.value_or(false) ? ": inside)" : ": <strong>outside</strong>)");
    if (c->nees_mean_standing) text += Num("; where she stands %.2f", *c->nees_mean_standing);
    text += "; error beyond 1 / 2 / 3 sigma on " + pct(c->exceed[0]) + " / " + pct(c->exceed[1]) + " / " +
            pct(c->exceed[2]) + " % of the ticks (a consistent estimate: " + pct(c->gaussian[0]) + " / " +
            pct(c->gaussian[1]) + " / " + pct(c->gaussian[2]) + " %)";
    row("Estimate consistency (plan error in its own covariance, 2 dof)", text);
  }
  if (!s.perception.watchers.empty()) {
    std::string faults;
    for (const auto& [name, w] : s.perception.watchers) {
      if (!faults.empty()) faults += "; ";
      faults += name + ": blind " + Seconds(w.time_blind_s) + ", frozen " + Seconds(w.time_frozen_s) + ", " +
                (w.frames_dropped ? std::to_string(*w.frames_dropped) : std::string(kNotRecorded)) + " frames dropped";
    }
    row("Watchers' faults (blind: dropped or dark frames)", faults);
    std::string hidden;
    for (const auto& [name, w] : s.perception.watchers) {
      for (const auto& [person, sec] : w.time_hidden_s) {
        if (sec <= 0.0) continue;
        if (!hidden.empty()) hidden += "; ";
        hidden += name + ": " + person + " " + Seconds(sec);
      }
    }
    if (!hidden.empty()) row("Persons hidden from a watcher by a station or an occluder", hidden);
    std::string blur;
    for (const auto& [name, w] : s.perception.watchers) {
      if (!w.frames_motion_blurred) continue;  // a run from before the blur was modelled
      if (!blur.empty()) blur += "; ";
      blur += name + ": " + std::to_string(*w.frames_motion_blurred) + " frames";
      if (w.subframes_per_blurred_frame && w.max_image_motion_px) {
        char detail[96];
        std::snprintf(detail, sizeof(detail), " (%.1f sub-frames each, up to %.1f px)", *w.subframes_per_blurred_frame,
                      *w.max_image_motion_px);
        blur += detail;
      }
    }
    if (!blur.empty()) row("Frames blurred by motion over the exposure", blur);
  }
  if (s.perception.link_sent) {
    row("Estimates the link to the leader lost",
        (s.perception.link_dropped ? std::to_string(*s.perception.link_dropped) : std::string(kNotRecorded)) + " of " +
            std::to_string(*s.perception.link_sent));
  }
  if (s.perception.id_swaps) row("Identity switches (persons in one vest)", std::to_string(*s.perception.id_swaps));
  row("Wall time; real-time factor", Seconds(s.wall_time_s) + "; " + General(s.real_time_factor));
  h << "</table>\n";
  h << "<h3>SSM parameters</h3>\n";
  if (s.ssm.params.empty()) {
    h << "<p class=\"nr\">not recorded</p>\n";
  } else {
    h << "<table class=\"facts\">\n";
    for (const auto& [name, value] : s.ssm.params) row(name, value);
    h << "</table>\n";
  }
  h << "</section>\n";
}


}  // namespace safecell::validation::page
