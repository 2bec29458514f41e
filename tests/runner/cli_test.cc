// The command-line program: exit status and outputs as a user sees them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status;
  std::string output;
};

Result RunCli(const std::string& args) {
  static int calls = 0;
  const fs::path log = fs::temp_directory_path() /
                       ("safecell_cli_test_" + std::to_string(getpid()) + "_" + std::to_string(calls++) + ".log");
  const std::string cmd = std::string(SAFECELL_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  Result r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, testing::ReadFile(log.string())};
  fs::remove(log);
  return r;
}

std::string WriteScenario(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "safecell_cli_scenarios";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// The paper scenario with its asset paths made absolute, to be written elsewhere.
std::string PaperWithAbsoluteUrdf() {
  std::string y = testing::Replace(testing::ReadFile(testing::SourcePath("scenarios/paper.yaml")),
                                   "../assets/worker/smart5six_worker.urdf",
                                   testing::SourcePath("assets/worker/smart5six_worker.urdf"));
  return testing::Replace(y, "meshes: ../assets/meshes", "meshes: " + testing::SourcePath("assets/meshes"));
}

TEST(Cli, UsageErrorsExitWithStatus2) {
  EXPECT_EQ(RunCli("").status, 2);
  EXPECT_EQ(RunCli("run").status, 2);
  EXPECT_EQ(RunCli("run " + testing::SourcePath("scenarios/paper.yaml")).status, 2);  // no --out
  EXPECT_EQ(RunCli("fly").status, 2);
  EXPECT_EQ(RunCli("--help").status, 0);
}

TEST(Cli, ABadScenarioListsItsProblemsAndExitsWith2) {
  const auto path = WriteScenario("bad.yaml", testing::Replace(PaperWithAbsoluteUrdf(), "f_min: 3.5", "f_min: -1"));
  const fs::path out = fs::temp_directory_path() / "safecell_cli_bad";
  fs::remove_all(out);
  const Result r = RunCli("run " + path + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("safety.f_min"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(path), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_EQ(RunCli("validate " + path).status, 2);
  EXPECT_EQ(RunCli("run /no/such.yaml --out " + out.string()).status, 2);
}

TEST(Cli, RunWritesOutputsAndValidatePasses) {
  EXPECT_EQ(RunCli("validate " + testing::SourcePath("scenarios/paper.yaml")).status, 0);
  const fs::path out = fs::temp_directory_path() / "safecell_cli_ok";
  fs::remove_all(out);
  const Result r = RunCli("run " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() +
                       " --duration 2 --seed 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("outputs: " + out.string()), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_NE(testing::ReadFile((out / "summary.json").string()).find("\"seed\": 3"), std::string::npos);
}

TEST(Cli, SnapshotExportsThePosedCell) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_snapshot_" + std::to_string(getpid()) + ".glb");
  const Result r = RunCli("snapshot " + testing::SourcePath("scenarios/paper.yaml") + " --time 8 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("49 bodies"), std::string::npos) << r.output;  // floor, 3 stations, 2 loads, 27 links, 16 parts
  EXPECT_GT(fs::file_size(out), 10000u);
  EXPECT_EQ(RunCli("snapshot " + testing::SourcePath("scenarios/paper.yaml") + " --time 8").status, 2);
  EXPECT_EQ(RunCli("snapshot " + testing::SourcePath("scenarios/paper.yaml") + " --time 500 --out " + out.string()).status, 2);
  fs::remove(out);
}

TEST(Cli, RenderWritesEachWatchersImages) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_render_" + std::to_string(getpid()));
  fs::remove_all(out);
  const Result r = RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() + " --times 1,2");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* cam : {"wa1", "wa2"}) {
    for (const char* kind : {"", "_mask", "_depth", "_overlay"}) {
      EXPECT_TRUE(fs::exists(out / (std::string(cam) + "_t1.00" + kind + ".png"))) << cam << kind;
    }
  }
  EXPECT_EQ(RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string()).status, 2);
  // One second of video per watcher (30 frames, MJPG).
  const Result v = RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() +
                          " --video --duration 1");
  ASSERT_EQ(v.status, 0) << v.output;
  EXPECT_GT(fs::file_size(out / "wa1.avi"), 10000u);
  EXPECT_GT(fs::file_size(out / "wa2.avi"), 10000u);
  fs::remove_all(out);
}

// A run that dies leaves nothing that looks complete: earlier outputs are
// removed first, and this run's files stay *.part.
TEST(Cli, ADivergingRunLeavesNoCompleteLookingOutputs) {
  std::string y = PaperWithAbsoluteUrdf();
  y = testing::Replace(y, "time_step: 0.001", "time_step: 0.01");
  y = testing::Replace(y, "period: 0.001", "period: 0.01");
  y = testing::Replace(y, "k_o: 20.0", "k_o: 100000.0");  // explicit Euler far past its stability limit
  const auto path = WriteScenario("diverging.yaml", y);
  const fs::path out = fs::temp_directory_path() / "safecell_cli_diverging";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << "{\"stale\": true}";  // from an earlier run
  const Result r = RunCli("run " + path + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("not finite"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(out / "events.csv"));
  EXPECT_TRUE(fs::exists(out / "timeseries.csv.part"));
}

}  // namespace
}  // namespace safecell::runner
