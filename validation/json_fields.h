#pragma once
// Typed, tolerant reads of one JSON object's fields, for reading back a file
// a run wrote (summary.json: validation/summary_reader.cc). A missing or null
// field is "not recorded" (nullopt); a field of the wrong type is too, and is
// noted in the caller's list of problems with its path
// ("clearance.min_human_m: expected a number, got \"x\"").

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace safecell::validation {

class JsonFields {
 public:
  // `j` may be null or absent (nothing present); `path` names the object in
  // problems ("" at the top); `problems` outlives this.
  JsonFields(const nlohmann::json* j, std::string path, std::vector<std::string>* problems);
  bool present() const { return j_ != nullptr; }

  // The field, nullptr when it is missing or null.
  const nlohmann::json* Get(const std::string& key) const;
  // The field as an object of its own (not present when missing, null or not an object).
  JsonFields Object(const std::string& key) const;
  // This object's fields in key order, null ones included (an object of
  // dynamic keys: per robot, per watcher); empty when not present.
  std::vector<std::pair<std::string, const nlohmann::json*>> Items() const;

  std::optional<double> Number(const std::string& key) const;
  std::optional<long> Integer(const std::string& key) const;  // a whole number given as 3.0 too
  std::optional<std::string> String(const std::string& key) const;
  std::optional<bool> Bool(const std::string& key) const;
  // A number or a string, as text (criteria's thresholds and values, parameters).
  std::optional<std::string> Text(const std::string& key) const;
  std::optional<std::array<double, 2>> Vec2(const std::string& key) const;
  std::optional<std::array<double, 3>> Vec3(const std::string& key) const;
  std::optional<std::array<std::string, 2>> Pair(const std::string& key) const;  // two names [a, b]
  const nlohmann::json* Array(const std::string& key) const;                     // nullptr: not a list

  // A value as text: a string as it is, a float with %.6g, anything else as JSON.
  static std::string AsText(const nlohmann::json& v);
  // The path of `key` in this object ("clearance.min_human_m").
  std::string Path(const std::string& key) const;
  // Notes that `key` is not `expected` ("a number") but `got`.
  void Problem(const std::string& key, const char* expected, const nlohmann::json& got) const;
  std::vector<std::string>* problems() const { return problems_; }

 private:
  template <std::size_t N>
  std::optional<std::array<double, N>> Vec(const std::string& key) const;

  const nlohmann::json* j_;
  std::string path_;
  std::vector<std::string>* problems_;
};

}  // namespace safecell::validation
