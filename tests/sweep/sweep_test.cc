// `safecell sweep`: the sampling, the rows, and whole sweeps through the
// program (threads, resume, a failing run, MPI, the page in Chromium).
#include "sweep/sweep.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <algorithm>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/test_util.h"

namespace safecell::sweep {
namespace {

namespace fs = std::filesystem;

SweepSpec Spec(int runs, const std::string& design = "uniform", std::uint64_t seed = 3) {
  SweepSpec s;
  s.scenario = "scenarios/paper.yaml";
  s.runs = runs;
  s.seed = seed;
  s.design = design;
  s.out_dir = "out/sw";
  s.vary = {ParseVary("operator.script[5].speed=0.8:2.0"), ParseVary("network.delay_ticks=1:5")};
  return s;
}

TEST(SweepPlan, SamplesAreSeededInTheirRangesAndIntegersWhereBothEndsAre) {
  const auto a = PlanSweep(Spec(50)), b = PlanSweep(Spec(50)), c = PlanSweep(Spec(50, "uniform", 4));
  std::set<std::string> ticks;
  int differ = 0;
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(a[i].values, b[i].values);
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].command, b[i].command);
    differ += a[i].values != c[i].values;
    const double speed = std::stod(a[i].values[0]);
    EXPECT_GE(speed, 0.8);
    EXPECT_LE(speed, 2.0);
    const std::string& t = a[i].values[1];
    EXPECT_EQ(t.find_first_not_of("0123456789"), std::string::npos) << t;
    EXPECT_GE(std::stoi(t), 1);
    EXPECT_LE(std::stoi(t), 5);
    ticks.insert(t);
  }
  EXPECT_EQ(differ, 50) << "another sampling seed must change every run";
  EXPECT_EQ(ticks.size(), 5u) << "both ends of an integer range are drawn";
  // More runs keep the first ones (a sweep can be extended and resumed).
  const auto longer = PlanSweep(Spec(80));
  for (int i = 0; i < 50; ++i) EXPECT_EQ(longer[i].values, a[i].values);
}

TEST(SweepPlan, ALatinHypercubePutsOneRunInEachStratumOfEveryField) {
  const int k = 40;
  SweepSpec s = Spec(k, "lhs");
  s.vary = {ParseVary("a=0.0:1.0"), ParseVary("b=10.0:30.0")};
  const auto runs = PlanSweep(s);
  for (std::size_t j = 0; j < 2; ++j) {
    std::vector<int> count(k, 0);
    for (const auto& r : runs) {
      const double x = std::stod(r.values[j]);
      const double u = (x - s.vary[j].lo) / (s.vary[j].hi - s.vary[j].lo);
      // %.6g keeps 6 digits: a value within 1e-5 of a stratum's edge may round across it.
      const int stratum = std::min(k - 1, static_cast<int>(std::floor(u * k + 1e-9)));
      ++count[stratum];
    }
    int ones = 0;
    for (int c : count) ones += c == 1;
    EXPECT_GE(ones, k - 2) << "field " << j;
  }
}

TEST(SweepPlan, TheReplayCommandSetsEverythingTheRunUsed) {
  SweepSpec s = Spec(2);
  s.sets = {"network.drop_probability=0.1"};
  s.perception = "ideal";
  s.duration = 20.0;
  const auto r = PlanSweep(s)[1];
  const std::string& c = r.command;
  EXPECT_EQ(c.rfind("safecell run scenarios/paper.yaml --out out/sw/runs/0001", 0), 0u) << c;
  for (const std::string& part :
       {std::string("--set network.drop_probability=0.1"), std::string("--set duration=20"),
        std::string("--set perception.mode=ideal"), "--set 'operator.script[5].speed=" + r.values[0] + "'",
        "--set network.delay_ticks=" + r.values[1], "--set seed=" + std::to_string(r.seed)}) {
    std::string unquoted = part;
    unquoted.erase(std::remove(unquoted.begin(), unquoted.end(), '\''), unquoted.end());
    EXPECT_TRUE(c.find(part) != std::string::npos || c.find(unquoted) != std::string::npos) << part << " in " << c;
  }
  // A seed the user sets is the runs' seed: none is derived.
  s.sets.push_back("seed=5");
  EXPECT_EQ(PlanSweep(s)[0].command.find("--set seed=" + std::to_string(PlanSweep(s)[0].seed)), std::string::npos);
}

TEST(SweepPlan, AVaryThatIsNotPathLoHiIsRefused) {
  for (const char* bad : {"speed", "speed=1", "=1:2", "speed=2:1", "speed=a:b", "speed=1:inf", "speed=nan:1"}) {
    EXPECT_THROW(ParseVary(bad), SweepError) << bad;
  }
  EXPECT_TRUE(ParseVary("x=1:4").integer);
  EXPECT_FALSE(ParseVary("x=1.0:4").integer);
}

