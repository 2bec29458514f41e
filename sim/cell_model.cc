#include "sim/cell_model.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace safecell::sim {

std::string SupportStationAt(const scenario::ScenarioConfig& config, const Eigen::Vector3d& p) {
  std::string name;
  double best = kSupportReach;
  for (const auto& st : config.stations) {
    using Kind = scenario::StationConfig::Kind;
    if (st.kind == Kind::kOperatorBase || st.kind == Kind::kWaypoint) continue;
    const double d = (st.position.head<2>() - p.head<2>()).norm();
    if (d <= best) best = d, name = st.name;
  }
  return name;
}

std::unique_ptr<CellModel> BuildCellModel(const scenario::ScenarioConfig& config) {
  auto m = std::make_unique<CellModel>();
  m->config = config;
  m->dt = config.time_step;
  m->num_workers = static_cast<int>(config.workers.size());
  m->robot = std::make_unique<twin::RobotModel>(
      twin::RobotModel::FromUrdfFile(config.urdf_path, config.root_link, config.tool_link, config.arm_root_link));
  const int nq = m->robot->num_joints();
  const int nb = m->robot->num_base_joints();
  if (nq - nb != 6 || nb != 2) {
    throw scenario::ScenarioError(config.source,
                                  {"robots.urdf: '" + config.urdf_path +
                                   "' must give 2 base joints and 6 arm joints between root and tool, got " +
                                   std::to_string(nb) + " and " + std::to_string(nq - nb)});
  }

  // The task function, the graph, the nominal path.
  m->task = std::make_unique<control::TaskFunction>(m->num_workers);
  m->graph = std::make_unique<control::CommGraph>(m->num_workers, config.edges);
  std::vector<control::LoadWaypoint> wps;
  for (const auto& w : config.waypoints) wps.push_back({w.position, w.yaw, w.move, w.dwell});
  std::vector<control::GraspFrame> grasps;
  for (const auto& w : config.workers) grasps.push_back({w.grasp_p_L, w.grasp_o});
  m->path = std::make_unique<control::LoadTransportPath>(*m->task, wps, grasps);
  m->gain_condition = control::CheckGainCondition(*m->graph, config.controller.gains.observer.k_o,
                                                  config.controller.gains.observer.k_sigma);

  // Loads: where they start, and when the formation picks them up or puts them down.
  std::map<std::string, int> load_index;
  for (const auto& l : config.loads) {
    load_index[l.name] = static_cast<int>(m->X_W_loads0.size());
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = l.position;
    X.linear() = Eigen::AngleAxisd(l.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    m->X_W_loads0.push_back(X);
  }
  auto support = [&](const Eigen::Vector3d& p) { return SupportStationAt(config, p); };
  for (size_t k = 0; k < config.waypoints.size(); ++k) {
    const auto& w = config.waypoints[k];
    const double s_mid = m->path->ArrivalS(static_cast<int>(k)) + 0.5 * w.dwell;
    if (!w.release.empty()) m->load_actions.push_back({s_mid, load_index.at(w.release), false, support(w.position)});
    if (!w.grasp.empty()) m->load_actions.push_back({s_mid, load_index.at(w.grasp), true, support(w.position)});
  }
  m->grasp_points_L.resize(3, m->num_workers);
  for (int i = 0; i < m->num_workers; ++i) m->grasp_points_L.col(i) = config.workers[static_cast<size_t>(i)].grasp_p_L;
  m->world_every = std::max(1L, std::lround(config.world_period / config.time_step));
  return m;
}

}  // namespace safecell::sim
