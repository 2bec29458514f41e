// The safety report (validation/report.h) from incomplete or missing run
// folders (a page that says "not recorded", or an error that says what to
// do), without gnuplot, from the command line, and of a real short run of
// the paper scenario (the contract with the runner's summary.json).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/test_util.h"
#include "tests/validation/report_synthetic_run.h"
#include "validation/report.h"
#include "validation/run_reader.h"

namespace safecell::validation {
namespace {

using namespace report_testing;  // the synthetic run folder (report_synthetic_run.h)

namespace fs = std::filesystem;

// ---- incomplete folders and errors ----

TEST(Report, AnEmptySummaryStillGivesAPageThatSaysNotRecorded) {
  const fs::path dir = FreshDir("empty_summary");
  std::ofstream(dir / "summary.json") << "{}\n";
  const ReportInfo info = WriteReport(dir);
  const std::string h = testing::ReadFile((dir / "report.html").string());
  EXPECT_EQ(info.verdict, "not recorded");
  EXPECT_NE(h.find("NO VERDICT RECORDED"), std::string::npos);
  EXPECT_EQ(h.find("VERDICT: PASS"), std::string::npos);
  EXPECT_NE(h.find("Not recorded: the run folder has no worst_clearance.png."), std::string::npos);
  EXPECT_NE(h.find("timeseries.csv (no plots over time)"), std::string::npos);
  EXPECT_EQ(info.images, 0);
}

TEST(Report, TimeseriesWithoutTheValidationColumnsDrawsThePapersFigures) {
  // A run made before the validation stage: no clr_*, ssm_* columns, no cell.
  const fs::path dir = SyntheticRun("old_run");
  std::ofstream(dir / "summary.json") << R"({"scenario": "old", "phases": [], "f_min": 3.5})";
  std::string ts = testing::ReadFile((dir / "timeseries.csv").string());
  std::ostringstream cut;
  std::istringstream in(ts);
  for (std::string line; std::getline(in, line);) {
    const auto fields = SplitCsvLine(line);
    for (size_t i = 0; i < 27; ++i) cut << (i ? "," : "") << fields[i];  // up to operator_valid
    cut << '\n';
  }
  std::ofstream(dir / "timeseries.csv") << cut.str();
  fs::remove(dir / "worst_clearance.png");
  const ReportInfo info = WriteReport(dir);
  const std::string h = testing::ReadFile((dir / "report.html").string());
  // Figs. 6-10, the operator and the top view (paths only); no clearance, no SSM.
  EXPECT_EQ(info.images, 7);
  EXPECT_NE(h.find("clr_human (no such column in timeseries.csv)"), std::string::npos);
  EXPECT_NE(h.find("Not drawn: nothing it needs is recorded."), std::string::npos);
}

TEST(Report, AMissingRunFolderIsAClearError) {
  const fs::path dir = fs::temp_directory_path() / "safecell_report_test_no_such_folder";
  fs::remove_all(dir);
  try {
    WriteReport(dir);
    FAIL() << "no error";
  } catch (const ReportInputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("safecell run"), std::string::npos) << e.what();
  }
}

TEST(Report, AFolderWithoutSummaryIsAClearError) {
  const fs::path dir = FreshDir("no_summary");
  std::ofstream(dir / "timeseries.csv.part") << "t\n";
  try {
    WriteReport(dir);
    FAIL() << "no error";
  } catch (const ReportInputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((dir / "summary.json").string() + " is missing"), std::string::npos) << m;
    EXPECT_NE(m.find("interrupted"), std::string::npos) << m;
    EXPECT_NE(m.find("(re)run the scenario"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  std::ofstream(dir / "summary.json") << "{\"scenario\": ";  // cut short
  EXPECT_THROW(WriteReport(dir), ReportInputError);
}

TEST(Report, MissingGnuplotNamesThePackage) {
  const fs::path dir = SyntheticRun("no_gnuplot");
  ReportOptions o;
  o.gnuplot = "/nonexistent/gnuplot";
  try {
    WriteReport(dir, o);
    FAIL() << "no error";
  } catch (const GnuplotError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_FALSE(fs::exists(dir / "report.html.part"));
}

TEST(Report, CommandLine) {
  const fs::path dir = SyntheticRun("cli");
  const fs::path log = dir.parent_path() / "cli.log";
  const std::string bin = SAFECELL_BINARY;
  EXPECT_EQ(Sh(bin + " report " + dir.string() + " > " + log.string() + " 2>&1"), 0) << testing::ReadFile(log.string());
  EXPECT_NE(testing::ReadFile(log.string()).find("verdict FAIL"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report.html"));

  const fs::path none = dir.parent_path() / "cli_none";
  fs::create_directories(none);
  EXPECT_EQ(Sh(bin + " report " + none.string() + " > " + log.string() + " 2>&1"), 2);
  const std::string out = testing::ReadFile(log.string());
  EXPECT_NE(out.find((none / "summary.json").string()), std::string::npos) << out;
  EXPECT_EQ(Sh(bin + " report > " + log.string() + " 2>&1"), 2);
  EXPECT_EQ(Sh(bin + " report /no/such/run > " + log.string() + " 2>&1"), 2);
  EXPECT_NE(testing::ReadFile(log.string()).find("/no/such/run"), std::string::npos);
}

// The real thing: a short run of the paper scenario with --report, read
// back without a field of the wrong type (the contract with the runner).
TEST(Report, RunWithReportWritesTheReportOfARealRun) {
  const fs::path dir = FreshDir("real_run");
  const fs::path log = dir.parent_path() / "real_run.log";
  ASSERT_EQ(Sh(std::string(SAFECELL_BINARY) + " run " + testing::SourcePath("scenarios/paper.yaml") + " --out " +
               dir.string() + " --duration 1.5 --perception ideal --report > " + log.string() + " 2>&1"),
            0)
      << testing::ReadFile(log.string());
  EXPECT_NE(testing::ReadFile(log.string()).find("wrote " + (dir / "report.html").string()), std::string::npos);
  const std::string h = testing::ReadFile((dir / "report.html").string());
  EXPECT_NE(h.find("VERDICT: "), std::string::npos);
  EXPECT_EQ(h.find("(shown as not recorded)"), std::string::npos) << "summary.json has a field of an unexpected type";
  const SummaryRecord s = ParseSummary(testing::ReadFile((dir / "summary.json").string()), "summary.json");
  EXPECT_TRUE(s.problems.empty()) << s.problems.front();
  EXPECT_GE(ImageSources(h).size(), 9u);
  // Every field the report reads is found under the name the runner writes
  // (a renamed key would be "not recorded" here, not a wrong type).
  EXPECT_TRUE(s.scenario && s.scenario_sha256 && s.program_version && s.seed && s.duration_s && s.ticks);
  EXPECT_TRUE(s.f_min && s.task_completed && s.completion_time_s && s.nominal_completion_time_s);
  ASSERT_TRUE(s.contacts.has_value());
  for (const char* kind : {"robot-human", "load-human", "robot-station", "human-station", "load-station"}) {
    ASSERT_TRUE(s.contacts->count(kind)) << kind;
    EXPECT_TRUE(s.contacts->at(kind).count && s.contacts->at(kind).ticks) << kind;
  }
  EXPECT_TRUE(s.contacts->at("robot-human").critical && s.contacts->at("robot-human").standing);
  EXPECT_TRUE(s.contacts->at("robot-station").unplanned);
  EXPECT_TRUE(s.perception.mode);
  EXPECT_TRUE(s.clearance.recorded && s.clearance.backend && s.clearance.human.min_m && s.clearance.unknown_ticks &&
              s.clearance.ticks_checked);
  EXPECT_FALSE(s.clearance.per_robot.empty());
  EXPECT_TRUE(s.ssm.recorded && s.ssm.violations && s.ssm.violation_time_s);
  EXPECT_FALSE(s.ssm.params.empty());
  EXPECT_TRUE(s.belief_vs_truth.recorded && s.belief_vs_truth.events);
  EXPECT_TRUE(s.verdict.recorded && s.verdict.result);
  EXPECT_GE(s.verdict.criteria.size(), 10u);
  bool reported_row = false;
  for (const auto& c : s.verdict.criteria) reported_row = reported_row || !c.judged;
  EXPECT_TRUE(reported_row) << "\"judged\": false rows are read";
  EXPECT_TRUE(s.cell.recorded);
  EXPECT_NE(h.find("td class=\"result reported\""), std::string::npos) << "a reported row is shown as such";
}

}  // namespace
}  // namespace safecell::validation
