#pragma once
// Whether a blob is the whole vest: the vest's full image footprint, as the
// track's predicted chest point and the camera make it, against the pixels
// that passed the colour test. A blob cut by the image border, the search
// window, a station's corner or an arm in front is smaller than the
// footprint, and its centroid is not the chest's image: a sliver of vest at
// the image's edge sits up to the footprint's radius from it. The bound on
// that offset, bias_px, widens the view's measurement noise (the fusion's
// covariance then covers it), and a view with too little of the vest left
// is not used at all.
//
// The footprint: the vest's ellipsoid (semi-axes a forward, b sideways, c
// up; her heading unknown) seen from the camera at the predicted point:
// horizontally at most max(a, b) and at least min(a, b) wide (half), and
// vertically sqrt(c^2 cos^2 e + h^2 sin^2 e) with e the ray's elevation
// (a camera looking down sees the ellipsoid's top). The smallest footprint
// sets the expected area, the largest the radius and the box.

#include <Eigen/Core>

#include "perception/camera_model.h"
#include "perception/vest_detector.h"

namespace safecell::perception {

// The share of the smallest footprint a whole vest's blob covers at least
// (measured on the paper cell's views, 0.7-1.0; its shaded rim falls below
// the detector's r_min).
inline constexpr double kWholeFill = 0.7;

struct ViewFootprint {
  bool in_front = false;          // the predicted point is in front of the camera
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // the predicted chest pixel
  double expected_area_px = 0.0;  // the smallest full footprint, px^2
  double radius_px = 0.0;         // the largest semi-axis, px
  double fill = 0.0;              // blob area / expected area, in [0, 1]
  bool cut_by_border = false;     // the largest footprint reaches beyond the image
  double bias_px = 0.0;           // a bound on the blob centroid's offset from the chest pixel (0 for a whole blob)
};

// `semi_axes`: the vest's ellipsoid (forward, sideways, up), m.
ViewFootprint PredictFootprint(const CameraModel& camera, const Eigen::Vector3d& p_chest_W,
                               const Eigen::Vector3d& semi_axes, const VestDetection& blob);

}  // namespace safecell::perception
