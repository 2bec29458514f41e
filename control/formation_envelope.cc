#include "control/formation_envelope.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace safecell::control {
namespace {

Vector2 Rotate(double yaw, const Vector2& v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

FormationEnvelope::FormationEnvelope(std::vector<EnvelopePart> parts) : parts_(std::move(parts)) {
  for (const auto& p : parts_) {
    if (!(p.radius >= 0.0) || !p.a_L.allFinite() || !p.b_L.allFinite() || !(p.z_lo <= p.z_hi)) {
      throw std::invalid_argument("FormationEnvelope: part '" + p.name +
                                  "' needs finite ends, a radius >= 0 and z_lo <= z_hi");
    }
    plan_radius_ = std::max({plan_radius_, p.a_L.norm() + p.radius, p.b_L.norm() + p.radius});
  }
}

void FormationEnvelope::Pose(const FormationPose& pose, std::vector<PlanCapsule>* out) const {
  out->resize(parts_.size());
  const Vector2 o = pose.p_WL.head<2>();
  for (size_t k = 0; k < parts_.size(); ++k) {
    const EnvelopePart& part = parts_[k];
    PlanCapsule& c = (*out)[k];
    c.a = o + Rotate(pose.yaw, part.a_L);
    c.b = o + Rotate(pose.yaw, part.b_L);
    c.radius = part.radius;
    const double z0 = part.z_relative ? pose.p_WL.z() : 0.0;
    c.z_lo = z0 + part.z_lo;
    c.z_hi = z0 + part.z_hi;
  }
}

EnvelopeProximity FormationEnvelope::Proximity(const FormationPose& pose, const PersonDisc& person) const {
  Pose(pose, &posed_);
  EnvelopeProximity out;
  out.distance = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < posed_.size(); ++k) {
    const PlanDistance d = CapsuleToDisc(posed_[k], person.p, person.radius);
    if (d.distance < out.distance) {
      out.distance = d.distance;
      out.part = static_cast<int>(k);
      out.normal = d.normal;
      out.witness = d.witness_a;
    }
  }
  if (out.part < 0) return out;
  const Vector2 r = out.witness - pose.p_WL.head<2>();
  const Vector2 v_per_s = pose.dp_ds + pose.dyaw_ds * Vector2(-r.y(), r.x());
  out.dD_ds = out.normal.dot(v_per_s);
  out.dD_dt_person = -out.normal.dot(person.v);
  return out;
}

double FormationEnvelope::SpeedPerRate(const FormationPose& pose) const {
  return pose.dp_ds.norm() + std::abs(pose.dyaw_ds) * plan_radius_;
}

}  // namespace safecell::control
