// The run folder's CSV tables (timeseries.csv, events.csv) as run_reader.h
// declares them: quoted fields, columns by name, numbers with unknown as NaN.
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "validation/run_reader.h"

namespace safecell::validation {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

int CsvTable::Find(const std::string& column) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == column) return static_cast<int>(i);
  }
  return -1;
}

const std::string& CsvTable::Field(size_t row, int column) const {
  static const std::string kEmpty;
  if (column < 0 || row >= rows.size()) return kEmpty;
  const auto& r = rows[row];
  return static_cast<size_t>(column) < r.size() ? r[static_cast<size_t>(column)] : kEmpty;
}

std::vector<double> CsvTable::Numbers(const std::string& column) const {
  const int c = Find(column);
  if (c < 0) return {};
  std::vector<double> out(rows.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string& f = Field(i, c);
    if (f.empty()) continue;
    char* end = nullptr;
    const double v = std::strtod(f.c_str(), &end);
    if (end && *end == '\0' && std::isfinite(v)) out[i] = v;
  }
  return out;
}

std::vector<std::string> CsvTable::Texts(const std::string& column) const {
  const int c = Find(column);
  if (c < 0) return {};
  std::vector<std::string> out(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) out[i] = Field(i, c);
  return out;
}

CsvTable ReadCsv(const std::filesystem::path& path) {
  CsvTable t;
  std::ifstream in(path);
  if (!in) return t;
  t.present = true;
  std::string line;
  if (!std::getline(in, line)) return t;
  t.header = SplitCsvLine(line);
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r") continue;
    t.rows.push_back(SplitCsvLine(line));
  }
  return t;
}

}  // namespace safecell::validation
