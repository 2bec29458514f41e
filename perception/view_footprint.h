#pragma once
// Whether a blob is the whole vest: the vest's full image footprint, as the
// track's predicted chest point and the camera make it, against the pixels
// that passed the colour test. A blob cut by the image border, the search
// window, a station's corner or an arm in front is smaller than the
// footprint, and its centroid is not the chest's image: a sliver of vest at
// the image's edge sits up to the footprint's radius from it. The offset's
// std per image axis, bias_px, grows with the share of the footprint lost (CentroidBias)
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
// (px): R (fraction + per_loss (1 - fill)) along u (the image's rows: across
// her body) and R (fraction_v + per_loss_v (1 - fill)) along v (up her body),
// with R the footprint's radius, at least floor_px; a vest cut by the image's
// border at least 0.6 of its overflow on that axis (below). An arm hanging
// in front of one side of the vest, seen obliquely, takes a quarter of it and
// moves the centroid across her body by a fifth to a third of R, for as long
// as she stands so. Fitted (maximum likelihood) on 34,700 views of seven
// random walks through the paper cell against the true chest pixel: u
// 0.036 + 0.54 (1 - fill), v 0.030 + 0.13 (1 - fill); the detector's own
// centroid noise, frame to frame while she stands, is 0.008-0.022 px
// (WatcherParams::detection_sigma_px). Held out, the shipped scenarios'
// views: RMS error over std 0.76-1.24 across her body. Up her body the
// walks' arms move the centroid little, but a horizontal occluder (a link,
// the carried load passing in front of a camera) cuts the vest from below
// or above and moves it up her body as far as an arm does across: 4.1 px
// (0.6 R) at fill 0.37 in a walk whose estimate that left 16 cm off at 6.7
// sigma under the fitted 0.13. So v grows with the share lost as u does.
struct CentroidBias {
  double fraction = 0.036;    // of R, a whole vest, along u
  double per_loss = 0.54;     // of R, per share of the footprint lost, along u
  double floor_px = 0.0;
  double fraction_v = 0.030;  // the same along v
  double per_loss_v = 0.54;
  // The std (u, v) for a footprint of radius R px of which the blob covers `fill`.
  Eigen::Vector2d Std(double radius_px, double fill) const {
    const double loss = 1.0 - fill;
    return {std::max(floor_px, radius_px * (fraction + per_loss * loss)),
            std::max(floor_px, radius_px * (fraction_v + per_loss_v * loss))};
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
  Eigen::Vector2d bias_px = Eigen::Vector2d::Zero();  // the blob centroid's offset from the chest pixel: its std along u, v (CentroidBias)
};

// `semi_axes`: the vest's ellipsoid (forward, sideways, up), m.
ViewFootprint PredictFootprint(const CameraModel& camera, const Eigen::Vector3d& p_chest_W,
                               const Eigen::Vector3d& semi_axes, const VestDetection& blob,
                               const CentroidBias& bias = {});

}  // namespace safecell::perception
