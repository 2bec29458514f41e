#include "sim/world_stage.h"

#include "sim/format.h"

namespace safecell::sim {

twin::WorldSpec MakeWorldSpec(const CellModel& model) {
  const scenario::ScenarioConfig& config = model.config;
  twin::WorldSpec spec;
  spec.margin = config.world_margin;
  spec.floor_size = config.floor_size;
  spec.floor_mesh = config.mesh_dir + "/cell/floor.obj";
  for (const auto& st : config.stations) {
    using Kind = scenario::StationConfig::Kind;
    if (st.kind == Kind::kOperatorBase || st.kind == Kind::kWaypoint) continue;  // no solid
    twin::StationSpec s;
    s.name = st.name;
    s.mesh = config.mesh_dir + "/cell/station.obj";
    s.X_WS.translation() = st.position;
    spec.stations.push_back(s);
  }
  for (const auto& oc : config.occluders) {
    twin::StationSpec s;
    s.name = oc.name;
    s.mesh = config.mesh_dir + "/cell/box.obj";
    s.X_WS.translation() = Eigen::Vector3d(oc.position.x(), oc.position.y(), 0.0);
    s.X_WS.linear() = Eigen::AngleAxisd(oc.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.scale = oc.size;
    s.rgb = Eigen::Vector3d(0.45, 0.42, 0.40);
    spec.stations.push_back(s);
  }
  for (size_t i = 0; i < config.loads.size(); ++i) {
    spec.loads.push_back({config.loads[i].name, config.mesh_dir + "/cell/load.obj", model.X_W_loads0[i]});
  }
  spec.human_mesh_dir = config.mesh_dir + "/human";
  spec.persons.clear();
  for (const auto& p : config.persons) spec.persons.push_back({p.name, p.stature, p.vest});
  return spec;
}

WorldStage::WorldStage(const CellModel& model) : model_(model) {
  std::vector<std::string> names;
  for (const auto& w : model.config.workers) names.push_back(w.name);
  world_ = std::make_unique<twin::CellWorld>(*model.robot, names, MakeWorldSpec(model));
}

WorldStage::~WorldStage() = default;

void WorldStage::Pose(const KinematicsStage& kinematics, const std::vector<Eigen::Isometry3d>& X_W_loads,
                      const std::vector<OperatorOutput>& persons) {
  for (int i = 0; i < model_.num_workers; ++i) world_->SetRobotLinkPoses(i, kinematics.EvalLinkPoses(i));
  for (size_t l = 0; l < X_W_loads.size(); ++l) world_->SetLoadPose(static_cast<int>(l), X_W_loads[l]);
  for (size_t p = 0; p < persons.size(); ++p) world_->SetHumanPose(static_cast<int>(p), persons[p].body);
}

void WorldStage::DetectContacts(double t, control::EventSink* events) {
  const auto& contacts = world_->DetectContacts();
  const double dt_world = model_.dt * static_cast<double>(model_.world_every);
  for (const twin::Contact& c : contacts) {
    contact_ticks_[c.kind] += model_.world_every;
    const auto key = std::make_pair(c.body_a, c.body_b);
    auto it = contact_last_.find(key);
    const bool onset = it == contact_last_.end() || t - it->second > kRearm_s + dt_world;
    contact_last_[key] = t;
    if (!onset) continue;
    ++contact_onsets_[c.kind];
    if (events) {
      const auto& A = world_->bodies()[static_cast<size_t>(c.body_a)];
      const auto& B = world_->bodies()[static_cast<size_t>(c.body_b)];
      events->Emit(t, "contact_" + c.kind,
                   Fmt("%s <-> %s: depth %.1f mm at (%.3f, %.3f, %.3f)", A.name.c_str(), B.name.c_str(),
                       1e3 * c.depth, c.p_W.x(), c.p_W.y(), c.p_W.z()));
    }
  }
}

}  // namespace safecell::sim
