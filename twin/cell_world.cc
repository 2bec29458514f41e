#include "twin/cell_world.h"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <map>
#include <tuple>

#include "twin/mesh_io.h"

namespace safecell::twin {

const char* ToString(BodyKind kind) {
  switch (kind) {
    case BodyKind::kRobotLink:
      return "robot";
    case BodyKind::kLoad:
      return "load";
    case BodyKind::kHuman:
      return "human";
    case BodyKind::kStation:
      return "station";
    case BodyKind::kFloor:
      return "floor";
  }
  return "?";
}

const char* ToString(ContactKind kind) {
  switch (kind) {
    case ContactKind::kRobotHuman:
      return "robot-human";
    case ContactKind::kLoadHuman:
      return "load-human";
    case ContactKind::kRobotRobot:
      return "robot-robot";
    case ContactKind::kRobotStation:
      return "robot-station";
    case ContactKind::kRobotLoad:
      return "robot-load";
    case ContactKind::kHumanStation:
      return "human-station";
    case ContactKind::kLoadStation:
      return "load-station";
    case ContactKind::kLoadLoad:
      return "load-load";
  }
  return "?";
}

namespace {

btTransform ToBullet(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  const Eigen::Vector3d& p = X.translation();
  return btTransform(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                     btVector3(p.x(), p.y(), p.z()));
}

// The kind of a pair, and whether it is ever tested (false: never). The
// pair's bodies in the kind's order: *first is the body of the kind's first
// word.
bool PairKind(const WorldBody& a, const WorldBody& b, ContactKind* kind, bool* swapped) {
  const BodyKind ka = a.kind, kb = b.kind;
  auto is = [&](BodyKind x, BodyKind y, ContactKind k) {
    if (ka == x && kb == y) return *kind = k, *swapped = false, true;
    if (ka == y && kb == x) return *kind = k, *swapped = true, true;
    return false;
  };
  if (ka == BodyKind::kFloor || kb == BodyKind::kFloor) return false;
  if (is(BodyKind::kRobotLink, BodyKind::kRobotLink, ContactKind::kRobotRobot)) return a.robot != b.robot;
  if (is(BodyKind::kRobotLink, BodyKind::kHuman, ContactKind::kRobotHuman)) return true;
  if (is(BodyKind::kLoad, BodyKind::kHuman, ContactKind::kLoadHuman)) return true;
  if (is(BodyKind::kRobotLink, BodyKind::kStation, ContactKind::kRobotStation)) return true;
  if (is(BodyKind::kHuman, BodyKind::kStation, ContactKind::kHumanStation)) return true;
  if (is(BodyKind::kLoad, BodyKind::kStation, ContactKind::kLoadStation)) return true;
  if (is(BodyKind::kLoad, BodyKind::kLoad, ContactKind::kLoadLoad)) return true;
  if (is(BodyKind::kRobotLink, BodyKind::kLoad, ContactKind::kRobotLoad)) {
    const WorldBody& link = ka == BodyKind::kRobotLink ? a : b;
    return !link.gripper;
  }
  return false;  // human-human, station-station
}

}  // namespace

// Bullet's collision world with its broadphase boxes kept fat: each body's
// box is its exact one (Bullet's contact threshold included) grown by
// kAabbSlack, and is posed again only once the body may have moved more than
// that since (its origin's travel plus its rotation's change times its
// radius). The broadphase then offers a superset of the pairs exact boxes
// would; the narrow phase, which alone makes contact points (and only
// within the contact threshold, inside the exact boxes), sees every pair it
// would have seen, so the contacts are the same while most ticks pose no box.
class LazyAabbWorld final : public btCollisionWorld {
 public:
  using btCollisionWorld::btCollisionWorld;
  static constexpr btScalar kAabbSlack = 0.02;  // m

