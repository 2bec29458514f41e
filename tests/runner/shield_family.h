#pragma once
// What every run under the shield must show (tests/runner/shield_family_test.cc
// with ideal perception, tests/golden/golden_test.cc in the file's own
// mode): no critical contact, no ISO/TS 15066 violation, no robot or
// carried-load contact with the furniture beyond the plan, every standstill
// held by every joint (from the plant), every clearance known, the task done.
#include <gtest/gtest.h>

#include <string>

#include "runner/run.h"

namespace safecell::runner {

inline void ExpectShielded(const RunSummary& s, const std::string& replay) {
  ASSERT_FALSE(s.contacts.empty()) << replay << ": the world ran";
  EXPECT_EQ(s.contacts.at(twin::ContactKind::kRobotHuman).critical, 0) << replay;
  EXPECT_EQ(s.contacts.at(twin::ContactKind::kLoadHuman).critical, 0) << replay;
  EXPECT_EQ(s.contacts_of(twin::ContactKind::kRobotStation), 0) << replay;
  EXPECT_EQ(s.contacts.at(twin::ContactKind::kLoadStation).unplanned, 0) << replay;
  EXPECT_EQ(s.contacts.at(twin::ContactKind::kLoadLoad).unplanned, 0) << replay;
  EXPECT_EQ(s.ssm.violations, 0) << replay;
  EXPECT_EQ(s.clearance.unknown_ticks, 0) << replay;
  EXPECT_EQ(s.shield.standstill_moving_s, 0.0) << replay << ": a joint moved while the shield held";
  EXPECT_LE(s.shield.standstill_max_joint_speed, 1e-9) << replay;
  EXPECT_TRUE(s.task_completed) << replay << ": completion " << s.completion_time_s;
}

}  // namespace safecell::runner
