#pragma once
// What every protective scenario must show (tests/runner/protective_family_test.cc
// with ideal perception, tests/golden/golden_test.cc in the file's own mode):
// nobody is touched, avoidance never drives a robot into a station, every
// person's clearance is at least the threshold, no ISO/TS 15066 violation, the
// leader's rule held whenever the formation moved on its path, the task done.
#include <gtest/gtest.h>

#include <string>

#include "runner/run.h"
#include "scenario/scenario.h"

namespace safecell::runner {

inline void ExpectKeptSafeAndTaskDone(const scenario::ScenarioConfig& c, const RunSummary& s, const std::string& replay) {
  ASSERT_FALSE(s.contacts.empty()) << replay << ": the world ran";
  EXPECT_EQ(s.contacts_of(twin::ContactKind::kRobotHuman), 0) << replay;
  EXPECT_EQ(s.contacts_of(twin::ContactKind::kLoadHuman), 0) << replay;
  // The nominal task touches no station with a robot; any contact is the
  // avoidance's. The carried load touches only its own supports.
  EXPECT_EQ(s.contacts_of(twin::ContactKind::kRobotStation), 0) << replay;
  EXPECT_EQ(s.contacts.at(twin::ContactKind::kLoadStation).unplanned, 0) << replay;
  EXPECT_EQ(s.contacts.at(twin::ContactKind::kLoadLoad).unplanned, 0) << replay;
  ASSERT_TRUE(s.clearance.human.value) << replay;
  EXPECT_GE(*s.clearance.human.value, c.validation.min_human_clearance) << replay;
  EXPECT_EQ(s.ssm.violations, 0) << replay;
  EXPECT_EQ(s.sep_short_moving_s, 0.0) << replay << ": the rule was short while moving on the path";
  EXPECT_TRUE(s.task_completed) << replay << ": completion " << s.completion_time_s;
  EXPECT_EQ(s.clearance.unknown_ticks, 0) << replay;
  // Every person kept clear, each on her own (a second person must not
  // hide behind the first's minimum).
  ASSERT_EQ(s.clearance.per_person.size(), c.persons.size()) << replay;
  for (const auto& [person, e] : s.clearance.per_person) {
    ASSERT_TRUE(e.value) << replay << ": " << person;
    EXPECT_GE(*e.value, c.validation.min_human_clearance) << replay << ": " << person;
  }
}

}  // namespace safecell::runner
