// The protective layer's declared geometry of the paper cell: the envelope
// built from the URDF's meshes at the start, and whether it keeps holding
// the real robots while the leader poses it from its own reference over a
// whole run (the drift of the bases relative to the load, the arms' motion
// and the tracking error are what envelope_margin must cover).
#include "sim/formation_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "control/protective_layer.h"
#include "sim/cell_builder.h"
#include "sim/cell_simulation.h"
#include "tests/test_util.h"
#include "twin/mesh_io.h"

namespace safecell::sim {
namespace {

scenario::ScenarioConfig PaperCell(control::SafetyMethod method) {
  scenario::ScenarioConfig c = scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  c.perception.mode = safecell::scenario::PerceptionMode::kIdeal;
  c.world_enabled = false;
  c.validation.enabled = false;
  c.controller.method = method;
  return c;
}

// How far outside the posed envelope (plan) each robot's collision-mesh
// vertices are, at most (negative: inside, by that much at least).
double WorstExcess(const CellModel& model, const KinematicsStage& kin, const control::FormationEnvelope& env,
                   const control::FormationPose& pose, std::string* worst_part) {
  std::vector<control::PlanCapsule> posed;
  env.Pose(pose, &posed);
  double worst = -1e9;
  for (int i = 0; i < model.num_workers; ++i) {
    const auto& X = kin.EvalLinkPoses(i);
    for (const auto& g : model.robot->link_geometry()) {
      if (g.collision_mesh.empty()) continue;
      static std::map<std::string, twin::MeshSet> cache;
      if (!cache.count(g.collision_mesh)) cache[g.collision_mesh] = twin::LoadMeshSet(g.collision_mesh, g.link);
      const Eigen::Isometry3d T = X[static_cast<size_t>(g.segment)] * g.X_LC;
      for (const auto& part : cache[g.collision_mesh].parts) {
        for (const auto& v : part.vertices) {
          const Eigen::Vector3d p = T * v.cwiseProduct(g.collision_scale);
          // Inside some part of this robot's envelope (base or arm)?
          double best = 1e9;
          for (int k = 2 * i; k < 2 * i + 2; ++k) {
            const auto& c = posed[static_cast<size_t>(k)];
            const Eigen::Vector2d q = control::ClosestPointOnSegment(c.a, c.b, p.head<2>());
            best = std::min(best, (p.head<2>() - q).norm() - c.radius);
          }
          if (best > worst) {
            worst = best;
            *worst_part = model.config.workers[static_cast<size_t>(i)].name + "/" + g.link;
          }
        }
      }
    }
  }
  return worst;
}

TEST(FormationGeometry, TheEnvelopeHoldsEveryRobotAtTheStart) {
  const auto model = BuildCellModel(PaperCell(control::SafetyMethod::kProtective));
  KinematicsStage kin(*model);
  SolveStartConfigurations(*model, &kin);
  const control::FormationEnvelope env = BuildFormationEnvelope(*model, kin);
  ASSERT_EQ(env.parts().size(), 2u * 3u + 1u);  // base + arm per robot, the load
  for (const auto& p : env.parts()) {
    std::printf("  %-8s a_L (%6.3f, %6.3f) b_L (%6.3f, %6.3f) r %.3f z [%.3f, %.3f]%s\n", p.name.c_str(), p.a_L.x(),
                p.a_L.y(), p.b_L.x(), p.b_L.y(), p.radius, p.z_lo, p.z_hi, p.z_relative ? " (above the load)" : "");
  }
  control::FormationPose pose;
  const auto L = model->path->LoadAt(0.0);
  pose.p_WL = L.p;
  pose.yaw = L.yaw;
  std::string part;
  // By construction, every vertex is inside by the margin (to rounding).
  EXPECT_LE(WorstExcess(*model, kin, env, pose, &part), -model->config.envelope_margin + 1e-9) << part;
}

// Over the whole paper task (ideal perception, the protective layer), every
// vertex of every robot stays inside the envelope that the leader poses
// from its own reference (s_r, the avoidance offset): the declared
// geometry is a true bound of the real robots.
TEST(FormationGeometry, TheEnvelopePosedFromTheReferenceHoldsTheRobotsOverAWholeRun) {
  CellSimulation sim(PaperCell(control::SafetyMethod::kProtective), 7, nullptr);
  const auto* layer = dynamic_cast<const control::ProtectiveLayer*>(&sim.controller().safety());
  ASSERT_NE(layer, nullptr);
  double worst = -1e9, t_worst = 0.0;
  std::string worst_part;
  const long n = std::lround(75.0 / sim.dt());
  for (long k = 0; k <= n; ++k) {
    sim.Evaluate();
    if (k % 250 == 0) {
      const auto& st = layer->status();
      const Eigen::Vector2d offset = st.p_r.head<2>() - [&] {
        control::PathSample ps;
        sim.path().SampleAt(st.s_r, &ps);
        return Eigen::Vector2d(ps.sigma.head<2>());
      }();
      std::string part;
      const double e = WorstExcess(sim.model(), sim.kinematics_stage(), layer->envelope(), layer->PoseAt(st.s_r, offset),
                                   &part);
      if (std::getenv("SAFECELL_ENVELOPE_TRACE")) std::printf("    t %.2f s_r %.2f excess %+.3f %s\n", sim.time(), st.s_r, e, part.c_str());
      if (e > worst) {
        worst = e;
        t_worst = sim.time();
        worst_part = part;
      }
    }
    sim.Advance();
  }
  std::printf("  worst vertex excess over the run: %+.4f m (%s at %.2f s)\n", worst, worst_part.c_str(), t_worst);
  EXPECT_LE(worst, 0.0) << worst_part << " at " << t_worst << " s";
}

}  // namespace
}  // namespace safecell::sim
