#include "validation/error_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <nlohmann/json.hpp>

namespace safecell::validation {

namespace {

constexpr double kEdgeSlack = 1e-9;  // k given as a bin edge (3.0, 0.01 x 300) lands on its own bin

// The smallest bin edge (or kept value) with at most `allowed` of the values above it.
double InflationOf(const std::vector<long>& bins, std::vector<double> beyond, long allowed) {
  if (static_cast<long>(beyond.size()) > allowed) {
    std::sort(beyond.begin(), beyond.end(), std::greater<double>());
    return beyond[static_cast<size_t>(allowed)];
  }
  long above = static_cast<long>(beyond.size());
  double k = ErrorRatioHistogram::kMaxRatio;
  for (int i = ErrorRatioHistogram::kBins - 1; i >= 0; --i) {
    // `above` values lie above edge (i + 1) kBin.
    if (above > allowed) break;
    k = (i + 1) * ErrorRatioHistogram::kBin;
    above += bins[static_cast<size_t>(i)];
    if (above <= allowed) k = i * ErrorRatioHistogram::kBin;
  }
  return k;
}

long Allowed(double fraction, long ticks) {
  return static_cast<long>(std::floor(std::max(0.0, fraction) * static_cast<double>(ticks) + 1e-9));
}

int BinOf(double k, double bin) { return static_cast<int>(std::floor(k / bin + kEdgeSlack)); }

}  // namespace

FloorGrid FloorGrid::Centred(const Eigen::Vector2d& floor_size, double cell) {
  FloorGrid g;
  g.cell = cell;
  g.nx = std::max(1, static_cast<int>(std::ceil(floor_size.x() / cell - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil(floor_size.y() / cell - 1e-9)));
  g.min = -0.5 * Eigen::Vector2d(g.nx * cell, g.ny * cell);
  return g;
}

int FloorGrid::CellOf(const Eigen::Vector2d& p) const {
  if (!p.allFinite() || !(cell > 0.0)) return -1;
  const int i = static_cast<int>(std::floor((p.x() - min.x()) / cell));
  const int j = static_cast<int>(std::floor((p.y() - min.y()) / cell));
  if (i < 0 || j < 0 || i >= nx || j >= ny) return -1;
  return j * nx + i;
}

Eigen::Vector2d FloorGrid::Centre(int c) const {
  return min + cell * Eigen::Vector2d((c % nx) + 0.5, (c / nx) + 0.5);
}

ErrorRatioHistogram::ErrorRatioHistogram(FloorGrid grid, double floor)
    : grid_(grid), floor_(floor), cells_(static_cast<size_t>(std::max(0, grid.nx * grid.ny)) * kCellBins, 0) {}

void ErrorRatioHistogram::Add(double error, double sigma, const Eigen::Vector2d& p_W) {
  if (!(sigma > 0.0) || !std::isfinite(sigma) || !std::isfinite(error)) {
    ++untracked_;
    return;
  }
  const double r = std::abs(error) / sigma;
  ++ticks_;
  max_ = std::max(max_, r);
  const bool over_floor = std::abs(error) > floor_;
  if (r >= kMaxRatio) {
    beyond_.push_back(r);
    if (over_floor) floor_beyond_.push_back(r);
  } else {
    const size_t b = static_cast<size_t>(std::min(kBins - 1, static_cast<int>(r / kBin)));
    ++bins_[b];
    if (over_floor) ++floor_bins_[b];
  }
  const int c = grid_.CellOf(p_W);
  if (c >= 0) {
    const int b = std::min(kCellBins - 1, static_cast<int>(r / kCellBin));
    ++cells_[static_cast<size_t>(c) * kCellBins + static_cast<size_t>(b)];
  }
}

void ErrorRatioHistogram::Merge(const ErrorRatioHistogram& o) {
  if (!(o.grid_ == grid_)) throw std::invalid_argument("ErrorRatioHistogram::Merge: the floor grids differ");
  if (o.floor_ != floor_) throw std::invalid_argument("ErrorRatioHistogram::Merge: the Z_d floors differ");
  for (size_t i = 0; i < floor_bins_.size(); ++i) floor_bins_[i] += o.floor_bins_[i];
  floor_beyond_.insert(floor_beyond_.end(), o.floor_beyond_.begin(), o.floor_beyond_.end());
  ticks_ += o.ticks_;
  untracked_ += o.untracked_;
  max_ = std::max(max_, o.max_);
  for (size_t i = 0; i < bins_.size(); ++i) bins_[i] += o.bins_[i];
  beyond_.insert(beyond_.end(), o.beyond_.begin(), o.beyond_.end());
  for (size_t i = 0; i < cells_.size(); ++i) cells_[i] += o.cells_[i];
}

namespace {

long AboveOf(const std::vector<long>& bins, const std::vector<double>& beyond, double k) {
  if (k >= ErrorRatioHistogram::kMaxRatio) {
    return static_cast<long>(std::count_if(beyond.begin(), beyond.end(), [k](double r) { return r > k; }));
  }
  long n = static_cast<long>(beyond.size());
  for (int i = std::max(0, BinOf(k, ErrorRatioHistogram::kBin)); i < ErrorRatioHistogram::kBins; ++i) {
    n += bins[static_cast<size_t>(i)];
  }
  return n;
}

}  // namespace

long ErrorRatioHistogram::Above(double k) const { return AboveOf(bins_, beyond_, k); }
long ErrorRatioHistogram::AboveFloor(double k) const { return AboveOf(floor_bins_, floor_beyond_, k); }

double ErrorRatioHistogram::Inflation(double fraction) const {
  if (ticks_ == 0) return 0.0;
  return InflationOf(bins_, beyond_, Allowed(fraction, ticks_));
}

double ErrorRatioHistogram::InflationOverFloor(double fraction) const {
  if (ticks_ == 0) return 0.0;
  return InflationOf(floor_bins_, floor_beyond_, Allowed(fraction, ticks_));
}

double ErrorRatioHistogram::Quantile(double q) const {
  if (ticks_ == 0) return std::numeric_limits<double>::quiet_NaN();
  const long target = std::max(1L, static_cast<long>(std::ceil(std::clamp(q, 0.0, 1.0) * ticks_ - 1e-9)));
  long cum = 0;
  for (int i = 0; i < kBins; ++i) {
    cum += bins_[static_cast<size_t>(i)];
    if (cum >= target) return (i + 1) * kBin;
  }
  std::vector<double> b = beyond_;
  std::sort(b.begin(), b.end());
  return b[static_cast<size_t>(std::min<long>(target - cum - 1, static_cast<long>(b.size()) - 1))];
}

long ErrorRatioHistogram::CellTicks(int c) const {
  if (c < 0 || c >= grid_.nx * grid_.ny) return 0;
  long n = 0;
  for (int b = 0; b < kCellBins; ++b) n += cells_[static_cast<size_t>(c) * kCellBins + static_cast<size_t>(b)];
  return n;
}

long ErrorRatioHistogram::CellAbove(int c, double k) const {
  if (c < 0 || c >= grid_.nx * grid_.ny) return 0;
  long n = 0;
  for (int b = std::clamp(BinOf(k, kCellBin), 0, kCellBins - 1); b < kCellBins; ++b) {
    n += cells_[static_cast<size_t>(c) * kCellBins + static_cast<size_t>(b)];
  }
  return n;
}

double ErrorRatioHistogram::CellQuantile(int c, double q) const {
  const long total = CellTicks(c);
  if (total == 0) return std::numeric_limits<double>::quiet_NaN();
  const long target = std::max(1L, static_cast<long>(std::ceil(std::clamp(q, 0.0, 1.0) * total - 1e-9)));
  long cum = 0;
  for (int b = 0; b < kCellBins; ++b) {
    cum += cells_[static_cast<size_t>(c) * kCellBins + static_cast<size_t>(b)];
    if (cum >= target) return b == kCellBins - 1 ? std::numeric_limits<double>::infinity() : (b + 1) * kCellBin;
  }
  return std::numeric_limits<double>::infinity();
}

std::string ErrorRatioHistogram::ToJson() const {
  nlohmann::json j;
  j["format"] = "safecell.error_over_sigma";
  j["version"] = 1;
  j["ratio"] = "|p_est - p_true| / sqrt(trace P), per tracked tick and person";
  j["bin"] = kBin;
  j["ticks"] = ticks_;
  j["untracked"] = untracked_;
  j["max"] = max_;
  // The bins that hold ticks, as [bin, count] pairs.
  auto sparse = [](const std::vector<long>& counts) {
    nlohmann::json out = nlohmann::json::array();
    for (size_t i = 0; i < counts.size(); ++i) {
      if (counts[i] > 0) out.push_back({i, counts[i]});
    }
    return out;
  };
  j["bins"] = sparse(bins_);
  j["beyond"] = beyond_;
  j["floor_m"] = floor_;
  j["over_floor_bins"] = sparse(floor_bins_);
  j["over_floor_beyond"] = floor_beyond_;
  j["grid"] = {{"min", {grid_.min.x(), grid_.min.y()}}, {"cell", grid_.cell}, {"nx", grid_.nx}, {"ny", grid_.ny}};
  j["cell_bin"] = kCellBin;
  nlohmann::json cells = nlohmann::json::array();
  for (size_t i = 0; i < cells_.size(); ++i) {
    if (cells_[i] > 0) cells.push_back({i / kCellBins, i % kCellBins, cells_[i]});
  }
  j["cells"] = cells;
  return j.dump();
}

ErrorRatioHistogram ErrorRatioHistogram::FromJson(const std::string& text, const std::string& where) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw CalibrationInputError(where + ": " + field + ": " + what +
                                " (the file is written by `safecell run` for `safecell calibrate`; rerun the "
                                "calibration into a new folder)");
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    fail("(whole file)", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("format", "") != "safecell.error_over_sigma") {
    fail("format", "must be 'safecell.error_over_sigma'");
  }
  if (j.value("version", 0) != 1) fail("version", "must be 1");
  if (!j.contains("bin") || !j["bin"].is_number() || j["bin"].get<double>() != kBin) fail("bin", "must be 0.01");
  if (!j.contains("cell_bin") || !j["cell_bin"].is_number() || j["cell_bin"].get<double>() != kCellBin)
    fail("cell_bin", "must be 0.1");
  FloorGrid g;
  try {
    const auto& gj = j.at("grid");
    g.min = Eigen::Vector2d(gj.at("min").at(0).get<double>(), gj.at("min").at(1).get<double>());
    g.cell = gj.at("cell").get<double>();
    g.nx = gj.at("nx").get<int>();
    g.ny = gj.at("ny").get<int>();
  } catch (const std::exception&) {
    fail("grid", "needs {min: [x, y], cell, nx, ny}");
  }
  if (!(g.cell > 0.0) || g.nx < 1 || g.ny < 1 || g.nx * static_cast<long>(g.ny) > 1000000) {
    fail("grid", "needs cell > 0 and 1 <= nx, ny (at most 1e6 cells)");
  }
  double floor = 0.0;
  if (!j.contains("floor_m") || !j["floor_m"].is_number() || !((floor = j["floor_m"].get<double>()) >= 0.0)) {
    fail("floor_m", "must be a distance >= 0 (Z_d's floor, m)");
  }
  ErrorRatioHistogram h(g, floor);
  try {
    h.ticks_ = j.at("ticks").get<long>();
    h.untracked_ = j.at("untracked").get<long>();
    h.max_ = j.at("max").get<double>();
    long sum = 0;
    for (const auto& b : j.at("bins")) {
      const int i = b.at(0).get<int>();
      const long n = b.at(1).get<long>();
      if (i < 0 || i >= kBins || n < 0) fail("bins", "an entry [bin, count] is out of range");
      h.bins_[static_cast<size_t>(i)] += n;
      sum += n;
    }
    for (const auto& v : j.at("beyond")) {
      const double r = v.get<double>();
      if (!(r >= kMaxRatio)) fail("beyond", "holds a ratio under 20");
      h.beyond_.push_back(r);
    }
    sum += static_cast<long>(h.beyond_.size());
    if (sum != h.ticks_) fail("ticks", "differs from the bins' total");
    for (const auto& b : j.at("over_floor_bins")) {
      const int i = b.at(0).get<int>();
      const long n = b.at(1).get<long>();
      if (i < 0 || i >= kBins || n < 0 || n > h.bins_[static_cast<size_t>(i)]) {
        fail("over_floor_bins", "an entry [bin, count] is out of range (or above its bin's count)");
      }
      h.floor_bins_[static_cast<size_t>(i)] += n;
    }
    for (const auto& v : j.at("over_floor_beyond")) {
      const double r = v.get<double>();
      if (!(r >= kMaxRatio)) fail("over_floor_beyond", "holds a ratio under 20");
      h.floor_beyond_.push_back(r);
    }
    if (h.floor_beyond_.size() > h.beyond_.size()) fail("over_floor_beyond", "holds more values than beyond");
    for (const auto& c : j.at("cells")) {
      const long cell = c.at(0).get<long>(), bin = c.at(1).get<long>(), n = c.at(2).get<long>();
      if (cell < 0 || cell >= g.nx * static_cast<long>(g.ny) || bin < 0 || bin >= kCellBins || n < 0) {
        fail("cells", "an entry [cell, bin, count] is out of range");
      }
      h.cells_[static_cast<size_t>(cell * kCellBins + bin)] += n;
    }
  } catch (const CalibrationInputError&) {
    throw;
  } catch (const std::exception& e) {
    fail("ticks/untracked/max/bins/beyond/over_floor_bins/over_floor_beyond/cells",
         std::string("missing or of the wrong type (") + e.what() + ")");
  }
  return h;
}

double BootstrapInflation(const std::vector<ErrorRatioHistogram>& walks, double fraction, double q, int resamples,
                          std::uint64_t seed, bool over_floor) {
  if (walks.empty() || resamples < 1) return std::numeric_limits<double>::quiet_NaN();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, walks.size() - 1);
  std::vector<double> k(static_cast<size_t>(resamples));
  std::vector<long> bins(ErrorRatioHistogram::kBins);
  std::vector<double> beyond;
  for (double& ki : k) {
    std::fill(bins.begin(), bins.end(), 0);
    beyond.clear();
    long ticks = 0;
    for (size_t w = 0; w < walks.size(); ++w) {
      const ErrorRatioHistogram& h = walks[pick(rng)];
      const std::vector<long>& hb = over_floor ? h.floor_bins() : h.bins();
      const std::vector<double>& ht = over_floor ? h.floor_beyond() : h.beyond();
      for (size_t i = 0; i < bins.size(); ++i) bins[i] += hb[i];
      beyond.insert(beyond.end(), ht.begin(), ht.end());
      ticks += h.ticks();
    }
    ki = ticks > 0 ? InflationOf(bins, beyond, Allowed(fraction, ticks)) : 0.0;
  }
  std::sort(k.begin(), k.end());
  const size_t i = static_cast<size_t>(std::min<double>(k.size() - 1, std::ceil(q * k.size()) - 1));
  return k[i];
}

}  // namespace safecell::validation
