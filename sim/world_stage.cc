#include "sim/world_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "control/format.h"

namespace safecell::sim {

twin::WorldSpec MakeWorldSpec(const CellModel& model) {
  const scenario::ScenarioConfig& config = model.config;
  twin::WorldSpec spec;
  spec.margin = config.world_margin;
  spec.floor_size = config.floor_size;
  spec.floor_mesh = config.mesh_dir + "/cell/floor.glb";
  for (const auto& st : config.stations) {
    using Kind = scenario::StationConfig::Kind;
    if (st.kind == Kind::kOperatorBase || st.kind == Kind::kWaypoint) continue;  // no solid
    twin::StationSpec s;
    s.name = st.name;
    s.mesh = config.mesh_dir + "/cell/station.glb";
    s.X_WS.translation() = st.position;
    spec.stations.push_back(s);
  }
  for (const auto& oc : config.occluders) {
    twin::StationSpec s;
    s.name = oc.name;
    s.mesh = config.mesh_dir + "/cell/box.glb";
    s.X_WS.translation() = Eigen::Vector3d(oc.position.x(), oc.position.y(), 0.0);
    s.X_WS.linear() = Eigen::AngleAxisd(oc.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.scale = oc.size;
    s.rgb = Eigen::Vector3d(0.45, 0.42, 0.40);
    spec.stations.push_back(s);
  }
  for (size_t i = 0; i < config.loads.size(); ++i) {
    spec.loads.push_back({config.loads[i].name, config.mesh_dir + "/cell/load.glb", model.X_W_loads0[i]});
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
  persons_.resize(static_cast<size_t>(world_->num_persons()));
  // Where each load rests at the start: the solid station under it.
  for (const Eigen::Isometry3d& X : model.X_W_loads0) resting_on_.push_back(SupportStationAt(model.config, X.translation()));
}

WorldStage::~WorldStage() = default;

void WorldStage::Pose(const KinematicsStage& kinematics, const std::vector<Eigen::Isometry3d>& X_W_loads,
                      const std::vector<OperatorOutput>& persons, int carried_load) {
  for (int i = 0; i < model_.num_workers; ++i) world_->SetRobotLinkPoses(i, kinematics.EvalLinkPoses(i));
  for (size_t l = 0; l < X_W_loads.size(); ++l) world_->SetLoadPose(static_cast<int>(l), X_W_loads[l]);
  for (size_t p = 0; p < persons.size(); ++p) world_->SetHumanPose(static_cast<int>(p), persons[p].body);
  if (carried_load != carried_) OnGraspChange(carried_load, X_W_loads);
}

void WorldStage::OnGraspChange(int carried_load, const std::vector<Eigen::Isometry3d>& X_W_loads) {
  // A load put down rests on the station under it now.
  if (carried_ >= 0) {
    const auto l = static_cast<size_t>(carried_);
    resting_on_[l] = SupportStationAt(model_.config, X_W_loads[l].translation());
  }
  carried_ = carried_load;
  world_->SetCarriedLoad(carried_load);
  supports_.clear();
  for (const LoadAction& a : model_.load_actions) {
    if (a.load == carried_load && !a.support.empty()) supports_.push_back(a.support);
  }
}

bool WorldStage::Planned(int other) const {
  const twin::WorldBody& b = world_->bodies()[static_cast<size_t>(other)];
  std::string station = b.name;
  if (b.kind == twin::BodyKind::kLoad) station = resting_on_[static_cast<size_t>(b.index)];
  if (station.empty()) return false;
  return std::find(supports_.begin(), supports_.end(), station) != supports_.end();
}

double WorldStage::PointSpeed(int body, const Eigen::Vector3d& p_W) const {
  const auto b = static_cast<size_t>(body);
  if (X_W_prev_.size() != world_->bodies().size()) return std::numeric_limits<double>::quiet_NaN();
  const double period = model_.dt * static_cast<double>(model_.world_every);
  const Eigen::Vector3d p_B = world_->bodies()[b].X_WB.inverse() * p_W;
  return (p_W - X_W_prev_[b] * p_B).norm() / period;
}

control::EventKind ContactEvent(twin::ContactKind kind) {
  return static_cast<control::EventKind>(static_cast<int>(control::EventKind::kContactRobotHuman) +
                                         static_cast<int>(kind));
}

void WorldStage::DetectContacts(double t, control::EventSink* events) {
  using twin::ContactKind;
  const auto& contacts = world_->DetectContacts();
  const double dt_world = model_.dt * static_cast<double>(model_.world_every);
  const double standstill = model_.config.validation.ssm.standstill_speed;
  const auto& bodies = world_->bodies();
  // Detections are world_every ticks apart; a gap in them (a run whose
  // world is posed less often) makes the speeds unknown.
  if (!X_W_prev_.empty() && std::abs(t - t_prev_ - dt_world) > 0.5 * model_.dt) X_W_prev_.clear();
  for (const twin::Contact& c : contacts) {
    const twin::WorldBody& A = bodies[static_cast<size_t>(c.body_a)];
    const twin::WorldBody& B = bodies[static_cast<size_t>(c.body_b)];
    ContactKind kind = c.kind;
    // A resting load is furniture: her touch is a human-station contact.
    if (kind == ContactKind::kLoadHuman && A.index != carried_) kind = ContactKind::kHumanStation;
    ContactCounts& n = counts_[static_cast<size_t>(kind)];
    n.ticks += model_.world_every;
    const auto key = std::make_pair(c.body_a, c.body_b);
    auto it = episodes_.find(key);
    // A new episode when apart long enough, or when the pair's meaning
    // changed under it (the formation picks up the load she is touching:
    // furniture becomes the carried load).
    const bool onset =
        it == episodes_.end() || t - it->second.last_t > kRearm_s + dt_world || it->second.kind != kind;
    if (onset) {
      it = episodes_.insert_or_assign(key, Episode{}).first;
      it->second.kind = kind;
    }
    Episode& ep = it->second;
    ep.last_t = t;
    const bool person = kind == ContactKind::kRobotHuman || kind == ContactKind::kLoadHuman;
    std::string what;
    if (person) {
      // The robot's (or the carried load's) point at the contact.
      const double v = PointSpeed(c.body_a, c.p_W);
      const bool moving = !(v <= standstill);  // unknown counts as moving
      PersonContacts& pc = persons_[static_cast<size_t>(B.robot)];
      char speed[64];
      std::snprintf(speed, sizeof(speed), std::isnan(v) ? "speed unknown" : "%.4f m/s", v);
      if (onset) {
        ep.critical = moving;
        ++(moving ? n.critical : n.standing);
        ++(moving ? pc.critical : pc.standing);
        ep.counted_standing = !moving;
        what = moving ? Fmt("critical: %s moving at %s", A.name.c_str(), speed)
                      : Fmt("standing: %s at standstill (%s); she walked into it", A.name.c_str(), speed);
      } else if (moving && !ep.critical) {
        // It began to move while touching her: the episode is critical.
        ep.critical = true;
        --n.standing, --pc.standing;
        ++n.critical, ++pc.critical;
        if (events) {
          events->Emit(t, control::EventKind::kContactCritical,
                       Fmt("%s <-> %s: %s began to move (%s) while touching her: the contact is critical",
                           A.name.c_str(), B.name.c_str(), A.name.c_str(), speed));
        }
      }
    } else if (onset) {
      if (kind == ContactKind::kLoadStation || kind == ContactKind::kLoadLoad) {
        const bool planned = Planned(c.body_b);
        ++(planned ? n.planned : n.unplanned);
        what = planned ? "planned: the carry's own support" : "unplanned: not where the plan puts it down or picks it up";
      } else if (kind == ContactKind::kRobotStation || kind == ContactKind::kRobotLoad) {
        ++n.unplanned;
        what = "unplanned: a robot against the cell's furniture";
      } else if (kind == ContactKind::kHumanStation) {
        what = c.kind == ContactKind::kLoadHuman ? "furniture: a load resting on " +
                                                       (resting_on_[static_cast<size_t>(A.index)].empty()
                                                            ? std::string("the cell")
                                                            : resting_on_[static_cast<size_t>(A.index)])
                                                 : "furniture";
      }
    }
    if (!onset) continue;
    ++n.onsets;
    if (events) {
      events->Emit(t, ContactEvent(kind),
                   Fmt("%s <-> %s: depth %.1f mm at (%.3f, %.3f, %.3f)%s%s", A.name.c_str(), B.name.c_str(),
                       1e3 * c.depth, c.p_W.x(), c.p_W.y(), c.p_W.z(), what.empty() ? "" : "; ", what.c_str()));
    }
  }
  X_W_prev_.clear();
  for (const auto& b : bodies) X_W_prev_.push_back(b.X_WB);
  t_prev_ = t;
}

}  // namespace safecell::sim
