#pragma once
// The small cell the world and clearance tests share: two workers (wo1 at
// the origin with its arm upright, wo2 6 m away along -x), a station 10 m
// along x, a load 10 m along y, and the operator's parts (not posed here;
// `far` puts every part 20 m away).

#include <memory>
#include <string>
#include <vector>

#include "twin/cell_world.h"
#include "twin/shape_builder.h"

namespace safecell::twin::testing {

struct TwoRobotCell {
  TwoRobotCell() : model(RobotModel::FromUrdfFile(Root() + "/assets/worker/smart5six_worker.urdf")) {
    spec.floor_mesh = Root() + "/assets/meshes/cell/floor.glb";
    spec.human_mesh_dir = Root() + "/assets/meshes/human";
    StationSpec ps;
    ps.name = "ps1";
    ps.mesh = Root() + "/assets/meshes/cell/station.glb";
    ps.X_WS = Translation(10, 0, 0);
    spec.stations = {ps};
    spec.loads = {{"load1", Root() + "/assets/meshes/cell/load.glb", Translation(0, 10, 0.85)}};
    world = std::make_unique<CellWorld>(model, std::vector<std::string>{"wo1", "wo2"}, spec);
    PoseRobot(0, Eigen::VectorXd::Zero(8));
    Eigen::VectorXd q2 = Eigen::VectorXd::Zero(8);
    q2(0) = -6.0;
    PoseRobot(1, q2);
    for (auto& p : far) p = Translation(0, -20, 0);
  }
  static std::string Root() { return SAFECELL_SOURCE_DIR; }

  void PoseRobot(int robot, const Eigen::VectorXd& q) {
    auto ws = model.MakeWorkspace();
    std::vector<Eigen::Isometry3d> X;
    model.CalcLinkPoses(q, ws.get(), &X);
    world->SetRobotLinkPoses(robot, X);
  }
  // Every part far away but `part`, posed at X.
  HumanPose Only(HumanPart part, const Eigen::Isometry3d& X) const {
    HumanPose pose = far;
    pose[static_cast<size_t>(part)] = X;
    return pose;
  }

  RobotModel model;
  WorldSpec spec;
  std::unique_ptr<CellWorld> world;
  HumanPose far;
};

}  // namespace safecell::twin::testing