TEST(SweepRows, ARowTravelsBetweenRanksUnchanged) {
  SweepRun r;
  r.index = 7;
  r.seed = 123456789;
  r.values = {"1.25", "3"};
  r.command = "safecell run 'a b.yaml' --out x";
  r.ok = true;
  r.verdict = "FAIL";
  r.failed_criteria = "contacts; ssm";
  r.min_clearance = -0.25;
  r.ssm_margin = 0.125;
  r.ssm_violations = 3;
  r.critical_contacts = 2;
  r.standing_contacts = 5;
  r.furniture_contacts = 1;
  r.unknown_clearance_ticks = 4;
  r.completed = true;
  r.completion_time = 88.5;
  r.completion_delay = 18.5;
  r.efficiency = 0.75;
  r.nees_samples = 9000;
  r.nees_mean = 1.75;
  r.nees_n_eff = 3.5;
  r.nees_moving_samples = 2000;
  r.nees_moving_mean = 2.25;
  r.nees_moving_n_eff = 40.5;
  const SweepRun d = DecodeRun(EncodeRun(r));
  SweepSpec s = Spec(1);
  EXPECT_EQ(SweepCsv(s, {d}), SweepCsv(s, {r}));
  EXPECT_TRUE(std::isnan(d.perception_rmse)) << "unknown stays unknown";
  EXPECT_EQ(d.nees_samples, 9000);
  EXPECT_EQ(d.nees_mean, 1.75);
  EXPECT_EQ(d.nees_moving_samples, 2000);
  EXPECT_EQ(d.nees_moving_mean, 2.25);
  // Unknown figures are empty fields; a field with a comma or a quote is quoted.
  const std::string csv = SweepCsv(s, {r});
  EXPECT_NE(csv.find(",safecell run 'a b.yaml' --out x\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("FAIL,contacts; ssm,-0.25,0.125,3,2,5,1,4,true,88.5,18.5,0.75,"), std::string::npos) << csv;
}

TEST(SweepRows, EfficiencyIsTheNominalTimeOverTheCompletionTimeOfACompletedRun) {
  nlohmann::json s = {{"task_completed", true}, {"completion_time_s", 87.5}, {"nominal_completion_time_s", 70.0}};
  SweepRun r;
  ReadRunFigures(s, &r);
  EXPECT_DOUBLE_EQ(r.efficiency, 0.8);
  EXPECT_DOUBLE_EQ(r.completion_delay, 17.5);
  s["task_completed"] = false;
  ReadRunFigures(s, &r);
  EXPECT_TRUE(std::isnan(r.efficiency)) << "a run that did not complete has no efficiency (unknown, an empty field)";
}

// ---- whole sweeps through the program ----

struct Result {
  int status;
  std::string output;
};

Result Sh(const std::string& cmd, const fs::path& cwd) {
  const fs::path log = cwd / ("sh_" + std::to_string(getpid()) + ".log");
  const int rc = std::system(("cd " + cwd.string() + " && " + cmd + " > " + log.string() + " 2>&1").c_str());
  Result r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, testing::ReadFile(log.string())};
  fs::remove(log);
  return r;
}

// A folder of this process's own (CTest runs each test in a process of its own, in parallel).
fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("safecell_sweep_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The csv without its wall-time column (the one column that may differ).
std::string WithoutWallTime(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  int col = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cur;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      if (ch == ',' && !quoted) {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    f.push_back(cur);
    if (col < 0) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "wall_time_s") col = static_cast<int>(i);
      }
    }
    if (col >= 0 && col < static_cast<int>(f.size())) f.erase(f.begin() + col);
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    out += "\n";
  }
  return out;
}

// A short sweep: the first 20 s of the paper cell (the scaling phase), ideal perception.
const std::string kSweepArgs = " --runs 4 --vary operator.script[1].speed=0.6:1.6 --vary operator.ramp_time=0.5:1.2 "
                               "--perception ideal --duration 20 --seed 11";

class SweepCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(Fresh("cli"));
    fs::create_directories(*dir_ / "scenarios");
    fs::copy_file(testing::SourcePath("scenarios/paper.yaml"), *dir_ / "scenarios/paper.yaml");
    fs::copy(testing::SourcePath("scenarios/calibration"), *dir_ / "scenarios/calibration");
    fs::create_directories(*dir_ / "assets");
    fs::create_directory_symlink(testing::SourcePath("assets/meshes"), *dir_ / "assets/meshes");
    fs::create_directory_symlink(testing::SourcePath("assets/worker"), *dir_ / "assets/worker");
    first_ = new Result(Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml" + kSweepArgs + " --jobs 2 --out sw",
                           *dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete first_;
  }
  static fs::path* dir_;
  static Result* first_;
};
fs::path* SweepCli::dir_ = nullptr;
Result* SweepCli::first_ = nullptr;

