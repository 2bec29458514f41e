#pragma once
// `safecell calibrate SCENARIO --walks K --out DIR`: the watchers' sensing
// uncertainty characterised (ISO/TS 15066's Z_d), not assumed. K seeded
// random walks of the scenario's person (its operator.random_walk, the seed
// varied) run with the watchers as a sweep in DIR/walks/ (resumable: the
// same command goes on where it stopped); each run bins its error over
// sigma (validation/error_calibration.h); the bins add up to
//   DIR/error_over_sigma.csv  the distribution of r = |error| / sqrt(trace P):
//                             per 0.01 bin, its ticks and the share above it
//   DIR/floor_map.csv         per 0.5 m floor cell: tracked ticks, ticks over
//                             k_map sigma (k rounded up to the cells' 0.1
//                             bins; sigma alone, without Z_d's floor),
//                             the 99th percentile of r
//   DIR/floor_map.png         the same, drawn (ticks; the share over k_map)
//   DIR/calibration.json      k_point: the least inflation with at most
//                             --target (1e-4) of tracked ticks over Z_d =
//                             max(floor, k sigma), the floor the scenario's
//                             validation.ssm.position_uncertainty (and
//                             k_sigma_only, for k sigma without it); k, the
//                             one a scenario takes: k_point's 95 % upper
//                             bound over walks (bootstrap); the
//                             quantiles, the declared k's exceedance, the
//                             cell's fingerprint (written last: the
//                             calibration is complete when it exists)
// A scenario takes its Z_d from it with
//   perception: {z_d: {calibration: DIR/calibration.json}}
// (scenario/perception_section.cc checks the fingerprint: the same cameras,
// perception settings and cell layout).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace safecell::sweep {

struct CalibrateSpec {
  std::string scenario;
  std::vector<std::string> sets;  // --set PATH=VALUE
  int walks = 100;
  std::uint64_t seed = 1;         // the walks' draw (and the bootstrap's)
  int jobs = 0;                   // threads (0: every core)
  std::string out_dir;
  double target = 1e-4;           // the share of tracked ticks k may leave over
  std::optional<double> duration;
  bool progress = true;
};

struct CalibrationFigures {
  long walks = 0, tracked_ticks = 0;
  double k = 0.0;                      // adopted: the 95 % bound over walks (bootstrap) of the inflation at the target
  double k_point = 0.0;                // the inflation at the target over the pooled ticks (with the floor)
  long ticks_over_k_point = 0;
  double k_sigma_only = 0.0;           // ... for k sigma without the floor
  double z_d_floor = 0.0;              // m, Z_d's floor (validation.ssm.position_uncertainty)
  long ticks_over_k = 0;
  int walks_over_k = 0;                // walks with a tick over k
  double declared_k = 3.0;             // the scenario's validation.ssm.uncertainty_sigmas
  double exceedance_at_declared = 0.0; // share of ticks over Z_d with the declared k
  double exceedance_at_declared_sigma_only = 0.0;  // ... over the declared k sigma alone
  double gaussian_exceedance_at_k = 0.0;  // P(chi2_3 > 3 k^2): a consistent 3-D estimate's
  double median = 0.0, q99 = 0.0, q999 = 0.0, q9999 = 0.0, max = 0.0;
  std::vector<std::string> written;
};

// Runs the calibration (throws SweepError on a wrong request, e.g. a
// scenario without operator.random_walk); `status` is the sweep's (1 when a
// walk failed: then nothing but the walks is written).
CalibrationFigures RunCalibration(const CalibrateSpec& spec, int* status);

// P(chi2_3 > x): the share of a consistent 3-D estimate's ticks with
// |e|^2 / (trace P / 3) > x.
double ChiSquare3Survival(double x);

}  // namespace safecell::sweep
