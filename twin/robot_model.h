#pragma once
// The kinematic model of one worker, built once from its URDF (urdfdom),
// evaluated with orocos-kdl. urdfdom and KDL stay inside robot_model.cc:
// callers see Eigen types only.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace safecell::twin {

// Thrown when a URDF cannot be turned into a usable model. The message names
// the file, the element and what to change.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

struct JointInfo {
  std::string name;
  bool prismatic = false;
  double lower = 0.0;     // rad or m
  double upper = 0.0;     // rad or m
  double velocity = 0.0;  // rad/s or m/s, > 0
};

// Per-tick kinematic quantities of the end-effector frame E (the tool).
struct EndEffectorKinematics {
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  Vector6 x = Vector6::Zero();          // [p_WE_W; o], o = ZYX (yaw, pitch, roll)
  Matrix6X J_geometric;                 // (6 x n) [v_WE_W; omega_WE_W] = J q_dot
  Matrix6X J_analytic;                  // (6 x n) x_dot = J_A q_dot
  Vector6 Jdot_qdot = Vector6::Zero();  // x_ddot = J_A q_ddot + Jdot_qdot
};

class RobotModel;

// A link's geometry as the URDF gives it (meshes only; primitives are not
// used by safecell's assets). Paths are resolved: relative to the URDF's
// folder, or package://NAME/REST against the nearest ancestor folder NAME.
struct LinkGeometry {
  std::string link;
  int segment = -1;  // index of the chain segment whose tip frame is this link
  std::string visual_mesh, collision_mesh;  // empty if none
  Eigen::Vector3d visual_scale = Eigen::Vector3d::Ones(), collision_scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d X_LV = Eigen::Isometry3d::Identity();  // visual origin in the link frame
  Eigen::Isometry3d X_LC = Eigen::Isometry3d::Identity();  // collision origin in the link frame
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
};

// Resolves a URDF mesh filename as described above; throws ModelError naming
// the URDF and the link when a package:// folder cannot be found.
std::string ResolveMeshPath(const std::string& filename, const std::string& urdf_path, const std::string& link);

// Per-robot buffers of the kinematics solvers (KDL solvers are stateful):
// one per robot and thread, made by RobotModel::MakeWorkspace().
class KinematicsWorkspace {
 public:
  ~KinematicsWorkspace();
  KinematicsWorkspace(const KinematicsWorkspace&) = delete;
  KinematicsWorkspace& operator=(const KinematicsWorkspace&) = delete;

 private:
  friend class RobotModel;

  struct Impl;
  explicit KinematicsWorkspace(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class RobotModel {
 public:
  // Parses `urdf_path` and builds the chain from `root_link` to `tip_link`.
  // `arm_root_link` marks where the arm (the part solved by SolveArmIk)
  // starts. Throws ModelError naming the file and the offending element.
  static RobotModel FromUrdfFile(const std::string& urdf_path, const std::string& root_link = "world",
                                 const std::string& tip_link = "tool",
                                 const std::string& arm_root_link = "base_link");

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  ~RobotModel();

  int num_joints() const;
  const std::vector<JointInfo>& joints() const;
  const std::string& urdf_path() const;
  // Number of leading joints that belong to the base (before arm_root_link).
  int num_base_joints() const;

  // Links of the chain (root excluded) that carry a mesh.
  const std::vector<LinkGeometry>& link_geometry() const;
  int num_segments() const;
  // The world pose of every chain segment's tip frame (the link frames), in
  // chain order: (num_segments).
  void CalcLinkPoses(const Eigen::VectorXd& q, KinematicsWorkspace* ws, std::vector<Eigen::Isometry3d>* X_WL) const;
  // The link frames computed by the last CalcEndEffectorKinematics on `ws`
  // (no recomputation).
  const std::vector<Eigen::Isometry3d>& EvalLinkPoses(const KinematicsWorkspace& ws) const;

  // Fresh per-robot buffers (KDL solvers are stateful): one per robot/thread.
  std::unique_ptr<KinematicsWorkspace> MakeWorkspace() const;

  // Pose, analytical and geometric Jacobians and J_A_dot q_dot at (q, q_dot),
  // in one pass over the KDL chain's segments with the closed-form columns
  // of J and of d/dt(J) q_dot.
  // o_hint selects the Euler branch (pass the previous o for continuity).
  void CalcEndEffectorKinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& q_dot,
                                 const Eigen::Vector3d& o_hint, KinematicsWorkspace* ws,
                                 EndEffectorKinematics* out) const;

  // KDL's own solvers (ChainJntToJacSolver, ChainJntToJacDotSolver, hybrid
  // representation) for the geometric J and d/dt(J) q_dot: the reference the
  // fast path above is tested against (about 3x slower).
  void CalcReferenceKinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& q_dot, KinematicsWorkspace* ws,
                               Matrix6X* J_geometric, Vector6* Jdot_qdot) const;

  Eigen::Isometry3d CalcEndEffectorPose(const Eigen::VectorXd& q, KinematicsWorkspace* ws) const;

  // Solves the arm joints so that the tool reaches X_WE with the base joints
  // held at q_seed's values. Returns false if the solver did not converge to
  // 1e-6 (m, rad) within joint limits; q_out then holds the last iterate.
  bool SolveArmIk(const Eigen::Isometry3d& X_WE, const Eigen::VectorXd& q_seed, Eigen::VectorXd* q_out) const;

 private:
  struct Impl;
  explicit RobotModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace safecell::twin
