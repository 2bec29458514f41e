#pragma once
// The report page's shared parts (validation/report.cc and its sections in
// report_story.cc, report_measured.cc): the text of a figure that may be
// unrecorded, events.csv read back, the page being written. Internal to the
// report; not installed as an interface of its own.

#include <array>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "validation/run_reader.h"

namespace safecell::validation::page {

inline constexpr const char* kNotRecorded = "not recorded";

// ---- text ----
std::string Num(const char* format, double v);  // printf of one number
// "0.123 m", or "not recorded".
std::string Meters(const std::optional<double>& v);
std::string Seconds(const std::optional<double>& v);
// A length of time: short ones keep their digits (0.001 s, not 0.00 s).
std::string Duration(const std::optional<double>& v);
std::string Text(const std::optional<std::string>& v);
std::string Count(const std::optional<long>& v);
std::string General(const std::optional<double>& v);
std::string PairText(const std::optional<std::array<std::string, 2>>& p);
// An HTML table cell whose text is grey when not recorded.
std::string Cell(const std::string& text);

// ---- events ----
struct Event {
  double t = 0.0;
  bool t_known = false;
  std::string kind, detail;
};
std::vector<Event> ReadEvents(const CsvTable& table);
const Event* First(const std::vector<Event>& events, const std::string& kind_prefix);
// The contact a reader should see first: one with a person, else one
// beyond the plan, else any (a carried load on its own station is planned
// and says little; docs/CONTACTS.md).
const Event* FirstContact(const std::vector<Event>& events);
std::string At(const Event& e);
// Events a safety engineer looks for (transitions are in the phases).
bool Notable(const std::string& kind);

// ---- the page ----
struct Page {
  std::ostringstream html;
  std::vector<std::string> not_recorded;  // for the closing list
  int images = 0;
};
std::string VerdictWord(const SummaryRecord::Verdict& v);

// The sections written outside report.cc.
void Story(const RunFolder& run, const std::vector<Event>& events, Page* p);  // "What happened" (report_story.cc)
void FiguresTable(const RunFolder& run, Page* p);                            // "Measured" (report_measured.cc)

}  // namespace safecell::validation::page
