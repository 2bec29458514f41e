#include "twin/robot_model.h"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarrayvel.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "twin/euler_zyx.h"

namespace safecell::twin {

struct KinematicsWorkspace::Impl {
  explicit Impl(const KDL::Chain& chain)
      : fk(chain), jac(chain), jac_dot(chain), q(chain.getNrOfJoints()), qv(chain.getNrOfJoints()),
        J(chain.getNrOfJoints()) {
    jac_dot.setHybridRepresentation();  // reference point at E, world axes: same as J
  }
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainJntToJacDotSolver jac_dot;
  KDL::JntArray q;
  KDL::JntArrayVel qv;
  KDL::Jacobian J;
  // Per movable joint, world frame: axis and origin (fast path).
  std::vector<Eigen::Vector3d> z, o;
  // Per segment: the link frames of the last CalcEndEffectorKinematics.
  std::vector<Eigen::Isometry3d> X_WL;
};

KinematicsWorkspace::KinematicsWorkspace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KinematicsWorkspace::~KinematicsWorkspace() = default;

struct RobotModel::Impl {
  std::string urdf_path;
  KDL::Chain chain;      // root_link -> tip_link, all joints
  KDL::Chain arm_chain;  // arm_root_link -> tip_link
  std::vector<JointInfo> joints;
  std::vector<bool> revolute;  // per movable joint
  int num_base_joints = 0;
  std::vector<LinkGeometry> geometry;
};

namespace {

KDL::Frame ToKdl(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

std::string Where(const std::string& path) { return "URDF file '" + path + "'"; }

// Walks from tip up to root and returns the joints in root-to-tip order.
std::vector<urdf::JointConstSharedPtr> JointsBetween(const urdf::ModelInterface& model, const std::string& path,
                                                     const std::string& root, const std::string& tip) {
  if (!model.getLink(root)) {
    throw ModelError(Where(path) + ": no link named '" + root +
                     "' (the chain root); add <link name=\"" + root + "\"/> or pass the robot's root link");
  }
  auto link = model.getLink(tip);
  if (!link) {
    throw ModelError(Where(path) + ": no link named '" + tip +
                     "' (the chain tip, the end-effector frame); add it or name the tool link in the scenario");
  }
  std::vector<urdf::JointConstSharedPtr> joints;
  // At most one joint per link on the way up: more is a loop (a link its
  // own ancestor, found by tests/fuzz/fuzz_urdf: the walk never ended).
  const size_t max_steps = model.links_.size();
  while (link->name != root) {
    if (!link->parent_joint) {
      throw ModelError(Where(path) + ": link '" + tip + "' is not below link '" + root +
                       "' in the kinematic tree; check the <parent>/<child> of the joints between them");
    }
    if (joints.size() >= max_steps) {
      throw ModelError(Where(path) + ": the joints above link '" + tip + "' form a loop (joint '" +
                       link->parent_joint->name + "' and its parents); a URDF is a tree: fix the <parent>/<child>");
    }
    joints.push_back(link->parent_joint);
    const std::string parent = link->parent_joint->parent_link_name;
    link = model.getLink(parent);
    if (!link) {
      throw ModelError(Where(path) + ": joint '" + joints.back()->name + "' names a parent link '" + parent +
                       "' that does not exist");
    }
  }
  return {joints.rbegin(), joints.rend()};
}

KDL::Chain BuildChain(const std::vector<urdf::JointConstSharedPtr>& joints, const std::string& path,
                      std::vector<JointInfo>* infos) {
  KDL::Chain chain;
  for (const auto& j : joints) {
    const KDL::Frame X_PJ = ToKdl(j->parent_to_joint_origin_transform);
    const KDL::Vector axis_J(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint kdl_joint(j->name, KDL::Joint::None);
    JointInfo info;
    info.name = j->name;
    switch (j->type) {
      case urdf::Joint::FIXED:
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC: {
        if (axis_J.Norm() < 1e-9) {
          throw ModelError(Where(path) + ": joint '" + j->name + "' has a zero <axis>; give a unit axis");
        }
        if (!j->limits || !(j->limits->velocity > 0.0) || !(j->limits->lower < j->limits->upper)) {
          throw ModelError(Where(path) + ": joint '" + j->name +
                           "' needs <limit lower=... upper=... velocity=...> with lower < upper and velocity > 0");
        }
        const bool prismatic = j->type == urdf::Joint::PRISMATIC;
        kdl_joint = KDL::Joint(j->name, X_PJ.p, X_PJ.M * axis_J,
                               prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
        info.prismatic = prismatic;
        info.lower = j->limits->lower;
        info.upper = j->limits->upper;
        info.velocity = j->limits->velocity;
        break;
      }
      default:
        throw ModelError(Where(path) + ": joint '" + j->name +
                         "' has a type safecell does not model (continuous, floating or planar); "
                         "use revolute with limits, prismatic or fixed");
    }
    chain.addSegment(KDL::Segment(j->child_link_name, kdl_joint, X_PJ));
    if (kdl_joint.getType() != KDL::Joint::None && infos) infos->push_back(info);
  }
  return chain;
}

Eigen::Isometry3d ToEigen(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

}  // namespace

std::string ResolveMeshPath(const std::string& filename, const std::string& urdf_path, const std::string& link) {
  namespace fs = std::filesystem;
  const fs::path base = fs::absolute(fs::path(urdf_path)).parent_path();
  const std::string pkg = "package://", file = "file://";
  if (filename.rfind(file, 0) == 0) return filename.substr(file.size());
  if (filename.rfind(pkg, 0) == 0) {
    const std::string rest = filename.substr(pkg.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const std::string sub = slash == std::string::npos ? "" : rest.substr(slash + 1);
    for (fs::path dir = base; !dir.empty(); dir = dir.parent_path()) {
      if (dir.filename() == name) return (dir / sub).lexically_normal().string();
      std::error_code ec;
      if (fs::is_directory(dir / name, ec)) return (dir / name / sub).lexically_normal().string();
      if (dir == dir.root_path()) break;
    }
    throw ModelError(Where(urdf_path) + ": link '" + link + "' mesh '" + filename + "': no folder named '" + name +
                     "' at or above '" + base.string() + "'; use a path relative to the URDF instead");
  }
  const fs::path p(filename);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

RobotModel::RobotModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

RobotModel RobotModel::FromUrdfFile(const std::string& urdf_path, const std::string& root_link,
                                    const std::string& tip_link, const std::string& arm_root_link) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(urdf_path, ec)) {
    throw ModelError(Where(urdf_path) + " does not exist or is not a file; fix the robot's 'urdf' path "
                     "(relative paths are relative to the scenario file)");
  }
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) {
    throw ModelError(Where(urdf_path) + " could not be parsed by urdfdom (its message is printed above); "
                     "check that it is well-formed XML with one <robot> element");
  }
  auto impl = std::make_unique<Impl>();
  impl->urdf_path = urdf_path;
  const auto all = JointsBetween(*model, urdf_path, root_link, tip_link);
  impl->chain = BuildChain(all, urdf_path, &impl->joints);
  const auto arm = JointsBetween(*model, urdf_path, arm_root_link, tip_link);
  impl->arm_chain = BuildChain(arm, urdf_path, nullptr);
  impl->num_base_joints = static_cast<int>(impl->chain.getNrOfJoints() - impl->arm_chain.getNrOfJoints());
  for (const auto& j : impl->joints) impl->revolute.push_back(!j.prismatic);
  if (impl->joints.empty()) {
    throw ModelError(Where(urdf_path) + ": the chain from '" + root_link + "' to '" + tip_link +
                     "' has no movable joint");
  }
  // Geometry of the chain's links.
  for (unsigned s = 0; s < impl->chain.getNrOfSegments(); ++s) {
    const std::string& name = impl->chain.getSegment(s).getName();
    const auto link = model->getLink(name);
    if (!link) continue;
    LinkGeometry g;
    g.link = name;
    g.segment = static_cast<int>(s);
    if (link->visual && link->visual->geometry && link->visual->geometry->type == urdf::Geometry::MESH) {
      const auto* mesh = static_cast<const urdf::Mesh*>(link->visual->geometry.get());
      g.visual_mesh = ResolveMeshPath(mesh->filename, urdf_path, name);
      g.visual_scale << mesh->scale.x, mesh->scale.y, mesh->scale.z;
      g.X_LV = ToEigen(link->visual->origin);
      if (link->visual->material) {
        const auto& c = link->visual->material->color;
        g.rgba << static_cast<double>(c.r), static_cast<double>(c.g), static_cast<double>(c.b), static_cast<double>(c.a);
        // urdfdom resolves named materials defined at the robot level.
        if (link->visual->material->color.r == 0 && link->visual->material->color.g == 0 &&
            link->visual->material->color.b == 0) {
          const auto named = model->getMaterial(link->visual->material_name);
          if (named) {
            const auto& n = named->color;
            g.rgba << static_cast<double>(n.r), static_cast<double>(n.g), static_cast<double>(n.b), static_cast<double>(n.a);
          }
        }
      }
    }
    if (link->collision && link->collision->geometry && link->collision->geometry->type == urdf::Geometry::MESH) {
      const auto* mesh = static_cast<const urdf::Mesh*>(link->collision->geometry.get());
      g.collision_mesh = ResolveMeshPath(mesh->filename, urdf_path, name);
      g.collision_scale << mesh->scale.x, mesh->scale.y, mesh->scale.z;
      g.X_LC = ToEigen(link->collision->origin);
    } else if (link->collision && link->collision->geometry) {
      throw ModelError(Where(urdf_path) + ": link '" + name +
                       "' has a primitive collision shape; safecell builds collision geometry from meshes only "
                       "(use <mesh filename=...>)");
    }
    if (!g.visual_mesh.empty() || !g.collision_mesh.empty()) impl->geometry.push_back(g);
  }
  return RobotModel(std::move(impl));
}

int RobotModel::num_joints() const { return static_cast<int>(impl_->joints.size()); }
const std::vector<JointInfo>& RobotModel::joints() const { return impl_->joints; }
const std::string& RobotModel::urdf_path() const { return impl_->urdf_path; }
int RobotModel::num_base_joints() const { return impl_->num_base_joints; }
const std::vector<LinkGeometry>& RobotModel::link_geometry() const { return impl_->geometry; }
int RobotModel::num_segments() const { return static_cast<int>(impl_->chain.getNrOfSegments()); }

const std::vector<Eigen::Isometry3d>& RobotModel::EvalLinkPoses(const KinematicsWorkspace& ws) const {
  return ws.impl_->X_WL;
}

void RobotModel::CalcLinkPoses(const Eigen::VectorXd& q, KinematicsWorkspace* /*ws*/,
                               std::vector<Eigen::Isometry3d>* X_WL) const {
  X_WL->resize(impl_->chain.getNrOfSegments());
  KDL::Frame X_WF = KDL::Frame::Identity();
  int j = 0;
  for (unsigned s = 0; s < impl_->chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = impl_->chain.getSegment(s);
    if (seg.getJoint().getType() == KDL::Joint::None) {
      X_WF = X_WF * seg.getFrameToTip();
    } else {
      X_WF = X_WF * seg.pose(q(j++));
    }
    Eigen::Isometry3d& X = (*X_WL)[s];
    X.setIdentity();
    for (int r = 0; r < 3; ++r) {
      X.translation()(r) = X_WF.p(r);
      for (int c2 = 0; c2 < 3; ++c2) X.linear()(r, c2) = X_WF.M(r, c2);
    }
  }
}

std::unique_ptr<KinematicsWorkspace> RobotModel::MakeWorkspace() const {
  return std::unique_ptr<KinematicsWorkspace>(
      new KinematicsWorkspace(std::make_unique<KinematicsWorkspace::Impl>(impl_->chain)));
}

Eigen::Isometry3d RobotModel::CalcEndEffectorPose(const Eigen::VectorXd& q, KinematicsWorkspace* workspace) const {
  KinematicsWorkspace::Impl* ws = workspace->impl_.get();
  ws->q.data = q;
  KDL::Frame X;
  ws->fk.JntToCart(ws->q, X);
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    X_WE.translation()(r) = X.p(r);
    for (int c = 0; c < 3; ++c) X_WE.linear()(r, c) = X.M(r, c);
  }
  return X_WE;
}

void RobotModel::CalcEndEffectorKinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& q_dot,
                                           const Eigen::Vector3d& o_hint, KinematicsWorkspace* workspace,
                                           EndEffectorKinematics* out) const {
  const int n = num_joints();
  KinematicsWorkspace::Impl* ws = workspace->impl_.get();
  ws->z.resize(static_cast<size_t>(n));
  ws->o.resize(static_cast<size_t>(n));
  std::vector<bool>& revolute = impl_->revolute;

  // One pass over the chain's segments (KDL's model): the world axis and
  // origin of every joint, and the tool pose.
  KDL::Frame X_WF = KDL::Frame::Identity();
  int j = 0;
  ws->X_WL.resize(impl_->chain.segments.size());
  for (size_t s = 0; s < impl_->chain.segments.size(); ++s) {
    const KDL::Segment& seg = impl_->chain.segments[s];
    const KDL::Joint& joint = seg.getJoint();
    if (joint.getType() == KDL::Joint::None) {
      X_WF = X_WF * seg.getFrameToTip();
    } else {
      const KDL::Vector z_W = X_WF.M * joint.JointAxis();
      const KDL::Vector o_W = X_WF * joint.JointOrigin();
      ws->z[static_cast<size_t>(j)] = Eigen::Vector3d(z_W.x(), z_W.y(), z_W.z());
      ws->o[static_cast<size_t>(j)] = Eigen::Vector3d(o_W.x(), o_W.y(), o_W.z());
      X_WF = X_WF * seg.pose(q(j));
      ++j;
    }
    Eigen::Isometry3d& X = ws->X_WL[s];
    X.setIdentity();
    for (int r = 0; r < 3; ++r) {
      X.translation()(r) = X_WF.p(r);
      for (int c2 = 0; c2 < 3; ++c2) X.linear()(r, c2) = X_WF.M(r, c2);
    }
  }
  Eigen::Isometry3d& X_WE = out->X_WE;
  X_WE.setIdentity();
  for (int r = 0; r < 3; ++r) {
    X_WE.translation()(r) = X_WF.p(r);
    for (int c2 = 0; c2 < 3; ++c2) X_WE.linear()(r, c2) = X_WF.M(r, c2);
  }
  const Eigen::Vector3d p_WE = X_WE.translation();
  const Eigen::Vector3d o = EulerZyxFromRotation(X_WE.linear(), o_hint);
  out->x << p_WE, o;

  // Geometric Jacobian (reference point E, world axes):
  //   revolute  J_j = [z_j x (p_E - o_j); z_j],  prismatic J_j = [z_j; 0].
  Matrix6X& J = out->J_geometric;
  J.resize(6, n);
  for (int k = 0; k < n; ++k) {
    const auto& z = ws->z[static_cast<size_t>(k)];
    if (revolute[static_cast<size_t>(k)]) {
      J.col(k) << z.cross(p_WE - ws->o[static_cast<size_t>(k)]), z;
    } else {
      J.col(k) << z, Eigen::Vector3d::Zero();
    }
  }
  // J_dot q_dot = sum_j J_dot_j q_dot_j with, for joint j, omega_j the angular
  // velocity of the link carrying its axis and v_oj the velocity of its origin:
  //   z_dot_j = omega_j x z_j,
  //   revolute:  d/dt[z x (p_E - o)] = z_dot x (p_E - o) + z x (v_E - v_o)
  //   prismatic: d/dt[z] = z_dot
  const Eigen::Vector3d v_E = J.topRows<3>() * q_dot;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_lin = Eigen::Vector3d::Zero(), a_rot = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const auto& z = ws->z[static_cast<size_t>(k)];
    const auto& ok = ws->o[static_cast<size_t>(k)];
    Eigen::Vector3d v_o = Eigen::Vector3d::Zero();
    for (int i = 0; i < k; ++i) {
      const auto& zi = ws->z[static_cast<size_t>(i)];
      v_o += (revolute[static_cast<size_t>(i)] ? zi.cross(ok - ws->o[static_cast<size_t>(i)]) : zi) * q_dot(i);
    }
    const Eigen::Vector3d z_dot = omega.cross(z);
    if (revolute[static_cast<size_t>(k)]) {
      a_lin += (z_dot.cross(p_WE - ok) + z.cross(v_E - v_o)) * q_dot(k);
      a_rot += z_dot * q_dot(k);
      omega += z * q_dot(k);
    } else {
      a_lin += z_dot * q_dot(k);
    }
  }

