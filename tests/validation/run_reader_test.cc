// validation/run_reader.h: summary.json read back typed and tolerant. A
// field that is missing or null is unknown (nullopt), a field of the wrong
// type is unknown and named in `problems`, never a stand-in number; text
// that is not a JSON object, and a folder without summary.json, are errors
// that name the file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/test_util.h"
#include "validation/run_reader.h"

namespace safecell::validation {
namespace {

namespace fs = std::filesystem;

TEST(RunReader, SplitsQuotedCsvFields) {
  const auto f = SplitCsvLine("1.5,contact_robot-human,\"a, b \"\"c\"\"\",");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[2], "a, b \"c\"");
  EXPECT_EQ(f[3], "");
}

TEST(RunReader, MissingAndMistypedFieldsAreNotRecorded) {
  const SummaryRecord s = ParseSummary(
      R"({"scenario": 5, "seed": 3, "clearance": {"min_human_m": "near", "min_human_t_s": null},
          "verdict": {"criteria": [{"name": "x", "pass": null}]}})", "summary.json");
  EXPECT_FALSE(s.scenario);
  EXPECT_EQ(s.seed, 3u);
  EXPECT_TRUE(s.clearance.recorded);
  EXPECT_FALSE(s.clearance.human.min_m);
  EXPECT_FALSE(s.clearance.human.t_s);
  EXPECT_FALSE(s.ssm.recorded);
  ASSERT_EQ(s.verdict.criteria.size(), 1u);
  EXPECT_FALSE(s.verdict.criteria[0].pass.has_value());
  EXPECT_FALSE(s.verdict.result);
  ASSERT_EQ(s.problems.size(), 2u);
  EXPECT_NE(s.problems[0].find("scenario"), std::string::npos);
  EXPECT_NE(s.problems[1].find("clearance.min_human_m"), std::string::npos);
}

TEST(RunReader, FieldsReadTypedAndUnknownStaysUnknown) {
  const SummaryRecord s = ParseSummary(R"({
    "scenario": "paper", "seed": 7, "duration_s": 100.0, "ticks": 100001,
    "f_min": 3.5, "task_completed": true, "completion_time_s": null,
    "phases": [{"state": "scaling", "t_start": 6.0, "t_end": 9.25}],
    "program": {"name": "safecell", "version": "0.1.0", "git": null}
  })", "test");
  EXPECT_EQ(s.scenario, std::optional<std::string>("paper"));
  EXPECT_EQ(s.seed, std::optional<std::uint64_t>(7));
  EXPECT_EQ(s.duration_s, std::optional<double>(100.0));
  EXPECT_EQ(s.ticks, std::optional<long>(100001));
  EXPECT_EQ(s.f_min, std::optional<double>(3.5));
  EXPECT_EQ(s.task_completed, std::optional<bool>(true));
  EXPECT_FALSE(s.completion_time_s.has_value());  // null: unknown
  EXPECT_FALSE(s.wall_time_s.has_value());        // absent: unknown
  ASSERT_TRUE(s.phases.has_value());
  ASSERT_EQ(s.phases->size(), 1u);
  EXPECT_EQ((*s.phases)[0].state, "scaling");
  EXPECT_EQ((*s.phases)[0].t_end, 9.25);
  EXPECT_EQ(s.program_version, std::optional<std::string>("0.1.0"));
  EXPECT_FALSE(s.program_git.has_value());  // built without git
  EXPECT_TRUE(s.problems.empty());
}

TEST(RunReader, AFieldOfTheWrongTypeIsUnknownAndNamed) {
  const SummaryRecord s = ParseSummary(R"({"duration_s": "long", "seed": -3, "f_min": 3.5})", "test");
  EXPECT_FALSE(s.duration_s.has_value());
  EXPECT_FALSE(s.seed.has_value());
  EXPECT_EQ(s.f_min, std::optional<double>(3.5));
  ASSERT_GE(s.problems.size(), 1u);
  bool named = false;
  for (const auto& p : s.problems) named = named || p.find("duration_s") != std::string::npos;
  EXPECT_TRUE(named) << s.problems.front();
}

TEST(RunReader, NotAnObjectOrNoSummaryIsAnErrorNamingTheFile) {
  EXPECT_THROW(ParseSummary("[1, 2]", "x/summary.json"), ReportInputError);
  EXPECT_THROW(ParseSummary("{not json", "x/summary.json"), ReportInputError);
  const fs::path dir = testing::FreshTempDir("run_reader");
  try {
    ReadRunFolder(dir);
    ADD_FAILURE() << "a folder without summary.json was read";
  } catch (const ReportInputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  std::ofstream(dir / "summary.json") << R"({"scenario": "paper"})";
  const RunFolder r = ReadRunFolder(dir);
  EXPECT_EQ(r.summary.scenario, std::optional<std::string>("paper"));
  EXPECT_FALSE(r.timeseries.present);  // absent files are absent, not errors
  EXPECT_FALSE(r.worst_clearance_png.has_value());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace safecell::validation
