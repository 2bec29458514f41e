// The paper's qualitative results, as regression tests on scenarios/paper.yaml
// (Section V: a scaling phase, then an impedance phase; the task completes;
// the errors converge), and the self-consistency of what a run writes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;
using testing::Csv;

class PaperScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new scenario::ScenarioConfig(scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml")));
    // The method's regressions run on the truth (ideal perception); the
    // watchers have their own tests below.
    config_->perception.mode = safecell::scenario::PerceptionMode::kIdeal;
    dir_ = new fs::path(fs::temp_directory_path() / ("safecell_paper_test_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    RunOptions opt;
    opt.out_dir = dir_->string();
    RunScenario(*config_, opt);
    csv_ = new Csv(testing::ReadCsv((*dir_ / "timeseries.csv").string()));
    summary_ = new nlohmann::json(nlohmann::json::parse(testing::ReadFile((*dir_ / "summary.json").string())));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete csv_;
    delete summary_;
    delete config_;
    delete dir_;
  }
  const Csv& csv() const { return *csv_; }
  const nlohmann::json& summary() const { return *summary_; }
  const std::string& State(size_t row) const { return csv_->text.at("state")[row]; }
  // First and last row index of the first phase of `state` starting at or after t0.
  std::pair<size_t, size_t> Phase(const std::string& state, double t0 = 0.0) const {
    size_t a = 0;
    while (a < csv().rows() && (State(a) != state || csv()["t"][a] < t0)) ++a;
    size_t b = a;
    while (b + 1 < csv().rows() && State(b + 1) == state) ++b;
    return {a, b};
  }

  static scenario::ScenarioConfig* config_;
  static fs::path* dir_;
  static Csv* csv_;
  static nlohmann::json* summary_;
};
scenario::ScenarioConfig* PaperScenario::config_ = nullptr;
fs::path* PaperScenario::dir_ = nullptr;
Csv* PaperScenario::csv_ = nullptr;
nlohmann::json* PaperScenario::summary_ = nullptr;

TEST_F(PaperScenario, OutputsAreCompleteAndNamedAsDocumented) {
  for (const char* f : {"timeseries.csv", "events.csv", "summary.json"}) EXPECT_TRUE(fs::exists(*dir_ / f)) << f;
  for (const auto& e : fs::directory_iterator(*dir_)) EXPECT_NE(e.path().extension(), ".part") << e.path();
  for (const char* c : {"t", "state", "s_n", "s_r", "ds", "ds_dot", "ds_ddot", "f", "d", "d_dot", "d_ddot", "p_r_x",
                        "p_r_y", "p_r_z", "p_n_x", "p_n_y", "p_n_z", "p_o_x", "p_o_y", "p_o_z", "task_error",
                        "observer_error"}) {
    EXPECT_NE(std::find(csv().header.begin(), csv().header.end(), c), csv().header.end()) << c;
  }
  for (const char* k : {"scenario", "seed", "duration_s", "phases", "f_min", "f_min_observed", "task_completed",
                        "completion_time_s", "nominal_completion_time_s", "task_error_final", "observer_error_initial",
                        "observer_error_final", "gain_condition", "wall_time_s", "real_time_factor"}) {
    EXPECT_TRUE(summary().contains(k)) << k;
  }
  EXPECT_EQ(csv().rows(), 10001u);  // 100 s every 10 ms, both ends included
  EXPECT_FALSE(summary()["gain_condition"]["satisfied"].get<bool>());  // the paper's gains: (15) not met
}

TEST_F(PaperScenario, AScalingPhaseThenAnImpedancePhase) {
  const auto& phases = summary()["phases"];
  ASSERT_GE(phases.size(), 2u);
  EXPECT_EQ(phases[0]["state"], "scaling");
  double t_first_scaling_end = phases[0]["t_end"];
  bool impedance_after = false;
  for (const auto& p : phases) impedance_after |= p["state"] == "impedance" && p["t_start"] >= t_first_scaling_end;
  EXPECT_TRUE(impedance_after);
  EXPECT_GT(t_first_scaling_end - phases[0]["t_start"].get<double>(), 1.0);  // a real phase, not a blip
}

// In scaling, the leader holds f >= f_min: exactly up to f_tol = 1e-6 (the
// slack of the bound, plus %.9g rounding in the log).
TEST_F(PaperScenario, SafetyFunctionStaysAboveFMinWhileScaling) {
  double worst = 0.0;
  size_t at_bound = 0, n = 0;
  for (size_t r = 0; r < csv().rows(); ++r) {
    if (State(r) != "scaling") continue;
    ++n;
    worst = std::max(worst, 3.5 - csv()["f"][r]);
    at_bound += std::abs(csv()["f"][r] - 3.5) < 1e-4;
  }
  EXPECT_LT(worst, 1e-6) << "worst undershoot " << worst;
  EXPECT_LT(summary()["worst_scaling_undershoot"].get<double>(), 1e-6);
  EXPECT_GT(at_bound, 50u) << "f should sit at f_min for part of the scaling phase";  // >= 0.5 s of rows
  EXPECT_GT(n, 0u);
}

TEST_F(PaperScenario, SafetyFunctionRisesInImpedanceAndThePathIsRecovered) {
  const auto [a, b] = Phase("impedance");
  ASSERT_LT(a, csv().rows());
  ASSERT_GT(b, a + 100);
  // f rises: within 2 s of t_s it is clearly above its value at t_s^- and f_min.
  double f_max = 0.0;
  for (size_t r = a; r < a + 200; ++r) f_max = std::max(f_max, csv()["f"][r]);
  EXPECT_GT(f_max, csv()["f"][a - 1] + 0.5);
  EXPECT_GT(f_max, 3.5);
  // Afterwards p_r is back at p_r(t_s) (the row before the phase; the reference
  // moves < 1 cm in one 10 ms row) and the path parameter moves on again.
  const Eigen::Vector3d p_before(csv()["p_r_x"][a - 1], csv()["p_r_y"][a - 1], csv()["p_r_z"][a - 1]);
  const Eigen::Vector3d p_after(csv()["p_r_x"][b + 1], csv()["p_r_y"][b + 1], csv()["p_r_z"][b + 1]);
  EXPECT_LT((p_after - p_before).norm(), 0.01);
  EXPECT_NE(State(b + 1), "impedance");
  EXPECT_GT(csv()["s_r"][b + 300], csv()["s_r"][b + 1] + 0.1);
  // During impedance s_r is frozen.
  EXPECT_EQ(csv()["s_r"][a + 1], csv()["s_r"][b]);
}

TEST_F(PaperScenario, TheTaskCompletesAndTheErrorsConverge) {
  EXPECT_TRUE(summary()["task_completed"].get<bool>());
  const double t_done = summary()["completion_time_s"], t_nominal = summary()["nominal_completion_time_s"];
  EXPECT_GE(t_done, t_nominal);  // slowed down, never ahead at the end
  EXPECT_LT(t_done, config_->duration);
  // Observer error starts non-zero (each agent's prior is off by ~5 cm / 0.05 rad).
  EXPECT_GT(summary()["observer_error_initial"].get<double>(), 0.1);
  // Both converge to the chatter floor of the sign-based estimator (dt = 1 ms).
  EXPECT_LT(summary()["observer_error_final"].get<double>(), 1e-3);
  EXPECT_LT(summary()["task_error_final"].get<double>(), 2e-3);
  // The final load pose is the last waypoint: load2 stacked on load1 at DS.
  const size_t last = csv().rows() - 1;
  EXPECT_NEAR(csv()["p_r_x"][last], 3.0, 1e-9);
  EXPECT_NEAR(csv()["p_r_z"][last], 0.90, 1e-9);
}

// f in each row from the row's own d, d_dot, d_ddot and the scenario's
// weights; d from the row's p_r and p_o; d_dot consistent with how d moves.
TEST_F(PaperScenario, LogsAreSelfConsistent) {
  const auto& w = config_->controller.safety.f;
  for (size_t r = 0; r < csv().rows(); ++r) {
    const double d = csv()["d"][r], dd = csv()["d_dot"][r], ddd = csv()["d_ddot"][r];
    const double a2 = w.k_a2 * (1.0 + std::exp(-w.g1 * d - w.g2 * dd)), a1 = w.k_a1 * std::exp(-w.g3 * d);
    const double f = a2 * ddd + a1 * dd + w.a0 * d;
    // %.9g: relative rounding 5e-10 per value, amplified by |a2 d_ddot| <= ~30.
    ASSERT_NEAR(csv()["f"][r], f, 1e-7 * (1.0 + std::abs(a2 * ddd))) << "row " << r;
    const Eigen::Vector3d p_r(csv()["p_r_x"][r], csv()["p_r_y"][r], csv()["p_r_z"][r]);
    const Eigen::Vector3d p_o(csv()["p_o_x"][r], csv()["p_o_y"][r], csv()["p_o_z"][r]);
    ASSERT_NEAR(d, (p_r - p_o).norm(), 1e-8 * (1.0 + d)) << "row " << r;
  }
  // d_dot against a central difference of d over +-10 ms, away from phase
  // switches: error ~ (10 ms)^2 |d'''| / 6.
  size_t checked = 0;
  for (size_t r = 1; r + 1 < csv().rows(); ++r) {
    if (State(r - 1) != State(r) || State(r + 1) != State(r) || State(r) == "impedance") continue;
    const double fd = (csv()["d"][r + 1] - csv()["d"][r - 1]) / 0.02;
    ASSERT_NEAR(csv()["d_dot"][r], fd, 5e-3) << "t = " << csv()["t"][r];
    ++checked;
  }
  EXPECT_GT(checked, 7000u);
}

TEST_F(PaperScenario, SameSeedSameNumbers) {
  // A 20 s run with the same seed reproduces the first 20 s of the full run
  // bit for bit (every column except nothing: the run is deterministic).
  const fs::path dir = fs::temp_directory_path() / ("safecell_paper_test_20s_" + std::to_string(getpid()));
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.duration = 20.0;
  RunScenario(*config_, opt);
  const std::string full = testing::ReadFile((*dir_ / "timeseries.csv").string());
  const std::string part = testing::ReadFile((dir / "timeseries.csv").string());
  ASSERT_GT(part.size(), 1000u);
  EXPECT_EQ(full.compare(0, part.size(), part), 0);
  // Another seed changes the agents' priors, hence the observer error.
  opt.seed = 8;
  opt.duration = 1.0;
  const RunSummary other = RunScenario(*config_, opt);
  EXPECT_NE(other.observer_error_initial, summary()["observer_error_initial"].get<double>());
  fs::remove_all(dir);
}

// In the Bullet world the operator never touches a robot link or a load.
TEST_F(PaperScenario, NoContactBetweenTheOperatorAndTheRobots) {
  ASSERT_TRUE(summary()["world"].get<bool>());
  EXPECT_EQ(summary()["contacts"]["robot-human"]["count"].get<long>(), 0);
  EXPECT_EQ(summary()["contacts"]["load-human"]["count"].get<long>(), 0);
  EXPECT_EQ(summary()["contacts"]["robot-robot"]["count"].get<long>(), 0);
  EXPECT_EQ(summary()["contacts"]["robot-station"]["count"].get<long>(), 0);
  // The loads were carried: picked up twice, put down twice.
  const std::string events = testing::ReadFile((*dir_ / "events.csv").string());
  size_t grasps = 0, releases = 0;
  for (size_t p = events.find(",grasp,"); p != std::string::npos; p = events.find(",grasp,", p + 1)) ++grasps;
  for (size_t p = events.find(",release,"); p != std::string::npos; p = events.find(",release,", p + 1)) ++releases;
  EXPECT_EQ(grasps, 2u);
  EXPECT_EQ(releases, 2u);
}

// Without the safety layer, an operator standing on the carry's path is hit:
// the contacts are events, counted, and the run goes on to the end.
TEST_F(PaperScenario, WithoutTheSafetyLayerAnOperatorInThePathIsHit) {
  scenario::ScenarioConfig c = *config_;
  c.controller.safety.enabled = false;
  c.persons[0].script.start = Eigen::Vector2d(1.0, -0.5);  // beside w1, where the first carry turns
  c.persons[0].script.actions = {{twin::OperatorAction::Kind::kPause, {}, 1.0, 100.0, "stand in the path"}};
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_paper_test_nosafety_" + std::to_string(getpid()))).string();
  opt.duration = 25.0;
  const RunSummary s = RunScenario(c, opt);
  EXPECT_TRUE(s.phases.empty());  // always nominal
  EXPECT_EQ(s.safety_method_name(), "off");
  // The formation drives into her: every contact is critical, and the verdict says FAIL.
  EXPECT_GT(s.contacts.at(twin::ContactKind::kRobotHuman).critical, 0);
  EXPECT_FALSE(s.verdict.pass);
  const std::string events = testing::ReadFile(opt.out_dir + "/events.csv");
  EXPECT_NE(events.find("contact_robot-human"), std::string::npos);
  EXPECT_TRUE(fs::exists(opt.out_dir + "/summary.json"));
  fs::remove_all(opt.out_dir);
}

// With the watchers the leader gets the cameras' estimate: errors within
// the target, both cameras detecting, the truth and the belief side by side.
TEST_F(PaperScenario, WatchersEstimateTheOperatorWithinFiveCentimetres) {
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_paper_test_watchers_" + std::to_string(getpid()))).string();
  opt.duration = 12.0;
  opt.perception = safecell::scenario::PerceptionMode::kWatchers;
  const RunSummary s = RunScenario(*config_, opt);
  const auto j = nlohmann::json::parse(testing::ReadFile(opt.out_dir + "/summary.json"))["perception"];
  EXPECT_EQ(j["mode"], "watchers");
  EXPECT_LT(j["position_rmse_m"].get<double>(), 0.05);
  EXPECT_GT(j["detection_rate"]["wa1"].get<double>(), 0.9);
  EXPECT_GT(j["detection_rate"]["wa2"].get<double>(), 0.9);
  EXPECT_NEAR(j["mean_latency_s"].get<double>(), 0.05 + 0.5 / 30.0, 0.01);  // latency + half a frame
  EXPECT_LT(j["time_lost_s"].get<double>(), 0.1);  // only until the first estimate arrives
  const Csv ts = testing::ReadCsv(opt.out_dir + "/timeseries.csv");
  for (const char* c : {"p_o_true_x", "det_wa1", "det_wa2", "vest_px_wa1", "operator_valid", "p_o_std"}) {
    EXPECT_NE(std::find(ts.header.begin(), ts.header.end(), c), ts.header.end()) << c;
  }
  EXPECT_EQ(s.phases.front().state, "scaling");  // stopped while the operator is not yet seen
  fs::remove_all(opt.out_dir);
}

// The paper's results with the watchers (the shipped default) are checked on
// the golden test's run of paper.yaml: tests/runner/paper_results.h.

// A slower, lossy network: five-tick delay, 5 % of messages dropped (seeded).
TEST_F(PaperScenario, ToleratesDelayAndDrops) {
  scenario::ScenarioConfig c = *config_;
  c.controller.bus.delay_ticks = 5;
  c.controller.bus.drop_probability = 0.05;
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_paper_test_lossy_" + std::to_string(getpid()))).string();
  opt.duration = 23.8;  // ends in the dwell at DS (22-24 s): the cell at rest
  const RunSummary s = RunScenario(c, opt);
  const double rate = static_cast<double>(s.messages_dropped) / (s.messages_dropped + s.messages_delivered);
  EXPECT_NEAR(rate, 0.05, 0.005);  // 150k link deliveries: binomial std 0.0006
  EXPECT_LT(s.task_error_max, 0.2);
  EXPECT_LT(s.observer_error_final, 1e-3);
  EXPECT_LT(s.task_error_final, 2e-3);
  EXPECT_EQ(s.phases.front().state, "scaling");
  fs::remove_all(opt.out_dir);
}

}  // namespace
}  // namespace safecell::runner
