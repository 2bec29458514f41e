// operator.random_walk (scenario/random_walk.h): the same seed draws the
// same walk and different seeds different ones; every leg keeps its
// clearance from every solid, over its whole length; the draws honour
// their ranges; she leaves at the exit; and what cannot be drawn or is
// written wrong is refused with the field and the fix.
#include "scenario/random_walk.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scenario/scenario.h"
#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

std::string Walk() { return testing::ReadFile(testing::SourcePath("scenarios/random_walk.yaml")); }

ScenarioConfig Load(const std::string& yaml) {
  return LoadScenarioFromString(yaml, "walk.yaml", testing::SourcePath("scenarios"));
}

double DistanceToBox(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double half) {
  return ((p - c).cwiseAbs() - Eigen::Vector2d(half, half)).cwiseMax(0.0).norm();
}

TEST(RandomWalk, EveryLegKeepsClearOfTheStationsAndTheDrawsHonourTheirRanges) {
  for (const int seed : {1, 2, 3, 50, 777, 123456}) {
    const ScenarioConfig c = Load(testing::Replace(Walk(), "seed: 11", "seed: " + std::to_string(seed)));
    const auto& script = c.persons.at(0).script;
    ASSERT_GE(script.actions.size(), 1u + 2u * 6u + 1u) << seed;  // wait, 6 x (leg, pause), exit
    ASSERT_EQ(script.actions.front().kind, twin::OperatorAction::Kind::kPause);
    EXPECT_GE(script.actions.front().duration, 0.0);
    EXPECT_LE(script.actions.front().duration, 20.0);
    Eigen::Vector2d here = script.start;
    int legs = 0;
    for (const auto& a : script.actions) {
      if (a.kind == twin::OperatorAction::Kind::kPause) {
        EXPECT_GE(a.duration, 0.0);
        EXPECT_LE(a.duration, 20.0);
        continue;
      }
      ++legs;
      EXPECT_GE(a.speed, 0.8) << seed;
      EXPECT_LE(a.speed, 2.0) << seed;
      // The whole leg, every 1 cm, 0.5 m clear of every solid station's 0.7 m top.
      const double length = (a.target - here).norm();
      for (double u = 0.0; u <= length; u += 0.01) {
        const Eigen::Vector2d p = here + (a.target - here) * (length > 0 ? u / length : 0.0);
        for (const auto& st : c.stations) {
          if (st.kind != StationConfig::Kind::kPicking && st.kind != StationConfig::Kind::kDepositing) continue;
          ASSERT_GE(DistanceToBox(p, st.position.head<2>(), 0.35), 0.5 - 0.05) << "seed " << seed << " " << st.name;
        }
      }
      here = a.target;
    }
    EXPECT_GE(legs, 7);
    EXPECT_NEAR(here.x(), 7.5, 1e-12);  // she leaves at the exit
    EXPECT_NEAR(here.y(), -5.5, 1e-12);
  }
}

TEST(RandomWalk, TheSameSeedDrawsTheSameWalkAndAnotherSeedAnother) {
  const auto a = Load(Walk()).persons.at(0).script.actions;
  const auto b = Load(Walk()).persons.at(0).script.actions;
  const auto other = Load(testing::Replace(Walk(), "seed: 11", "seed: 12")).persons.at(0).script.actions;
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].target, b[k].target);
    EXPECT_EQ(a[k].speed, b[k].speed);
    EXPECT_EQ(a[k].duration, b[k].duration);
  }
  EXPECT_NE(a[1].target, other[1].target);
}

TEST(RandomWalk, WhatCannotBeDrawnOrIsWrittenWrongIsRefusedWithTheFix) {
  auto problem = [](const std::string& yaml) {
    try {
      Load(yaml);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // Too much clearance for the area: names the leg and the fields to change.
  std::string p = problem(testing::Replace(Walk(), "clearance: 0.5 ", "clearance: 20.0"));
  EXPECT_NE(p.find("operator.random_walk"), std::string::npos) << p;
  EXPECT_NE(p.find("clearance"), std::string::npos) << p;
  // A range upside down.
  p = problem(testing::Replace(Walk(), "speed: [0.8, 2.0]", "speed: [2.0, 0.8]"));
  EXPECT_NE(p.find("operator.random_walk.speed"), std::string::npos) << p;
  // An empty area.
  p = problem(testing::Replace(Walk(), "area_max: [5.0, 4.0]", "area_max: [-6.0, 4.0]"));
  EXPECT_NE(p.find("operator.random_walk.area_max"), std::string::npos) << p;
  // A script and a random walk at once.
  p = problem(testing::Replace(Walk(), "  script: ~\n", "  script: [{pause: 1.0}]\n"));
  EXPECT_NE(p.find("not both"), std::string::npos) << p;
  // A negative seed.
  p = problem(testing::Replace(Walk(), "seed: 11", "seed: -3"));
  EXPECT_NE(p.find("operator.random_walk.seed"), std::string::npos) << p;
}

}  // namespace
}  // namespace safecell::scenario
