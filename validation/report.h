#pragma once
// `safecell report RUN_DIR`: the run's safety report, RUN_DIR/report.html,
// the page a safety engineer reads and forwards.
//
// One self-contained HTML file (every image a base64 data URI, no external
// resource, no network): the scenario's provenance, the verdict and its
// criteria, a plain-language account of what failed and when, the paper's
// Figures 6-10 for this run and the validation's figures (true clearance
// against the controller's d, SSM margin, operator truth against belief, a
// top view of the cell, worst_clearance.png), all plotted by gnuplot
// (pngcairo). Whatever the run folder lacks (a file, a summary field, a
// timeseries column) the page says "not recorded"; unknown values (empty
// CSV fields) are gaps in the plots, never zeros.
//
// Written as report.html.part and renamed to report.html when complete.

#include <filesystem>
#include <string>
#include <vector>

#include "validation/gnuplot.h"
#include "validation/run_reader.h"

namespace safecell::validation {

struct ReportOptions {
  std::string gnuplot = "gnuplot";  // executable (PATH lookup without '/')
  bool keep_work_dir = false;       // keep gnuplot's scripts, data and PNGs (temporary folder) for inspection
};

struct ReportInfo {
  std::filesystem::path html;              // RUN_DIR/report.html
  std::string verdict;                     // "PASS", "FAIL", or "not recorded"
  int images = 0;                          // <img> elements in the page (plots + worst_clearance.png)
  std::vector<std::string> not_recorded;   // what the run folder lacked, as the page lists it
  std::filesystem::path work_dir;          // the temporary folder (removed unless keep_work_dir)
};

// Reads RUN_DIR, draws the figures and writes RUN_DIR/report.html.
// Throws ReportInputError when RUN_DIR or RUN_DIR/summary.json is missing or
// unreadable, GnuplotError when gnuplot is missing or fails, and
// std::runtime_error when report.html cannot be written.
ReportInfo WriteReport(const std::filesystem::path& run_dir, const ReportOptions& options = {});

// The page for an already-read run folder; figures are drawn in work_dir.
// (WriteReport = ReadRunFolder + this + the atomic write.)
std::string RenderReportHtml(const RunFolder& run, const ReportOptions& options,
                             const std::filesystem::path& work_dir, ReportInfo* info);

}  // namespace safecell::validation
