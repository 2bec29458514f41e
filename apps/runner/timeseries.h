#pragma once
// DIR/timeseries.csv: one row per logged tick, the columns named by the
// header. Unknown values (no operator estimate, a clearance that could not
// be computed) are empty fields; an unbounded scaling bound is inf / -inf.

#include <ostream>
#include <string>

#include "sim/cell_simulation.h"

namespace safecell::runner {

std::string TimeseriesHeader(const sim::CellSimulation& sim);
// The row of the tick the simulation was last evaluated at.
void WriteTimeseriesRow(std::ostream& out, const sim::CellSimulation& sim, double task_error);

}  // namespace safecell::runner
