#pragma once
// The paper's results with the watchers (scenarios/paper.yaml as shipped:
// the leader sees the operator through the cameras): a scaling phase while
// she steps towards the load, later an impedance phase when she crosses,
// the task completed, no contact, the true clearance above the threshold,
// no ISO/TS 15066 violation, position RMSE under 5 cm. Checked on the golden
// test's run of paper.yaml (tests/golden/golden_test.cc), which is that run,
// so that CI runs it once.
// With the watchers, the operator's turn back towards BS1 at 12.5 s (she
// turns while setting off, as a person does) shifts the vest the cameras
// see; the constant-acceleration tracker read it as an acceleration of
// -8.5 m/s^2, the paper's f dipped below f_min, the leader went to
// impedance for good and a base later touched her. With the IMM tracker
// (perception/chest_tracker.h) the paper's results hold with the cameras too.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "runner/run.h"
#include "scenario/scenario.h"

namespace safecell::runner {

inline void ExpectThePapersResultsWithTheWatchers(const scenario::ScenarioConfig& c, const RunSummary& s,
                                                  const std::string& replay) {
  ASSERT_EQ(c.perception.mode, safecell::scenario::PerceptionMode::kWatchers) << replay;
  // A scaling phase after the first second (until the first estimate
  // arrives the operator is unknown and the leader holds the task), and the
  // impedance phase when she crosses the second carry's path (after 50 s).
  bool scaling = false, impedance = false;
  for (const auto& p : s.phases) {
    scaling = scaling || (p.t_start >= 1.0 && p.state == "scaling");
    impedance = impedance || (p.t_start >= 50.0 && p.state == "impedance");
  }
  EXPECT_TRUE(scaling) << replay;
  EXPECT_TRUE(impedance) << replay;
  EXPECT_TRUE(s.task_completed) << replay << ": completion " << s.completion_time_s;
  const double rmse = s.perception.position_rmse();
  EXPECT_LT(rmse, 0.05) << replay;
  std::printf("watchers: position RMSE %.4f m, max %.4f m, acceleration RMSE %.3f m/s^2\n", rmse,
              s.perception.max_position_error, s.perception.acceleration_rmse());
  ASSERT_FALSE(s.contacts.empty()) << replay << ": the world ran";
  const long contacts = s.contacts_of(twin::ContactKind::kRobotHuman);
  EXPECT_EQ(contacts, 0) << replay;
  ASSERT_TRUE(s.clearance.human.value.has_value()) << replay;
  EXPECT_GE(*s.clearance.human.value, c.validation.min_human_clearance) << replay;
  EXPECT_EQ(s.ssm.violations, 0) << replay;
  // Whatever happens, the verdict tells it: a contact is never a pass.
  if (contacts > 0 || !s.task_completed) {
    EXPECT_FALSE(s.verdict.pass) << replay;
  }
}

}  // namespace safecell::runner