  // Analytical Jacobian of the ZYX chart: o_dot = T(o)^-1 omega,
  // o_ddot = T^-1 (omega_dot - T_dot o_dot).
  const Eigen::Matrix3d T_inv = EulerZyxRateMatrix(o).inverse();
  out->J_analytic.resize(6, n);
  out->J_analytic.topRows<3>() = J.topRows<3>();
  out->J_analytic.bottomRows<3>().noalias() = T_inv * J.bottomRows<3>();
  const Eigen::Vector3d o_dot = out->J_analytic.bottomRows<3>() * q_dot;
  out->Jdot_qdot << a_lin, T_inv * (a_rot - EulerZyxRateMatrixDotTimesRate(o, o_dot));
}

void RobotModel::CalcReferenceKinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& q_dot,
                                         KinematicsWorkspace* workspace, Matrix6X* J_geometric,
                                         Vector6* Jdot_qdot) const {
  KinematicsWorkspace::Impl* ws = workspace->impl_.get();
  ws->q.data = q;
  ws->jac.JntToJac(ws->q, ws->J);
  *J_geometric = ws->J.data;
  ws->qv.q.data = q;
  ws->qv.qdot.data = q_dot;
  KDL::Twist t;
  ws->jac_dot.JntToJacDot(ws->qv, t);
  *Jdot_qdot << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z();
}

