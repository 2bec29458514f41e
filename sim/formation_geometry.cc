#include "sim/formation_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "twin/mesh_io.h"

namespace safecell::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Bounds {
  double z_lo = kInf, z_hi = -kInf;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(kInf), hi = Eigen::Vector2d::Constant(-kInf);
  void Add(const Eigen::Vector3d& p) {
    z_lo = std::min(z_lo, p.z());
    z_hi = std::max(z_hi, p.z());
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
};

// Every collision-mesh vertex of robot i's links in `links` (or of all the
// others when `complement`), in the load frame X_WL.
std::vector<Eigen::Vector3d> LinkVertices_L(const CellModel& model, const KinematicsStage& kinematics, int robot,
                                            const std::set<std::string>& links, bool complement,
                                            const Eigen::Isometry3d& X_WL) {
  std::vector<Eigen::Vector3d> out;
  const auto& X_W = kinematics.EvalLinkPoses(robot);
  const Eigen::Isometry3d X_LW = X_WL.inverse();
  for (const auto& g : model.robot->link_geometry()) {
    if (g.collision_mesh.empty()) continue;
    if (links.count(g.link) == (complement ? 1u : 0u)) continue;
    const twin::MeshSet mesh = twin::LoadMeshSet(g.collision_mesh, "link '" + g.link + "'");
    const Eigen::Isometry3d X = X_LW * X_W[static_cast<size_t>(g.segment)] * g.X_LC;
    for (const auto& part : mesh.parts) {
      for (const auto& v : part.vertices) out.push_back(X * v.cwiseProduct(g.collision_scale));
    }
  }
  return out;
}

}  // namespace

