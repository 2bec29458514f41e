#include "twin/human_avatar.h"

#include <algorithm>
#include <cmath>

#include "twin/jet.h"

namespace safecell::twin {

namespace {

constexpr double kSpeedEps = 1e-4;  // m/s: regularizes the cadence at rest

Eigen::Isometry3d MakePose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }

// Rotation taking -z onto unit vector d (shortest arc).
Eigen::Matrix3d AimDown(const Eigen::Vector3d& d) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(0, 0, -1), d).toRotationMatrix();
}

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

struct HumanAvatar::Body {
  Jet2 x, y, z;          // pelvis position (world), with derivatives
  double yaw = 0.0;      // heading
  double phase = 0.0;    // strides
  double amp = 0.0;      // gait amplitude scale in [0, 1)
  double step = 0.0;     // step length, m
};

HumanAvatar::HumanAvatar(const OperatorScriptConfig& script, double stature, std::vector<ReachGesture> gestures,
                         const HumanGaitParams& gait)
    : script_(script), dims_(HumanBodyDims::FromStature(stature)), gestures_(std::move(gestures)), gait_(gait) {
  // Phase table: phi(t) = int_0^t rate(v) dt by Simpson's rule per interval.
  const double t_end = script_.end_time() + 1.0;
  const long n = static_cast<long>(std::ceil(t_end / phase_dt_)) + 1;
  phase_table_.resize(static_cast<size_t>(n));
  double phi = 0.0;
  for (long k = 0; k < n; ++k) {
    phase_table_[static_cast<size_t>(k)] = phi;
    const double t0 = k * phase_dt_;
    const double r0 = PhaseRate(script_.At(t0).v_WC.norm());
    const double r1 = PhaseRate(script_.At(t0 + 0.5 * phase_dt_).v_WC.norm());
    const double r2 = PhaseRate(script_.At(t0 + phase_dt_).v_WC.norm());
    phi += phase_dt_ / 6.0 * (r0 + 4.0 * r1 + r2);
  }
}

double HumanAvatar::PhaseRate(double v) const {
  // cadence c = sqrt(v / W) steps/s (regularized at rest); strides = steps / 2.
  const double W = gait_.walk_ratio;
  return 0.5 * (std::sqrt((v + kSpeedEps) / W) - std::sqrt(kSpeedEps / W));
}

double HumanAvatar::StepLength(double v) const { return v / std::max(2.0 * PhaseRate(v), 1e-9); }

double HumanAvatar::Phase(double t) const {
  if (t <= 0.0) return 0.0;
  const double u = t / phase_dt_;
  const size_t k = static_cast<size_t>(std::floor(u));
  if (k + 1 >= phase_table_.size()) return phase_table_.back();
  // Cubic Hermite between table nodes with the exact rates as slopes: C1,
  // and consistent with PhaseRate to O(dt^4).
  const double s = u - static_cast<double>(k);
  const double p0 = phase_table_[k], p1 = phase_table_[k + 1];
  const double m0 = PhaseRate(script_.At(k * phase_dt_).v_WC.norm()) * phase_dt_;
  const double m1 = PhaseRate(script_.At((k + 1) * phase_dt_).v_WC.norm()) * phase_dt_;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
}

