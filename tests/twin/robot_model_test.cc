#include "twin/robot_model.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

#include <filesystem>
#include <fstream>
#include <random>

#include "twin/euler_zyx.h"

namespace safecell::twin {
namespace {

const std::string kUrdf = std::string(SAFECELL_SOURCE_DIR) + "/assets/worker/smart5six_worker.urdf";

// The standard-DH data of the Smart5 SiX.
const double kA[6] = {0.150, 0.590, 0.130, 0, 0, 0};
const double kD[6] = {0.450, 0, 0, 0.6471, 0, 0.095};
const double kAlpha[6] = {-M_PI / 2, 0, -M_PI / 2, M_PI / 2, -M_PI / 2, 0};
const double kOffset[6] = {0, -M_PI / 2, -M_PI / 2, 0, 0, 0};

Eigen::Isometry3d DhTool(const Eigen::VectorXd& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translate(Eigen::Vector3d(q(0), q(1), 0.50));  // base joints, mounting height
  for (int i = 0; i < 6; ++i) {
    X.rotate(Eigen::AngleAxisd(q(2 + i) + kOffset[i], Eigen::Vector3d::UnitZ()));
    X.translate(Eigen::Vector3d(kA[i], 0, kD[i]));
    X.rotate(Eigen::AngleAxisd(kAlpha[i], Eigen::Vector3d::UnitX()));
  }
  X.translate(Eigen::Vector3d(0, 0, 0.150));  // TCP
  X.rotate(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  return X;
}

class RobotModelTest : public ::testing::Test {
 protected:
  RobotModelTest() : model(RobotModel::FromUrdfFile(kUrdf)), ws(model.MakeWorkspace()) {}
  Eigen::VectorXd RandomQ(std::mt19937_64* rng) {
    Eigen::VectorXd q(8);
    for (int i = 0; i < 8; ++i) {
      const auto& j = model.joints()[static_cast<size_t>(i)];
      const double lo = std::max(j.lower, -3.0), hi = std::min(j.upper, 3.0);
      q(i) = std::uniform_real_distribution<double>(lo, hi)(*rng);
    }
    q(6) = std::uniform_real_distribution<double>(-2.0, -0.3)(*rng);  // keep |pitch| away from pi/2 often
    return q;
  }
  EndEffectorKinematics Kin(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::Vector3d& hint) {
    EndEffectorKinematics k;
    model.CalcEndEffectorKinematics(q, qd, hint, ws.get(), &k);
    return k;
  }
  RobotModel model;
  std::unique_ptr<KinematicsWorkspace> ws;
};

TEST_F(RobotModelTest, JointsAndLimitsFromTheUrdf) {
  ASSERT_EQ(model.num_joints(), 8);
  EXPECT_EQ(model.num_base_joints(), 2);
  const auto& j = model.joints();
  EXPECT_TRUE(j[0].prismatic && j[1].prismatic);
  const double deg = M_PI / 180.0;
  const double lo[6] = {-170, -85, -170, -210, -130, -2700}, hi[6] = {170, 155, 0, 210, 130, 2700};
  const double vel[6] = {140, 160, 170, 450, 375, 550};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(j[2 + i].lower, lo[i] * deg, 1e-5) << j[2 + i].name;
    EXPECT_NEAR(j[2 + i].upper, hi[i] * deg, 1e-5) << j[2 + i].name;
    EXPECT_NEAR(j[2 + i].velocity, vel[i] * deg, 1e-5) << j[2 + i].name;
  }
}

TEST_F(RobotModelTest, ForwardKinematicsIsTheStandardDhChain) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = RandomQ(&rng);
    const Eigen::Isometry3d X = model.CalcEndEffectorPose(q, ws.get());
    const Eigen::Isometry3d X_dh = DhTool(q);
    EXPECT_TRUE(X.translation().isApprox(X_dh.translation(), 1e-12)) << trial;
    EXPECT_TRUE(X.linear().isApprox(X_dh.linear(), 1e-12)) << trial;
  }
}

