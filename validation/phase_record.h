#pragma once
// One stretch of a safety mode other than nominal: what summary.json's
// `phases` lists, the run's statistics record and the report reads back.

#include <string>

namespace safecell::validation {

struct PhaseRecord {
  std::string state;  // control::ToString(SafetyMode): "scaling", "impedance", "avoidance", "failsafe", "standstill"
  double t_start = 0.0, t_end = 0.0;  // s
};

}  // namespace safecell::validation