TEST_F(SweepCli, EveryRunIsARowWithItsFiguresAndItsFolder) {
  ASSERT_EQ(first_->status, 0) << first_->output;
  const std::string text = testing::ReadFile((*dir_ / "sw/sweep.csv").string());
  ASSERT_EQ(std::count(text.begin(), text.end(), '\n'), 5) << text;
  for (int i = 0; i < 4; ++i) {
    char name[8];
    std::snprintf(name, sizeof(name), "%04d", i);
    EXPECT_TRUE(fs::exists(*dir_ / "sw/runs" / name / "summary.json")) << name;
    EXPECT_FALSE(fs::exists(*dir_ / "sw/runs" / name / "timeseries.csv")) << "series only with --keep-series";
  }
  // Every row has its figures: the clearance is measured in every run of this cell.
  std::istringstream in(text);
  std::string header, line;
  std::getline(in, header);
  int fails = 0;
  while (std::getline(in, line)) {
    EXPECT_NE(line.find(",ok,"), std::string::npos) << line;
    EXPECT_EQ(line.find(",error,"), std::string::npos) << line;
    // A FAIL names its failed criteria (the paper's law here: the first 20 s
    // end before the task does, so at least "task completed" fails).
    if (line.find(",ok,FAIL,") != std::string::npos) {
      ++fails;
      EXPECT_EQ(line.find(",ok,FAIL,,"), std::string::npos) << "a FAIL row without its criteria: " << line;
    }
  }
  EXPECT_GT(fails, 0) << "20 s runs cannot complete the task: every verdict is FAIL";
}

TEST_F(SweepCli, ARowsCommandReplaysItsRunExactly) {
  ASSERT_EQ(first_->status, 0) << first_->output;
  const fs::path summary = *dir_ / "sw/runs/0002/summary.json";
  const std::string before = testing::ReadFile(summary.string());
  const std::string text = testing::ReadFile((*dir_ / "sw/sweep.csv").string());
  const std::size_t at = text.find("safecell run scenarios/paper.yaml --out sw/runs/0002");
  ASSERT_NE(at, std::string::npos) << text;
  std::string cmd = text.substr(at, text.find('\n', at) - at);
  if (!cmd.empty() && cmd.back() == '"') cmd.pop_back();
  for (std::size_t q = cmd.find("\"\""); q != std::string::npos; q = cmd.find("\"\"", q + 1)) cmd.erase(q, 1);
  const Result r = Sh(std::string(SAFECELL_BINARY) + cmd.substr(std::string("safecell").size()), *dir_);
  ASSERT_EQ(r.status, 0) << cmd << "\n" << r.output;
  const std::string after = testing::ReadFile(summary.string());
  // The same run: everything but the clock.
  auto strip = [](std::string s) {
    for (const char* key : {"\"wall_time_s\"", "\"real_time_factor\"", "\"date\""}) {
      const std::size_t k = s.find(key);
      if (k != std::string::npos) s.erase(k, s.find('\n', k) - k);
    }
    return s;
  };
  EXPECT_EQ(strip(after), strip(before));
}

TEST_F(SweepCli, TheSameCommandResumesAndAnotherSweepIsRefused) {
  ASSERT_EQ(first_->status, 0) << first_->output;
  const std::string csv = testing::ReadFile((*dir_ / "sw/sweep.csv").string());
  const Result again = Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml" + kSweepArgs + " --out sw", *dir_);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("4 already complete"), std::string::npos) << again.output;
  EXPECT_EQ(WithoutWallTime(testing::ReadFile((*dir_ / "sw/sweep.csv").string())), WithoutWallTime(csv));
  // One run gone: only it runs again.
  fs::remove_all(*dir_ / "sw/runs/0001");
  const Result third = Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml" + kSweepArgs + " --out sw", *dir_);
  ASSERT_EQ(third.status, 0) << third.output;
  EXPECT_NE(third.output.find("3 already complete"), std::string::npos) << third.output;
  EXPECT_EQ(WithoutWallTime(testing::ReadFile((*dir_ / "sw/sweep.csv").string())), WithoutWallTime(csv));
  // Another sweep into the same folder.
  const Result other = Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml" +
                              testing::Replace(kSweepArgs, "--seed 11", "--seed 12") + " --out sw",
                          *dir_);
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_NE(other.output.find("differs in: seed"), std::string::npos) << other.output;
}