HumanAvatar::Body HumanAvatar::BodyAt(double t) const {
  const OperatorState path = script_.At(t);
  const Eigen::Vector2d e = path.heading;
  const Eigen::Vector2d lat(-e.y(), e.x());
  // Speed along the walk and its derivatives (the heading is constant while walking).
  const double v = path.v_WC.head<2>().dot(e);
  const Jet2 speed{v, path.a_WC.head<2>().dot(e), path.j_WC.head<2>().dot(e)};
  // Gait amplitude g(v) = v / (v + v0).
  const double v0 = gait_.speed_scale;
  const Jet2 g = Apply(speed, v / (v + v0), v0 / ((v + v0) * (v + v0)), -2.0 * v0 / ((v + v0) * (v + v0) * (v + v0)));
  // Phase phi with phi' = rate(v), phi'' = rate'(v) v_dot.
  const double W = gait_.walk_ratio;
  const double rate = PhaseRate(v), drate = 0.25 / std::sqrt(W * (v + kSpeedEps));
  const Jet2 phi{Phase(t), rate, drate * speed.d};
  const Jet2 th = (2.0 * M_PI) * phi;  // one cycle per stride

  Body b;
  const Jet2 sway = gait_.sway * (g * Sin(th));
  const Jet2 bob = gait_.bob * (g * (Jet2::Constant(0.5) - 0.5 * Cos(2.0 * th)));  // twice per stride
  b.x = Jet2{path.p_WC.x(), path.v_WC.x(), path.a_WC.x()} + lat.x() * sway;
  b.y = Jet2{path.p_WC.y(), path.v_WC.y(), path.a_WC.y()} + lat.y() * sway;
  b.z = Jet2::Constant(dims_.hip_height) - gait_.drop * g - bob;
  b.yaw = path.facing_yaw;  // turns while she sets off (operator_script.h)
  b.phase = phi.v;
  b.amp = g.v;
  b.step = v > 1e-6 ? StepLength(v) : 0.0;
  return b;
}

OperatorState HumanAvatar::Chest(double t) const { return ChestOf(t, BodyAt(t)); }
HumanPose HumanAvatar::Pose(double t) const { return PoseOf(t, BodyAt(t)); }
void HumanAvatar::Sample(double t, OperatorState* chest, HumanPose* pose) const {
  const Body b = BodyAt(t);
  *chest = ChestOf(t, b);
  *pose = PoseOf(t, b);
}

OperatorState HumanAvatar::ChestOf(double t, const Body& b) const {
  OperatorState s = script_.At(t);
  // The chest point rides rigidly on the pelvis (no trunk tilt).
  s.p_WC << b.x.v, b.y.v, b.z.v + dims_.chest_z;
  s.v_WC << b.x.d, b.y.d, b.z.d;
  s.a_WC << b.x.dd, b.y.dd, b.z.dd;
  s.j_WC.setZero();  // not modelled beyond acceleration
  return s;
}

