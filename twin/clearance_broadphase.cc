// The backends' shared base, part 3 of 3: the broadphase. Bounding volumes
// posed per body, lower bounds on a pair's distance (spheres, then the
// shapes' support functions), and the group minimum that visits pairs in
// the order of their bounds and stops when no bound can beat the best.

#include "twin/clearance_query_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace safecell::twin::internal {

void BoundingVolume::Pose(const Eigen::Isometry3d& X_WF) {
  center_W = X_WF * center_F;
  R_WF = X_WF.linear();
  aabb_half_W = R_WF.cwiseAbs() * half_F;
}

double SphereLowerBound(const BoundingVolume& a, const BoundingVolume& b) {
  return (a.center_W - b.center_W).norm() - a.radius - b.radius;
}

double TightLowerBound(const BoundingVolume& a, const BoundingVolume& b) {
  const Eigen::Vector3d c = b.center_W - a.center_W;
  const double D = c.norm();
  double lb = D - a.radius - b.radius;
  // The world AABBs: their distance when apart; when they overlap, their
  // largest (negative) gap along an axis, which no overlap of what they
  // enclose can undercut (the signed distance is the largest gap over all
  // directions, and the boxes' gap along an axis is below the shapes').
  const Eigen::Vector3d gaps = c.cwiseAbs() - a.aabb_half_W - b.aabb_half_W;
  lb = std::max(lb, gaps.maxCoeff() > 0.0 ? gaps.cwiseMax(0.0).norm() : gaps.maxCoeff());
  // The boxes' gap along the centres' line u: D less the boxes' extents along u.
  if (D > 0.0) {
    const Eigen::Vector3d u = c / D;
    lb = std::max(lb, D - a.half_F.dot((a.R_WF.transpose() * u).cwiseAbs()) -
                          b.half_F.dot((b.R_WF.transpose() * u).cwiseAbs()));
  }
  return lb;
}

SignedDistancePair ClearanceQueryBase::ComputeMinimum(const std::vector<int>& group_a, const std::vector<int>& group_b) {
  CheckGroups("ClearanceQuery::ComputeMinimum", group_a, group_b);
  if (!CheckPoses(group_a, group_b)) return Unknown(-1, -1);
  return ComputeMinimumUnchecked(group_a.data(), group_a.size(), group_b.data(), group_b.size());
}

double ClearanceQueryBase::SupportLowerBound(const Shape& a, const Shape& b) {
  // The gap between the shapes along the line from a's centre to b's: no
  // two points of them are closer than that.
  const Eigen::Vector3d c = b.bounds.center_W - a.bounds.center_W;
  const double D = c.norm();
  if (!(D > 0.0)) return -std::numeric_limits<double>::infinity();
  const Eigen::Vector3d u = c / D;
  return D - SupportS(a.posed.shape, a.X_WS.linear().transpose() * u) -
         SupportS(b.posed.shape, b.X_WS.linear().transpose() * -u);
}

