// A run folder read back (run_reader.h): summary.json, the CSV tables, the
// image and the scenario text; what the report and the sweep read. The
// summary's schema is summary_reader.cc, the CSV table csv_table.cc.
#include "validation/run_reader.h"

#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>

namespace safecell::validation {

namespace fs = std::filesystem;

namespace {

std::optional<std::string> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string FileTimeUtc(const fs::path& path) {
  std::error_code ec;
  const auto ft = fs::last_write_time(path, ec);
  if (ec) return "";
  // file_time_type's clock is not system_clock in C++17: convert by offsets.
  const auto sys = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
      ft - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
  const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[40];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

}  // namespace

RunFolder ReadRunFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ReportInputError("no run folder '" + dir.string() +
                           "': give the folder a run wrote (safecell run SCENARIO --out DIR), or run it first");
  }
  const fs::path summary_path = dir / "summary.json";
  const auto text = ReadBytes(summary_path);
  if (!text) {
    const bool partial = fs::exists(dir / "summary.json.part") || fs::exists(dir / "timeseries.csv.part");
    throw ReportInputError("'" + dir.string() + "' holds no complete run: " + summary_path.string() + " is missing" +
                           (partial ? " (a run was interrupted there)" : "") +
                           "; a run writes summary.json last, when it has finished: (re)run the scenario "
                           "(safecell run SCENARIO --out " + dir.string() + ")");
  }
  RunFolder r;
  r.dir = dir;
  r.summary = ParseSummary(*text, summary_path.string());
  r.timeseries = ReadCsv(dir / "timeseries.csv");
  r.events = ReadCsv(dir / "events.csv");
  r.worst_clearance_png = ReadBytes(dir / "worst_clearance.png");
  r.scenario_yaml = ReadBytes(dir / "scenario.resolved.yaml");
  const std::string written = FileTimeUtc(summary_path);
  if (!written.empty()) r.summary_written_utc = written;
  return r;
}

}  // namespace safecell::validation