HumanPose HumanAvatar::PoseOf(double t, const Body& b) const {
  const HumanBodyDims& d = dims_;
  HumanPose X;
  const Eigen::Matrix3d R_yaw = Rz(b.yaw);
  const Eigen::Isometry3d X_WP = MakePose(Eigen::Vector3d(b.x.v, b.y.v, b.z.v), R_yaw);
  for (HumanPart p : {HumanPart::kPelvis, HumanPart::kAbdomen, HumanPart::kChest, HumanPart::kHead}) {
    X[static_cast<size_t>(p)] = X_WP;
  }

  // Legs: ankle targets in the heading frame; stance feet move back under
  // the body (world-fixed at constant speed), swing feet come forward lifted.
  const double beta = gait_.duty_factor;
  for (int side = 0; side < 2; ++side) {  // 0 = left, 1 = right
    const double phase = b.phase + 0.5 * side;
    const double f = phase - std::floor(phase);
    double fwd, lift = 0.0;
    if (f < beta) {
      fwd = b.step * (beta - 2.0 * f);
    } else {
      const double u = (f - beta) / (1.0 - beta);
      fwd = b.step * beta * (-std::cos(M_PI * u));
      lift = gait_.foot_lift * b.amp * std::sin(M_PI * u);
    }
    const double ys = side == 0 ? d.hip_half_width : -d.hip_half_width;
    const Eigen::Vector3d hip_W = X_WP * Eigen::Vector3d(0, ys, 0);
    const double dz = d.ankle_height + lift - hip_W.z();  // < 0
    const double L1 = d.thigh, L2 = d.shank;
    const double r = std::min(std::hypot(fwd, dz), 0.999 * (L1 + L2));
    const double gamma = std::atan2(fwd, -dz);
    const double knee = M_PI - std::acos(std::clamp((L1 * L1 + L2 * L2 - r * r) / (2 * L1 * L2), -1.0, 1.0));
    const double thigh = gamma + std::acos(std::clamp((L1 * L1 + r * r - L2 * L2) / (2 * L1 * r), -1.0, 1.0));
    const Eigen::Matrix3d R_thigh = R_yaw * Ry(-thigh), R_shank = R_yaw * Ry(-(thigh - knee));
    const Eigen::Vector3d knee_W = hip_W + R_thigh * Eigen::Vector3d(0, 0, -L1);
    const Eigen::Vector3d ankle_W = knee_W + R_shank * Eigen::Vector3d(0, 0, -L2);
    X[static_cast<size_t>(side == 0 ? HumanPart::kThighL : HumanPart::kThighR)] = MakePose(hip_W, R_thigh);
    X[static_cast<size_t>(side == 0 ? HumanPart::kShankL : HumanPart::kShankR)] = MakePose(knee_W, R_shank);
    X[static_cast<size_t>(side == 0 ? HumanPart::kFootL : HumanPart::kFootR)] = MakePose(ankle_W, R_yaw);
  }

  // Arms: swing opposite to the legs; the right arm may reach for a target.
  double reach_w = 0.0;
  Eigen::Vector3d reach_target = Eigen::Vector3d::Zero();
  for (const ReachGesture& g : gestures_) {
    if (t < g.t_start || t > g.t_start + g.duration) continue;
    const double ramp = std::min(0.5, 0.5 * g.duration);
    reach_w = SmoothStep((t - g.t_start) / ramp) * SmoothStep((g.t_start + g.duration - t) / ramp);
    reach_target = g.target;
  }
  const double swing = gait_.arm_swing * b.amp * std::sin(2.0 * M_PI * b.phase);
  for (int side = 0; side < 2; ++side) {
    const double ys = side == 0 ? d.shoulder_half_width : -d.shoulder_half_width;
    const Eigen::Vector3d shoulder_W = X_WP * Eigen::Vector3d(0, ys, d.shoulder_z);
    const double flex = side == 0 ? swing : -swing;            // forward swing of the upper arm
    const double elbow = 0.15 + 0.25 * b.amp + 0.3 * std::max(flex, 0.0);  // slight bend, more when forward
    Eigen::Matrix3d R_upper = R_yaw * Ry(-flex) * Rx(side == 0 ? 0.22 : -0.22);  // arms hang clear of the vest
    Eigen::Matrix3d R_fore = R_upper * Ry(-elbow);
    if (side == 1 && reach_w > 0.0) {
      // A straight arm aimed at the target, blended in by reach_w.
      const Eigen::Vector3d dir = (reach_target - shoulder_W).normalized();
      const Eigen::Quaterniond q_swing(R_upper), q_reach(AimDown(dir));
      R_upper = q_swing.slerp(reach_w, q_reach).toRotationMatrix();
      R_fore = Eigen::Quaterniond(R_upper * Ry(-elbow)).slerp(reach_w, Eigen::Quaterniond(R_upper)).toRotationMatrix();
    }
    const Eigen::Vector3d elbow_W = shoulder_W + R_upper * Eigen::Vector3d(0, 0, -d.upper_arm);
    const Eigen::Vector3d wrist_W = elbow_W + R_fore * Eigen::Vector3d(0, 0, -d.forearm);
    X[static_cast<size_t>(side == 0 ? HumanPart::kUpperArmL : HumanPart::kUpperArmR)] = MakePose(shoulder_W, R_upper);
    X[static_cast<size_t>(side == 0 ? HumanPart::kForearmL : HumanPart::kForearmR)] = MakePose(elbow_W, R_fore);
    X[static_cast<size_t>(side == 0 ? HumanPart::kHandL : HumanPart::kHandR)] = MakePose(wrist_W, R_fore);
  }
  return X;
}

}  // namespace safecell::twin
