#pragma once
// Reading YAML into config structs with every problem collected under its
// field path. Internal to scenario/ (yaml-cpp types stay in this module).

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/field_bounds.h"
#include "scenario/scenario.h"

namespace safecell::scenario {
struct FieldOverride;
}

namespace safecell::scenario::internal {

inline constexpr double kDeg = M_PI / 180.0;

inline std::string JoinProblems(const std::string& source, const std::vector<std::string>& problems) {
  std::ostringstream os;
  os << "scenario '" << source << "': " << problems.size() << (problems.size() == 1 ? " problem" : " problems");
  for (const auto& p : problems) os << "\n  - " << p;
  return os.str();
}

inline std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
inline std::string Index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

inline const char* TypeName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Null:
      return "null";
    default:
      return "undefined";
  }
}

// A mapping being read: tracks which keys were consumed so that unknown
// keys (typos) are reported, and records problems with their paths.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, std::vector<std::string>* problems)
      : node_(node), path_(std::move(path)), problems_(problems) {
    ok_ = node.IsMap();
    if (!ok_) Problem("", std::string("must be a mapping of keys to values, got ") + TypeName(node));
  }
  // Reports the keys nobody asked for. Never throws: a key that is itself a
  // list or a mapping (`? [a, b]`, `{x: 1}: 2`) is a problem, not a crash.
  ~MapReader() {
    if (!ok_) return;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) {
        Problem("", std::string("a key must be a plain name, got ") + TypeName(kv.first) + " as a key");
        continue;
      }
      const std::string key = kv.first.Scalar();
      if (!used_.count(key)) {
        Problem(key, "unknown key; known keys here: " + Known() + " (check the spelling)");
      }
    }
  }
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  bool ok() const { return ok_; }
  // Whether `key` is given (not null); does not mark it known.
  bool Has(const std::string& key) const {
    if (!ok_) return false;
    const YAML::Node& lookup = node_;
    const YAML::Node c = lookup[key];
    return c.IsDefined() && !c.IsNull();
  }
  const std::string& path() const { return path_; }
  std::string PathOf(const std::string& key) const { return Join(path_, key); }
  void Problem(const std::string& key, const std::string& msg) const {
    problems_->push_back((key.empty() ? (path_.empty() ? std::string("(top level)") : path_) : PathOf(key)) + ": " +
                         msg);
  }

  // Returns the child node if present (marks it known); records a problem if
  // required and missing.
  YAML::Node Child(const std::string& key, bool required) {
    used_.insert(key);
    known_.insert(key);
    if (!ok_) return YAML::Node(YAML::NodeType::Undefined);
    // Look up through a const node: operator[] on a mutable one inserts.
    const YAML::Node& lookup = node_;
    YAML::Node c = lookup[key];
    if (!c.IsDefined() || c.IsNull()) {
      if (required) Problem(key, "missing; this field is required");
      return YAML::Node(YAML::NodeType::Undefined);
    }
    return c;
  }

  bool Number(const std::string& key, double* out, bool required) {
    YAML::Node c = Child(key, required);
    if (!c) return false;
    return ToNumber(c, PathOf(key), out, problems_);
  }
  // A scalar yaml-cpp converts to T; `what` names the type in the message.
  template <typename T>
  bool Scalar(const std::string& key, T* out, bool required, const char* what) {
    YAML::Node c = Child(key, required);
    if (!c) return false;
    try {
      if (!c.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      *out = c.as<T>();
      return true;
    } catch (const YAML::Exception&) {
      problems_->push_back(PathOf(key) + ": must be " + what + ", got " + Describe(c));
      return false;
    }
  }
  bool Integer(const std::string& key, long* out, bool required) {
    long v = 0;
    if (!Scalar(key, &v, required, "an integer")) return false;
    if (!CheckFieldBound(PathOf(key), static_cast<double>(v), problems_)) return false;
    *out = v;
    return true;
  }
  bool Bool(const std::string& key, bool* out, bool required) { return Scalar(key, out, required, "true or false"); }
  bool String(const std::string& key, std::string* out, bool required) {
    YAML::Node c = Child(key, required);
    if (!c) return false;
    if (!c.IsScalar()) {
      problems_->push_back(PathOf(key) + ": must be a string, got " + TypeName(c));
      return false;
    }
    *out = c.as<std::string>();
    return true;
  }
  // A fixed-size list of numbers.
  bool Vector(const std::string& key, int size, Eigen::VectorXd* out, bool required) {
    YAML::Node c = Child(key, required);
    if (!c) return false;
    return ToVector(c, PathOf(key), size, out, problems_);
  }

  static bool ToNumber(const YAML::Node& c, const std::string& path, double* out, std::vector<std::string>* problems) {
    try {
      if (!c.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      const double v = c.as<double>();
      if (!std::isfinite(v)) {
        problems->push_back(path + ": must be a finite number, got " + c.as<std::string>());
        return false;
      }
      if (!CheckFieldBound(path, v, problems)) return false;  // field_bounds.cc
      *out = v;
      return true;
    } catch (const YAML::Exception&) {
      problems->push_back(path + ": must be a number, got " + Describe(c));
      return false;
    }
  }
  static bool ToVector(const YAML::Node& c, const std::string& path, int size, Eigen::VectorXd* out,
                       std::vector<std::string>* problems) {
    if (!c.IsSequence() || (size >= 0 && static_cast<int>(c.size()) != size)) {
      problems->push_back(path + ": must be a list of " + (size >= 0 ? std::to_string(size) : std::string("some")) +
                          " numbers, got " + Describe(c));
      return false;
    }
    out->resize(static_cast<Eigen::Index>(c.size()));
    bool ok = true;
    for (size_t i = 0; i < c.size(); ++i) {
      double v = 0.0;
      ok = ToNumber(c[i], Index(path, i), &v, problems) && ok;
      (*out)(static_cast<Eigen::Index>(i)) = v;
    }
    return ok;
  }
  static std::string Describe(const YAML::Node& c) {
    if (c.IsScalar()) return "'" + c.as<std::string>() + "'";
    if (c.IsSequence()) return "a list of " + std::to_string(c.size());
    return TypeName(c);
  }

 private:
  std::string Known() const {
    std::string s;
    for (const auto& k : known_) s += (s.empty() ? "" : ", ") + k;
    return s;
  }
  YAML::Node node_;
  std::string path_;
  std::vector<std::string>* problems_;
  std::set<std::string> used_, known_;
  bool ok_ = false;
};

// Reads a key that must be declared before the destructor runs: all keys a
// section knows are declared by calling Child/Number/... on every load.

// A list at `key` whose items are read by `item`.
inline void ForEach(MapReader& m, const std::string& key, bool required,
             const std::function<void(const YAML::Node&, const std::string&)>& item) {
  YAML::Node c = m.Child(key, required);
  if (!c) return;
  if (!c.IsSequence()) {
    m.Problem(key, std::string("must be a list, got ") + TypeName(c));
    return;
  }
  for (size_t i = 0; i < c.size(); ++i) item(c[i], Index(m.PathOf(key), i));
}

// A number at `key` that must be > 0 (>= 0; a 3-vector of positive
// diagonal entries), the problem named by its path when it is not.
inline void Positive(MapReader& m, const std::string& key, double* out, bool required) {
  if (m.Number(key, out, required) && !(*out > 0.0)) {
    std::ostringstream os;
    os << "must be > 0, got " << *out;
    m.Problem(key, os.str());
  }
}
inline void NonNegative(MapReader& m, const std::string& key, double* out) {
  if (m.Number(key, out, false) && !(*out >= 0.0)) {
    std::ostringstream os;
    os << "must be >= 0, got " << *out;
    m.Problem(key, os.str());
  }
}
inline void Diagonal(MapReader& m, const std::string& key, Eigen::Matrix3d* out) {
  Eigen::VectorXd v;
  if (!m.Vector(key, 3, &v, false)) return;
  if ((v.array() <= 0.0).any()) m.Problem(key, "diagonal entries must be > 0 (positive definite)");
  *out = v.asDiagonal();
}

// The document-level checks (yaml_document.cc): the 1-based line where a
// second document starts (0: none; at most two are parsed), and keys given
// twice in a mapping (each node visited once, aliases included).
int SecondDocumentLine(const std::string& yaml);
void FindDuplicateKeys(const YAML::Node& root, std::vector<std::string>* problems);
// One file's text as a YAML tree, with those checks; throws ScenarioError naming `source`.
YAML::Node ParseScenarioDocument(const std::string& yaml, const std::string& source);

// `base:` resolved (scenario_base.cc): the tree the file and its bases make,
// paths made absolute; throws ScenarioError. `dir` is the file's folder.
YAML::Node ResolveBase(YAML::Node root, const std::string& source, const std::string& dir);
// `robots.formation` expanded into robots.workers and graph (formation.cc).
void ExpandFormation(YAML::Node root, std::vector<std::string>* problems);
// The resolved tree as YAML text (what `safecell config` prints, what a run records).
std::string EmitScenario(const YAML::Node& root);

// The `perception:` section (perception_section.cc).
void ReadPerceptionSection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                           std::vector<std::string>* problems);

