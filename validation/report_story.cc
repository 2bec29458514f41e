// The report's "What happened": the run told in plain language, from the
// verdict down to each finding a safety engineer looks for, every figure
// from summary.json and events.csv (validation/report_page.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "validation/html.h"
#include "validation/report_page.h"

namespace safecell::validation::page {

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


}  // namespace safecell::validation::page
