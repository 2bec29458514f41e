#pragma once
// The builder's steps that need more than the model: each robot's start
// configuration and each agent's prior. (BuildCellModel makes the model; the
// stages' constructors make the rest; CellSimulation calls them in order.)

#include <cstdint>
#include <vector>

#include "control/worker_agent.h"
#include "sim/cell_model.h"
#include "sim/kinematics_stage.h"
#include "sim/robot_state.h"

namespace safecell::sim {

// Each arm grasps the load at the first waypoint (IK from base_start and
// arm_seed); the kinematics stage is initialized there. Throws ScenarioError
// listing every worker that cannot reach its grasp.
std::vector<RobotState> SolveStartConfigurations(const CellModel& model, KinematicsStage* kinematics);

struct AgentPriors {
  std::vector<control::AgentMessage> initial;       // (N) z, w, xh at t0
  std::vector<Eigen::VectorXd> postures, weights;  // (N) the null-space posture task's target and weights
};

// Each agent's prior on x: the truth x0 plus seeded Gaussian error
// (control.initial_estimate_error), z = k_sigma J_sigma xh, w = 0; the
// posture task keeps the arms (not the bases) near their start.
AgentPriors MakeAgentPriors(const CellModel& model, const std::vector<RobotState>& robots, const Eigen::VectorXd& x0,
                            std::uint64_t seed);

}  // namespace safecell::sim