SignedDistancePair ClearanceQueryBase::ComputeMinimumUnchecked(const int* group_a, size_t na, const int* group_b,
                                                               size_t nb) {
  const auto by_bound = [](const Candidate& x, const Candidate& y) { return x.lower_bound > y.lower_bound; };
  SignedDistancePair best = Unknown(-1, -1);
  double best_d = std::numeric_limits<double>::infinity();
  double failed_bound = std::numeric_limits<double>::infinity();  // smallest lower bound of a failed pair
  int failed_a = -1, failed_b = -1;
  // Pops the candidate of least bound from `heap` while that bound is below
  // the best distance; a bound below `max_level` is first tightened
  // (`tighten(c, level)`) and the candidate put back. Returns false when the
  // heap has nothing nearer.
  const auto next = [&](std::vector<Candidate>* heap, int max_level, const auto& tighten, Candidate* out) {
    while (!heap->empty()) {
      std::pop_heap(heap->begin(), heap->end(), by_bound);
      Candidate c = heap->back();
      heap->pop_back();
      if (c.lower_bound >= best_d) return false;  // nothing left can be nearer
      if (c.level == max_level) {
        *out = c;
        return true;
      }
      ++c.level;
      c.lower_bound = std::max(c.lower_bound, tighten(c, c.level));
      if (c.lower_bound < best_d) {
        heap->push_back(c);
        std::push_heap(heap->begin(), heap->end(), by_bound);
      }
    }
    return false;
  };

  // Body pairs, nearest bound first. With several bodies in B, each body
  // of A first enters against B's whole volume (b = -1, the box around B's
  // boxes) and meets B's bodies one by one only when that comes up.
  body_pairs_.clear();
  BoundingVolume group_b_volume;
  if (nb > 2) {
    Eigen::AlignedBox3d box;
    for (size_t j = 0; j < nb; ++j) {
      const BoundingVolume& v = body(group_b[j]).bounds;
      box.extend(v.center_W - v.aabb_half_W);
      box.extend(v.center_W + v.aabb_half_W);
    }
    group_b_volume.center_W = box.center();
    group_b_volume.half_F = group_b_volume.aabb_half_W = 0.5 * box.sizes();
    group_b_volume.radius = group_b_volume.half_F.norm();
    for (size_t i = 0; i < na; ++i) {
      body_pairs_.push_back({TightLowerBound(body(group_a[i]).bounds, group_b_volume), group_a[i], -1, 0});
    }
  } else {
    for (size_t i = 0; i < na; ++i) {
      for (size_t j = 0; j < nb; ++j) {
        body_pairs_.push_back(
            {SphereLowerBound(body(group_a[i]).bounds, body(group_b[j]).bounds), group_a[i], group_b[j], 0});
      }
    }
  }
  std::make_heap(body_pairs_.begin(), body_pairs_.end(), by_bound);
  const auto tighten_bodies = [&](const Candidate& c, int) {
    if (c.b >= 0) return TightLowerBound(body(c.a).bounds, body(c.b).bounds);
    // Body a against all of B: now against each of B's bodies.
    for (size_t j = 0; j < nb; ++j) {
      const double lb = SphereLowerBound(body(c.a).bounds, body(group_b[j]).bounds);
      if (lb < best_d) {
        body_pairs_.push_back({lb, c.a, group_b[j], 0});
        std::push_heap(body_pairs_.begin(), body_pairs_.end(), by_bound);
      }
    }
    return std::numeric_limits<double>::infinity();  // the group candidate itself is done
  };
  Candidate bodies{};
  while (next(&body_pairs_, 1, tighten_bodies, &bodies)) {
    const Body& A = body(bodies.a);
    const Body& B = body(bodies.b);
    // Their shape pairs, nearest bound first.
    shape_pairs_.clear();
    for (size_t i = 0; i < A.shapes.size(); ++i) {
      for (size_t j = 0; j < B.shapes.size(); ++j) {
        const double lb = SphereLowerBound(A.shapes[i].bounds, B.shapes[j].bounds);
        if (lb < best_d) shape_pairs_.push_back({lb, static_cast<int>(i), static_cast<int>(j), 0});
      }
    }
    std::make_heap(shape_pairs_.begin(), shape_pairs_.end(), by_bound);
    const auto tighten_shapes = [&](const Candidate& c, int level) {
      const Shape& sa = A.shapes[static_cast<size_t>(c.a)];
      const Shape& sb = B.shapes[static_cast<size_t>(c.b)];
      return level == 1 ? TightLowerBound(sa.bounds, sb.bounds) : SupportLowerBound(sa, sb);
    };
    Candidate shapes{};
    while (next(&shape_pairs_, 2, tighten_shapes, &shapes)) {
      const SignedDistancePair r = CalcCheckedShapeDistance(bodies.a, shapes.a, bodies.b, shapes.b);
      if (!r.valid) {
        if (shapes.lower_bound < failed_bound) {
          failed_bound = shapes.lower_bound;
          failed_a = bodies.a;
          failed_b = bodies.b;
        }
      } else if (r.distance < best_d) {
        best = r;
        best_d = r.distance;
      }
    }
  }
  return ResolveMinimum(best, failed_bound, failed_a, failed_b);
}

SignedDistancePair ClearanceQueryBase::ResolveMinimum(const SignedDistancePair& best, double failed_bound, int failed_a,
                                                      int failed_b) {
  // A failed pair whose lower bound is not above the best could have been
  // the minimum: the answer is unknown (and names that pair).
  if (failed_bound <= (best.valid ? best.distance : std::numeric_limits<double>::infinity())) {
    return Unknown(failed_a, failed_b);
  }
  return best;
}

}  // namespace safecell::twin::internal
