// The backends' shared base, part 2 of 3: the checks every answer passes
// (the poses, the witness points against the distance, the separating
// plane), the failure records, and the fallback backend for a pair this
// one fails; an unknown answer is never a large distance.

#include "twin/clearance_query_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace safecell::twin::internal {

SignedDistancePair ClearanceQueryBase::Unknown(int a, int b) {
  SignedDistancePair r;
  r.body_a = a;
  r.body_b = b;
  return r;
}

void ClearanceQueryBase::CheckGroups(const char* function, const std::vector<int>& group_a,
                                     const std::vector<int>& group_b) const {
  if (group_a.empty() || group_b.empty()) {
    throw std::invalid_argument(std::string(function) + ": " + (group_a.empty() ? "group_a" : "group_b") +
                                " is empty (a minimum over no pair is not a distance)");
  }
  // Marks: stamp * 2 + 0 in A, + 1 in B (a fresh stamp per call, no clearing).
  group_mark_.resize(bodies_.size(), -1);
  ++group_stamp_;
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<int>& group = pass == 0 ? group_a : group_b;
    const char* group_name = pass == 0 ? "group_a" : "group_b";
    for (int id : group) {
      CheckId(function, id);
      int& mark = group_mark_[static_cast<size_t>(id)];
      if (mark / 2 == group_stamp_) {
        throw std::invalid_argument(std::string(function) + ": body " + std::to_string(id) + " ('" + body(id).name +
                                    "') " +
                                    (mark % 2 == pass ? std::string("appears twice in ") + group_name
                                                      : std::string("is in both groups")));
      }
      mark = group_stamp_ * 2 + pass;
    }
  }
}

void ClearanceQueryBase::CountBadPose(int a, int b) {
  ++failures_;
  ++failures_by_[static_cast<size_t>(ClearanceFailure::kBadPose)];
  ++unanswered_;  // no backend answers for a body without a pose
  if (failure_log_.size() < kFailureLogSize) {
    ClearanceFailureRecord r;
    r.reason = ClearanceFailure::kBadPose;
    r.backend = backend();
    r.body_a = a;
    r.body_b = b;
    failure_log_.push_back(r);
  }
}

bool ClearanceQueryBase::CheckPoses(const std::vector<int>& group_a, const std::vector<int>& group_b) {
  for (const std::vector<int>* group : {&group_a, &group_b}) {
    for (int id : *group) {
      if (!body(id).pose_ok) return CountBadPose(group == &group_a ? id : -1, group == &group_b ? id : -1), false;
    }
  }
  return true;
}

bool ClearanceQueryBase::IsConsistent(int a, int sa, int b, int sb, const RawDistance& raw,
                                      ClearanceFailureRecord* why) const {
  const Shape& A = body(a).shapes[static_cast<size_t>(sa)];
  const Shape& B = body(b).shapes[static_cast<size_t>(sb)];
  const Eigen::Vector3d& c_WA = A.bounds.center_W;
  const Eigen::Vector3d& c_WB = B.bounds.center_W;
  const double D = (c_WA - c_WB).norm();
  const double d = raw.distance;
  const double tol = kWitnessAbsTolerance + kWitnessRelTolerance * std::abs(d);
  // Bounds from the bounding spheres: the distance is at most D + rA + rB
  // (no two points are farther apart), and at least D - rA - rB (moving A
  // that far along the centres' line separates the spheres). FCL answers an
  // unsupported pair with DBL_MAX: caught here.
  auto fail = [&](ClearanceFailure reason) {
    if (why) {
      why->reason = reason;
      why->distance = d;
      why->witness_gap = (raw.p_WA - raw.p_WB).norm();
    }
    return false;
  };
  if (!(std::isfinite(d) && raw.p_WA.allFinite() && raw.p_WB.allFinite())) return fail(ClearanceFailure::kNonFinite);
  if (!(d <= D + A.bounds.radius + B.bounds.radius + tol && d >= D - A.bounds.radius - B.bounds.radius - tol)) {
    return fail(ClearanceFailure::kOutOfBounds);
  }
  if (std::abs((raw.p_WA - raw.p_WB).norm() - std::abs(d)) > tol) return fail(ClearanceFailure::kWitnessDistance);
  if (std::abs(d) <= kNhatMinDistance) return true;  // touching: no direction to check against
  // The witnesses on the shapes' supporting planes across n: p_WA the point
  // of A least far along n, p_WB the point of B farthest along n. Then d is
  // the gap between A and B along n, which is never above the true signed
  // distance (that is the largest gap over all directions): an accepted
  // answer can be too small, never too large.
  const Eigen::Vector3d n = (raw.p_WA - raw.p_WB) / d;
  const double min_A = n.dot(c_WA) - SupportS(A.posed.shape, A.X_WS.linear().transpose() * -n);
  const double max_B = n.dot(c_WB) + SupportS(B.posed.shape, B.X_WS.linear().transpose() * n);
  const double plane_error = std::max(std::abs(n.dot(raw.p_WA) - min_A), std::abs(n.dot(raw.p_WB) - max_B));
  if (plane_error <= tol) return true;
  fail(ClearanceFailure::kWitnessPlane);
  if (why) why->plane_error = plane_error;
  return false;
}