control::FormationEnvelope BuildFormationEnvelope(const CellModel& model, const KinematicsStage& kinematics) {
  const double margin = model.config.envelope_margin;
  const auto L0 = model.path->LoadAt(0.0);
  Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
  X_WL.translation() = L0.p;
  X_WL.linear() = Eigen::AngleAxisd(L0.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::set<std::string> base_links = {model.config.arm_root_link, "arm_base", "shoulder"};
  int base_segment = -1;
  for (const auto& g : model.robot->link_geometry()) {
    if (g.link == model.config.arm_root_link) base_segment = g.segment;
  }
  if (base_segment < 0) {
    throw scenario::ScenarioError(model.config.source, {"robots.arm_root_link: '" + model.config.arm_root_link +
                                                        "' carries no mesh; the protective layer needs the base's "
                                                        "geometry (or set safety.method: paper)"});
  }
  std::vector<control::EnvelopePart> parts;
  for (int i = 0; i < model.num_workers; ++i) {
    const std::string& name = model.config.workers[static_cast<size_t>(i)].name;
    // The joint-1 axis: the base's origin (the base joints are x, y).
    const Eigen::Vector2d base_W = kinematics.EvalLinkPoses(i)[static_cast<size_t>(base_segment)].translation().head<2>();
    const Eigen::Vector2d axis_L = (X_WL.inverse() * Eigen::Vector3d(base_W.x(), base_W.y(), 0.0)).head<2>();
    const Eigen::Vector2d grasp_L = model.grasp_points_L.col(i).head<2>();

    control::EnvelopePart base;
    base.name = name + "/base";
    base.a_L = base.b_L = axis_L;
    base.z_relative = false;
    base.z_lo = kInf;
    base.z_hi = -kInf;
    for (const auto& v : LinkVertices_L(model, kinematics, i, base_links, false, X_WL)) {
      base.radius = std::max(base.radius, (v.head<2>() - axis_L).norm());
      base.z_lo = std::min(base.z_lo, v.z() + X_WL.translation().z());
      base.z_hi = std::max(base.z_hi, v.z() + X_WL.translation().z());
    }
    base.radius += margin + model.config.base_drift_margin;
    control::EnvelopePart arm;
    arm.name = name + "/arm";
    arm.a_L = axis_L;
    arm.b_L = grasp_L;
    arm.z_relative = true;
    arm.z_lo = kInf;
    arm.z_hi = -kInf;
    for (const auto& v : LinkVertices_L(model, kinematics, i, base_links, true, X_WL)) {
      const Eigen::Vector2d q = control::ClosestPointOnSegment(axis_L, grasp_L, v.head<2>());
      arm.radius = std::max(arm.radius, (v.head<2>() - q).norm());
      arm.z_lo = std::min(arm.z_lo, v.z());
      arm.z_hi = std::max(arm.z_hi, v.z());
    }
    arm.radius += margin;
    arm.z_lo -= margin;
    if (base.z_lo > base.z_hi || arm.z_lo > arm.z_hi) {
      throw scenario::ScenarioError(model.config.source,
                                    {"robots.urdf: worker '" + name +
                                     "' has no collision meshes on its base or arm links; the protective layer needs "
                                     "them (or set safety.method: paper)"});
    }
    parts.push_back(base);
    parts.push_back(arm);
  }
  // The load: a disc round its frame's origin over its mesh's plan extent.
  control::EnvelopePart load;
  load.name = "load";
  load.z_relative = true;
  load.z_lo = kInf;
  load.z_hi = -kInf;
  const twin::MeshSet mesh = twin::LoadMeshSet(model.config.mesh_dir + "/cell/load.glb", "the load");
  for (const auto& part : mesh.parts) {
    for (const auto& v : part.vertices) {
      load.radius = std::max(load.radius, v.head<2>().norm());
      load.z_lo = std::min(load.z_lo, v.z());
      load.z_hi = std::max(load.z_hi, v.z());
    }
  }
  load.radius += margin;
  load.z_lo -= margin;
  load.z_hi += margin;
  parts.push_back(load);
  return control::FormationEnvelope(std::move(parts));
}

control::CellObstacles BuildCellObstacles(const CellModel& model) {
  const scenario::ScenarioConfig& config = model.config;
  control::CellObstacles out;
  Bounds station;
  const twin::MeshSet mesh = twin::LoadMeshSet(config.mesh_dir + "/cell/station.glb", "station");
  for (const auto& part : mesh.parts)
    for (const auto& v : part.vertices) station.Add(v);
  for (const auto& st : config.stations) {
    using Kind = scenario::StationConfig::Kind;
    if (st.kind == Kind::kOperatorBase || st.kind == Kind::kWaypoint) continue;  // no solid
    control::PlanBox b;
    b.center = st.position.head<2>() + 0.5 * (station.lo + station.hi);
    b.half = 0.5 * (station.hi - station.lo);
    b.z_lo = st.position.z() + station.z_lo;
    b.z_hi = st.position.z() + station.z_hi;
    out.boxes.push_back(b);
    out.names.push_back(st.name);
  }
  // Each occluder: the world-axis box round its (yawed) footprint, which
  // holds it (exact when its yaw is a multiple of 90 degrees).
  for (const auto& oc : config.occluders) {
    const double c = std::abs(std::cos(oc.yaw)), s = std::abs(std::sin(oc.yaw));
    control::PlanBox b;
    b.center = oc.position;
    b.half = 0.5 * Eigen::Vector2d(c * oc.size.x() + s * oc.size.y(), s * oc.size.x() + c * oc.size.y());
    b.z_lo = 0.0;
    b.z_hi = oc.size.z();
    out.boxes.push_back(b);
    out.names.push_back(oc.name);
  }
  // The floor's outside: a slab 1 m thick beyond each edge.
  const Eigen::Vector2d h = 0.5 * config.floor_size;
  const double big = 1e3;
  const struct {
    Eigen::Vector2d c, half;
    const char* name;
  } walls[4] = {{{h.x() + 0.5, 0.0}, {0.5, h.y() + 1.0}, "floor edge +x"},
                {{-h.x() - 0.5, 0.0}, {0.5, h.y() + 1.0}, "floor edge -x"},
                {{0.0, h.y() + 0.5}, {h.x() + 1.0, 0.5}, "floor edge +y"},
                {{0.0, -h.y() - 0.5}, {h.x() + 1.0, 0.5}, "floor edge -y"}};
  for (const auto& w : walls) {
    control::PlanBox b;
    b.center = w.c;
    b.half = w.half;
    b.z_lo = -big;
    b.z_hi = big;
    out.boxes.push_back(b);
    out.names.push_back(w.name);
  }
  return out;
}

}  // namespace safecell::sim
