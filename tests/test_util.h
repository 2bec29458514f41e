#pragma once
// Helpers shared by the tests: a fresh temporary folder, the paper scenario's text, CSV and events.csv reading.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace safecell::testing {

// A new, empty folder for one test: TMP/safecell_NAME_PID (an earlier one removed).
inline std::filesystem::path FreshTempDir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("safecell_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string SourcePath(const std::string& rel) { return std::string(SAFECELL_SOURCE_DIR) + "/" + rel; }

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces the first occurrence of `from` (which must exist) by `to`.
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) throw std::runtime_error("test setup: '" + from + "' not in the scenario");
  return text.replace(pos, from.size(), to);
}

// A CSV with a header row: numeric columns by name, plus the raw text of
// one string column.
struct Csv {
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> num;
  std::map<std::string, std::vector<std::string>> text;
  size_t rows() const { return num.empty() ? 0 : num.begin()->second.size(); }
  const std::vector<double>& operator[](const std::string& c) const { return num.at(c); }
};

inline Csv ReadCsv(const std::string& path,
                   const std::vector<std::string>& text_columns = {"state", "clr_pair_a", "clr_pair_b"}) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) csv.header.push_back(c);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (size_t i = 0; i < csv.header.size(); ++i) {
      // A row ending in empty fields ("...,1,,") yields no cell for them: empty.
      if (!std::getline(ls, cell, ',')) cell.clear();
      const std::string& name = csv.header[i];
      bool is_text = false;
      for (const auto& t : text_columns) is_text = is_text || t == name;
      if (is_text) csv.text[name].push_back(cell);
      else csv.num[name].push_back(cell.empty() ? std::nan("") : std::stod(cell));  // empty: unknown
    }
  }
  return csv;
}

// One line of events.csv: time, kind, detail (its CSV quotes taken off).
struct Event {
  double t;
  std::string kind, detail;
};

inline std::vector<Event> ReadEvents(const std::string& path) {
  std::vector<Event> out;
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t a = line.find(','), b = line.find(',', a + 1);
    std::string detail = line.substr(b + 1);
    if (detail.size() >= 2 && detail.front() == '"') detail = detail.substr(1, detail.size() - 2);
    out.push_back({std::stod(line.substr(0, a)), line.substr(a + 1, b - a - 1), detail});
  }
  return out;
}

}  // namespace safecell::testing
