#pragma once
// summary.json: every figure of a run's RunSummary, the verdict, the
// program and the scenario's identity, and the cell's layout for the
// report's top view. Unknown figures are null, never a stand-in number.

#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"

namespace safecell::runner {

nlohmann::json SummaryJson(const RunSummary& s, const scenario::ScenarioConfig& config);

}  // namespace safecell::runner