  void updateAabbs() override {
    const int n = m_collisionObjects.size();
    if (static_cast<int>(posed_.size()) != n) posed_.assign(static_cast<size_t>(n), Posed{});
    for (int i = 0; i < n; ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      Posed& p = posed_[static_cast<size_t>(i)];
      const btTransform& X = o->getWorldTransform();
      if (p.radius < 0.0) {
        btVector3 lo, hi;
        o->getCollisionShape()->getAabb(btTransform::getIdentity(), lo, hi);
        p.radius = 0.0;
        for (int c = 0; c < 8; ++c) {
          const btVector3 corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
          p.radius = std::max(p.radius, corner.length());
        }
      } else {
        // How far any point of the body can have moved since its box was posed.
        btScalar rot = 0.0;
        for (int r = 0; r < 3; ++r) rot += (X.getBasis()[r] - p.X.getBasis()[r]).length2();
        const btScalar travel = (X.getOrigin() - p.X.getOrigin()).length() + std::sqrt(rot) * p.radius;
        if (travel <= kAabbSlack) continue;
      }
      btVector3 lo, hi;
      o->getCollisionShape()->getAabb(X, lo, hi);
      const btVector3 grow(gContactBreakingThreshold + kAabbSlack, gContactBreakingThreshold + kAabbSlack,
                           gContactBreakingThreshold + kAabbSlack);
      getBroadphase()->setAabb(o->getBroadphaseHandle(), lo - grow, hi + grow, m_dispatcher1);
      p.X = X;
    }
  }

 private:
  struct Posed {
    btTransform X = btTransform::getIdentity();  // the pose its box was posed at
    btScalar radius = -1.0;                     // m, of the shape about its origin (< 0: not posed yet)
  };
  std::vector<Posed> posed_;
};

struct CellWorld::Impl {
  // Only the collision half of Bullet: no dynamics, every body kinematic.
  // Its pools sized for a cell (a few hundred pairs near contact at once;
  // beyond a pool Bullet allocates from the heap): the default 4096 each
  // are 4 MB written through at every world's construction.
  static btDefaultCollisionConstructionInfo PoolSizes() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 512;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 512;
    return info;
  }
  btDefaultCollisionConfiguration config{PoolSizes()};
  // The dispatcher knows its world, for the near callback (no global: runs
  // on several threads each have their own world).
  struct Dispatcher : btCollisionDispatcher {
    using btCollisionDispatcher::btCollisionDispatcher;
    const CellWorld* world = nullptr;
  };
  Dispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  LazyAabbWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;

  struct Filter : btOverlapFilterCallback {
    const std::vector<WorldBody>* bodies = nullptr;
    bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override {
      const auto* o0 = static_cast<const btCollisionObject*>(p0->m_clientObject);
      const auto* o1 = static_cast<const btCollisionObject*>(p1->m_clientObject);
      ContactKind kind;
      bool swapped;
      return PairKind((*bodies)[static_cast<size_t>(o0->getUserIndex())],
                      (*bodies)[static_cast<size_t>(o1->getUserIndex())], &kind, &swapped);
    }
  } filter;

  // A load's pairs with the stations and the other loads are kept by the
  // broadphase (they are always candidates), but their narrow phase runs
  // only while one of the two is the carried load: a resting pair's
  // manifold is neither refreshed nor read (DetectContacts skips it too).
  static bool Wanted(const CellWorld& w, int a, int b) {
    const BodyKind ka = w.bodies_[static_cast<size_t>(a)].kind, kb = w.bodies_[static_cast<size_t>(b)].kind;
    const bool resting_pair = (ka == BodyKind::kLoad && (kb == BodyKind::kStation || kb == BodyKind::kLoad)) ||
                              (kb == BodyKind::kLoad && ka == BodyKind::kStation);
    if (!resting_pair) return true;
    const int carried = w.carried_load_ >= 0 ? w.load_bodies_[static_cast<size_t>(w.carried_load_)] : -1;
    return a == carried || b == carried;
  }
  static void NearCallback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher,
                           const btDispatcherInfo& info) {
    const auto* o0 = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
    const auto* o1 = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
    const CellWorld* w = static_cast<Dispatcher&>(dispatcher).world;
    if (w && !Wanted(*w, o0->getUserIndex(), o1->getUserIndex())) return;
    btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
  }
};


