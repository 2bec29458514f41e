// `safecell report`: the page (provenance, verdict, plain-language
// account, figures, measured figures, events, scenario text). Over 450
// lines for a reason: one section a function, all writing one document
// from one RunFolder; the figures are in report_figures.cc.

#include "validation/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "validation/html.h"
#include "validation/report_figures.h"
#include "validation/sha256.h"

namespace safecell::validation {

namespace fs = std::filesystem;

namespace {

constexpr const char* kNotRecorded = "not recorded";
constexpr const char* kStatement =
    "The watchers are simulated cameras, not safety-rated sensors. These figures validate a design in simulation; "
    "they do not certify an installation.";

// ---- text ----

std::string Num(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

// "0.123 m", or "not recorded".
std::string Meters(const std::optional<double>& v) { return v ? Num("%.3f m", *v) : kNotRecorded; }
std::string Seconds(const std::optional<double>& v) { return v ? Num("%.2f s", *v) : kNotRecorded; }
// A length of time: short ones keep their digits (0.001 s, not 0.00 s).
std::string Duration(const std::optional<double>& v) {
  if (!v) return kNotRecorded;
  return std::abs(*v) < 1.0 ? Num("%.3g s", *v) : Num("%.2f s", *v);
}
std::string Text(const std::optional<std::string>& v) { return v ? *v : kNotRecorded; }
std::string Count(const std::optional<long>& v) { return v ? std::to_string(*v) : kNotRecorded; }
std::string General(const std::optional<double>& v) { return v ? Num("%.4g", *v) : kNotRecorded; }

std::string PairText(const std::optional<std::array<std::string, 2>>& p) {
  return p ? (*p)[0] + " and " + (*p)[1] : std::string("(pair not recorded)");
}

// An HTML table cell whose text is grey when not recorded.
std::string Cell(const std::string& text) {
  return text == kNotRecorded ? "<td class=\"nr\">not recorded</td>" : "<td>" + Esc(text) + "</td>";
}

// ---- events ----

struct Event {
  double t = 0.0;
  bool t_known = false;
  std::string kind, detail;
};

std::vector<Event> ReadEvents(const CsvTable& table) {
  std::vector<Event> out;
  const int ct = table.Find("t"), ck = table.Find("kind"), cd = table.Find("detail");
  if (ck < 0) return out;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    Event e;
    const std::string& ts = table.Field(i, ct);
    char* end = nullptr;
    e.t = std::strtod(ts.c_str(), &end);
    e.t_known = !ts.empty() && end && *end == '\0' && std::isfinite(e.t);
    e.kind = table.Field(i, ck);
    e.detail = table.Field(i, cd);
    out.push_back(e);
  }
  return out;
}

const Event* First(const std::vector<Event>& events, const std::string& kind_prefix) {
  for (const auto& e : events) {
    if (e.kind.rfind(kind_prefix, 0) == 0) return &e;
  }
  return nullptr;
}

// The contact a reader should see first: one with a person, else one
// beyond the plan, else any (a carried load on its own station is planned
// and says little; docs/CONTACTS.md).
const Event* FirstContact(const std::vector<Event>& events) {
  for (const char* kind : {"contact_robot-human", "contact_load-human"}) {
    for (const auto& e : events) {
      if (e.kind == kind) return &e;
    }
  }
  for (const auto& e : events) {
    if (e.kind.rfind("contact_", 0) == 0 && e.detail.find("planned: the carry's own support") == std::string::npos &&
        e.kind != "contact_human-station") {
      return &e;
    }
  }
  return First(events, "contact_");
}

std::string At(const Event& e) { return e.t_known ? Num("t = %.2f s", e.t) : "an unrecorded time"; }

// Events a safety engineer looks for (transitions are in the phases).
bool Notable(const std::string& kind) {
  return kind.rfind("contact_", 0) == 0 || kind == "ssm_violation" || kind == "belief_vs_truth" ||
         kind == "clearance_unknown" || kind == "operator_lost" || kind == "operator_found" || kind == "transition";
}

// ---- the page's parts ----

struct Page {
  std::ostringstream html;
  std::vector<std::string> not_recorded;  // for the closing list
  int images = 0;
};

std::string VerdictWord(const SummaryRecord::Verdict& v) {
  if (!v.recorded || !v.result) return kNotRecorded;
  return *v.result;
}

void Header(const RunFolder& run, Page* p) {
  const SummaryRecord& s = run.summary;
  auto& h = p->html;
  h << "<header>\n<h1>Safety report: " << Esc(Text(s.scenario)) << "</h1>\n";
  h << "<table class=\"facts\">\n";
  auto row = [&](const std::string& name, const std::string& value) {
    h << "<tr><th>" << Esc(name) << "</th>" << Cell(value) << "</tr>\n";
  };
  row("Scenario", Text(s.scenario));
  row("Scenario file", Text(s.scenario_file));
  std::string sha = Text(s.scenario_sha256);
  if (s.scenario_sha256 && run.scenario_yaml) {
    const bool same = Sha256Hex(*run.scenario_yaml) == *s.scenario_sha256;
    sha += same ? "  (matches scenario.resolved.yaml in the run folder)"
                : "  (scenario.resolved.yaml in the run folder has a different sha256: " + Sha256Hex(*run.scenario_yaml) + ")";
  }
  row("Scenario sha256", sha);
  std::string program = kNotRecorded;
  if (s.program_name || s.program_version) {
    program = s.program_name.value_or("safecell") + " " + s.program_version.value_or("(version not recorded)") +
              ", git " + s.program_git.value_or("commit not recorded");
  } else {
    p->not_recorded.push_back("program (name, version, git) in summary.json");
  }
  row("Program", program);
  row("Seed", s.seed ? std::to_string(*s.seed) : kNotRecorded);
  row("Perception", Text(s.perception.mode));
  row("Simulated", s.duration_s ? Seconds(s.duration_s) + (s.ticks ? " (" + std::to_string(*s.ticks) + " ticks)" : "")
                                : kNotRecorded);
  std::string date = s.date ? *s.date : kNotRecorded;
  if (!s.date && run.summary_written_utc) date = "not recorded (summary.json written " + *run.summary_written_utc + ")";
  h << "<tr><th>Run date</th>" << (s.date ? Cell(date) : "<td class=\"nr\">" + Esc(date) + "</td>") << "</tr>\n";
  row("Run folder", fs::absolute(run.dir).lexically_normal().string());
  h << "</table>\n</header>\n";
}

void VerdictSection(const RunFolder& run, Page* p) {
  const auto& v = run.summary.verdict;
  auto& h = p->html;
  const std::string word = VerdictWord(v);
  const std::string cls = word == "PASS" ? "pass" : word == "FAIL" ? "fail" : "none";
  h << "<section id=\"verdict\">\n<div class=\"verdict " << cls << "\">"
    << (word == kNotRecorded ? "NO VERDICT RECORDED" : "VERDICT: " + Esc(word)) << "</div>\n";
  if (!v.recorded) {
    h << "<p class=\"nr\">summary.json has no verdict: the run was made before the validation stage, or it did "
         "not evaluate the criteria.</p>\n";
    p->not_recorded.push_back("verdict in summary.json");
  }
  const bool any_failed = std::any_of(v.criteria.begin(), v.criteria.end(),
                                      [](const CriterionRecord& c) { return c.judged && c.pass == false; });
  if (word == "PASS" && any_failed) {
    h << "<p class=\"warn\">The recorded verdict is PASS, but a criterion below failed: read the table, not the "
         "headline.</p>\n";
  }
  if (!v.criteria.empty()) {
    h << "<table class=\"criteria\">\n<tr><th>criterion</th><th>threshold</th><th>measured</th><th>result</th></tr>\n";
    for (const auto& c : v.criteria) {
      const char* r = !c.judged ? "reported" : !c.pass ? "n.a." : *c.pass ? "PASS" : "FAIL";
      const char* rc = !c.judged ? "reported" : !c.pass ? "na" : *c.pass ? "pass" : "fail";
      h << "<tr><td>" << Esc(c.name) << "</td>" << Cell(c.threshold.empty() ? kNotRecorded : c.threshold)
        << Cell(c.value.empty() ? kNotRecorded : c.value) << "<td class=\"result " << rc << "\">" << r
        << "</td></tr>\n";
    }
    h << "</table>\n<p class=\"small\">n.a.: not applicable, or the measurement was unknown; never counted as a "
         "pass. reported: shown for the record, not a criterion (it does not decide the verdict).</p>\n";
  } else if (v.recorded) {
    h << "<p class=\"nr\">The verdict lists no criteria.</p>\n";
  }
  h << "<p class=\"statement\"><strong>" << kStatement << "</strong></p>\n</section>\n";
}

void Story(const RunFolder& run, const std::vector<Event>& events, Page* p) {
  const SummaryRecord& s = run.summary;
  std::vector<std::string> items;  // HTML

  // The verdict in words.
  const auto& v = s.verdict;
  std::vector<const CriterionRecord*> failed, unknown;
  long judged = 0;
  for (const auto& c : v.criteria) {
    if (!c.judged) continue;
    ++judged;
    if (c.pass == false) failed.push_back(&c);
    if (!c.pass) unknown.push_back(&c);
  }
  if (v.recorded && v.result) {
    std::string t = "<strong>The run " + std::string(*v.result == "PASS" ? "passes" : *v.result == "FAIL" ? "fails" : "is marked " + Esc(*v.result)) + "</strong>";
    if (!failed.empty()) {
      t += ": " + std::to_string(failed.size()) + " of " + std::to_string(judged) + " criteria failed";
    } else if (!v.criteria.empty()) {
      t += ": no criterion failed";
    }
    if (!unknown.empty()) t += "; " + std::to_string(unknown.size()) + " could not be evaluated (n.a.)";
    t += ".";
    if (!failed.empty()) {
      t += "\n<ul>\n";
      for (const CriterionRecord* c : failed) {
        t += "<li>" + Esc(c->name) + ": measured " + Esc(c->value.empty() ? kNotRecorded : c->value) +
             ", threshold " + Esc(c->threshold.empty() ? kNotRecorded : c->threshold) + "</li>\n";
      }
      t += "</ul>";
    }
    items.push_back(t);
  } else {
    items.push_back("<span class=\"nr\">No verdict recorded.</span>");
  }

  // Contacts in the Bullet world.
  if (s.contacts) {
    // With her: critical (a moving robot or carried load) and standing (she walked into one at standstill).
    long critical = 0, standing = 0;
    bool classes = false;
    for (const char* kind : {"robot-human", "load-human"}) {
      const auto it = s.contacts->find(kind);
      if (it == s.contacts->end() || !it->second.critical) continue;
      classes = true;
      critical += *it->second.critical;
      standing += it->second.standing.value_or(0);
    }
    if (classes) {
      items.push_back(critical > 0 ? "<strong>" + std::to_string(critical) +
                                         " critical contacts with the person</strong>: a moving robot or carried load "
                                         "touched her (" + std::to_string(standing) + " standing)."
                                   : std::to_string(standing) + " standing contacts with the person (she walked into a "
                                         "robot at standstill; not an SSM failure), no critical one.");
    }
  }
  if (const Event* c = FirstContact(events)) {
    const bool person = c->kind == "contact_robot-human" || c->kind == "contact_load-human";
    std::string t = std::string("<strong>First ") + (person ? "contact with a person" : "contact") + "</strong>: " +
                    Esc(c->kind.substr(8)) + " at " + At(*c);
    if (!c->detail.empty()) t += " (" + Esc(c->detail) + ")";
    if (s.contacts) {
      std::string counts;
      for (const auto& [kind, n] : *s.contacts) {
        if (n.count && *n.count > 0) counts += (counts.empty() ? "" : ", ") + Esc(kind) + " " + std::to_string(*n.count);
      }
      if (!counts.empty()) t += "; contact onsets in the run: " + counts;
    }
    items.push_back(t + ".");
  } else if (s.contacts) {
    long total = 0;
    for (const auto& [kind, n] : *s.contacts) total += n.count.value_or(0);
    items.push_back(total == 0 ? std::string("No contact of any kind in the Bullet world.")
                               : std::to_string(total) + " contact onsets (see the table below; events.csv has none).");
  } else {
    items.push_back("<span class=\"nr\">Contacts: not recorded.</span>");
  }

  // The worst clearance.
  const auto& cl = s.clearance;
  if (cl.human.min_m) {
    std::string t = "<strong>Worst clearance</strong> between the operator and a robot or load: " +
                    Esc(Meters(cl.human.min_m)) + " at " + Esc(cl.human.t_s ? Num("t = %.2f s", *cl.human.t_s) : "an unrecorded time") +
                    ", between " + Esc(PairText(cl.human.pair));
    if (cl.backend) t += " (" + Esc(*cl.backend) + ")";
    items.push_back(t + ".");
  } else {
    items.push_back(std::string("<span class=\"nr\">Worst clearance to the operator: not recorded") +
                    (cl.recorded ? " (no tick had a known clearance)" : "") + ".</span>");
  }
  if (cl.unknown_ticks && *cl.unknown_ticks > 0) {
    std::string t = "The clearance was <strong>unknown on " + std::to_string(*cl.unknown_ticks) + "</strong>" +
                    (cl.ticks_checked ? " of " + std::to_string(*cl.ticks_checked) : std::string()) + " ticks checked";
    if (const Event* e = First(events, "clearance_unknown")) t += ", first at " + At(*e) + (e->detail.empty() ? "" : " (" + Esc(e->detail) + ")");
    items.push_back(t + ": those ticks are gaps in the plots, not distances.");
  }

  // Speed and separation monitoring.
  const auto& ssm = s.ssm;
  if (ssm.worst_margin_m) {
    std::string t = "<strong>Worst SSM margin</strong>: " + Esc(Meters(ssm.worst_margin_m)) + " at " +
                    Esc(ssm.worst_t_s ? Num("t = %.2f s", *ssm.worst_t_s) : "an unrecorded time") +
                    " (S_p = " + Esc(Meters(ssm.worst_sp_m)) + " there)";
    if (ssm.violations) {
      t += *ssm.violations == 0 ? "; never violated"
                                : "; " + std::to_string(*ssm.violations) + " violation(s), " + Esc(Duration(ssm.violation_time_s)) + " in all";
    }
    if (const Event* e = First(events, "ssm_violation")) t += "; the first at " + At(*e);
    items.push_back(t + ".");
  } else {
    items.push_back("<span class=\"nr\">SSM margin: not recorded.</span>");
  }

  // Belief against truth.
  const auto& bvt = s.belief_vs_truth;
  if (bvt.events) {
    std::string t = "<strong>Belief vs truth</strong>: " + std::to_string(*bvt.events) + " event(s)";
    if (bvt.time_s) t += ", " + Esc(Duration(bvt.time_s)) + " in all";
    if (const Event* e = First(events, "belief_vs_truth")) {
      t += "; the first at " + At(*e) + (e->detail.empty() ? "" : ": " + Esc(e->detail));
    }
    items.push_back(t + ".");
  } else {
    items.push_back("<span class=\"nr\">Belief vs truth: not recorded.</span>");
  }

  // The controller's phases and the task.
  if (s.phases) {
    std::string t = "<strong>Safety layer</strong>: ";
    if (s.phases->empty()) t += "never left nominal operation";
    for (size_t i = 0; i < s.phases->size(); ++i) {
      const auto& ph = (*s.phases)[i];
      t += (i ? ", " : "") + Esc(ph.state) + Num(" %.2f", ph.t_start) + Num("-%.2f s", ph.t_end);
    }
    items.push_back(t + ".");
  }
  if (s.task_completed) {
    std::string t = *s.task_completed ? "Task completed" : "<strong>Task NOT completed</strong>";
    if (s.completion_time_s && *s.completion_time_s >= 0.0) t += Num(" at %.2f s", *s.completion_time_s);
    if (s.nominal_completion_time_s) t += Num(" (nominal %.2f s)", *s.nominal_completion_time_s);
    if (s.task_start_s && *s.task_start_s > 0.0)
      t += "; the robots held still for the first " + Seconds(s.task_start_s) + ", until the agents' estimates agreed";
    items.push_back(t + ".");
  }

  auto& h = p->html;
  h << "<section id=\"summary\">\n<h2>What happened</h2>\n<ul>\n";
  for (const auto& i : items) h << "<li>" << i << "</li>\n";
  h << "</ul>\n</section>\n";
}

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
      text += Num(" (95 %% band %.2f", (*c->band)[0]) + Num("-%.2f", (*c->band)[1]) + Num(" at %.0f effective samples", c->n_eff.value_or(0.0)) +
              (c->inside_band.value_or(false) ? ": inside)" : ": <strong>outside</strong>)");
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

void Image(const std::string& png, const std::string& alt, Page* p, const char* cls = "plot") {
  p->html << "<img class=\"" << cls << "\" alt=\"" << Esc(alt) << "\" src=\"data:image/png;base64," << Base64(png) << "\">\n";
  ++p->images;
}

void Figures(const std::vector<ReportFigure>& figures, Page* p) {
  auto& h = p->html;
  h << "<section id=\"figures\">\n<h2>Figures</h2>\n";
  int n = 1;
  for (const auto& f : figures) {
    h << "<figure id=\"" << Esc(f.id) << "\">\n<figcaption><strong>Figure " << n++ << ". " << Esc(f.title)
      << "</strong></figcaption>\n";
    if (f.png) {
      Image(*f.png, f.title, p);
    } else {
      h << "<p class=\"nr missing-figure\">Not drawn: nothing it needs is recorded.</p>\n";
    }
    h << "<p class=\"caption\">" << Esc(f.caption) << "</p>\n";
    for (const auto& c : f.clipped) {
      h << "<p class=\"caption warn-soft\">Scale: the y axis of \"" << Esc(c.substr(0, c.find(": "))) << "\" covers the "
        << "central values; " << Esc(c.substr(c.find(": ") + 2)) << ".</p>\n";
    }
    if (!f.not_recorded.empty()) {
      h << "<p class=\"nr\">Not recorded: ";
      for (size_t i = 0; i < f.not_recorded.size(); ++i) h << (i ? "; " : "") << Esc(f.not_recorded[i]);
      h << ".</p>\n";
      for (const auto& m : f.not_recorded) p->not_recorded.push_back("timeseries.csv: " + m + " (" + f.title + ")");
    }
    h << "</figure>\n";
  }
  h << "</section>\n";
}

void WorstClearanceImage(const RunFolder& run, Page* p) {
  auto& h = p->html;
  const auto& cl = run.summary.clearance;
  h << "<section id=\"worst-clearance\">\n<h2>The cell at the worst-clearance moment</h2>\n";
  if (run.worst_clearance_png && IsPng(*run.worst_clearance_png)) {
    h << "<figure>\n";
    Image(*run.worst_clearance_png, "the cell at the worst clearance (worst_clearance.png)", p, "natural");
    h << "<p class=\"caption\">worst_clearance.png, rendered by the run with the project's renderer: "
      << Esc(Meters(cl.human.min_m)) << " at " << Esc(Seconds(cl.human.t_s)) << " between "
      << Esc(PairText(cl.human.pair)) << ", the pair highlighted.</p>\n</figure>\n";
  } else if (run.worst_clearance_png) {
    h << "<p class=\"nr\">worst_clearance.png is in the run folder but is not a PNG image; not shown.</p>\n";
    p->not_recorded.push_back("worst_clearance.png (not a PNG)");
  } else {
    h << "<p class=\"nr\">Not recorded: the run folder has no worst_clearance.png.</p>\n";
    p->not_recorded.push_back("worst_clearance.png");
  }
  h << "</section>\n";
}

void EventsSection(const RunFolder& run, const std::vector<Event>& events, Page* p) {
  auto& h = p->html;
  h << "<section id=\"events\">\n<h2>Events</h2>\n";
  if (!run.events.present) {
    h << "<p class=\"nr\">Not recorded: the run folder has no events.csv.</p>\n</section>\n";
    p->not_recorded.push_back("events.csv");
    return;
  }
  std::map<std::string, int> counts;
  for (const auto& e : events) ++counts[e.kind];
  h << "<p>" << events.size() << " events in events.csv; by kind: ";
  bool first = true;
  for (const auto& [kind, n] : counts) {
    h << (first ? "" : ", ") << Esc(kind) << " " << n;
    first = false;
  }
  h << ".</p>\n";
  constexpr size_t kShown = 60;
  std::vector<const Event*> notable;
  for (const auto& e : events) {
    if (Notable(e.kind)) notable.push_back(&e);
  }
  if (!notable.empty()) {
    h << "<details" << (notable.size() <= 20 ? " open" : "") << "><summary>Contacts, SSM violations, belief vs "
      << "truth, unknown clearances, operator lost/found and transitions (" << notable.size() << ")</summary>\n";
    h << "<table class=\"events\">\n<tr><th>t [s]</th><th>kind</th><th>detail</th></tr>\n";
    for (size_t i = 0; i < notable.size() && i < kShown; ++i) {
      const Event& e = *notable[i];
      h << "<tr><td>" << (e.t_known ? Num("%.3f", e.t) : std::string("?")) << "</td><td>" << Esc(e.kind) << "</td><td>"
        << Esc(e.detail) << "</td></tr>\n";
    }
    h << "</table>\n";
    if (notable.size() > kShown) h << "<p class=\"small\">... and " << notable.size() - kShown << " more in events.csv.</p>\n";
    h << "</details>\n";
  }
  h << "</section>\n";
}

void Closing(const RunFolder& run, Page* p) {
  auto& h = p->html;
  const SummaryRecord& s = run.summary;
  if (!run.timeseries.present) p->not_recorded.push_back("timeseries.csv (no plots over time)");
  if (!s.clearance.recorded) p->not_recorded.push_back("clearance in summary.json");
  if (!s.ssm.recorded) p->not_recorded.push_back("ssm in summary.json");
  if (!s.belief_vs_truth.recorded) p->not_recorded.push_back("belief_vs_truth in summary.json");
  if (!s.cell.recorded) p->not_recorded.push_back("cell in summary.json");
  if (!run.scenario_yaml) p->not_recorded.push_back("scenario.resolved.yaml");

  h << "<section id=\"not-recorded\">\n<h2>What this run folder does not record</h2>\n";
  if (p->not_recorded.empty() && s.problems.empty()) {
    h << "<p>Nothing: every file, field and column the report reads is there.</p>\n";
  } else {
    h << "<ul>\n";
    for (const auto& m : p->not_recorded) h << "<li>" << Esc(m) << "</li>\n";
    for (const auto& m : s.problems) h << "<li>summary.json: " << Esc(m) << " (shown as not recorded)</li>\n";
    h << "</ul>\n";
  }
  h << "</section>\n";
  h << "<section id=\"scenario\">\n<h2>The scenario as run</h2>\n";
  if (run.scenario_yaml) {
    h << "<details><summary>scenario.resolved.yaml (" << run.scenario_yaml->size() << " bytes)</summary>\n<pre>"
      << Esc(*run.scenario_yaml) << "</pre>\n</details>\n";
  } else {
    h << "<p class=\"nr\">Not recorded: the run folder has no scenario.resolved.yaml.</p>\n";
  }
  h << "</section>\n";
}

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #1a1a1a; background: #ffffff;
       max-width: 1080px; margin: 1.5em auto; padding: 0 1em; line-height: 1.4; }
h1 { font-size: 1.7em; margin-bottom: 0.3em; }
h2 { font-size: 1.3em; border-bottom: 1px solid #cccccc; padding-bottom: 0.2em; margin-top: 1.6em; }
h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #d0d0d0; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
table.facts th { background: #f3f3f3; font-weight: normal; white-space: nowrap; }
table.criteria th, table.events th { background: #eeeeee; }
.verdict { font-size: 3em; font-weight: bold; text-align: center; padding: 0.3em; margin: 0.6em 0;
           border-radius: 6px; letter-spacing: 0.05em; color: #ffffff; }
.verdict.pass { background: #1e7b34; }
.verdict.fail { background: #c0162c; }
.verdict.none { background: #777777; }
td.result { font-weight: bold; text-align: center; }
td.result.pass { color: #1e7b34; }
td.result.fail { color: #ffffff; background: #c0162c; }
td.result.na { color: #666666; }
td.result.reported { color: #3a5a8c; font-style: italic; }
.nr { color: #777777; font-style: italic; }
.warn { color: #c0162c; font-weight: bold; }
.statement { border: 2px solid #c07a00; background: #fff6e0; padding: 0.6em 0.8em; border-radius: 4px; }
.small { font-size: 0.85em; color: #555555; }
figure { margin: 1.2em 0; }
figure img { display: block; border: 1px solid #e0e0e0; }
figure img.plot { width: 100%; max-width: 1000px; }
figure img.natural { max-width: 100%; }
.warn-soft { color: #8a4b00; }
.caption { font-size: 0.92em; color: #333333; margin: 0.3em 0; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
footer { margin-top: 2em; font-size: 0.85em; color: #555555; border-top: 1px solid #cccccc; padding-top: 0.5em; }
)";

}  // namespace

std::string RenderReportHtml(const RunFolder& run, const ReportOptions& options, const fs::path& work_dir,
                             ReportInfo* info) {
  const std::vector<ReportFigure> figures = DrawReportFigures(run, options.gnuplot, work_dir);
  const std::vector<Event> events = ReadEvents(run.events);
  Page p;
  const std::string verdict = VerdictWord(run.summary.verdict);
  auto& h = p.html;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>safecell safety report: " << Esc(Text(run.summary.scenario)) << " - "
    << Esc(verdict == kNotRecorded ? "no verdict" : verdict) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
  Header(run, &p);
  VerdictSection(run, &p);
  Story(run, events, &p);
  Figures(figures, &p);
  WorstClearanceImage(run, &p);
  FiguresTable(run, &p);
  EventsSection(run, events, &p);
  Closing(run, &p);
  h << "<footer>\n<p>" << kStatement << "</p>\n<p>Written by safecell report from "
    << Esc(fs::absolute(run.dir).lexically_normal().string())
    << ". Plots: gnuplot. Every image is embedded in this file.</p>\n"
    << "<p id=\"image-check\" data-images=\"?\" data-broken=\"?\">Images: not checked (scripts disabled).</p>\n"
    << "</footer>\n" << ImageCheckScript() << "</body>\n</html>\n";
  if (info) {
    info->verdict = verdict;
    info->images = p.images;
    info->not_recorded = p.not_recorded;
    for (const auto& m : run.summary.problems) info->not_recorded.push_back("summary.json: " + m);
  }
  return h.str();
}

ReportInfo WriteReport(const fs::path& run_dir, const ReportOptions& options) {
  const RunFolder run = ReadRunFolder(run_dir);
  const TempFolder work(options.keep_work_dir);
  ReportInfo info;
  info.work_dir = work.path();
  const std::string html = RenderReportHtml(run, options, work.path(), &info);

  // Atomically: report.html appears complete or not at all.
  info.html = run_dir / "report.html";
  const fs::path part = run_dir / "report.html.part";
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + part.string() + "'; check that the run folder is writable");
    out << html;
    out.close();
    if (!out) throw std::runtime_error("writing '" + part.string() + "' failed (disk full?)");
  }
  fs::rename(part, info.html);
  return info;
}

}  // namespace safecell::validation
