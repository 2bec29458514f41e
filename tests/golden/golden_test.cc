// Golden regression: every scenario in scenarios/ is run as its file says,
// and its key figures are compared with tests/golden/NAME.json (a value and
// a tolerance per figure). A failure names each figure that moved, from
// what to what, and the command that reproduces the run. When a change is
// meant to move them, tools/update_golden.sh rewrites the files (keeping
// each file's tolerances), so the diff shows in review.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/runner/paper_results.h"
#include "tests/runner/protective_family.h"
#include "tests/runner/shield_family.h"
#include "tests/test_util.h"

namespace safecell {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The figures a golden file keeps, from a run's summary.json, with the
// tolerance each gets when first written: what a change of the controller,
// the world or the perception would move.
//   exact: verdict, phase count, SSM violations, contacts (a safety count
//   that changes is a finding, never noise);
//   times 0.1 s (100 control ticks), clearances 5 mm, f 0.02, RMSE 5 mm.
json Figures(const json& s) {
  json f = json::object();
  auto put = [&](const std::string& name, const json& value, double tol) {
    f[name] = {{"value", value}, {"tol", tol}};
  };
  auto at = [&](std::initializer_list<const char*> path) -> json {
    const json* j = &s;
    for (const char* k : path) {
      if (!j->is_object() || !j->contains(k)) return nullptr;
      j = &(*j)[k];
    }
    return *j;
  };
  put("verdict", at({"verdict", "result"}), 0);
  const json phases = at({"phases"});
  put("phases.count", phases.is_array() ? json(phases.size()) : json(), 0);
  if (phases.is_array()) {
    for (std::size_t i = 0; i < phases.size(); ++i) {
      const std::string p = "phases[" + std::to_string(i) + "].";
      put(p + "state", phases[i].value("state", ""), 0);
      put(p + "t_start_s", phases[i].contains("t_start") ? phases[i]["t_start"] : json(), 0.1);
      put(p + "t_end_s", phases[i].contains("t_end") ? phases[i]["t_end"] : json(), 0.1);
    }
  }
  put("f_min_observed", at({"f_min_observed"}), 0.02);
  put("task_completed", at({"task_completed"}), 0);
  put("completion_time_s", at({"task_completed"}) == true ? at({"completion_time_s"}) : json(), 0.1);
  put("min_human_clearance_m", at({"clearance", "min_human_m"}), 0.005);
  put("ssm.violations", at({"ssm", "violations"}), 0);
  put("ssm.worst_margin_m", at({"ssm", "worst_margin_m"}), 0.005);
  const json contacts = at({"contacts"});
  if (contacts.is_object()) {
    for (const auto& [kind, c] : contacts.items()) put("contacts." + kind, c.value("count", -1), 0);
  }
  const json mode = at({"perception", "mode"});
  put("perception.position_rmse_m", mode == "watchers" ? at({"perception", "position_rmse_m"}) : json(), 0.005);
  return f;
}

std::string Show(const json& v) { return v.is_null() ? "null (unknown)" : v.dump(); }

// "" when `now` is within `tol` of `was`, else what moved.
std::string Moved(const std::string& name, const json& was, const json& now, double tol) {
  if (was.is_number() && now.is_number()) {
    const double a = was.get<double>(), b = now.get<double>();
    if (std::fabs(a - b) <= tol) return "";
    std::ostringstream os;
    os << name << " moved from " << Show(was) << " to " << Show(now) << " (by " << b - a << "; tolerance " << tol << ")";
    return os.str();
  }
  if (was == now) return "";
  return name + " changed from " + Show(was) + " to " + Show(now);
}

std::vector<std::string> Scenarios() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(testing::SourcePath("scenarios"))) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, KeyFiguresMatchTheGoldenFile) {
  const std::string name = GetParam();
  const std::string scenario = "scenarios/" + name + ".yaml";
  const fs::path golden = testing::SourcePath("tests/golden/" + name + ".json");
  const fs::path out = fs::temp_directory_path() / ("safecell_golden_" + name + "_" + std::to_string(getpid()));
  const std::string replay = "build/safecell run " + scenario + " --out out/" + name;
  runner::RunOptions opt;
  opt.out_dir = out.string();
  const scenario::ScenarioConfig config = scenario::LoadScenario(testing::SourcePath(scenario));
  const runner::RunSummary summary = runner::RunScenario(config, opt);
  // A protective scenario also shows what the family must (the family test
  // runs the same with ideal perception).
  if (config.controller.method == control::SafetyMethod::kProtective) {
    runner::ExpectKeptSafeAndTaskDone(config, summary, replay);
  }
  // A shield scenario shows what every shielded run must (the family test
  // runs the same with ideal perception and asks for PASS; with the
  // watchers the perception criterion is issue 24's).
  if (config.controller.method == control::SafetyMethod::kShield) runner::ExpectShielded(summary, replay);
  // The estimate's consistency is measured wherever it has a covariance
  // (the watchers), over every tick it was valid, and is unknown otherwise.
  const validation::ConsistencyFigures& cf = summary.perception.consistency;
  if (config.perception.mode == safecell::scenario::PerceptionMode::kWatchers) {
    EXPECT_EQ(cf.samples + cf.singular, summary.perception.valid_ticks) << replay;
    EXPECT_GT(cf.samples, 0) << replay;
    EXPECT_LT(cf.band_lo, 2.0) << replay;
    EXPECT_GT(cf.band_hi, 2.0) << replay;
    for (size_t k = 0; k < 3; ++k) EXPECT_LE(cf.exceed_radius[k], cf.exceed[k]) << replay;
    EXPECT_GE(cf.exceed[0], cf.exceed[1]);
    EXPECT_GE(cf.exceed[1], cf.exceed[2]);
  } else {
    EXPECT_EQ(cf.samples, 0) << replay;
  }
  // The shipped default also shows the paper's results with the watchers.
  if (name == "paper") runner::ExpectThePapersResultsWithTheWatchers(config, summary, replay);
  std::ifstream in(out / "summary.json");
  const json now = Figures(json::parse(in));
  fs::remove_all(out);

  const bool update = std::getenv("SAFECELL_UPDATE_GOLDEN") != nullptr;
  json file;
  if (fs::exists(golden)) {
    std::ifstream g(golden);
    file = json::parse(g);
  } else if (!update) {
    FAIL() << golden << " does not exist: write it with tools/update_golden.sh (then review and commit it)";
  }
  if (update) {
    json next = {{"scenario", name}, {"replay", replay}, {"figures", now}};
    if (file.contains("figures")) {  // a tolerance edited by hand stays
      for (auto& [k, v] : next["figures"].items()) {
        if (file["figures"].contains(k)) v["tol"] = file["figures"][k]["tol"];
      }
    }
    std::ofstream(golden) << next.dump(2) << "\n";
    GTEST_SKIP() << "safecell-skip: wrote " << golden;
  }

  std::vector<std::string> moved;
  const json& was = file.at("figures");
  for (const auto& [k, v] : was.items()) {
    if (!now.contains(k)) {
      moved.push_back(k + " is gone (it was " + Show(v["value"]) + ")");
      continue;
    }
    const std::string m = Moved(k, v["value"], now[k]["value"], v.value("tol", 0.0));
    if (!m.empty()) moved.push_back(m);
  }
  for (const auto& [k, v] : now.items()) {
    if (!was.contains(k)) moved.push_back(k + " is new (now " + Show(v["value"]) + ")");
  }
  std::string report;
  for (const std::string& m : moved) report += "  " + m + "\n";
  EXPECT_TRUE(moved.empty()) << "scenario " << name << ": " << moved.size() << " figure(s) moved against " << golden
                             << ":\n"
                             << report << "reproduce: " << replay
                             << "\nif the change is intended: tools/update_golden.sh, then review the diff of "
                             << "tests/golden/" << name << ".json";
}

INSTANTIATE_TEST_SUITE_P(Scenarios, Golden, ::testing::ValuesIn(Scenarios()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace safecell
