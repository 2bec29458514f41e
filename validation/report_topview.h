#pragma once
// The report's top view: the cell from above (floor, stations, occluders,
// watchers), the load's reference path, the operator's true path, and the
// two closest points of the worst clearance.

#include <filesystem>
#include <string>

#include "validation/report_plot.h"

namespace safecell::validation {

void TopView(const RunFolder& run, const plot::Timeseries& ts, const std::string& gnuplot,
             const std::filesystem::path& work_dir, ReportFigure* fig);

}  // namespace safecell::validation
