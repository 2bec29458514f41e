#pragma once
// Whether a blob is the whole vest: the vest's full image footprint, as the
// track's predicted chest point and the camera make it, against the pixels
// that passed the colour test. A blob cut by the image border, the search
// window, a station's corner or an arm in front is smaller than the
// footprint, and its centroid is not the chest's image: a sliver of vest at
// the image's edge sits up to the footprint's radius from it. The offset's
// std per image axis, bias_px, grows across her body with the share of the
// footprint's area lost and up it with the share of its height lost
// (CentroidBias), and widens the view's measurement noise (the fusion's covariance then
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

// The share of the smallest footprint's height a whole vest's blob spans
// (its bounding box; measured on the paper cell's views: median 0.97-1.0,
// the shaded rim again).
inline constexpr double kWholeHeight = 0.97;

// The blob centroid's offset from the chest pixel, as a std per image axis
// (px), with R the footprint's radius, at least floor_px:
//  - along u (the image's rows: across her body) R (fraction + per_loss
//    (1 - fill)): an arm hanging in front of one side of the vest, seen
//    obliquely, takes a quarter of it and moves the centroid across her body
//    by a fifth to a third of R, for as long as she stands so. Fitted
//    (maximum likelihood) on 34,700 views of seven random walks through the
//    paper cell against the true chest pixel: 0.036 + 0.54 (1 - fill); held
//    out on eight more walks (43,600 views), RMS offset over std 0.96.
//  - along v (up her body) R fraction_v + per_loss_v R (1 - fill) +
//    per_height_loss_v (kWholeHeight - height_fill) H, with H the smallest
//    footprint's half height (px) and height_fill the blob's box height over
//    that footprint's: an arm takes area but leaves the vest's height, so the
//    share of area lost says little up her body (the per-axis offsets of
//    121,000 views: at fill 0.4-0.85 the v offset is 0.03-0.06 R, where the
//    area's slope gave 0.16-0.37 R); a horizontal occluder (a link, the carried
//    load passing in front of a camera) cuts the vest from below or above and
//    takes its height: the centroid moves by half the height lost, as for a
//    rectangle cut on one side (per_height_loss_v = 1; 0.46 R measured at
//    height_fill 0.48). Fitted with that slope on the eight walks: fraction_v
//    0.038, per_loss_v 0 (the fit's -0.013); held out on the 12 shipped
//    scenarios' 77,000 views, RMS offset over std 0.95 (0.56-1.19 by height
//    fill), 0.014 % beyond 3 std.
// A vest cut by the image's border: at least 0.6 of its overflow on that
// axis (below).
struct CentroidBias {
  double fraction = 0.036;    // of R, a whole vest, along u
  double per_loss = 0.54;     // of R, per share of the footprint lost, along u
  double floor_px = 0.0;
  double fraction_v = 0.038;  // of R, along v
  double per_loss_v = 0.0;    // of R, per share of the footprint lost, along v
  double per_height_loss_v = 1.0;  // of H, per share of the footprint's height missing, along v
  // The std (u, v) for a footprint of radius R px of which the blob covers
  // `fill` of the area and `height_fill` of the smallest footprint's height
  // 2 H (H = half_height_px).
  Eigen::Vector2d Std(double radius_px, double fill, double height_fill, double half_height_px) const {
    const double loss = 1.0 - fill;
    const double height_loss = std::max(0.0, kWholeHeight - height_fill);
    return {std::max(floor_px, radius_px * (fraction + per_loss * loss)),
            std::max(floor_px, radius_px * (fraction_v + per_loss_v * loss) + per_height_loss_v * height_loss * half_height_px)};
  }
};

struct ViewFootprint {
  bool in_front = false;          // the predicted point is in front of the camera
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // the predicted chest pixel
  double expected_area_px = 0.0;  // the smallest full footprint, px^2
  double radius_px = 0.0;         // the largest semi-axis, px
  double fill = 0.0;              // blob area / expected area, in [0, 1]
  double half_height_px = 0.0;    // the smallest footprint's half height, px
  double height_fill = 0.0;       // the blob's box height over 2 half_height_px (>= 0)
  bool cut_by_border = false;     // the largest footprint reaches beyond the image
  bool partial = false;           // less than a whole vest's fill, or cut by the border
  Eigen::Vector2d bias_px = Eigen::Vector2d::Zero();  // the blob centroid's offset from the chest pixel: its std along u, v (CentroidBias)
};

// `semi_axes`: the vest's ellipsoid (forward, sideways, up), m.
ViewFootprint PredictFootprint(const CameraModel& camera, const Eigen::Vector3d& p_chest_W,
                               const Eigen::Vector3d& semi_axes, const VestDetection& blob,
                               const CentroidBias& bias = {});

}  // namespace safecell::perception
