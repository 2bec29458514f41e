#pragma once
// The physical and practical bounds of every numeric field of a scenario,
// in one table: what is refused (exit 2, the field's path, the allowed
// range) and why. The loader checks every number it reads against it
// (yaml_reader.h); docs/SCENARIO_FIELDS.md is generated from it
// (`safecell fields`) and a test keeps the two equal.

#include <set>
#include <string>
#include <vector>

namespace safecell::scenario {

struct FieldBound {
  const char* path;  // the key path with [] for any list index; operator.* also covers operators[].*
  double lo, hi;     // inclusive
  const char* unit;
  bool integer;      // refuses non-integers instead of truncating
  const char* why;
};

const std::vector<FieldBound>& FieldBounds();

// The table's pattern of a concrete path: indices become [] and
// `operators[i].` becomes `operator.` ("operators[1].script[4].speed" ->
// "operator.script[].speed").
std::string FieldPattern(const std::string& path);
// The bound of a concrete path, or null when the table has none.
const FieldBound* FindFieldBound(const std::string& path);

// Checks `v` read at `path` against its bound; false (and a problem naming
// the path, the range and the reason) when it is outside it.
bool CheckFieldBound(const std::string& path, double v, std::vector<std::string>* problems);

// Numeric paths read without a bound since the process started (a test
// keeps this empty over every scenario).
std::set<std::string> UnboundedFieldsSeen();
// Patterns of the table that were checked at least once.
std::set<std::string> BoundedFieldsSeen();

// The table as Markdown (docs/SCENARIO_FIELDS.md).
std::string FieldBoundsMarkdown();

}  // namespace safecell::scenario