CellWorld::CellWorld(const RobotModel& model, const std::vector<std::string>& robot_names, const WorldSpec& spec)
    : margin_(spec.margin), impl_(std::make_unique<Impl>()) {
  impl_->filter.bodies = &bodies_;
  impl_->world.getPairCache()->setOverlapFilterCallback(&impl_->filter);
  impl_->dispatcher.world = this;
  impl_->dispatcher.setNearCallback(&Impl::NearCallback);
  const Eigen::Vector3d one = Eigen::Vector3d::Ones();

  // Floor, stations, loads.
  {
    WorldBody floor;
    floor.kind = BodyKind::kFloor;
    floor.name = "floor";
    floor.mesh = LoadMeshSet(spec.floor_mesh, "the floor");
    floor.rgb = Eigen::Vector3d(0.75, 0.75, 0.72);
    AddBody(floor, Eigen::Isometry3d::Identity(), Eigen::Vector3d(spec.floor_size.x(), spec.floor_size.y(), 1.0));
  }
  for (const auto& st : spec.stations) {
    WorldBody b;
    b.kind = BodyKind::kStation;
    b.name = st.name;
    b.mesh = LoadMeshSet(st.mesh, "station '" + st.name + "'");
    b.rgb = st.rgb;
    const int id = AddBody(b, Eigen::Isometry3d::Identity(), st.scale);
    SetPose(id, st.X_WS);
  }
  for (size_t i = 0; i < spec.loads.size(); ++i) {
    WorldBody b;
    b.kind = BodyKind::kLoad;
    b.name = spec.loads[i].name;
    b.index = static_cast<int>(i);
    b.mesh = LoadMeshSet(spec.loads[i].mesh, "load '" + b.name + "'");
    b.rgb = Eigen::Vector3d(0.15, 0.45, 0.75);
    load_bodies_.push_back(AddBody(b, Eigen::Isometry3d::Identity(), one));
    SetPose(load_bodies_.back(), spec.loads[i].X_WL);
  }

  // Robot links: one body per link with a collision mesh (visual mesh for display).
  const auto& geom = model.link_geometry();
  robot_bodies_.assign(robot_names.size(), std::vector<int>(static_cast<size_t>(model.num_segments()), -1));
  std::map<std::string, MeshSet> cache;  // the same link meshes for every robot
  for (size_t r = 0; r < robot_names.size(); ++r) {
    for (const LinkGeometry& g : geom) {
      if (g.collision_mesh.empty()) continue;
      const std::string owner = "link '" + g.link + "' of URDF '" + model.urdf_path() + "'";
      auto it = cache.find(g.collision_mesh);
      if (it == cache.end()) it = cache.emplace(g.collision_mesh, LoadMeshSet(g.collision_mesh, owner)).first;
      WorldBody b;
      b.kind = BodyKind::kRobotLink;
      b.name = robot_names[r] + "/" + g.link;
      b.robot = static_cast<int>(r);
      b.index = g.segment;
      b.gripper = g.segment == model.num_segments() - 1;
      b.mesh = it->second;
      for (auto& p : b.mesh.parts)
        for (auto& v : p.vertices) v = g.X_LC * v.cwiseProduct(g.collision_scale);
      b.rgb = g.rgba.head<3>();
      if (r == 0) robot_triangles_ += static_cast<int>(b.mesh.num_triangles());
      robot_bodies_[r][static_cast<size_t>(g.segment)] = AddBody(b, Eigen::Isometry3d::Identity(), one);
    }
  }

  // The persons: the generator's parts, scaled to each one's stature.
  const bool several = spec.persons.size() > 1;
  for (size_t p = 0; p < spec.persons.size(); ++p) {
    const PersonSpec& person = spec.persons[p];
    const double k = person.stature / 1.75;
    human_bodies_.emplace_back();
    for (int i = 0; i < kNumHumanParts; ++i) {
      const auto part = static_cast<HumanPart>(i);
      WorldBody b;
      b.kind = BodyKind::kHuman;
      b.name = several ? person.name + "/" + ToString(part) : std::string(ToString(part));
      b.robot = static_cast<int>(p);
      b.index = i;
      b.mesh = LoadMeshSet(spec.human_mesh_dir + "/" + ToString(part) + ".glb",
                           std::string("body part '") + b.name + "'");
      b.rgb = HumanPartColor(part, person.vest);
      human_bodies_.back().push_back(AddBody(b, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Constant(k)));
    }
  }
}

CellWorld::~CellWorld() = default;

