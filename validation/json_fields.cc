// JsonFields (json_fields.h): a JSON object's fields read typed, a missing
// or null one unknown, a mistyped one unknown and noted.
#include "validation/json_fields.h"

#include <cmath>
#include <cstdio>

namespace safecell::validation {

using nlohmann::json;

JsonFields::JsonFields(const json* j, std::string path, std::vector<std::string>* problems)
    : j_(j && j->is_object() ? j : nullptr), path_(std::move(path)), problems_(problems) {
  if (j && !j->is_null() && !j->is_object()) Problem("", "an object", *j);
}

const json* JsonFields::Get(const std::string& key) const {
  if (!j_) return nullptr;
  const auto it = j_->find(key);
  if (it == j_->end() || it->is_null()) return nullptr;
  return &*it;
}

JsonFields JsonFields::Object(const std::string& key) const { return JsonFields(Get(key), Path(key), problems_); }

std::vector<std::pair<std::string, const json*>> JsonFields::Items() const {
  std::vector<std::pair<std::string, const json*>> out;
  if (!j_) return out;
  for (const auto& [name, value] : j_->items()) out.emplace_back(name, &value);
  return out;
}

std::optional<double> JsonFields::Number(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  if (v->is_number()) return v->get<double>();
  Problem(key, "a number", *v);
  return std::nullopt;
}

std::optional<long> JsonFields::Integer(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  if (v->is_number_integer()) return v->get<long>();
  if (v->is_number() && std::floor(v->get<double>()) == v->get<double>()) return std::lround(v->get<double>());
  Problem(key, "an integer", *v);
  return std::nullopt;
}

std::optional<std::string> JsonFields::String(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  if (v->is_string()) return v->get<std::string>();
  Problem(key, "a string", *v);
  return std::nullopt;
}

std::optional<bool> JsonFields::Bool(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  if (v->is_boolean()) return v->get<bool>();
  Problem(key, "true or false", *v);
  return std::nullopt;
}

std::optional<std::string> JsonFields::Text(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  return AsText(*v);
}

template <std::size_t N>
std::optional<std::array<double, N>> JsonFields::Vec(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  if (v->is_array() && v->size() == N) {
    std::array<double, N> out{};
    bool ok = true;
    for (std::size_t i = 0; i < N; ++i) {
      ok = ok && (*v)[i].is_number();
      if (ok) out[i] = (*v)[i].get<double>();
    }
    if (ok) return out;
  }
  Problem(key, N == 2 ? "[x, y] numbers" : "[x, y, z] numbers", *v);
  return std::nullopt;
}

std::optional<std::array<double, 2>> JsonFields::Vec2(const std::string& key) const { return Vec<2>(key); }
std::optional<std::array<double, 3>> JsonFields::Vec3(const std::string& key) const { return Vec<3>(key); }

std::optional<std::array<std::string, 2>> JsonFields::Pair(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return std::nullopt;
  if (v->is_array() && v->size() == 2 && (*v)[0].is_string() && (*v)[1].is_string()) {
    return std::array<std::string, 2>{(*v)[0].get<std::string>(), (*v)[1].get<std::string>()};
  }
  Problem(key, "two names [a, b]", *v);
  return std::nullopt;
}

const json* JsonFields::Array(const std::string& key) const {
  const json* v = Get(key);
  if (!v) return nullptr;
  if (v->is_array()) return v;
  Problem(key, "a list", *v);
  return nullptr;
}

std::string JsonFields::AsText(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.6g", v.get<double>());
    return buf;
  }
  return v.dump();
}

std::string JsonFields::Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void JsonFields::Problem(const std::string& key, const char* expected, const json& got) const {
  std::string shown = got.dump();
  if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
  problems_->push_back(Path(key) + ": expected " + expected + ", got " + shown);
}

}  // namespace safecell::validation