TEST_F(RobotModelTest, WristCentreReachIs140) {
  // Wrist centre: 0.245 m behind the TCP along the flange axis (= +z of the tool).
  // Kinematic reach a1 + a2 + sqrt(a3^2 + d4^2) = 1.400 m needs the forearm in
  // line with the upper arm, at q3 = +11.4 deg, just past J3's upper limit (0):
  // within the limits the reach is 0.15 + sqrt((0.59 + 0.6471)^2 + 0.13^2) = 1.394 m.
  auto reach = [&](double q3_max) {
    double r = 0.0;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
    for (double q2 = 1.2; q2 <= 2.0; q2 += 0.0005) {
      for (double q3 = -0.5; q3 <= q3_max + 1e-12; q3 += 0.0005) {
        q(3) = q2;
        q(4) = q3;
        const Eigen::Isometry3d X = model.CalcEndEffectorPose(q, ws.get());
        r = std::max(r, (X.translation() + 0.245 * X.linear().col(2)).head<2>().norm());
      }
    }
    return r;
  };
  EXPECT_NEAR(reach(0.3), 0.15 + 0.59 + std::hypot(0.13, 0.6471), 1e-6);
  EXPECT_NEAR(reach(0.3), 1.40, 1e-4);
  EXPECT_NEAR(reach(0.0), 0.15 + std::hypot(0.59 + 0.6471, 0.13), 1e-6);
}

// Geometric and analytical Jacobians and J_A_dot q_dot against central
// differences (h = 1e-6: truncation ~h^2, rounding ~1e-16/h: ~1e-9).
TEST_F(RobotModelTest, JacobiansMatchFiniteDifferences) {
  std::mt19937_64 rng(2);
  const double h = 1e-6;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = RandomQ(&rng);
    const Eigen::VectorXd qd = Eigen::VectorXd::Random(8);
    const auto k = Kin(q, qd, Eigen::Vector3d::Zero());
    if (std::abs(k.x(4)) > 1.3) continue;  // near the chart singularity
    for (int j = 0; j < 8; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const auto kp = Kin(qp, qd, k.x.tail<3>()), km = Kin(qm, qd, k.x.tail<3>());
      const Eigen::Vector3d v_fd = (kp.X_WE.translation() - km.X_WE.translation()) / (2 * h);
      const Eigen::Matrix3d W = (kp.X_WE.linear() - km.X_WE.linear()) / (2 * h) * k.X_WE.linear().transpose();
      const Eigen::Vector3d w_fd(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((k.J_geometric.col(j).head<3>() - v_fd).norm(), 1e-8) << trial << " joint " << j;
      EXPECT_LT((k.J_geometric.col(j).tail<3>() - w_fd).norm(), 1e-8) << trial << " joint " << j;
      EXPECT_LT((k.J_analytic.col(j) - (kp.x - km.x) / (2 * h)).norm(), 1e-7) << trial << " joint " << j;
    }
    // d/dt J_A along q(t) = q + t q_dot.
    const auto kp = Kin(q + h * qd, qd, k.x.tail<3>()), km = Kin(q - h * qd, qd, k.x.tail<3>());
    const Vector6 jdq_fd = (kp.J_analytic - km.J_analytic) / (2 * h) * qd;
    EXPECT_LT((k.Jdot_qdot - jdq_fd).norm(), 1e-6 * (1.0 + jdq_fd.norm())) << trial;
  }
}

// The closed-form fast path against KDL's own solvers.
TEST_F(RobotModelTest, FastPathAgreesWithKdlSolvers) {
  std::mt19937_64 rng(3);
  const double h = 1e-6;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = RandomQ(&rng);
    const Eigen::VectorXd qd = Eigen::VectorXd::Random(8);
    Matrix6X J_kdl;
    Vector6 jdq_kdl;
    model.CalcReferenceKinematics(q, qd, ws.get(), &J_kdl, &jdq_kdl);
    const auto k = Kin(q, qd, Eigen::Vector3d::Zero());
    EXPECT_TRUE(k.J_geometric.isApprox(J_kdl, 1e-12)) << trial;
    // KDL's d/dt(J) q_dot against finite differences of the geometric J.
    const auto kp = Kin(q + h * qd, qd, Eigen::Vector3d::Zero()), km = Kin(q - h * qd, qd, Eigen::Vector3d::Zero());
    const Vector6 fd = (kp.J_geometric - km.J_geometric) / (2 * h) * qd;
    EXPECT_LT((jdq_kdl - fd).norm(), 1e-6 * (1.0 + fd.norm())) << trial;
  }
}

