#pragma once
// What every run under the shield must show (tests/runner/shield_family_test.cc
// with ideal perception, tests/golden/golden_test.cc in the file's own
// mode): no critical contact, no ISO/TS 15066 violation, no robot or
// carried-load contact with the furniture beyond the plan, every standstill
// held by every joint (from the plant), every clearance known, the task done,
// and no joint at a velocity or position limit anywhere in the run.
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
  // The catch-up within the joints (control/catch_up_profile.h): no joint
  // reached its velocity or position limit, and the formation tracked its
  // task (the largest task error, metres and radians stacked, under 0.1:
  // the declared envelope's tracking allowance is 0.1 m in every shipped cell).
  EXPECT_EQ(s.limit_hits, 0) << replay << ": a joint at its limit (joint_speed_share_max " << s.joint_speed_share_max
                             << ")";
  EXPECT_LT(s.task_error_max, 0.1) << replay;
}

}  // namespace safecell::runner
