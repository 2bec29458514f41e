#pragma once
// Link-level clearances of the cell: the signed distances between the
// robots' links, the loads, the stations and the operator's body parts,
// computed on the exact convex parts of their meshes (one convex hull per
// mesh part, no margin) by a ClearanceQuery backend (FCL or Bullet). This is
// the validation's measure; CellWorld's contacts (margin-inflated Bullet
// hulls) are a separate, coarser signal.
//
// Each clearance is one group query through the backend's broadphase: a
// robot's links (or a load) as group A, the operator's parts (or every
// station) as group B. The floor is not registered.

#include <memory>
#include <string>
#include <vector>

#include "twin/cell_world.h"
#include "twin/clearance_query.h"

namespace safecell::twin {

// One evaluation of the cell's clearances. In every pair, body_a and body_b
// are CellWorld body indices (world.bodies()[i].name names them; -1 when a
// failed query cannot name a pair); body_a is the robot link or the load,
// body_b the body part or the station, so nhat_BA_W points from the operator
// (or the station) towards the robot (or the load).
struct CellClearance {
  SignedDistancePair human;                       // every robot link and every computed load vs every body part
  std::vector<SignedDistancePair> robot_human;    // (robots) the robot's links vs every body part of every person
  std::vector<SignedDistancePair> load_human;     // (loads) the load vs every body part of every person
  // The same per person: [robot][person], [load][person] (robot_human[r] is
  // the least of robot_person[r]; with one person they are equal).
  std::vector<std::vector<SignedDistancePair>> robot_person, load_person;
  std::vector<SignedDistancePair> robot_station;  // (robots) the robot's links vs every station; empty without stations
  // (loads) the load vs every station; empty without stations. A load
  // resting on a station shows about 0 here (valid; 1.3e-8 m deep for the
  // cell's meshes, their float coordinates): the caller decides when that
  // counts.
  std::vector<SignedDistancePair> load_station;
  // (loads) whether the load's entries were computed (Compute(only_load)
  // leaves the others out: not valid, not computed, not unknown).
  std::vector<char> load_computed;
  // Computed entries above that are not valid (the query failed or a pose
  // is not finite): their clearance is unknown. `human` is unknown as soon
  // as one robot_human or computed load_human entry is.
  int unknown = 0;
  bool all_valid() const { return unknown == 0; }
};

class CellClearanceQuery {
 public:
  // Registers every body of `world` but the floor (each mesh part one
  // convex hull, in the body frame) with a new query of `backend`. Keeps a
  // reference to `world`, which must outlive this object. Throws
  // std::invalid_argument naming the body if a part is not a closed convex
  // mesh.
  CellClearanceQuery(const CellWorld& world, ClearanceBackend backend);

  // Copies the world's current body poses (WorldBody::X_WB) into the query.
  // Precondition: the world has been posed for this tick (SetRobotLinkPoses,
  // SetLoadPose, SetHumanPose).
  void Update();
  static constexpr int kAllLoads = -2;
  // The clearances at the poses of the last Update(): every robot, and the
  // loads: all of them (kAllLoads), only load `only_load`, or none (-1; a
  // load resting on a station is part of the cell, not a hazard).
  CellClearance Compute(int only_load = kAllLoads);
  // `*c` from an earlier Compute of these loads, brought up to the poses of
  // the last Update() for the robots with robots[r] set and, with `loads`,
  // the loads it computed; the other entries stay as they were (the
  // caller's motion bound proves they cannot matter). `human` and `unknown`
  // are then of every entry, recomputed or kept.
  void Recompute(const std::vector<char>& robots, bool loads, CellClearance* c);

  int num_robots() const { return static_cast<int>(robot_links_.size()); }
  int num_loads() const { return static_cast<int>(loads_.size()); }
  int num_persons() const { return static_cast<int>(persons_.size()); }
  // The world body's name ("wo1/upper_arm", "chest", "ps1"), or "?" for -1.
  const std::string& BodyName(int world_body) const;
  const ClearanceQuery& query() const { return *query_; }
  // The shape pairs of the last Compute() that neither backend answered
  // (each backend's record in turn; query().failure_log()), in words with
  // the world's body names.
  const std::vector<ClearanceFailureRecord>& failures() const { return query_->failure_log(); }
  const std::vector<ClearanceFailureRecord>& rescues() const { return query_->rescue_log(); }
  std::string Describe(const ClearanceFailureRecord& r) const;

 private:
  SignedDistancePair Minimum(const std::vector<int>& group_a, const std::vector<int>& group_b);
  SignedDistancePair AgainstPersons(const std::vector<int>& group, std::vector<SignedDistancePair>* per_person);
  void ComputeRobot(size_t r, CellClearance* c);
  void ComputeLoad(size_t l, CellClearance* c);
  void Summarize(CellClearance* c) const;

  const CellWorld& world_;
  std::unique_ptr<ClearanceQuery> query_;
  std::vector<int> world_body_;                 // query id -> world body index
  std::vector<std::vector<int>> robot_links_;   // [robot] -> query ids of its links
  std::vector<std::vector<int>> loads_;         // [load] -> {query id}
  std::vector<std::vector<int>> persons_;       // [person] -> query ids of her parts
  std::vector<int> stations_;                   // query ids
};

}  // namespace safecell::twin
