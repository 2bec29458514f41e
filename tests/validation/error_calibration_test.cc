// The calibration's histogram of error over sigma: exact counts at bin
// edges, the inflation at an exceedance against a sorted sample, the merge,
// the file round trip, the per-cell map, and the bootstrap's bound.
#include "validation/error_calibration.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace safecell::validation {
namespace {

FloorGrid Grid() { return FloorGrid::Centred(Eigen::Vector2d(4.0, 2.0), 0.5); }

// |N(0, I_3)| / sqrt(3): the ratio of a consistent 3-D estimate (sigma^2 = trace P).
std::vector<double> ConsistentRatios(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> r(static_cast<size_t>(n));
  for (double& x : r) {
    const Eigen::Vector3d e(g(rng), g(rng), g(rng));
    x = e.norm() / std::sqrt(3.0);
  }
  return r;
}

TEST(FloorGrid, CentredCellsCoverTheFloorAndNameTheirCentres) {
  const FloorGrid g = Grid();
  EXPECT_EQ(g.nx, 8);
  EXPECT_EQ(g.ny, 4);
  EXPECT_EQ(g.CellOf(Eigen::Vector2d(-1.99, -0.99)), 0);
  EXPECT_EQ(g.CellOf(Eigen::Vector2d(1.99, 0.99)), 31);
  EXPECT_EQ(g.CellOf(Eigen::Vector2d(2.01, 0.0)), -1);
  EXPECT_EQ(g.CellOf(Eigen::Vector2d(std::nan(""), 0.0)), -1);
  for (int c = 0; c < g.nx * g.ny; ++c) EXPECT_EQ(g.CellOf(g.Centre(c)), c);
}

TEST(ErrorRatioHistogram, CountsAboveABinEdgeExactlyAndKeepsTheTailBeyondTwenty) {
  ErrorRatioHistogram h(Grid());
  const Eigen::Vector2d p(0.1, 0.1);
  for (double r : {0.5, 1.005, 2.999, 3.001, 3.5, 25.0, 40.0}) h.Add(r * 0.02, 0.02, p);
  h.Add(0.1, 0.0, p);                            // no covariance: not a tracked tick
  h.Add(0.1, std::numeric_limits<double>::infinity(), p);
  EXPECT_EQ(h.ticks(), 7);
  EXPECT_EQ(h.untracked(), 2);
  EXPECT_EQ(h.Above(3.0), 4);  // 3.001, 3.5, 25, 40
  EXPECT_EQ(h.Above(1.0), 6);
  EXPECT_EQ(h.Above(30.0), 1);
  EXPECT_DOUBLE_EQ(h.max_ratio(), 40.0);
  // At most 1 of 7 above: k is the second largest (25), kept exactly.
  EXPECT_DOUBLE_EQ(h.Inflation(1.0 / 7.0), 25.0);
  // At most 2 above: the edge just over 3.5; at most 3: just over 3.001.
  EXPECT_NEAR(h.Inflation(2.0 / 7.0), 3.51, 1e-12);
  EXPECT_NEAR(h.Inflation(3.0 / 7.0), 3.01, 1e-12);
  EXPECT_EQ(h.Above(h.Inflation(2.0 / 7.0)), 2);
  EXPECT_EQ(h.Above(h.Inflation(3.0 / 7.0)), 3);
  EXPECT_DOUBLE_EQ(h.Inflation(1.0), 0.0);
  EXPECT_EQ(h.CellTicks(h.grid().CellOf(p)), 7);
  EXPECT_EQ(h.CellAbove(h.grid().CellOf(p), 3.0), 4);
}

// Z_d = max(floor, k sigma): a large ratio of a small error is inside the floor.
TEST(ErrorRatioHistogram, WithTheFloorOnlyErrorsBeyondItCount) {
  ErrorRatioHistogram h(Grid(), 0.1);
  const Eigen::Vector2d p = Eigen::Vector2d::Zero();
  h.Add(0.08, 0.01, p);   // r = 8, but 8 cm < 10 cm: covered by the floor
  h.Add(0.375, 0.0625, p);  // r = 6 (exact in binary), beyond the floor
  h.Add(0.50, 0.02, p);   // r = 25, beyond both
  for (int i = 0; i < 7; ++i) h.Add(0.01, 0.02, p);  // r = 0.5
  EXPECT_EQ(h.Above(5.0), 3);
  EXPECT_EQ(h.AboveFloor(5.0), 2);
  EXPECT_EQ(h.AboveFloor(7.0), 1);
  // At most 1 in 10 over: the ratio alone needs k just over 8, with the floor just over 6.
  EXPECT_NEAR(h.Inflation(0.1), 8.01, 1e-12);
  EXPECT_NEAR(h.InflationOverFloor(0.1), 6.01, 1e-12);
  EXPECT_DOUBLE_EQ(h.InflationOverFloor(0.0), 25.0) << "the largest, kept exactly: nothing above it";
  const ErrorRatioHistogram back = ErrorRatioHistogram::FromJson(h.ToJson(), "f.json");
  EXPECT_DOUBLE_EQ(back.floor(), 0.1);
  EXPECT_EQ(back.floor_bins(), h.floor_bins());
  EXPECT_EQ(back.floor_beyond(), h.floor_beyond());
  ErrorRatioHistogram other(Grid(), 0.2);
  EXPECT_THROW(h.Merge(other), std::invalid_argument);
}

TEST(ErrorRatioHistogram, TheInflationMatchesTheSortedSampleToOneBin) {
  const std::vector<double> r = ConsistentRatios(200000, 7);
  ErrorRatioHistogram h(Grid());
  for (double x : r) h.Add(x, 1.0, Eigen::Vector2d::Zero());
  std::vector<double> sorted = r;
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  for (double fraction : {1e-1, 1e-2, 1e-3, 1e-4}) {
    const double k = h.Inflation(fraction);
    const long allowed = static_cast<long>(std::floor(fraction * r.size() + 1e-9));
    // The exact answer lies in (sorted[allowed], sorted[allowed] + bin].
    EXPECT_GE(k, sorted[static_cast<size_t>(allowed)]) << fraction;
    EXPECT_LE(k, sorted[static_cast<size_t>(allowed)] + ErrorRatioHistogram::kBin + 1e-12) << fraction;
    EXPECT_LE(h.Above(k), allowed) << fraction;
  }
  // A consistent estimate: 3 sigma of the 3-D RMS leaves P(chi2_3 > 27) = 5.9e-6 of the ticks.
  EXPECT_LE(h.Above(3.0), 10);
  EXPECT_NEAR(h.Quantile(0.5), std::sqrt(2.366 / 3.0), 0.02);  // the median of chi2_3 is 2.366
}

TEST(ErrorRatioHistogram, MergedEqualsAddedTogetherAndTheFileRoundTrips) {
  const std::vector<double> a = ConsistentRatios(5000, 1), b = ConsistentRatios(7000, 2);
  ErrorRatioHistogram ha(Grid()), hb(Grid()), all(Grid());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(-2.5, 2.5), y(-1.2, 1.2);
  auto add = [&](ErrorRatioHistogram* h, double r) {
    const Eigen::Vector2d p(x(rng), y(rng));
    h->Add(r * 0.03, 0.03, p);
    all.Add(r * 0.03, 0.03, p);
  };
  for (double r : a) add(&ha, r);
  for (double r : b) add(&hb, 2.5 * r);  // a wider second walk (its tail near 10)
  ha.Add(0.03 * 22.0, 0.03, Eigen::Vector2d::Zero());
  all.Add(0.03 * 22.0, 0.03, Eigen::Vector2d::Zero());
  ha.Merge(hb);
  EXPECT_EQ(ha.ticks(), all.ticks());
  EXPECT_EQ(ha.bins(), all.bins());
  EXPECT_DOUBLE_EQ(ha.Inflation(1e-3), all.Inflation(1e-3));
  for (int c = 0; c < all.grid().nx * all.grid().ny; ++c) {
    EXPECT_EQ(ha.CellTicks(c), all.CellTicks(c));
    EXPECT_EQ(ha.CellAbove(c, 2.0), all.CellAbove(c, 2.0));
  }
  const ErrorRatioHistogram back = ErrorRatioHistogram::FromJson(ha.ToJson(), "test.json");
  EXPECT_EQ(back.ticks(), ha.ticks());
  EXPECT_EQ(back.bins(), ha.bins());
  EXPECT_EQ(back.beyond(), ha.beyond());
  EXPECT_DOUBLE_EQ(back.max_ratio(), ha.max_ratio());
  EXPECT_DOUBLE_EQ(back.Inflation(1e-4), ha.Inflation(1e-4));
  for (int c = 0; c < all.grid().nx * all.grid().ny; ++c) EXPECT_EQ(back.CellTicks(c), ha.CellTicks(c));
  ErrorRatioHistogram other(FloorGrid::Centred(Eigen::Vector2d(4.0, 4.0), 0.5));
  EXPECT_THROW(ha.Merge(other), std::invalid_argument);
}

TEST(ErrorRatioHistogram, AFileThatIsNotOneNamesItselfAndTheField) {
  const auto expect_error = [](const std::string& text, const std::string& field) {
    try {
      ErrorRatioHistogram::FromJson(text, "runs/0001/error_over_sigma.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const CalibrationInputError& e) {
      EXPECT_NE(std::string(e.what()).find("runs/0001/error_over_sigma.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_error("{", "whole file");
  expect_error("{\"format\": \"other\"}", "format");
  ErrorRatioHistogram h(Grid());
  h.Add(0.01, 0.02, Eigen::Vector2d::Zero());
  std::string text = h.ToJson();
  const std::string ticks = "\"ticks\":1";
  ASSERT_NE(text.find(ticks), std::string::npos);
  text.replace(text.find(ticks), ticks.size(), "\"ticks\":2");
  expect_error(text, "ticks");
}

TEST(BootstrapInflation, BoundsThePointEstimateFromAboveAndIsSeeded) {
  // Walks of different quality: the bound at 95 % is at least the pooled estimate.
  std::vector<ErrorRatioHistogram> walks;
  ErrorRatioHistogram pooled(Grid());
  for (int w = 0; w < 40; ++w) {
    ErrorRatioHistogram h(Grid());
    const double scale = 1.0 + 0.05 * (w % 7);
    for (double r : ConsistentRatios(3000, 100 + static_cast<std::uint64_t>(w))) h.Add(scale * r, 1.0, Eigen::Vector2d::Zero());
    pooled.Merge(h);
    walks.push_back(h);
  }
  const double k = pooled.Inflation(1e-3);
  const double k95 = BootstrapInflation(walks, 1e-3, 0.95, 200, 9);
  const double k05 = BootstrapInflation(walks, 1e-3, 0.05, 200, 9);
  EXPECT_GE(k95, k);
  EXPECT_LE(k05, k);
  EXPECT_LT(k95 - k05, 0.5 * k);  // 40 walks pin it to well within a factor
  EXPECT_DOUBLE_EQ(k95, BootstrapInflation(walks, 1e-3, 0.95, 200, 9));
}

}  // namespace
}  // namespace safecell::validation
