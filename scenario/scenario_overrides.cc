// Field overrides (`--set PATH=VALUE`) applied to the YAML tree before it is
// read, so an overridden field gets exactly the checks of the file: a wrong
// key is reported by the loader with the keys valid at that level.

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario {

namespace {

struct PathStep {
  std::string key;  // a mapping key, or empty for an index
  long index = -1;  // a list index
};

// "a.b[3].c" -> a, b, [3], c; "" on success, else what is wrong.
std::string SplitPath(const std::string& path, std::vector<PathStep>* steps) {
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos) return "unclosed '[' at character " + std::to_string(i + 1);
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.size() > 6 || digits.find_first_not_of("0123456789") != std::string::npos)
        return "'[" + digits + "]' is not a list index (a whole number)";
      steps->push_back({"", std::stol(digits)});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    size_t end = i;
    while (end < path.size() && path[end] != '.' && path[end] != '[') ++end;
    const std::string key = path.substr(i, end - i);
    if (key.empty()) return "empty key at character " + std::to_string(i + 1);
    steps->push_back({key, -1});
    i = end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) return "the path ends with '.'";
    }
  }
  if (steps->empty()) return "the path is empty";
  return "";
}

void Apply(YAML::Node root, const FieldOverride& o, std::vector<std::string>* problems) {
  const std::string where = "--set " + o.path;
  std::vector<PathStep> steps;
  const std::string bad = SplitPath(o.path, &steps);
  if (!bad.empty()) {
    problems->push_back(where + ": " + bad + " (write the scenario's key path, e.g. operator.script[5].speed)");
    return;
  }
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception&) {
    value = YAML::Node(o.value);  // not YAML on its own: a plain string
  }
  YAML::Node node = root;
  std::string walked;
  for (size_t k = 0; k < steps.size(); ++k) {
    const PathStep& s = steps[k];
    const bool last = k + 1 == steps.size();
    if (s.index >= 0) {
      if (!node.IsSequence()) {
        problems->push_back(where + ": '" + walked + "' is " + internal::TypeName(node) + ", not a list");
        return;
      }
      if (static_cast<size_t>(s.index) >= node.size()) {
        problems->push_back(where + ": '" + walked + "' has " + std::to_string(node.size()) +
                            " items; index " + std::to_string(s.index) + " is out of range");
        return;
      }
      walked += "[" + std::to_string(s.index) + "]";
      if (last) {
        node[static_cast<size_t>(s.index)] = value;
        return;
      }
      YAML::Node next = node[static_cast<size_t>(s.index)];
      node.reset(next);
      continue;
    }
    if (!node.IsMap()) {
      if (node.IsNull() || !node.IsDefined()) {
        node = YAML::Node(YAML::NodeType::Map);  // an absent optional section: made here, checked by the loader
      } else {
        problems->push_back(where + ": '" + walked + "' is " + internal::TypeName(node) + ", not a mapping");
        return;
      }
    }
    walked += (walked.empty() ? "" : ".") + s.key;
    if (last) {
      node[s.key] = value;
      return;
    }
    YAML::Node next = node[s.key];
    if (!next.IsDefined() || next.IsNull()) {
      node[s.key] = YAML::Node(YAML::NodeType::Map);
      next = node[s.key];
    }
    node.reset(next);
  }
}

}  // namespace

FieldOverride ParseOverride(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError("--set", {"'" + text + "': write PATH=VALUE, e.g. --set network.drop_probability=0.1"});
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

namespace internal {

void ApplyOverrides(YAML::Node root, const std::vector<FieldOverride>& overrides, std::vector<std::string>* problems) {
  for (const FieldOverride& o : overrides) Apply(root, o, problems);
}

}  // namespace internal

}  // namespace safecell::scenario
