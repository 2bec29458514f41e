#pragma once
// For tests/validation/summary_keys_test.cc: a run summary and a cell with
// every section of summary.json filled, each value distinct from every
// other (summary_fixture.cc), and the check that a SummaryRecord read back
// from the file holds each value as written and null as unknown
// (summary_read_back.cc).

#include "runner/run.h"
#include "scenario/scenario.h"
#include "validation/run_reader.h"

namespace safecell::testing {

// Every section filled: the shield, the watchers with two cameras, the
// validation stage, every contact kind, two persons; no value twice.
runner::RunSummary FullSummary();
// Stations of every kind, two occluders, two watchers, three workers.
scenario::ScenarioConfig FullCell();

// Every value `r` holds equals what SummaryJson(s, cell) wrote (gtest
// failures naming the field); unknown (null) is nullopt; no problems.
void ExpectReadBack(const runner::RunSummary& s, const scenario::ScenarioConfig& cell,
                    const validation::SummaryRecord& r);

}  // namespace safecell::testing
