// The clearance conformance suite (clearance_conformance.h), bodies resting
// face on face, for both backends: boxes (primitives and hulls, flush or
// tilted, 1e-12 .. 1e-6 m apart or deep) and the cell's load on its station
// as the paper run posed them, each query in a forked child, so that the
// FCL abort of the paper run fails the test instead of killing the suite.

#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "tests/twin/clearance_conformance.h"
#include "twin/mesh_io.h"

namespace safecell::twin::conformance {
namespace {

// ---- Resting face on face: the abort of the paper run ----

// The full paper run with FCL aborted the process (an assert compiled into
// libfcl.so: gjk_libccd-inl.h, ComputeVisiblePatch, isOutsidePolytopeFace)
// while load2 rested on station ps2 and the formation took its weight: the
// load's bottom face on the station's top face, coplanar to 3e-7 rad,
// 1e-8 .. 1e-7 m deep. libccd's EPA was reached through GST_LIBCCD signed
// distance. These cases, each query in a forked child (an abort then fails
// the test instead of killing the suite), reproduced it before the fix
// (FCL: the recorded paper poses and the tilted boxes and meshes aborted).

// One body (its parts, each a hull or a primitive) and its pose, with its
// meshes for the reference.
struct RestingBody {
  std::vector<ConvexShape> shapes;
  std::vector<TriangleMesh> meshes;  // the same solids as meshes
  Isometry3d X_W = Isometry3d::Identity();
};
struct RestingCase {
  std::string what;
  RestingBody top, bottom;
  // The expected signed distance and how close the answer must come to it.
  double distance = 0.0, tolerance = 1e-9;
  std::string family;  // for the table of worst errors
};

Isometry3d Tilt(double angle, const Vector3d& axis) { return Rotation(angle, axis); }

// Checks every case with the backend, in forked children (one per group of
// cases), both orders. The answers must be valid, as expected, with a unit
// normal along the faces' (z of the bottom body) where it is defined.
// Bullet's EPA misjudges some parallel-face overlaps (its answers are then
// rejected, unknown): for Bullet only the absence of an abort and, when
// valid, the distance within the run-time tolerance (kWitnessAbsTolerance).
void CheckResting(ClearanceBackend backend, const std::vector<RestingCase>& cases, size_t group, long* overlap_path) {
  for (size_t first = 0; first < cases.size(); first += group) {
    const size_t last = std::min(cases.size(), first + group);
    std::string how;
    const auto answers = RunInChild(
        9,
        [&](const std::function<void(std::vector<double>)>& send) {
          for (size_t i = first; i < last; ++i) {
            for (int order = 0; order < 2; ++order) {
              const RestingCase& c = cases[i];
              const RestingBody& A = order == 0 ? c.top : c.bottom;
              const RestingBody& B = order == 0 ? c.bottom : c.top;
              auto q = MakeClearanceQuery(backend);
              std::vector<PosedShape> sa, sb;
              for (const auto& s : A.shapes) sa.push_back({s, Isometry3d::Identity()});
              for (const auto& s : B.shapes) sb.push_back({s, Isometry3d::Identity()});
              q->AddBody("A", sa);
              q->AddBody("B", sb);
              q->SetPose(0, A.X_W);
              q->SetPose(1, B.X_W);
              const SignedDistancePair r = q->ComputePair(0, 1);
              send({r.valid ? 1.0 : 0.0, r.distance, r.nhat_BA_W.x(), r.nhat_BA_W.y(), r.nhat_BA_W.z(),
                    r.nhat_well_defined ? 1.0 : 0.0, static_cast<double>(q->overlap_queries()),
                    static_cast<double>(q->failures())});
            }
          }
        },
        &how);
    const size_t done = answers.size() / 2;
    EXPECT_TRUE(how.empty()) << ToString(backend) << ": " << how << ", at case '"
                             << cases[std::min(first + done, last - 1)].what << "'"
                             << (answers.size() % 2 ? " (swapped)" : "");
    for (size_t k = 0; k < answers.size(); ++k) {
      const RestingCase& c = cases[first + k / 2];
      const bool swapped = k % 2 == 1;
      const std::vector<double>& r = answers[k];
      const std::string what = std::string(ToString(backend)) + ", " + c.what + (swapped ? ", swapped" : "");
      *overlap_path += static_cast<long>(r[6]);
      Worst& w = WorstTable()[c.family][ToString(backend)];
      ++w.cases;
      if (r[0] == 0.0) {
        ++w.unknown;
        EXPECT_EQ(r[7], 1.0) << what << ": an unknown answer is counted";
        EXPECT_EQ(backend, ClearanceBackend::kBullet) << what << ": unknown";
        continue;
      }
      const double err = std::abs(r[1] - c.distance);
      w.distance = std::max(w.distance, err);
      // Bullet's GJK/EPA on nearly parallel faces: up to 5e-9 m off (seen);
      // the run-time tolerance applies.
      const double tolerance = backend == ClearanceBackend::kBullet ? std::max(c.tolerance, kWitnessAbsTolerance) : c.tolerance;
      EXPECT_LE(err, tolerance) << what << ": distance " << r[1] << ", expected " << c.distance;
      const Vector3d n(r[2], r[3], r[4]);
      EXPECT_NEAR(n.norm(), 1.0, 1e-9) << what;
      if (r[5] != 0.0) {
        // From B towards A: the bottom body's z for the top body, and back.
        const Vector3d z = c.bottom.X_W.linear().col(2) * (swapped ? -1.0 : 1.0);
        w.normal = std::max(w.normal, (n - z).norm());
        EXPECT_LT((n - z).norm(), 2e-6) << what << ": nhat " << n.transpose();
      }
    }
  }
  // Bullet may give up on a few (its EPA on parallel faces), never on many:
  // at most 1 % of a family's cases unknown (seen: 3 of 1,092), FCL none.
  std::set<std::string> families;
  for (const RestingCase& c : cases) families.insert(c.family);
  for (const auto& [family, per] : WorstTable()) {
    if (!families.count(family)) continue;
    const auto it = per.find(ToString(backend));
    if (it == per.end()) continue;
    if (backend == ClearanceBackend::kFcl) {
      EXPECT_EQ(it->second.unknown, 0) << family;
    } else {
      EXPECT_LE(100 * it->second.unknown, it->second.cases) << family << ": " << it->second.unknown << " unknown of "
                                                              << it->second.cases;
    }
  }
}

TEST_P(Conformance, BoxesRestingFaceOnFaceNeverAbortAndAreExact) {
  // Box A (half extents ha) on box B (hb, top face at z = 0), turned by
  // `yaw` about z and tilted by `tilt` about `axis` through A's centre, then
  // moved by dz along z; the whole under a world pose. A's footprint lies
  // well inside B's top face, so the distance is A's lowest vertex's z
  // (apart or overlapping: the depth along z is the least for these small
  // tilts). "flush": A's footprint is B's top face (edges and corners
  // coincide), no tilt: the distance is dz.
  const Vector3d ha(0.3, 0.2, 0.1), hb(0.5, 0.4, 0.1);
  std::mt19937 rng(70);
  const Isometry3d worlds[] = {Isometry3d::Identity(), Translation(-3.0, -1.8, 0.0), RandomPose(rng, 3.0)};
  const double dzs[] = {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6};
  const double tilts[] = {0.0, 1e-12, 1e-9, 1e-7, 1e-6};
  const Vector3d axes[] = {Vector3d::UnitX(), Vector3d::UnitY(), Vector3d(1, 1, 0).normalized()};
  const char* reps[] = {"box", "hull(box)", "hull(box) on box"};
  std::vector<RestingCase> cases;
  for (int rep = 0; rep < 3; ++rep) {
    for (int flush = 0; flush < 2; ++flush) {
      const Vector3d h_top = flush ? Vector3d(hb.x(), hb.y(), ha.z()) : ha;
      for (size_t world = 0; world < 3; ++world) {
        for (double yaw : {0.0, 0.3}) {
          for (double tilt : tilts) {
            for (const Vector3d& axis : axes) {
              if (flush && (yaw != 0.0 || tilt != 0.0)) continue;
              if (tilt == 0.0 && axis != axes[0]) continue;
              for (double dz : dzs) {
                const Isometry3d T = worlds[world];
                RestingCase c;
                char buf[200];
                std::snprintf(buf, sizeof buf, "%s%s, world %zu, yaw %g, tilt %g about (%g %g %g), dz %g", reps[rep],
                              flush ? " flush" : "", world, yaw, tilt, axis.x(), axis.y(), axis.z(), dz);
                c.what = buf;
                const Isometry3d X_top = Translation(0, 0, h_top.z() + dz) * Tilt(tilt, axis) * Rotation(yaw, Vector3d::UnitZ());
                c.top.X_W = T * X_top;
                c.bottom.X_W = T * Translation(0, 0, -hb.z());
                c.top.meshes = {MakeBox("top", h_top, Isometry3d::Identity())};
                c.bottom.meshes = {MakeBox("bottom", hb, Isometry3d::Identity())};
                c.top.shapes = {rep == 0 ? ConvexShape::Box(h_top) : ConvexShape::Hull(c.top.meshes[0])};
                c.bottom.shapes = {rep == 1 ? ConvexShape::Hull(c.bottom.meshes[0]) : ConvexShape::Box(hb)};
                c.distance = kInf;
                for (const Vector3d& v : c.top.meshes[0].vertices) c.distance = std::min(c.distance, (X_top * v).z());
                if (flush) c.distance = dz;
                c.family = std::string("resting ") + reps[rep] + (flush ? " flush" : "");
                cases.push_back(c);
              }
            }
          }
        }
      }
    }
  }
  long overlap_path = 0;
  CheckResting(GetParam(), cases, 50, &overlap_path);
  if (GetParam() == ClearanceBackend::kFcl) {
    EXPECT_GT(overlap_path, 100) << "the overlap path should have been taken";
  }
  std::printf("%s: %zu resting box cases, %ld answers by the overlap path\n", ToString(GetParam()), 2 * cases.size(),
              overlap_path);
}

// The cell's meshes: load.glb (a triangular plate, its frame on its top
// face, 5 cm thick) on station.glb (pedestal and a 0.7 x 0.7 m top plate,
// top face at z = 0.8), as scenarios/paper.yaml poses them: ps2 at
// (-3, -1.8, 0), load2 at height 0.85, yaw 0. In float coordinates the
// load's bottom is 1.27e-8 m below the station's top. Then three poses of
// load2 recorded on the paper run at ticks that aborted, and tilts and
// offsets around the resting pose. The reference is the brute-force
// separating-axis gap (exact when they touch or overlap); apart and tilted,
// it bounds the distance from below by less than tilt x size (1e-6 m).
TEST_P(Conformance, TheLoadRestingOnItsStationNeverAbortsAndIsExact) {
  const MeshSet load = LoadMeshSet(kRoot + "/assets/meshes/cell/load.glb", "load");
  const MeshSet station = LoadMeshSet(kRoot + "/assets/meshes/cell/station.glb", "station");
  const Isometry3d X_WS = Translation(-3.0, -1.8, 0.0);
  auto make = [&](const std::string& what, const Isometry3d& X_WL) {
    RestingCase c;
    c.what = what;
    c.top.meshes = load.parts;
    c.bottom.meshes = station.parts;
    for (const auto& p : load.parts) c.top.shapes.push_back(ConvexShape::Hull(p));
    for (const auto& p : station.parts) c.bottom.shapes.push_back(ConvexShape::Hull(p));
    c.top.X_W = X_WL;
    c.bottom.X_W = X_WS;
    c.distance = kInf;
    for (const auto& a : load.parts)
      for (const auto& b : station.parts) c.distance = std::min(c.distance, SatGap(a, X_WL, b, X_WS));
    c.family = "load on station";
    return c;
  };
  std::vector<RestingCase> cases;
  cases.push_back(make("the paper's resting pose", Translation(-3.0, -1.8, 0.85)));
  EXPECT_NEAR(cases.back().distance, 0.85 - 0.0500000007 - 0.800000012, 1e-9) << "the meshes' float coordinates";
  // load2's X_WL at t = 47.246, 47.552 and 47.594 s (each tick aborted).
  const double recorded[3][12] = {
      {0.99999999999989486, 3.1328265355927187e-07, 3.3604967847607978e-07, -2.9999999453387973,
       -3.1328272385285618e-07, 0.99999999999992928, 2.0889441078901169e-07, -1.8000000103233202,
       -3.3604961303302679e-07, -2.0889451606750319e-07, 0.99999999999992173, 0.85000006493406066},
      {0.99999999999989542, 3.1010084783362987e-07, 3.3847285243790545e-07, -2.9999999471996293,
       -3.1010092000580536e-07, 0.99999999999992994, 2.1301923039984444e-07, -1.8000000093895447,
       -3.3847278638038765e-07, -2.1301933536048812e-07, 0.99999999999992006, 0.85000009715973546},
      {0.99999999999989331, 3.1329010479512928e-07, 3.4174193031011221e-07, -2.9999999467942855,
       -3.132901784172366e-07, 0.99999999999992872, 2.1499019006745415e-07, -1.800000009389825,
       -3.4174186295574631e-07, -2.1499029713170159e-07, 0.99999999999991851, 0.85000009681208522}};
  for (int k = 0; k < 3; ++k) {
    Isometry3d X = Isometry3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) X.matrix()(i, j) = recorded[k][4 * i + j];
    cases.push_back(make("the paper run's pose " + std::to_string(k), X));
  }
  const double dzs[] = {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-7, -1e-7, 1e-6, -1e-6};
  const double tilts[] = {0.0, 1e-12, 1e-9, 1e-7, 3e-7, 1e-6};
  const Vector3d axes[] = {Vector3d::UnitX(), Vector3d::UnitY(), Vector3d(1, 1, 0).normalized()};
  for (double yaw : {0.0, 150.0}) {
    for (double tilt : tilts) {
      for (const Vector3d& axis : axes) {
        if (tilt == 0.0 && axis != axes[0]) continue;
        for (double dz : dzs) {
          char buf[160];
          std::snprintf(buf, sizeof buf, "yaw %g deg, tilt %g about (%g %g %g), dz %g", yaw, tilt, axis.x(), axis.y(),
                        axis.z(), dz);
          // Tilted about a point of its bottom face (as when a side is lifted).
          const Isometry3d X_WL = Translation(-3.0, -1.8, 0.85 + dz) * Translation(0.1, 0, -0.05) * Tilt(tilt, axis) *
                                  Translation(-0.1, 0, 0.05) * Rotation(yaw * M_PI / 180, Vector3d::UnitZ());
          RestingCase c = make(buf, X_WL);
          if (c.distance > 0.0 && tilt > 0.0) {  // the reference is a lower bound there
            c.tolerance = 1e-6;
            c.family = "load on station, apart and tilted";
          }
          cases.push_back(c);
        }
      }
    }
  }
  long overlap_path = 0;
  CheckResting(GetParam(), cases, 40, &overlap_path);
  if (GetParam() == ClearanceBackend::kFcl) {
    EXPECT_GT(overlap_path, 50) << "the overlap path should have been taken";
  }
  std::printf("%s: %zu load-on-station cases, %ld answers by the overlap path\n", ToString(GetParam()),
              2 * cases.size(), overlap_path);
}

}  // namespace
}  // namespace safecell::twin::conformance
