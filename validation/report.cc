// `safecell report`: the page (provenance, verdict, plain-language
// account, figures, measured figures, events, scenario text), one section a
// function writing one document from one RunFolder. The account is in
// report_story.cc, the measured tables in report_measured.cc, the shared
// parts in report_page.h, the figures in report_figures.cc.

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
#include "validation/report_page.h"
#include "validation/sha256.h"

namespace safecell::validation {

namespace fs = std::filesystem;

namespace {

using namespace page;

constexpr const char* kStatement =
    "The watchers are simulated cameras, not safety-rated sensors. These figures validate a design in simulation; "
    "they do not certify an installation.";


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
