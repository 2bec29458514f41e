// Two persons in the same vest (tests/scenarios/look_alike_crossing.yaml):
// the watchers tell them apart by association alone. Over the whole run each
// person's track stays hers: no identity switch, and on every row where both
// estimates are valid each is nearer its own person than the other one.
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

TEST(LookAlikes, TwoPersonsInOneVestKeepTheirTracksThroughTwoCrossings) {
  const scenario::ScenarioConfig c =
      scenario::LoadScenario(testing::SourcePath("tests/scenarios/look_alike_crossing.yaml"));
  ASSERT_EQ(c.persons.size(), 2u);
  ASSERT_EQ(c.persons[0].vest, c.persons[1].vest);
  RunOptions opt;
  opt.out_dir = (fs::temp_directory_path() / ("safecell_look_alike_" + std::to_string(getpid()))).string();
  opt.duration = 45.0;  // both crossings (at about 7 s and 18 s) and the walks to the east
  const RunSummary s = RunScenario(c, opt);
  EXPECT_EQ(s.perception.id_swaps, 0);
  EXPECT_EQ(s.perception.track_births, 2);  // one each, none lost and re-born
  const testing::Csv ts = testing::ReadCsv(opt.out_dir + "/timeseries.csv");
  const std::string b = c.persons[1].name;
  long both = 0;
  for (size_t k = 0; k < ts.rows(); ++k) {
    if (ts["operator_valid"][k] != 1.0 || ts[b + "_valid"][k] != 1.0) continue;
    ++both;
    auto d = [&](const std::string& est, const std::string& truth) {
      return std::hypot(ts[est + "_x"][k] - ts[truth + "_true_x"][k], ts[est + "_y"][k] - ts[truth + "_true_y"][k]);
    };
    const double own_a = d("p_o", "p_o"), own_b = d(b, b);
    const double cross_a = std::hypot(ts["p_o_x"][k] - ts[b + "_true_x"][k], ts["p_o_y"][k] - ts[b + "_true_y"][k]);
    const double cross_b = std::hypot(ts[b + "_x"][k] - ts["p_o_true_x"][k], ts[b + "_y"][k] - ts["p_o_true_y"][k]);
    EXPECT_LT(own_a, cross_a) << "t = " << ts["t"][k];
    EXPECT_LT(own_b, cross_b) << "t = " << ts["t"][k];
    EXPECT_LT(own_a, 0.5) << "t = " << ts["t"][k];
    EXPECT_LT(own_b, 0.5) << "t = " << ts["t"][k];
  }
  EXPECT_GT(both, 4000);  // most of the 45 s
  ASSERT_FALSE(s.contacts.empty());
  EXPECT_EQ(s.contacts_of(twin::ContactKind::kRobotHuman), 0);
  fs::remove_all(opt.out_dir);
}

}  // namespace
}  // namespace safecell::runner
