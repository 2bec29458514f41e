#pragma once
// The watchers' position error in their own uncertainty, for a calibrated
// Z_d (ISO/TS 15066: the sensing system's measurement uncertainty,
// characterised, not assumed; `safecell calibrate`).
//
// Per tracked tick and person, the ratio
//   r = |p_est - p_true| / sqrt(trace P)
// (the 3-D error over the 3-D RMS its covariance P claims): exactly what the
// SSM's Z_d = max(floor, k sqrt(trace P)) is compared with: the fraction of
// ticks with r > k is the fraction a Z_d of k sigma leaves uncovered, and
// that of ticks with r > k and |error| > floor (validation.ssm.
// position_uncertainty) the fraction the Z_d as the SSM computes it does;
// both are kept.
//
// Kept as a histogram: over the whole run in bins of kBin up to kMaxRatio
// (each value beyond kept exactly), and per cell of a floor grid (where she
// was, true position) in bins of kCellBin up to kCellMaxRatio (the last bin
// open). Histograms of runs add (Merge); the inflation at an exceedance is a
// bin's upper edge, so its count above is exact.
// Eigen and nlohmann_json (its file, error_over_sigma.json).

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace safecell::validation {

// A file of ratios cannot be read (names the file and the field).
class CalibrationInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Square cells over the floor, [min, min + n cell).
struct FloorGrid {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  double cell = 0.5;  // m
  int nx = 0, ny = 0;
  static FloorGrid Centred(const Eigen::Vector2d& floor_size, double cell);  // the floor centred on the origin
  int CellOf(const Eigen::Vector2d& p_W) const;  // -1 off the grid
  Eigen::Vector2d Centre(int cell_index) const;
  bool operator==(const FloorGrid& o) const {
    return min == o.min && cell == o.cell && nx == o.nx && ny == o.ny;
  }
};

class ErrorRatioHistogram {
 public:
  static constexpr double kBin = 0.01;
  static constexpr double kMaxRatio = 20.0;
  static constexpr int kBins = 2000;  // kMaxRatio / kBin
  static constexpr double kCellBin = 0.1;
  static constexpr int kCellBins = 100;  // [0, 10) and the last bin open above 9.9

  ErrorRatioHistogram() = default;
  // `floor`: Z_d's floor, m (the ticks whose error exceeds it are binned again).
  explicit ErrorRatioHistogram(FloorGrid grid, double floor = 0.0);

  // One tracked tick of one person: her estimate's error (m), its
  // covariance's sqrt(trace) (m) and her true plan position. A sigma that is
  // not finite and positive is not a tracked tick (counted in untracked()).
  void Add(double error, double sigma, const Eigen::Vector2d& p_W);
  void Merge(const ErrorRatioHistogram& other);  // throws std::invalid_argument on another grid or floor

  long ticks() const { return ticks_; }
  long untracked() const { return untracked_; }
  double max_ratio() const { return max_; }
  // Ticks with r > k, exact when k is a bin edge or beyond kMaxRatio; else
  // those in k's bin are counted above (an upper bound).
  long Above(double k) const;
  // The smallest k at which at most `fraction` of the ticks have r > k: a
  // bin's upper edge, or a value kept beyond kMaxRatio. 0 without ticks.
  double Inflation(double fraction) const;
  // The same with Z_d's floor: at most `fraction` of all ticks with
  // |error| > max(floor, k sigma); AboveFloor(k) counts those.
  double InflationOverFloor(double fraction) const;
  long AboveFloor(double k) const;
  double floor() const { return floor_; }
  // The q-quantile of r (a bin's upper edge: the smallest edge with at least q of the ticks at or below it).
  double Quantile(double q) const;

  // Per floor cell: ticks, and ticks with r above k (k rounded up to the cell's bins).
  const FloorGrid& grid() const { return grid_; }
  long CellTicks(int cell) const;
  long CellAbove(int cell, double k) const;
  double CellQuantile(int cell, double q) const;  // NaN without ticks

  // error_over_sigma.json; FromJson names `where` (the file) in its errors.
  std::string ToJson() const;
  static ErrorRatioHistogram FromJson(const std::string& text, const std::string& where);

  // The bin counts of the whole (for the calibration's distribution table).
  const std::vector<long>& bins() const { return bins_; }
  const std::vector<double>& beyond() const { return beyond_; }
  const std::vector<long>& floor_bins() const { return floor_bins_; }
  const std::vector<double>& floor_beyond() const { return floor_beyond_; }

 private:
  FloorGrid grid_;
  long ticks_ = 0, untracked_ = 0;
  double max_ = 0.0;
  std::vector<long> bins_ = std::vector<long>(kBins, 0);
  std::vector<double> beyond_;  // r >= kMaxRatio, unsorted
  double floor_ = 0.0;
  std::vector<long> floor_bins_ = std::vector<long>(kBins, 0);  // the ticks with |error| > floor_
  std::vector<double> floor_beyond_;
  std::vector<long> cells_;     // (nx ny kCellBins)
};

// The inflation's spread over walks: `resamples` bootstrap draws of the
// histograms (walks drawn with replacement, seeded), the inflation at
// `fraction` of each (over the floor: InflationOverFloor); returns the
// q-quantile of those (e.g. 0.95: an upper 95 % bound). Walks are
// independent; their ticks are not, which is why the walk, not the tick, is
// the unit drawn.
double BootstrapInflation(const std::vector<ErrorRatioHistogram>& walks, double fraction, double q,
                          int resamples, std::uint64_t seed, bool over_floor = false);

}  // namespace safecell::validation