TEST_F(SweepCli, AFailingRunIsARowWithItsErrorNotAnAbort) {
  // Walking speeds of 1 to 5 m/s: the runs that draw more than 3 m/s (a
  // run, the field's bound) are refused by the scenario's checks.
  const Result r = Sh(std::string(SAFECELL_BINARY) +
                          " sweep scenarios/paper.yaml --runs 8 --vary operator.script[1].speed=1.0:5.0 --perception ideal "
                          "--duration 2 --out bad",
                      *dir_);
  EXPECT_EQ(r.status, 1) << r.output;
  const std::string text = testing::ReadFile((*dir_ / "bad/sweep.csv").string());
  int errors = 0, ok = 0;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const std::size_t c = line.find(',', line.find(',') + 1);
    const bool zero = std::stod(line.substr(c + 1)) > 3.0;  // the drawn speed
    if (line.find(",error,") != std::string::npos) {
      ++errors;
      EXPECT_TRUE(zero) << line;
      EXPECT_NE(line.find("operator.script[1].speed"), std::string::npos) << line;
    } else {
      ++ok;
      EXPECT_FALSE(zero) << line;
    }
  }
  EXPECT_GT(errors, 0) << text;
  EXPECT_GT(ok, 0) << text;
  EXPECT_TRUE(fs::exists(*dir_ / "bad/sweep.html"));
}

TEST_F(SweepCli, AWrongPathOrRangeIsExit2BeforeAnyRun) {
  Result r = Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml --runs 2 --vary network.dealy_ticks=1:2 --out w1",
                *dir_);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("delay_ticks"), std::string::npos) << "the valid keys at that level: " << r.output;
  EXPECT_FALSE(fs::exists(*dir_ / "w1"));
  r = Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml --runs 2 --vary operator.ramp_time=2:1 --out w2", *dir_);
  EXPECT_EQ(r.status, 2) << r.output;
  r = Sh(std::string(SAFECELL_BINARY) + " sweep scenarios/paper.yaml --runs 0 --vary operator.ramp_time=1:2 --out w3", *dir_);
  EXPECT_EQ(r.status, 2) << r.output;
}

TEST_F(SweepCli, UnderMpiTwoRanksWriteTheRowsOfTheThreadedSweep) {
  ASSERT_EQ(first_->status, 0) << first_->output;
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "safecell-skip: mpirun is not installed (tools/setup.sh installs openmpi-bin)";
  }
  // The same relative --out in another folder, so that the replay commands match too.
  const fs::path other = *dir_ / "mpi";
  fs::create_directories(other);
  fs::create_directory_symlink(*dir_ / "scenarios", other / "scenarios");
  fs::create_directory_symlink(*dir_ / "assets", other / "assets");
  const Result r = Sh("mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SAFECELL_BINARY) +
                          " sweep scenarios/paper.yaml" + kSweepArgs + " --out sw",
                      other);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("on 2 MPI ranks"), std::string::npos) << r.output;
  EXPECT_EQ(WithoutWallTime(testing::ReadFile((other / "sw/sweep.csv").string())),
            WithoutWallTime(testing::ReadFile((*dir_ / "sw/sweep.csv").string())));
}

TEST_F(SweepCli, ThePageOpensInChromiumWithEveryImage) {
  ASSERT_EQ(first_->status, 0) << first_->output;
  const std::string chromium = "/usr/bin/chromium";
  if (access(chromium.c_str(), X_OK) != 0) GTEST_SKIP() << "safecell-skip: chromium is not installed";
  const std::string flags = " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                            "--disable-background-networking --disable-component-update --disable-sync --user-data-dir=";
  const fs::path page = *dir_ / "sw/sweep.html", shot = *dir_ / "shot.png";
  const Result dump = Sh(chromium + flags + (*dir_ / "p1").string() + " --virtual-time-budget=5000 --dump-dom file://" +
                             page.string() + " 2>/dev/null",
                         *dir_);
  ASSERT_EQ(dump.status, 0);
  const std::string& d = dump.output;
  EXPECT_NE(d.find("data-images=\"2\" data-broken=\"0\""), std::string::npos) << d.substr(0, 400);
  ASSERT_EQ(Sh(chromium + flags + (*dir_ / "p2").string() + " --screenshot=" + shot.string() +
                   " --window-size=1500,2000 file://" + page.string(),
               *dir_)
                .status,
            0);
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  long ink = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      ink += p[0] < 200 || p[1] < 200 || p[2] < 200;
    }
  }
  EXPECT_GT(static_cast<double>(ink) / (img.rows * img.cols), 0.05) << "the page is blank";
}

}  // namespace
}  // namespace safecell::sweep
