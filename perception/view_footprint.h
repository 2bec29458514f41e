#pragma once
// Whether a blob is the whole vest: the vest's full image footprint, as the
// track's predicted chest point and the camera make it, against the pixels
// that passed the colour test. A blob cut by the image border, the search
// window, a station's corner or an arm in front is smaller than the
// footprint, and its centroid is not the chest's image: a sliver of vest at
// the image's edge sits up to the footprint's radius from it. The offset's
// std, bias_px, grows with the share of the footprint lost (CentroidBias)
// and widens the view's measurement noise (the fusion's covariance then
// covers it); a view with too little of the vest left is not used at all.
//
// The footprint: the vest's ellipsoid (semi-axes a forward, b sideways, c
// up; her heading unknown) seen from the camera at the predicted point:
// horizontally at most max(a, b) and at least min(a, b) wide (half), and
// vertically sqrt(c^2 cos^2 e + h^2 sin^2 e) with e the ray's elevation
// (a camera looking down sees the ellipsoid's top). The smallest footprint
// sets the expected area, the largest the radius and the box.

#include <Eigen/Core>
#include <algorithm>

#include "perception/camera_model.h"
#include "perception/vest_detector.h"

namespace safecell::perception {

// The share of the smallest footprint a whole vest's blob covers at least
// (measured on the paper cell's views, 0.7-1.0; its shaded rim falls below
// the detector's r_min).
inline constexpr double kWholeFill = 0.7;

// The blob centroid's offset from the chest pixel, as a std per image axis
// (px): R (fraction + per_loss (1 - fill)) with R the footprint's radius, at
// least floor_px; a vest cut by the image's border at least 0.6 of its
// overflow (below). Measured on the paper cell's views (four random walks of
// 160 s with the watchers, 17,000 views; the offset's RMS per axis against
// the true chest pixel, binned by fill): 0.030 R whole (the detector's noise
// included), 0.057 R at fill 0.9, 0.10 at 0.8, 0.14 at 0.7, 0.20 at 0.6,
// 0.21 at 0.5, 0.31 at 0.3, 0.35 at 0.2. An arm hanging in front of one side
// of the vest, seen obliquely, takes a quarter of it and moves the centroid
// by a fifth of R, for as long as she stands so.
struct CentroidBias {
  double fraction = 0.045;  // of R, a whole vest
  double per_loss = 0.42;   // of R, per share of the footprint lost
  double floor_px = 0.0;
  // The std for a footprint of radius R px of which the blob covers `fill`.
  double Std(double radius_px, double fill) const {
    return std::max(floor_px, radius_px * (fraction + per_loss * (1.0 - fill)));
  }
};

struct ViewFootprint {
  bool in_front = false;          // the predicted point is in front of the camera
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // the predicted chest pixel
  double expected_area_px = 0.0;  // the smallest full footprint, px^2
  double radius_px = 0.0;         // the largest semi-axis, px
  double fill = 0.0;              // blob area / expected area, in [0, 1]
  bool cut_by_border = false;     // the largest footprint reaches beyond the image
  bool partial = false;           // less than a whole vest's fill, or cut by the border
  double bias_px = 0.0;           // the blob centroid's offset from the chest pixel: its std per axis (CentroidBias)
};

// `semi_axes`: the vest's ellipsoid (forward, sideways, up), m.
ViewFootprint PredictFootprint(const CameraModel& camera, const Eigen::Vector3d& p_chest_W,
                               const Eigen::Vector3d& semi_axes, const VestDetection& blob,
                               const CentroidBias& bias = {});

}  // namespace safecell::perception