TEST_F(RobotModelTest, ArmIkReachesAGraspFromAbove) {
  Eigen::VectorXd seed(8);
  const double deg = M_PI / 180.0;
  seed << -3.0, 3.25, 90 * deg, 50 * deg, -110 * deg, 0, -60 * deg, 0;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(-3.0, 2.25, 0.85);
  Eigen::VectorXd q;
  ASSERT_TRUE(model.SolveArmIk(target, seed, &q));
  EXPECT_EQ(q.head(2), seed.head(2));  // the base does not move
  const Eigen::Isometry3d X = model.CalcEndEffectorPose(q, ws.get());
  EXPECT_LT((X.translation() - target.translation()).norm(), 1e-6);
  EXPECT_LT((X.linear() - target.linear()).norm(), 1e-6);
}

// ---- Bad URDFs: each message names the file and the element ----

class BadUrdf : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const auto dir = std::filesystem::temp_directory_path() / "safecell_bad_urdf";
    std::filesystem::create_directories(dir);
    const auto path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::string MessageOf(const std::string& path) {
    try {
      RobotModel::FromUrdfFile(path);
    } catch (const ModelError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(BadUrdf, MissingFile) {
  const std::string msg = MessageOf("/nonexistent/robot.urdf");
  EXPECT_NE(msg.find("/nonexistent/robot.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST_F(BadUrdf, MalformedXml) {
  const auto path = Write("malformed.urdf", "<robot name='r'><link name='world'></robot");
  const std::string msg = MessageOf(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("could not be parsed"), std::string::npos) << msg;
}

TEST_F(BadUrdf, MissingToolLink) {
  const auto path = Write("notool.urdf",
                          "<robot name='r'><link name='world'/><link name='a'/>"
                          "<joint name='j' type='prismatic'><parent link='world'/><child link='a'/>"
                          "<axis xyz='1 0 0'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>");
  const std::string msg = MessageOf(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("'tool'"), std::string::npos) << msg;
}

TEST_F(BadUrdf, JointWithoutVelocityLimit) {
  const auto path = Write("novel.urdf",
                          "<robot name='r'><link name='world'/><link name='tool'/>"
                          "<joint name='j1' type='revolute'><parent link='world'/><child link='tool'/>"
                          "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='0' effort='1'/></joint></robot>");
  const std::string msg = MessageOf(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("'j1'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("velocity"), std::string::npos) << msg;
}

// Found by tests/fuzz/fuzz_urdf (a timeout): joints whose parents loop
// (a -> tool -> a; urdfdom accepts it, its root being elsewhere). The walk
// from the tool up to the root never ended; now it is a ModelError.
TEST_F(BadUrdf, JointsThatFormALoopAreAnErrorNotAHang) {
  const auto path = Write("loop.urdf",
                          "<robot name='r'><link name='world'/><link name='a'/><link name='tool'/>"
                          "<joint name='j1' type='revolute'><parent link='tool'/><child link='a'/>"
                          "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint>"
                          "<joint name='j2' type='revolute'><parent link='a'/><child link='tool'/>"
                          "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>");
  const std::string msg = MessageOf(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_TRUE(msg.find("loop") != std::string::npos || msg.find("not below") != std::string::npos ||
              msg.find("could not be parsed") != std::string::npos)
      << msg;
  // The fuzzer's own input: the worker URDF with base_x's parent the tool.
  const std::string worker = testing::ReadFile(SAFECELL_SOURCE_DIR "/tests/fuzz/corpus/urdf/loop.urdf");
  const auto dir = std::filesystem::temp_directory_path() / "safecell_bad_urdf" / "worker";
  std::filesystem::create_directories(dir);
  std::error_code ec;
  std::filesystem::create_directory_symlink(SAFECELL_SOURCE_DIR "/assets/meshes", dir.parent_path() / "meshes", ec);
  const std::string loop = (dir / "loop.urdf").string();
  std::ofstream(loop) << worker;
  const std::string m2 = MessageOf(loop);
  EXPECT_NE(m2.find("loop"), std::string::npos) << m2;
}

}  // namespace
}  // namespace safecell::twin
