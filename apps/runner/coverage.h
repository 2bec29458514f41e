#pragma once
// `safecell coverage`: where the watchers can see a person, before any run.
// Over a grid on the floor, a standing person's chest point (her declared
// stature's chest height) is seen by a watcher when it projects into its
// image (8 px inside the border), nothing static (the floor, the stations, the occluders)
// is in front of it in the watcher's own render of the static cell, and her
// vest covers at least the detector's minimum blob (its frontal area,
// shoulders' width by the chest's height, at that distance). The robots
// and the persons are left out: they move.
// The expected position error there follows from the ray geometry and the
// detection noise: each view constrains the two directions across its ray
// with a std of distance x sigma_px / f, so the information is
// J = sum_i (f_i / (d_i sigma_px))^2 (I - r_i r_i^T); one view adds the
// height prior's (1 / sigma_h^2) e_z e_z^T (the one-view fusion intersects
// the ray with the chest height); the error is sqrt(trace J^-1), the 3D RMS.
// Writes DIR/coverage.png (the floor map: views per point; expected error)
// and DIR/coverage.json (the grid, both fields, and the summary figures),
// as a run folder (run_folder.h): whole, or not at all.

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <cmath>

#include "perception/camera_model.h"
#include "perception/renderer.h"
#include "scenario/scenario.h"

namespace safecell::runner {

struct CoverageRequest {
  std::string out_dir;
  double cell_m = 0.1;             // grid spacing on the floor
  double detection_std_px = 0.5;   // the vest centroid's noise per image axis
  double height_prior_std = 0.05;  // m: the chest height's spread (gait bob, posture)
};

struct CoverageSummary {
  int nx = 0, ny = 0;
  double fraction_none = 0, fraction_one = 0, fraction_two_plus = 0;  // of the floor's grid points
  double error_p50 = 0, error_p95 = 0;  // m, over the points seen by at least one watcher
  // Along the persons' scripted walks (every 0.1 m of them).
  double path_fraction_two_plus = 0, path_error_mean = 0, path_error_max = 0;
  std::vector<std::string> written;
};

// The model on its own (the tool's per-point figures; for tests).
class CoverageModel {
 public:
  CoverageModel(const scenario::ScenarioConfig& config, const CoverageRequest& request);
  struct Point {
    int views = 0;
    double error = std::nan("");  // m, the expected 3D RMS error; NaN when no watcher sees the point
  };
  // At a chest point (x, y, chest height).
  Point At(const Eigen::Vector3d& p_W) const;
  double chest_height() const { return chest_height_; }
  double vest_area() const { return vest_area_; }
  int min_area_px() const { return min_area_px_; }
  const std::vector<perception::CameraModel>& cameras() const { return cameras_; }
  // Each fixed solid's footprint (stations and occluders): the convex hull
  // of its vertices seen from above, world x, y in m.
  const std::vector<std::vector<Eigen::Vector2d>>& footprints() const { return footprints_; }

 private:
  CoverageRequest request_;
  std::vector<perception::CameraModel> cameras_;
  std::vector<perception::RenderedImage> static_scene_;  // per camera: the floor, the stations, the occluders
  std::vector<std::vector<Eigen::Vector2d>> footprints_;
  double chest_height_ = 0.0, vest_area_ = 0.0;
  int min_area_px_ = 0;
};

CoverageSummary WriteCoverage(const scenario::ScenarioConfig& config, const CoverageRequest& request);

}  // namespace safecell::runner