bool RobotModel::SolveArmIk(const Eigen::Isometry3d& X_WE, const Eigen::VectorXd& q_seed,
                            Eigen::VectorXd* q_out) const {
  const int nb = num_base_joints();
  const int na = static_cast<int>(impl_->arm_chain.getNrOfJoints());
  // Pose of arm_root in the world with the base joints at their seed values.
  KDL::Chain base_chain;
  for (unsigned i = 0; i < impl_->chain.getNrOfSegments() - impl_->arm_chain.getNrOfSegments(); ++i) {
    base_chain.addSegment(impl_->chain.getSegment(i));
  }
  KDL::JntArray qb(base_chain.getNrOfJoints());
  qb.data = q_seed.head(nb);
  KDL::Frame X_WA;
  KDL::ChainFkSolverPos_recursive(base_chain).JntToCart(qb, X_WA);

  KDL::Frame X_WE_kdl;
  for (int r = 0; r < 3; ++r) {
    X_WE_kdl.p(r) = X_WE.translation()(r);
    for (int c = 0; c < 3; ++c) X_WE_kdl.M(r, c) = X_WE.linear()(r, c);
  }
  const KDL::Frame X_AE = X_WA.Inverse() * X_WE_kdl;

  KDL::ChainIkSolverPos_LMA ik(impl_->arm_chain, 1e-10, 1000, 1e-15);
  KDL::JntArray qa_seed(na), qa(na);
  qa_seed.data = q_seed.tail(na);
  const int rc = ik.CartToJnt(qa_seed, X_AE, qa);
  q_out->resize(num_joints());
  *q_out << q_seed.head(nb), qa.data;

  // Check the result ourselves: residual and limits.
  KDL::Frame X_check;
  KDL::ChainFkSolverPos_recursive(impl_->arm_chain).JntToCart(qa, X_check);
  const KDL::Twist err = KDL::diff(X_check, X_AE);
  bool ok = rc >= 0 && err.vel.Norm() < 1e-6 && err.rot.Norm() < 1e-6;
  for (int i = 0; i < num_joints(); ++i) {
    const auto& j = impl_->joints[static_cast<size_t>(i)];
    ok = ok && (*q_out)(i) >= j.lower && (*q_out)(i) <= j.upper;
  }
  return ok;
}

}  // namespace safecell::twin
