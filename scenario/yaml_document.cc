// The document-level checks of a scenario's YAML, before any section is
// read: a second document, keys given twice (ParseScenarioDocument). Both found their shape under
// the fuzzers (tests/fuzz): yaml-cpp 0.7's LoadAll never ends on ", x"; a
// walk that follows aliases is exponential.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <sstream>

#include "scenario/yaml_reader.h"

namespace safecell::scenario::internal {

namespace {

// Counts where documents start, for SecondDocumentLine.
class DocumentStarts final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  std::vector<YAML::Mark> starts;
};

// Keys given twice in one mapping (yaml-cpp keeps both and lookups see the
// first: the second would be ignored in silence). Each node is visited once:
// an alias is the node it names (same position in the text), so an alias
// bomb (each level 4 aliases of the last) costs its size, not 4^levels
// (found by tests/fuzz: a timeout). Depth-bounded: nesting deeper than any
// scenario has is itself a problem.
void WalkForDuplicateKeys(const YAML::Node& n, const std::string& path, int depth, std::set<int>* visited,
                          std::vector<std::string>* problems) {
  if (depth > 64) {
    problems->push_back((path.empty() ? std::string("(top level)") : path) +
                        ": nested more than 64 levels deep; no scenario field is");
    return;
  }
  if (!n.IsMap() && !n.IsSequence()) return;
  if (!visited->insert(n.Mark().pos).second) return;  // an alias of a node already checked
  if (n.IsMap()) {
    std::map<std::string, int> line_of;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) continue;  // the section's reader names it
      const std::string key = kv.first.Scalar();
      const int line = kv.first.Mark().line + 1;
      const auto it = line_of.find(key);
      if (it != line_of.end()) {
        problems->push_back(Join(path, key) + ": given twice (lines " + std::to_string(it->second) + " and " +
                            std::to_string(line) + "); only the first would count: keep one");
        continue;
      }
      line_of[key] = line;
      WalkForDuplicateKeys(kv.second, Join(path, key), depth + 1, visited, problems);
    }
  } else {
    for (size_t i = 0; i < n.size(); ++i) WalkForDuplicateKeys(n[i], Index(path, i), depth + 1, visited, problems);
  }
}

}  // namespace

// The line (1-based) where a second document starts, or 0. At most two
// documents are parsed, and a "second" one that starts where the first did
// (the parser made no progress) is none.
int SecondDocumentLine(const std::string& yaml) {
  std::stringstream in(yaml);
  YAML::Parser parser(in);
  DocumentStarts starts;
  for (int k = 0; k < 2 && parser.HandleNextDocument(starts); ++k) {
  }
  if (starts.starts.size() < 2 || starts.starts[1].pos <= starts.starts[0].pos) return 0;
  return starts.starts[1].line + 1;
}

void FindDuplicateKeys(const YAML::Node& root, std::vector<std::string>* problems) {
  std::set<int> visited;
  WalkForDuplicateKeys(root, "", 0, &visited, problems);
}

// Whether the text can hold more than one document: a YAML stream's second
// document follows a line that starts with "---" or "..." (or a directive,
// "%"); without one there is one document, and no second parse is needed.
namespace {
bool MayHoldSeveralDocuments(const std::string& yaml) {
  for (size_t pos = 0; pos < yaml.size();) {
    if (yaml.compare(pos, 3, "---") == 0 || yaml.compare(pos, 3, "...") == 0 || yaml[pos] == '%') return true;
    const size_t nl = yaml.find_first_of("\n\r", pos);
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return false;
}
}  // namespace

YAML::Node ParseScenarioDocument(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    // A second document is an error. Not YAML::LoadAll: on some invalid
    // input (", x") yaml-cpp 0.7's LoadAll yields documents without end
    // (found by tests/fuzz; TheParserCannotLoopOnAnInvalidStream).
    const int second = MayHoldSeveralDocuments(yaml) ? SecondDocumentLine(yaml) : 0;
    if (second > 0) {
      throw ScenarioError(source, {"line " + std::to_string(second) +
                                   ": a second YAML document ('---'); a scenario is one document: remove the rest "
                                   "or split it into files"});
    }
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source, {"line " + std::to_string(e.mark.line + 1) + ", column " +
                                 std::to_string(e.mark.column + 1) + ": not valid YAML (" + e.msg + ")"});
  }
  std::vector<std::string> duplicates;
  FindDuplicateKeys(root, &duplicates);
  if (!duplicates.empty()) throw ScenarioError(source, duplicates);
  return root;
}

}  // namespace safecell::scenario::internal
