// The protective layer, kept as the comparison, on the scenario family of
// scenarios/ (each documented in its file; their own method is the shield),
// with ideal perception: nobody is touched, avoidance never
// drives a robot or the load into a station, the validation measures a
// clearance of at least its threshold and no ISO/TS 15066 violation, the
// leader's rule held whenever the formation moved on its path, and the task
// is completed once the person has left.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <string>
#include <tuple>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "tests/runner/protective_family.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

using FamilyCase = std::tuple<std::string, std::string>;  // scenario, perception mode

class ProtectiveFamily : public ::testing::TestWithParam<FamilyCase> {};

TEST_P(ProtectiveFamily, KeepsThePersonSafeAndFinishesTheTask) {
  const auto& [name, mode] = GetParam();
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/" + name + ".yaml"));
  // The protective layer, kept as the comparison: each scenario under it
  // (the default method is the shield).
  ASSERT_EQ(c.controller.method, control::SafetyMethod::kShield) << name << " must use the default method";
  c.controller.method = control::SafetyMethod::kProtective;
  c.perception.mode = *safecell::scenario::ParsePerceptionMode(mode);
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_family_" + name + "_" + mode + "_" + std::to_string(getpid())))
                    .string();
  const RunSummary s = RunScenario(c, opt);
  fs::remove_all(opt.out_dir);
  const std::string replay =
      "safecell run scenarios/" + name + ".yaml --perception " + mode + " --set safety.method=protective";
  ExpectKeptSafeAndTaskDone(c, s, replay);
  std::printf("  %-16s %-8s clearance %.3f m, SSM worst %+.3f m, completed at %.1f s (nominal %.1f s)\n", name.c_str(),
              mode.c_str(), *s.clearance.human.value, s.ssm.worst_margin.value_or(NAN), s.completion_time_s,
              s.nominal_completion_time_s);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ProtectiveFamily,
                         ::testing::Combine(::testing::Values("stands_on_path", "head_on", "from_behind",
                                                              "sudden_entry", "waits_near_path", "beside_station",
                                                              "two_operators", "five_ring", "lossy_network"),
                                            // The files' own mode (the watchers) is the golden test's run, which
                                            // asserts the same (tests/golden/golden_test.cc): one run each.
                                            ::testing::Values("ideal")),
                         [](const ::testing::TestParamInfo<FamilyCase>& p) {
                           return std::get<0>(p.param) + "_" + std::get<1>(p.param);
                         });

}  // namespace
}  // namespace safecell::runner
