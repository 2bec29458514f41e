#pragma once
// The twin's world: the floor, the stations, every robot link, the loads and
// every part of the operator's body, as kinematic bodies in one Bullet
// collision world (Bullet stays in cell_world.cc). Each tick the caller
// poses the bodies and asks for contacts.
//
// Collision shapes: one convex hull per mesh part (the generator authors
// every link and body part as closed convex parts, so the hulls are a convex
// decomposition, not a single hull of the whole link). Every hull's Bullet
// collision margin is set to `margin` (default 1 mm) instead of Bullet's
// 0.04 m, which would inflate every shape by 4 cm; a contact is reported when
// the margin-inflated hulls overlap, i.e. at a gap below 2 margins.
//
// Pairs that are never tested: links of the same robot (adjacent links touch
// by design), a gripper and a load, two persons, anything and the floor (the
// bases and feet stand on it). A load and a station or another load are
// tested only while one of them is the carried load (SetCarriedLoad): loads
// rest on stations and on each other, and a resting pair's contact says
// nothing. The kinds (ContactKind) name the two bodies' kinds; what a
// contact means for the person (a moving robot, furniture) is the caller's
// to judge (sim/world_stage.h).

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "twin/human_avatar.h"
#include "twin/mesh.h"
#include "twin/robot_model.h"

namespace safecell::twin {

enum class BodyKind { kRobotLink, kLoad, kHuman, kStation, kFloor };

struct WorldBody {
  BodyKind kind = BodyKind::kFloor;
  std::string name;      // e.g. "wo1/upper_arm", "load1", "chest", "ps1"
  int robot = -1;        // kRobotLink: robot index; kHuman: person index
  int index = -1;        // kRobotLink: chain segment; kLoad: load index; kHuman: HumanPart
  bool gripper = false;  // kRobotLink: the tool link (holds the load)
  MeshSet mesh;          // in the body frame
  Eigen::Vector3d rgb = Eigen::Vector3d::Constant(0.7);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
};

// The kinds of body pairs the world tests. body_a of a Contact is the first
// kind named (the robot link in kRobotHuman, the load in kLoadStation).
enum class ContactKind {
  kRobotHuman,    // a robot link and a body part
  kLoadHuman,     // a load (carried or resting) and a body part
  kRobotRobot,    // links of two robots
  kRobotStation,  // a robot link and a station or occluder
  kRobotLoad,     // a robot link (not the gripper) and a load
  kHumanStation,  // a body part and a station or occluder
  kLoadStation,   // the carried load and a station or occluder
  kLoadLoad,      // the carried load and another load
};
inline constexpr int kNumContactKinds = 8;
const char* ToString(ContactKind kind);  // "robot-human", ...

struct Contact {
  ContactKind kind = ContactKind::kRobotHuman;
  int body_a = -1, body_b = -1;
  double depth = 0.0;  // m, > 0: overlap of the margin-inflated hulls
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

// A fixed solid: a station, or an occluder (a box mesh scaled to its size).
// Both are BodyKind::kStation: contacts with them are robot-station and
// human-station, their clearance is the robots' station clearance.
struct StationSpec {
  std::string name, mesh;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();      // of the mesh's vertices, in its own frame
  Eigen::Vector3d rgb = Eigen::Vector3d(0.55, 0.55, 0.5);  // as the cameras see it
};
struct LoadSpec {
  std::string name, mesh;
  Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
};

// A person in the cell: her body's meshes scaled to her stature, her vest's colour.
struct PersonSpec {
  std::string name = "operator";
  double stature = 1.75;  // m
  Vest vest = Vest::kOrange;
};

struct WorldSpec {
  double margin = 0.001;  // m
  Eigen::Vector2d floor_size = Eigen::Vector2d(16, 12);
  std::string floor_mesh;  // a 1 x 1 m tile, scaled to floor_size
  std::vector<StationSpec> stations;
  std::vector<LoadSpec> loads;
  std::string human_mesh_dir;  // <part>.glb for each HumanPart, authored at 1.75 m
  // The persons; their parts are named "chest", ... with one person and
  // "<name>/chest", ... with several.
  std::vector<PersonSpec> persons = {PersonSpec{}};
};

class CellWorld {
 public:
  // Loads every mesh (assimp) and builds the collision world. Throws
  // MeshError or ModelError naming the file and the link or part.
  CellWorld(const RobotModel& model, const std::vector<std::string>& robot_names, const WorldSpec& spec);
  ~CellWorld();
  CellWorld(const CellWorld&) = delete;
  CellWorld& operator=(const CellWorld&) = delete;

  const std::vector<WorldBody>& bodies() const { return bodies_; }
  int num_triangles_per_robot() const { return robot_triangles_; }

  void SetRobotLinkPoses(int robot, const std::vector<Eigen::Isometry3d>& X_WL);  // per chain segment
  void SetLoadPose(int load, const Eigen::Isometry3d& X_WL);
  void SetHumanPose(const HumanPose& pose) { SetHumanPose(0, pose); }
  void SetHumanPose(int person, const HumanPose& pose);
  int num_persons() const { return static_cast<int>(human_bodies_.size()); }
  // The world body of person `person`'s part.
  int human_body(int person, HumanPart part) const {
    return human_bodies_[static_cast<size_t>(person)][static_cast<size_t>(part)];
  }
  // The load the formation carries now (-1: none): its pairs with the
  // stations and the other loads are tested while it is carried.
  void SetCarriedLoad(int load);
  int carried_load() const { return carried_load_; }
  // The world body of load `load`.
  int load_body(int load) const { return load_bodies_[static_cast<size_t>(load)]; }

  // Runs collision detection on the current poses; one Contact per touching
  // pair (its deepest point).
  const std::vector<Contact>& DetectContacts();

 private:
  struct Impl;
  int AddBody(WorldBody body, const Eigen::Isometry3d& X_BC, const Eigen::Vector3d& scale);
  void SetPose(int body, const Eigen::Isometry3d& X_WB);

  std::vector<WorldBody> bodies_;
  std::vector<std::vector<int>> robot_bodies_;  // [robot][segment] -> body or -1
  std::vector<int> load_bodies_;
  std::vector<std::vector<int>> human_bodies_;  // [person][part] -> body
  std::vector<Contact> contacts_;
  int carried_load_ = -1;
  int robot_triangles_ = 0;
  double margin_ = 0.001;
  std::unique_ptr<Impl> impl_;
};

const char* ToString(BodyKind kind);

}  // namespace safecell::twin
