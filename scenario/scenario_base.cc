// A scenario that extends another (`base: FILE`), resolved into one YAML
// tree before any section is read:
//   - mappings merge key by key (the extending file's value wins);
//   - a list is replaced whole, unless the extending file addresses its items
//     by index (a mapping whose keys are all indices: `script: {5: {speed: 1.4}}`
//     merges into item 5);
//   - a key set to null (`operator: ~`) removes the base's key;
//   - paths inside a file (cell.meshes, robots.urdf, perception.z_d.calibration) stay relative to the
//     file that states them: they are made absolute as each file is read.
// Each file gets the document checks of a scenario (one document, no key
// given twice); a base chain is at most kMaxBaseDepth long and may not loop.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenario/scenario.h"
#include "scenario/yaml_reader.h"

namespace safecell::scenario::internal {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxBaseDepth = 8;
constexpr std::uintmax_t kMaxFileBytes = 16u << 20;  // far beyond any cell (paper.yaml: 9 kB)

// The keys whose values are paths, relative to the file that states them
// (a section, its subsection or nullptr, the key).
const char* const kPathFields[][3] = {
    {"cell", nullptr, "meshes"}, {"robots", nullptr, "urdf"}, {"perception", "z_d", "calibration"}};

void MakePathsAbsolute(YAML::Node root, const std::string& dir) {
  if (!root.IsMap()) return;
  for (const auto& f : kPathFields) {
    YAML::Node top = root[f[0]];
    if (!top.IsMap()) continue;
    if (f[1] && !top[f[1]]) continue;
    // A new handle, never `top = top[...]`: yaml-cpp's assignment writes through to the node.
    YAML::Node section = f[1] ? top[f[1]] : top;
    if (!section.IsMap()) continue;
    YAML::Node value = section[f[2]];
    if (!value.IsScalar()) continue;
    const fs::path p(value.Scalar());
    if (p.empty() || p.is_absolute()) continue;
    section[f[2]] = (fs::absolute(fs::path(dir.empty() ? "." : dir)) / p).lexically_normal().string();
  }
}

// True when every key of `n` (a mapping) is a list index.
bool IsIndexMap(const YAML::Node& n) {
  if (!n.IsMap() || n.size() == 0) return false;
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) return false;
    const std::string& k = kv.first.Scalar();
    if (k.empty() || k.size() > 6 || k.find_first_not_of("0123456789") != std::string::npos) return false;
  }
  return true;
}

std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// `over` merged onto a copy of `base`.
YAML::Node Merge(const YAML::Node& base, const YAML::Node& over, const std::string& path,
                 std::vector<std::string>* problems) {
  if (base.IsMap() && over.IsMap()) {
    YAML::Node out = YAML::Clone(base);
    for (const auto& kv : over) {
      if (!kv.first.IsScalar()) {
        problems->push_back(Join(path, "?") + ": a key must be a plain name, not " + std::string(TypeName(kv.first)));
        continue;
      }
      const std::string key = kv.first.Scalar();
      if (kv.second.IsNull()) {
        out.remove(key);  // `key: ~` removes the base's key
      } else if (out[key].IsDefined() && !out[key].IsNull()) {
        out[key] = Merge(out[key], kv.second, Join(path, key), problems);
      } else {
        out[key] = YAML::Clone(kv.second);
      }
    }
    return out;
  }
  if (base.IsSequence() && IsIndexMap(over)) {
    YAML::Node out = YAML::Clone(base);
    for (const auto& kv : over) {
      const std::size_t i = std::stoul(kv.first.Scalar());
      const std::string where = path + "[" + kv.first.Scalar() + "]";
      if (i >= out.size()) {
        problems->push_back(where + ": the base's list has " + std::to_string(out.size()) +
                            " items (an index edits an item the base has; to add items, give the whole list)");
        continue;
      }
      out[i] = Merge(out[i], kv.second, where, problems);
    }
    return out;
  }
  return YAML::Clone(over);  // a scalar, a list, or a change of kind: the extending file's value
}

std::string ReadBaseFile(const std::string& path, const std::string& named_by) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ScenarioError(named_by, {"base: '" + path + "' does not exist or is not a regular file (a base is "
                                   "relative to the folder of the file that names it)"});
  }
  if (fs::file_size(path, ec) > kMaxFileBytes) {
    throw ScenarioError(named_by, {"base: '" + path + "' is larger than 16 MB: not a scenario"});
  }
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in) throw ScenarioError(named_by, {"base: '" + path + "' could not be read"});
  return ss.str();
}

YAML::Node Resolve(YAML::Node root, const std::string& source, const std::string& dir,
                   std::vector<std::string>* chain) {
  MakePathsAbsolute(root, dir);
  if (!root.IsMap() || !root["base"].IsDefined()) return root;
  const YAML::Node b = root["base"];
  if (!b.IsScalar() || b.Scalar().empty()) {
    throw ScenarioError(source, {std::string("base: must be the file this scenario extends (e.g. base: paper.yaml), got ") +
                                 TypeName(b)});
  }
  const fs::path bp(b.Scalar());
  const std::string base_path =
      (bp.is_absolute() ? bp : fs::absolute(fs::path(dir.empty() ? "." : dir)) / bp).lexically_normal().string();
  std::error_code ec;
  const std::string canonical = fs::weakly_canonical(base_path, ec).string();
  for (const std::string& c : *chain) {
    if (c == canonical) {
      std::string loop;
      for (const std::string& x : *chain) loop += x + " -> ";
      throw ScenarioError(source, {"base: the chain of bases loops (" + loop + canonical + "): remove one `base:`"});
    }
  }
  if (static_cast<int>(chain->size()) >= kMaxBaseDepth) {
    throw ScenarioError(source, {"base: more than " + std::to_string(kMaxBaseDepth) +
                                 " files extend one another; flatten the chain"});
  }
  chain->push_back(canonical);
  YAML::Node base = ParseScenarioDocument(ReadBaseFile(base_path, source), base_path);
  base = Resolve(base, base_path, fs::path(base_path).parent_path().string(), chain);
  chain->pop_back();
  if (!base.IsMap()) throw ScenarioError(base_path, {"a base scenario must be a mapping of sections"});
  YAML::Node over = YAML::Clone(root);
  over.remove("base");
  std::vector<std::string> problems;
  YAML::Node merged = Merge(base, over, "", &problems);
  if (!problems.empty()) throw ScenarioError(source, problems);
  return merged;
}

}  // namespace

YAML::Node ResolveBase(YAML::Node root, const std::string& source, const std::string& dir) {
  std::vector<std::string> chain;
  if (!source.empty()) {
    std::error_code ec;
    const fs::path self = fs::weakly_canonical(source, ec);
    if (!ec && fs::is_regular_file(self, ec)) chain.push_back(self.string());
  }
  return Resolve(root, source, dir, &chain);
}

std::string EmitScenario(const YAML::Node& root) {
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace safecell::scenario::internal
