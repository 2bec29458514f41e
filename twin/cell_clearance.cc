#include "twin/cell_clearance.h"

#include <stdexcept>

namespace safecell::twin {

CellClearanceQuery::CellClearanceQuery(const CellWorld& world, ClearanceBackend backend)
    : world_(world), query_(MakeClearanceQuery(backend)) {
  // The other backend answers the shape pairs this one fails.
  query_->SetFallback(MakeClearanceQuery(backend == ClearanceBackend::kFcl ? ClearanceBackend::kBullet
                                                                             : ClearanceBackend::kFcl));
  const auto& bodies = world.bodies();
  for (size_t w = 0; w < bodies.size(); ++w) {
    const WorldBody& b = bodies[w];
    if (b.kind == BodyKind::kFloor) continue;
    std::vector<PosedShape> shapes;
    for (const TriangleMesh& part : b.mesh.parts) shapes.push_back({ConvexShape::Hull(part), Eigen::Isometry3d::Identity()});
    const int id = query_->AddBody(b.name, std::move(shapes));
    world_body_.push_back(static_cast<int>(w));
    switch (b.kind) {
      case BodyKind::kRobotLink:
        if (b.robot < 0) throw std::invalid_argument("CellClearanceQuery: link body '" + b.name + "' has no robot index");
        if (static_cast<size_t>(b.robot) >= robot_links_.size()) robot_links_.resize(static_cast<size_t>(b.robot) + 1);
        robot_links_[static_cast<size_t>(b.robot)].push_back(id);
        break;
      case BodyKind::kLoad:
        if (b.index < 0) throw std::invalid_argument("CellClearanceQuery: load body '" + b.name + "' has no load index");
        if (static_cast<size_t>(b.index) >= loads_.size()) loads_.resize(static_cast<size_t>(b.index) + 1);
        loads_[static_cast<size_t>(b.index)].push_back(id);
        break;
      case BodyKind::kHuman:
        if (b.robot < 0) throw std::invalid_argument("CellClearanceQuery: body part '" + b.name + "' has no person index");
        if (static_cast<size_t>(b.robot) >= persons_.size()) persons_.resize(static_cast<size_t>(b.robot) + 1);
        persons_[static_cast<size_t>(b.robot)].push_back(id);
        break;
      case BodyKind::kStation:
        stations_.push_back(id);
        break;
      case BodyKind::kFloor:
        break;
    }
  }
  for (size_t r = 0; r < robot_links_.size(); ++r) {
    if (robot_links_[r].empty()) throw std::invalid_argument("CellClearanceQuery: robot " + std::to_string(r) + " has no link body");
  }
  for (size_t l = 0; l < loads_.size(); ++l) {
    if (loads_[l].size() != 1) {
      throw std::invalid_argument("CellClearanceQuery: load " + std::to_string(l) + " has " +
                                  std::to_string(loads_[l].size()) + " bodies (expected 1)");
    }
  }
  if (persons_.empty()) throw std::invalid_argument("CellClearanceQuery: the world has no body part of the operator");
  for (size_t p = 0; p < persons_.size(); ++p) {
    if (persons_[p].empty()) throw std::invalid_argument("CellClearanceQuery: person " + std::to_string(p) + " has no body part");
  }
  Update();
}

void CellClearanceQuery::Update() {
  const auto& bodies = world_.bodies();
  for (size_t id = 0; id < world_body_.size(); ++id) {
    query_->SetPose(static_cast<int>(id), bodies[static_cast<size_t>(world_body_[id])].X_WB);
  }
}

const std::string& CellClearanceQuery::BodyName(int world_body) const {
  static const std::string unknown = "?";
  if (world_body < 0 || static_cast<size_t>(world_body) >= world_.bodies().size()) return unknown;
  return world_.bodies()[static_cast<size_t>(world_body)].name;
}

SignedDistancePair CellClearanceQuery::Minimum(const std::vector<int>& group_a, const std::vector<int>& group_b) {
  SignedDistancePair r = query_->ComputeMinimum(group_a, group_b);
  // Query ids to world body indices.
  r.body_a = r.body_a < 0 ? -1 : world_body_[static_cast<size_t>(r.body_a)];
  r.body_b = r.body_b < 0 ? -1 : world_body_[static_cast<size_t>(r.body_b)];
  return r;
}

std::string CellClearanceQuery::Describe(const ClearanceFailureRecord& r) const {
  auto name = [&](int id) {
    return id < 0 || static_cast<size_t>(id) >= world_body_.size() ? std::string("a group")
                                                                    : BodyName(world_body_[static_cast<size_t>(id)]);
  };
  return r.Describe(name(r.body_a), name(r.body_b));
}

// A group against every person: per person, and the least of them (unknown
// when one is: that one might have been the least).
SignedDistancePair CellClearanceQuery::AgainstPersons(const std::vector<int>& group,
                                                      std::vector<SignedDistancePair>* per_person) {
  SignedDistancePair least;
  least.valid = false;
  bool known = true;
  per_person->clear();
  for (const auto& parts : persons_) {
    per_person->push_back(Minimum(group, parts));
    const SignedDistancePair& r = per_person->back();
    if (!r.valid) known = false;
    else if (!least.valid || r.distance < least.distance) least = r;
  }
  if (per_person->size() == 1) return per_person->front();  // an unknown answer keeps its ids
  return known ? least : SignedDistancePair{};
}

void CellClearanceQuery::ComputeRobot(size_t r, CellClearance* c) {
  const auto& links = robot_links_[r];
  c->robot_human[r] = AgainstPersons(links, &c->robot_person[r]);
  if (!stations_.empty()) c->robot_station[r] = Minimum(links, stations_);
}

void CellClearanceQuery::ComputeLoad(size_t l, CellClearance* c) {
  const auto& load = loads_[l];
  c->load_computed[l] = 1;
  c->load_human[l] = AgainstPersons(load, &c->load_person[l]);
  // A load resting on a station touches it (coplanar faces, within the
  // meshes' float rounding): the backends answer that as about 0, valid
  // (FCL through its overlap path; see clearance_fcl.cc), never by a
  // solver that can abort.
  if (!stations_.empty()) c->load_station[l] = Minimum(load, stations_);
}

void CellClearanceQuery::Summarize(CellClearance* c) const {
  // The overall minimum is the least of the groups' minima (the robots in
  // order, then the computed loads; the first of equals), and unknown if any
  // of them is (that one might have been the least).
  c->human = SignedDistancePair{};
  c->human.valid = false;
  bool human_known = true;
  auto keep_nearest = [&](const SignedDistancePair& r) {
    if (!r.valid) {
      human_known = false;
    } else if (!c->human.valid || r.distance < c->human.distance) {
      c->human = r;
    }
  };
  for (const auto& r : c->robot_human) keep_nearest(r);
  for (size_t l = 0; l < c->load_human.size(); ++l) {
    if (c->load_computed[l]) keep_nearest(c->load_human[l]);
  }
  if (!human_known) c->human = SignedDistancePair{};
  c->unknown = 0;
  for (const auto* v : {&c->robot_human, &c->robot_station}) {
    for (const auto& r : *v) c->unknown += r.valid ? 0 : 1;
  }
  for (size_t l = 0; l < c->load_human.size(); ++l) {
    if (!c->load_computed[l]) continue;
    c->unknown += c->load_human[l].valid ? 0 : 1;
    if (l < c->load_station.size()) c->unknown += c->load_station[l].valid ? 0 : 1;
  }
  c->unknown += c->human.valid ? 0 : 1;
}

CellClearance CellClearanceQuery::Compute(int only_load) {
  query_->ClearFailureLog();
  CellClearance c;
  c.robot_human.resize(robot_links_.size());
  c.robot_person.resize(robot_links_.size());
  if (!stations_.empty()) c.robot_station.resize(robot_links_.size());
  for (size_t r = 0; r < robot_links_.size(); ++r) ComputeRobot(r, &c);
  c.load_human.resize(loads_.size());
  c.load_person.resize(loads_.size());
  if (!stations_.empty()) c.load_station.resize(loads_.size());
  c.load_computed.assign(loads_.size(), 0);
  for (size_t l = 0; l < loads_.size(); ++l) {
    if (only_load != kAllLoads && static_cast<int>(l) != only_load) continue;
    ComputeLoad(l, &c);
  }
  Summarize(&c);
  return c;
}

void CellClearanceQuery::Recompute(const std::vector<char>& robots, bool loads, CellClearance* c) {
  query_->ClearFailureLog();
  for (size_t r = 0; r < robot_links_.size() && r < robots.size() && r < c->robot_human.size(); ++r) {
    if (robots[r]) ComputeRobot(r, c);
  }
  if (loads) {
    for (size_t l = 0; l < loads_.size() && l < c->load_computed.size(); ++l) {
      if (c->load_computed[l]) ComputeLoad(l, c);
    }
  }
  Summarize(c);
}

}  // namespace safecell::twin