// The `watchers:` list (perception_section.cc): each camera's config.
void ReadWatchersSection(MapReader& top, ScenarioConfig* config, std::vector<std::string>* problems);

// The `world:` and `validation:` sections (validation_section.cc).
void ReadWorldSection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                      std::vector<std::string>* problems);
void ReadValidationSection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                           std::vector<std::string>* problems);

// The watchers' fingerprint (perception_section.cc): the SHA-256 of the
// cameras, the perception settings (without mode and z_d) and the cell's
// layout, as read (defaults filled in).
std::string PerceptionFingerprint(const ScenarioConfig& config);
// perception.z_d.calibration read and applied (after the validation section):
// validation.ssm.uncertainty_sigmas set to the file's k, its source recorded.
void ApplyZdCalibration(const YAML::Node& root, ScenarioConfig* config, std::vector<std::string>* problems);

// The `safety:` section (safety_section.cc).
void ReadSafetySection(const YAML::Node& n, const std::string& path, ScenarioConfig* config,
                       std::vector<std::string>* problems);

inline Eigen::Vector3d V3(const Eigen::VectorXd& v) {
  return v.size() == 3 ? Eigen::Vector3d(v(0), v(1), v(2)) : Eigen::Vector3d::Zero();
}

// Sets each override's field in the tree (scenario_overrides.cc); problems
// name the override's path.
void ApplyOverrides(YAML::Node root, const std::vector<FieldOverride>& overrides, std::vector<std::string>* problems);

}  // namespace safecell::scenario::internal
