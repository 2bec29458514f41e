// The report page's shared parts: the text of figures that may be
// unrecorded, events.csv read back (validation/report_page.h).
#include "validation/report_page.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "validation/html.h"

namespace safecell::validation::page {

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

std::string VerdictWord(const SummaryRecord::Verdict& v) {
  if (!v.recorded || !v.result) return kNotRecorded;
  return *v.result;
}

}  // namespace safecell::validation::page
