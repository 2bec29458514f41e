#pragma once
// Stages 4 and 7, the world (truth): the Bullet world posed from the tick's
// link frames, load poses and body pose (stage 4, before perception: the
// watchers render it), then its contacts when due (stage 7). Reads: the
// kinematics' link frames, the loads (which one is carried), the operator's
// body. Writes: the posed scene, contact onsets (events) and their classes.
//
// What a contact means (docs/CONTACTS.md):
//  - A person touched by a robot link or the carried load: *critical* when
//    the robot's (or load's) point at the contact moves faster than the
//    standstill speed (validation.ssm.standstill_speed, 1 mm/s) at any
//    detection of the episode, else *standing* (she walked into a robot at
//    standstill; ISO/TS 15066's SSM does not count it). The speed is the
//    point fixed in the robot's body, differenced over the last world
//    period; unknown (the first detection) counts as moving.
//  - A load resting on a station (not carried) is furniture: a person who
//    touches it is a human-station contact, never a person contact.
//  - Robots against the cell's furniture (robot-station, robot-load: a link
//    that is not the gripper against a load) are never planned; the carried
//    load against a station or another load is planned when the station is
//    the support of the carry's pick-up or put-down (LoadAction::support),
//    or the other load rests on it (a stack), else unplanned.
// An episode is one pair's contact from its onset until it has been apart
// for kRearm_s.

#include <array>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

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

// The event of a contact's onset (contact_<kind>).
control::EventKind ContactEvent(twin::ContactKind kind);
static_assert(static_cast<int>(control::EventKind::kContactLoadLoad) -
                      static_cast<int>(control::EventKind::kContactRobotHuman) ==
                  twin::kNumContactKinds - 1,
              "one contact event per twin::ContactKind, in its order");

// The counts of one contact kind over a run (episodes: onsets).
struct ContactCounts {
  long onsets = 0;
  long ticks = 0;      // control ticks spent in contact (each detection counts the world period)
  long critical = 0;   // person kinds: the robot or carried load moved during the episode
  long standing = 0;   // person kinds: it stood still throughout (she walked into it)
  long planned = 0;    // load-station, load-load: the carry's own support
  long unplanned = 0;  // furniture kinds: anything else (robot-station, robot-load: every episode)
};

// Per person: her contacts with a robot or the carried load.
struct PersonContacts {
  long critical = 0, standing = 0;
};

class WorldStage {
 public:
  static constexpr double kRearm_s = 0.05;  // a pair apart for longer than this touches again as a new onset

  // Loads every mesh and builds the Bullet world (MeshError/ModelError name the file).
  explicit WorldStage(const CellModel& model);
  ~WorldStage();

  void Pose(const KinematicsStage& kinematics, const std::vector<Eigen::Isometry3d>& X_W_loads,
            const std::vector<OperatorOutput>& persons, int carried_load);
  // Contact detection on the posed scene; onsets become events.
  void DetectContacts(double t, control::EventSink* events);

  const twin::CellWorld& world() const { return *world_; }
  // By twin::ContactKind (a resting load touched by a person counts as kHumanStation).
  const std::array<ContactCounts, twin::kNumContactKinds>& contacts() const { return counts_; }
  const ContactCounts& contacts(twin::ContactKind kind) const { return counts_[static_cast<size_t>(kind)]; }
  const std::vector<PersonContacts>& person_contacts() const { return persons_; }  // (persons)

 private:
  struct Episode {
    twin::ContactKind kind = twin::ContactKind::kRobotHuman;  // as classified (a load picked up under her hand changes it)
    double last_t = 0.0;
    bool critical = false;
    bool counted_standing = false;
  };
  // The speed of the point p_W fixed in world body b over the last world period (NaN: unknown).
  double PointSpeed(int body, const Eigen::Vector3d& p_W) const;
  // Whether the carried load's contact with station (or load) body `other` is its carry's own support.
  bool Planned(int other) const;
  void OnGraspChange(int carried_load, const std::vector<Eigen::Isometry3d>& X_W_loads);

  const CellModel& model_;
  std::unique_ptr<twin::CellWorld> world_;
  std::map<std::pair<int, int>, Episode> episodes_;  // pair -> its episode
  std::array<ContactCounts, twin::kNumContactKinds> counts_{};
  std::vector<PersonContacts> persons_;
  std::vector<Eigen::Isometry3d> X_W_prev_;  // every body's pose at the last detection
  double t_prev_ = 0.0;
  int carried_ = -1;
  std::vector<std::string> supports_;       // the carried load's planned supports (station names)
  std::vector<std::string> resting_on_;     // (loads) the station a resting load is on ("" unknown)
};

}  // namespace safecell::sim
