#pragma once
// Where along its path the shield's formation may be off it. The shield's
// offset is e = w(s) dp with |dp| <= max_offset and w(s) in [0, 1]: w is 0
// wherever the path does not move the load in plan (its dwells, the lifts
// and lowerings at the stations), so every grasp and release happens on the
// path, and 1 elsewhere, with |dw/ds| <= slope / max_offset between: the
// offset merges back as the formation nears a station, at most `slope`
// metres per unit s (the shield verifies that motion like any other, and
// keeps the offset formation off the obstacles itself).
//
// w is piecewise linear between samples every `step` of s; a sample is 0
// when a still stretch meets its neighbourhood, so w is 0 over every still
// stretch, not only at the samples.

#include <vector>

#include "control/load_transport_path.h"

namespace safecell::control {

class EvasionRoom {
 public:
  EvasionRoom() = default;  // no room anywhere: w = 0
  EvasionRoom(const LoadTransportPath& path, double max_offset, double slope);

  // w(s) in [0, 1], and its slope dw/ds (the left one at a sample).
  double W(double s) const;
  double dW(double s) const;
  // The bound on |dw/ds|.
  double slope() const { return slope_; }
  double max_offset() const { return max_offset_; }

 private:
  double step_ = 0.02;
  double max_offset_ = 0.0;
  double slope_ = 0.0;  // 1/s
  std::vector<double> w_;
};

}  // namespace safecell::control
