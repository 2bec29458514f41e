#pragma once
// The report's figures, drawn by gnuplot from a run folder: the paper's
// Figures 6-10 for this run, then the validation's (true clearance against
// the controller's d, SSM margin, operator truth against belief, the cell
// from above).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "validation/run_reader.h"

namespace safecell::validation {

struct ReportFigure {
  std::string id;                          // "fig6", "clearance", ... (file stem, HTML anchor)
  std::string title;                       // one line
  std::string caption;                     // what is drawn and how to read it
  std::vector<std::string> not_recorded;   // series left out: absent column or no known value
  std::vector<std::string> clipped;        // panels whose y range leaves extreme values out ("ylabel: off the chart: ...")
  std::optional<std::string> png;          // the image's bytes; nullopt: nothing to draw (all not recorded)
};

// Draws every figure in work_dir (scripts, data, PNGs) with `gnuplot`.
// Throws GnuplotError when gnuplot is missing or a script fails.
std::vector<ReportFigure> DrawReportFigures(const RunFolder& run, const std::string& gnuplot,
                                            const std::filesystem::path& work_dir);

}  // namespace safecell::validation