SignedDistancePair ClearanceQueryBase::CalcCheckedShapeDistance(int a, int sa, int b, int sb) {
  ClearanceFailureRecord why;
  SignedDistancePair own = CalcOwnShapeDistance(a, sa, b, sb, &why);
  if (own.valid) return own;
  ++failures_;
  ++failures_by_[static_cast<size_t>(why.reason)];
  ClearanceFailureRecord fallback_why;
  if (fallback_) {
    // The fallback poses the two bodies as here (lazily: only for the pairs this backend fails).
    auto* fb = static_cast<ClearanceQueryBase*>(fallback_.get());
    fb->SetPose(a, body(a).X_WB);
    fb->SetPose(b, body(b).X_WB);
    const SignedDistancePair r = fb->CalcOwnShapeDistance(a, sa, b, sb, &fallback_why);
    if (r.valid) {
      ++rescued_;
      if (rescue_log_.size() < kFailureLogSize) rescue_log_.push_back(why);
      return r;
    }
    ++fb->failures_;
    ++fb->failures_by_[static_cast<size_t>(fallback_why.reason)];
  }
  ++unanswered_;
  if (failure_log_.size() < kFailureLogSize) failure_log_.push_back(why);
  if (fallback_ && failure_log_.size() < kFailureLogSize) failure_log_.push_back(fallback_why);
  return own;
}

SignedDistancePair ClearanceQueryBase::CalcOwnShapeDistance(int a, int sa, int b, int sb, ClearanceFailureRecord* why) {
  ++pair_queries_;
  *why = ClearanceFailureRecord{};
  why->backend = backend();
  why->body_a = a;
  why->body_b = b;
  why->shape_a = sa;
  why->shape_b = sb;
  RawDistance raw;
  bool ok = false;
  try {
    no_answer_detail_.clear();
    ok = CalcShapeDistance(a, sa, b, sb, &raw);
    if (!ok) {
      why->reason = ClearanceFailure::kNoAnswer;
      why->what = no_answer_detail_;
    }
    ok = ok && IsConsistent(a, sa, b, sb, raw, why);
  } catch (const std::exception& e) {
    ok = false;  // a backend's exception is a failed query, never a distance
    why->reason = ClearanceFailure::kThrew;
    why->what = e.what();
  } catch (...) {
    ok = false;
    why->reason = ClearanceFailure::kThrew;
    why->what = "an exception not derived from std::exception";
  }
  if (!ok) return Unknown(a, b);
  SignedDistancePair out = Unknown(a, b);
  out.distance = raw.distance;
  out.p_WA = raw.p_WA;
  out.p_WB = raw.p_WB;
  const Eigen::Vector3d c = body(a).shapes[static_cast<size_t>(sa)].bounds.center_W -
                            body(b).shapes[static_cast<size_t>(sb)].bounds.center_W;
  if (std::abs(raw.distance) > kNhatMinDistance) {
    out.nhat_BA_W = (raw.p_WA - raw.p_WB) / raw.distance;
    out.nhat_well_defined = true;
  } else if (raw.nhat_BA_W.allFinite() && std::abs(raw.nhat_BA_W.norm() - 1.0) < 1e-6) {
    out.nhat_BA_W = raw.nhat_BA_W.normalized();
  } else if (c.norm() > 0.0) {
    out.nhat_BA_W = c.normalized();
  } else {
    out.nhat_BA_W = Eigen::Vector3d::UnitZ();
  }
  out.valid = true;
  return out;
}

SignedDistancePair ClearanceQueryBase::ComputePair(int a, int b) {
  CheckId("ClearanceQuery::ComputePair", a);
  CheckId("ClearanceQuery::ComputePair", b);
  if (a == b) {
    throw std::invalid_argument("ClearanceQuery::ComputePair: body " + std::to_string(a) + " ('" + body(a).name +
                                "') given twice (a body's distance to itself is not defined)");
  }
  if (!body(a).pose_ok || !body(b).pose_ok) {
    CountBadPose(a, b);
    return Unknown(a, b);
  }
  // One body pair: its shape pairs by increasing lower bound.
  return ComputeMinimumUnchecked(&a, 1, &b, 1);
}

}  // namespace safecell::twin::internal
