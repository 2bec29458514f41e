#pragma once
// Stages 4 and 7, the world (truth): the Bullet world posed from the tick's
// link frames, load poses and body pose (stage 4, before perception: the
// watchers render it), then its contacts when due (stage 7). Reads: the
// kinematics' link frames, the loads, the operator's body. Writes: the posed
// scene, contact onsets (events) and counts by kind.

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "control/event_sink.h"
#include "sim/cell_model.h"
#include "sim/kinematics_stage.h"
#include "sim/operator_stage.h"
#include "twin/cell_world.h"
#include "twin/human_body.h"

namespace safecell::sim {

// The world's specification from the model: floor, solid stations, loads at
// their start, the body's meshes and stature.
twin::WorldSpec MakeWorldSpec(const CellModel& model);

class WorldStage {
 public:
  static constexpr double kRearm_s = 0.05;  // a pair apart for longer than this touches again as a new onset

  // Loads every mesh and builds the Bullet world (MeshError/ModelError name the file).
  explicit WorldStage(const CellModel& model);
  ~WorldStage();

  void Pose(const KinematicsStage& kinematics, const std::vector<Eigen::Isometry3d>& X_W_loads,
            const std::vector<OperatorOutput>& persons);
  // Contact detection on the posed scene; onsets become events.
  void DetectContacts(double t, control::EventSink* events);

  const twin::CellWorld& world() const { return *world_; }
  const std::map<std::string, long>& contact_onsets() const { return contact_onsets_; }  // by kind
  const std::map<std::string, long>& contact_ticks() const { return contact_ticks_; }    // ticks in contact, by kind

 private:
  const CellModel& model_;
  std::unique_ptr<twin::CellWorld> world_;
  std::map<std::pair<int, int>, double> contact_last_;  // pair -> last time in contact
  std::map<std::string, long> contact_onsets_, contact_ticks_;
};

}  // namespace safecell::sim