int CellWorld::AddBody(WorldBody body, const Eigen::Isometry3d& X_BC, const Eigen::Vector3d& scale) {
  if (scale != Eigen::Vector3d::Ones()) {
    for (auto& p : body.mesh.parts)
      for (auto& v : p.vertices) v = v.cwiseProduct(scale);
  }
  const int id = static_cast<int>(bodies_.size());
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false);
  for (const TriangleMesh& part : body.mesh.parts) {
    auto hull = std::make_unique<btConvexHullShape>();
    for (const auto& v : part.vertices) hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
    hull->recalcLocalAabb();
    hull->setMargin(margin_);
    compound->addChildShape(ToBullet(X_BC), hull.get());
    impl_->shapes.push_back(std::move(hull));
  }
  auto obj = std::make_unique<btCollisionObject>();
  obj->setCollisionShape(compound.get());
  obj->setUserIndex(id);
  obj->setCollisionFlags(btCollisionObject::CF_KINEMATIC_OBJECT);
  // The body must be known before Bullet sees the object: the broadphase
  // tests a new proxy against the others at once, through the pair filter.
  bodies_.push_back(std::move(body));
  impl_->world.addCollisionObject(obj.get());
  impl_->shapes.push_back(std::move(compound));
  impl_->objects.push_back(std::move(obj));
  return id;
}

void CellWorld::SetPose(int body, const Eigen::Isometry3d& X_WB) {
  bodies_[static_cast<size_t>(body)].X_WB = X_WB;
  impl_->objects[static_cast<size_t>(body)]->setWorldTransform(ToBullet(X_WB));
}

void CellWorld::SetRobotLinkPoses(int robot, const std::vector<Eigen::Isometry3d>& X_WL) {
  const auto& ids = robot_bodies_[static_cast<size_t>(robot)];
  for (size_t s = 0; s < ids.size() && s < X_WL.size(); ++s) {
    if (ids[s] >= 0) SetPose(ids[s], X_WL[s]);
  }
}

void CellWorld::SetLoadPose(int load, const Eigen::Isometry3d& X_WL) {
  SetPose(load_bodies_[static_cast<size_t>(load)], X_WL);
}

void CellWorld::SetHumanPose(int person, const HumanPose& pose) {
  const auto& ids = human_bodies_[static_cast<size_t>(person)];
  for (int i = 0; i < kNumHumanParts; ++i) SetPose(ids[static_cast<size_t>(i)], pose[static_cast<size_t>(i)]);
}

void CellWorld::SetCarriedLoad(int load) {
  carried_load_ = load >= 0 && static_cast<size_t>(load) < load_bodies_.size() ? load : -1;
}

const std::vector<Contact>& CellWorld::DetectContacts() {
  impl_->world.performDiscreteCollisionDetection();
  contacts_.clear();
  btDispatcher* d = impl_->world.getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* man = d->getManifoldByIndexInternal(m);
    int a = man->getBody0()->getUserIndex(), b = man->getBody1()->getUserIndex();
    if (!Impl::Wanted(*this, a, b)) continue;  // a resting pair's manifold may be stale
    double deepest = 0.0;
    Eigen::Vector3d where = Eigen::Vector3d::Zero();
    for (int c = 0; c < man->getNumContacts(); ++c) {
      const btManifoldPoint& pt = man->getContactPoint(c);
      if (pt.getDistance() < -deepest) {
        deepest = -pt.getDistance();
        const btVector3& w = pt.getPositionWorldOnB();
        where = Eigen::Vector3d(w.x(), w.y(), w.z());
      }
    }
    if (deepest <= 0.0) continue;
    Contact ct;
    bool swapped = false;
    if (!PairKind(bodies_[static_cast<size_t>(a)], bodies_[static_cast<size_t>(b)], &ct.kind, &swapped)) continue;
    if (swapped) std::swap(a, b);
    // A carried load against a resting one: the carried load first.
    if (ct.kind == ContactKind::kLoadLoad && carried_load_ >= 0 && b == load_bodies_[static_cast<size_t>(carried_load_)]) {
      std::swap(a, b);
    }
    ct.body_a = a;
    ct.body_b = b;
    ct.depth = deepest;
    ct.p_W = where;
    contacts_.push_back(ct);
  }
  std::sort(contacts_.begin(), contacts_.end(), [](const Contact& x, const Contact& y) {
    return std::tie(x.body_a, x.body_b) < std::tie(y.body_a, y.body_b);
  });
  return contacts_;
}

}  // namespace safecell::twin
