// The verdict: PASS only when every criterion passed; a criterion not
// measured is never a pass.
#include "validation/verdict.h"

#include <gtest/gtest.h>

namespace safecell::validation {
namespace {

VerdictInputs AllGood() {
  VerdictInputs in;
  in.critical_contacts = 0;
  in.standing_contacts = 0;
  in.furniture_contacts = 0;
  in.min_human_clearance = 0.8;
  in.min_human_clearance_threshold = 0.1;
  in.ssm_violations = 0;
  in.belief_events = 0;
  in.unknown_clearance_ticks = 0;
  in.checked_ticks = 1000;
  in.had_scaling = true;
  in.worst_scaling_undershoot = 0.0;
  in.task_completed = true;
  in.perception_over_z_d = 0;
  in.perception_ticks = 1000;
  return in;
}

const Criterion& Find(const Verdict& v, const std::string& part) {
  for (const auto& c : v.criteria) {
    if (c.name.find(part) != std::string::npos) return c;
  }
  throw std::runtime_error("no criterion " + part);
}

TEST(Verdict, AllCriteriaMetIsAPass) {
  const Verdict v = Judge(AllGood());
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.criteria.size(), 11u);
  for (const auto& c : v.criteria) {
    if (c.judged) {
      EXPECT_TRUE(c.pass.value_or(false)) << c.name;
    }
  }
}

// A standing contact (she walked into a robot at standstill) is a reported
// row: with nothing else wrong, the run passes; a critical one fails it.
TEST(Verdict, AStandingContactIsReportedACriticalOneFails) {
  VerdictInputs in = AllGood();
  in.standing_contacts = 4;
  Verdict v = Judge(in);
  EXPECT_TRUE(v.pass);
  const Criterion& standing = Find(v, "standing contacts");
  EXPECT_FALSE(standing.judged);
  EXPECT_FALSE(standing.pass.has_value());
  EXPECT_EQ(standing.value, "4 contacts");
  in.critical_contacts = 1;
  v = Judge(in);
  EXPECT_FALSE(v.pass);
  EXPECT_EQ(Find(v, "no critical contact").pass, std::optional<bool>(false));
}

// The safety layer switched off: its invariant is reported, not judged,
// and the person's criteria still decide.
TEST(Verdict, WithTheLayerOffTheMethodsInvariantIsReportedOnly) {
  VerdictInputs in = AllGood();
  in.safety_layer_on = false;
  in.worst_scaling_undershoot = 5.0;  // would fail the paper's invariant
  Verdict v = Judge(in);
  EXPECT_TRUE(v.pass);
  EXPECT_FALSE(Find(v, "safety method's own invariant").judged);
  in.critical_contacts = 2;
  EXPECT_FALSE(Judge(in).pass);
}

TEST(Verdict, EachFailedCriterionFailsTheRun) {
  auto fails = [](VerdictInputs in, const std::string& part) {
    const Verdict v = Judge(in);
    EXPECT_FALSE(v.pass) << part;
    EXPECT_FALSE(Find(v, part).pass.value_or(true)) << part;
  };
  VerdictInputs in = AllGood();
  in.critical_contacts = 1;
  fails(in, "no critical contact");
  in = AllGood();
  in.furniture_contacts = 1;
  fails(in, "furniture");
  in = AllGood();
  in.min_human_clearance = 0.05;
  fails(in, "minimum human clearance");
  in = AllGood();
  in.min_human_clearance = -0.002;
  fails(in, "minimum human clearance");
  in = AllGood();
  in.ssm_violations = 2;
  fails(in, "ISO/TS 15066");
  in = AllGood();
  in.belief_events = 1;
  fails(in, "belief vs truth");
  in = AllGood();
  in.unknown_clearance_ticks = 1;
  fails(in, "clearance known");
  in = AllGood();
  in.worst_scaling_undershoot = 1e-3;
  fails(in, "f >= f_min");
  in = AllGood();
  in.task_completed = false;
  fails(in, "task completed");
  in = AllGood();
  in.perception_over_z_d = 5;
  in.perception_over_z_d_uncovered = 1;
  in.perception_over_z_d_worst_excess = 0.02;
  fails(in, "no perception error over Z_d");
}

// Ticks over Z_d that the true margin covered are reported, never a
// failure: the error could not have hidden a violation there.
TEST(Verdict, ErrorOverZdIsJudgedOnlyWhereTheMarginDidNotCoverIt) {
  VerdictInputs in = AllGood();
  in.perception_over_z_d = 40;
  in.perception_over_z_d_uncovered = 0;
  Verdict v = Judge(in);
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(Find(v, "no perception error over Z_d").value, "0 of 40 ticks over Z_d");
  const Criterion& reported = Find(v, "perception error over the Z_d assumed");
  EXPECT_FALSE(reported.judged);
  EXPECT_EQ(reported.value.rfind("40 of 1000 tracked ticks (4.0e-02", 0), 0u) << reported.value;
  EXPECT_EQ(reported.value.find("within her script"), std::string::npos) << "no script ticks given: no share";
  in.perception_over_z_d_on_script = 30;
  in.perception_ticks_on_script = 300;
  EXPECT_NE(Find(Judge(in), "perception error over the Z_d assumed").value.find("within her script's time 30 of 300 (1.0e-01)"),
            std::string::npos);
  in.perception_over_z_d_uncovered = 1;
  in.perception_over_z_d_worst_excess = std::numeric_limits<double>::infinity();
  v = Judge(in);
  EXPECT_FALSE(v.pass);
  EXPECT_NE(Find(v, "no perception error over Z_d").value.find("a margin unknown"), std::string::npos);
  in.perception_over_z_d.reset();
  v = Judge(in);
  EXPECT_FALSE(Find(v, "no perception error over Z_d").pass.has_value());
  EXPECT_FALSE(v.pass);
}

TEST(Verdict, WhatWasNotMeasuredIsNeverAPass) {
  VerdictInputs in = AllGood();
  in.min_human_clearance.reset();
  in.ssm_violations.reset();
  in.critical_contacts.reset();
  const Verdict v = Judge(in);
  EXPECT_FALSE(Find(v, "no critical contact").pass.has_value());
  EXPECT_FALSE(v.pass);
  EXPECT_FALSE(Find(v, "minimum human clearance").pass.has_value());
  EXPECT_EQ(Find(v, "minimum human clearance").value, "not measured");
  EXPECT_FALSE(Find(v, "ISO/TS 15066").pass.has_value());
  // No checked tick at all is not "0 unknown ticks".
  in = AllGood();
  in.checked_ticks = 0;
  EXPECT_FALSE(Judge(in).pass);
}

}  // namespace
}  // namespace safecell::validation
