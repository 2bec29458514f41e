#include "runner/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "twin/euler_zyx.h"

namespace safecell::runner {

namespace {

std::string Fmt(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

}  // namespace

CellSimulation::CellSimulation(const ScenarioConfig& config, std::uint64_t seed, control::EventSink* events)
    : config_(config), events_(events), dt_(config.time_step) {
  const int n_workers = static_cast<int>(config.workers.size());
  robot_model_ = std::make_unique<twin::RobotModel>(
      twin::RobotModel::FromUrdfFile(config.urdf_path, config.root_link, config.tool_link, config.arm_root_link));
  const int nq = robot_model_->num_joints();
  const int nb = robot_model_->num_base_joints();
  if (nq - nb != 6 || nb != 2) {
    throw ScenarioError(config.source, {"robots.urdf: '" + config.urdf_path +
                                        "' must give 2 base joints and 6 arm joints between root and tool, got " +
                                        std::to_string(nb) + " and " + std::to_string(nq - nb)});
  }

  // The models: task function, graph, nominal path.
  task_ = std::make_unique<control::TaskFunction>(n_workers);
  graph_ = std::make_unique<control::CommGraph>(n_workers, config.edges);
  std::vector<control::LoadWaypoint> wps;
  for (const auto& w : config.waypoints) wps.push_back({w.position, w.yaw, w.move, w.dwell});
  std::vector<control::GraspFrame> grasps;
  for (const auto& w : config.workers) grasps.push_back({w.grasp_p_L, w.grasp_o});
  path_ = std::make_unique<control::LoadTransportPath>(*task_, wps, grasps);

  // Start configurations: each arm grasps the load at the first waypoint.
  Eigen::VectorXd x0_d, dx, ddx;
  path_->EvalPoses(0.0, &x0_d, &dx, &ddx);
  robots_.resize(static_cast<size_t>(n_workers));
  std::vector<std::string> problems;
  x_.setZero(task_->dim());
  for (int i = 0; i < n_workers; ++i) {
    const auto& wc = config.workers[static_cast<size_t>(i)];
    workspaces_.push_back(robot_model_->MakeWorkspace());
    Eigen::VectorXd seed_q(nq);
    seed_q << wc.base_start, wc.arm_seed;
    Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d o_d = x0_d.segment<3>(6 * i + 3);
    X_WE.translation() = x0_d.segment<3>(6 * i);
    X_WE.linear() = twin::RotationFromEulerZyx(o_d);
    RobotState& r = robots_[static_cast<size_t>(i)];
    if (!robot_model_->SolveArmIk(X_WE, seed_q, &r.q)) {
      problems.push_back(Fmt("robots.workers[%d] (%s): the arm cannot reach its grasp at the first waypoint "
                             "(%.3f, %.3f, %.3f) within joint limits from base_start (%.3f, %.3f); move base_start "
                             "closer or change arm_seed_deg",
                             i, wc.name.c_str(), X_WE.translation().x(), X_WE.translation().y(),
                             X_WE.translation().z(), wc.base_start.x(), wc.base_start.y()));
      continue;
    }
    r.q_dot.setZero(nq);
    r.last_position_limit.assign(static_cast<size_t>(nq), -std::numeric_limits<double>::infinity());
    r.last_velocity_limit.assign(static_cast<size_t>(nq), -std::numeric_limits<double>::infinity());
    robot_model_->CalcEndEffectorKinematics(r.q, r.q_dot, o_d, workspaces_.back().get(), &r.kin);
    x_.segment<6>(6 * i) = r.kin.x;
  }
  if (!problems.empty()) throw ScenarioError(config.source, problems);

  // Each agent's prior on x: the truth plus seeded Gaussian error.
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<control::AgentMessage> initial;
  std::vector<Eigen::VectorXd> postures, weights;
  for (int i = 0; i < n_workers; ++i) {
    Eigen::VectorXd xh0 = x_;
    for (int j = 0; j < task_->dim(); ++j) {
      const double s = (j % 6) < 3 ? config.initial_error_position : config.initial_error_orientation;
      xh0(j) += s * normal(rng);
    }
    initial.push_back(control::MakeInitialAgentState(*task_, xh0, config.controller.gains.observer.k_sigma));
    postures.push_back(robots_[static_cast<size_t>(i)].q);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(nq);
    w.head(nb).setZero();  // the base is free to roam; the arm keeps its posture
    weights.push_back(w);
  }
  control::CellControllerConfig cc = config.controller;
  cc.leader = config.leader;
  cc.bus.seed = seed ^ 0x9e3779b97f4a7c15ULL;
  controller_ = std::make_unique<control::CellController>(*task_, *graph_, *path_, cc, initial, postures, weights);

  // Theorem 1's sufficient condition (15), reported, never silently ignored.
  const control::GainCondition gc =
      control::CheckGainCondition(*graph_, config.controller.gains.observer.k_o, config.controller.gains.observer.k_sigma);
  if (events_) {
    events_->Emit(0.0, "gain_condition",
                  Fmt("(15) k_sigma < k_o lambda_L / (2 N^2): lambda_L = %.4f, bound = %.4f, k_sigma = %.4f: %s",
                      gc.lambda_L, gc.bound, gc.k_sigma,
                      gc.satisfied ? "satisfied" : "NOT satisfied (the condition is sufficient only)"));
  }

  avatar_ = std::make_unique<twin::HumanAvatar>(config.operator_script, config.stature, config.gestures);
  sensors_.resize(static_cast<size_t>(n_workers));

  // Loads: where they start, and when the formation picks them up or puts them down.
  std::map<std::string, int> load_index;
  for (const auto& l : config.loads) {
    load_index[l.name] = static_cast<int>(X_W_loads_.size());
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = l.position;
    X.linear() = Eigen::AngleAxisd(l.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_W_loads_.push_back(X);
  }
  for (size_t k = 0; k < config.waypoints.size(); ++k) {
    const auto& w = config.waypoints[k];
    const double s_mid = path_->ArrivalS(static_cast<int>(k)) + 0.5 * w.dwell;
    if (!w.release.empty()) load_actions_.push_back({s_mid, load_index.at(w.release), false});
    if (!w.grasp.empty()) load_actions_.push_back({s_mid, load_index.at(w.grasp), true});
  }
  grasp_points_.resize(3, n_workers);
  for (int i = 0; i < n_workers; ++i) grasp_points_.col(i) = config.workers[static_cast<size_t>(i)].grasp_p_L;

  // The Bullet world.
  if (config.world_enabled) {
    twin::WorldSpec spec;
    spec.margin = config.world_margin;
    spec.floor_size = config.floor_size;
    spec.floor_mesh = config.mesh_dir + "/cell/floor.obj";
    for (const auto& st : config.stations) {
      if (st.kind == StationConfig::Kind::kOperatorBase || st.kind == StationConfig::Kind::kWaypoint) continue;
      twin::StationSpec s;
      s.name = st.name;
      s.mesh = config.mesh_dir + "/cell/station.obj";
      s.X_WS.translation() = st.position;
      spec.stations.push_back(s);
    }
    for (size_t i = 0; i < config.loads.size(); ++i) {
      spec.loads.push_back({config.loads[i].name, config.mesh_dir + "/cell/load.obj", X_W_loads_[i]});
    }
    spec.human_mesh_dir = config.mesh_dir + "/human";
    spec.stature = config.stature;
    std::vector<std::string> names;
    for (const auto& w : config.workers) names.push_back(w.name);
    world_ = std::make_unique<twin::CellWorld>(*robot_model_, names, spec);
    world_every_ = std::max(1L, std::lround(config.world_period / config.time_step));
  }

  // Perception: the watchers' cameras, or the truth.
  if (config.perception.mode == "watchers") {
    if (!world_) throw ScenarioError(config.source, {"perception.mode: 'watchers' needs world.enabled: true"});
    perception::WatcherParams wp;
    for (const auto& w : config.watchers) {
      perception::CameraConfig cam;
      cam.name = w.name;
      cam.position = w.position;
      cam.look_at = w.look_at;
      cam.width = w.width;
      cam.height = w.height;
      cam.fov_y_rad = w.fov_y_deg * M_PI / 180.0;
      cam.fps = w.fps;
      cam.distortion = w.distortion;
      wp.cameras.push_back(cam);
    }
    wp.latency = config.perception.latency;
    wp.lost_after = config.perception.lost_after;
    wp.noise.read_noise = config.perception.read_noise;
    wp.noise.shot_noise = config.perception.shot_noise;
    wp.noise.exposure = config.perception.exposure;
    wp.noise.motion_blur_px = config.perception.motion_blur_px;
    wp.chest_height_prior = avatar_->dims().hip_height + avatar_->dims().chest_z;
    wp.seed = seed ^ 0x5bd1e995ULL;
    auto w = std::make_unique<perception::WatcherObserver>(*world_, wp);
    watchers_ = w.get();
    observer_ = std::move(w);
  } else {
    observer_ = std::make_unique<perception::IdealObserver>();
  }
}

CellSimulation::~CellSimulation() = default;

void CellSimulation::Evaluate() {
  const double t = time();
  avatar_->Sample(t, &op_truth_, &human_pose_);  // the truth at t: the chest, and the body for the world

  for (size_t i = 0; i < robots_.size(); ++i) {
    RobotState& r = robots_[i];
    const Eigen::Vector3d hint = r.kin.x.tail<3>();
    robot_model_->CalcEndEffectorKinematics(r.q, r.q_dot, hint, workspaces_[i].get(), &r.kin);
    control::AgentSensors& s = sensors_[i];
    s.x = r.kin.x;
    s.J = r.kin.J_analytic;
    s.Jdot_qdot = r.kin.Jdot_qdot;
    s.q = r.q;
    s.q_dot = r.q_dot;
    x_.segment<6>(static_cast<Eigen::Index>(6 * i)) = r.kin.x;
    const bool near = std::abs(r.kin.x(4)) > 1.4;
    if (near && !r.near_chart_singularity && events_) {
      events_->Emit(t, "orientation_chart", Fmt("worker %zu: |pitch| = %.3f rad, near the ZYX chart's singularity at "
                                                "pi/2; the analytical Jacobian is ill-conditioned there",
                                                i + 1, r.kin.x(4)));
    }
    r.near_chart_singularity = near;
  }
  UpdateLoads(t);

  // The world at t (the watchers render it), then what the leader learns.
  const bool world_tick = world_ && tick_ % world_every_ == 0;
  if (world_ && (world_tick || watchers_)) PoseWorld();
  op_estimate_ = observer_->Observe(t, op_truth_);

  controller_->Step(tick_, t, dt_, sensors_, op_estimate_, &y_, events_);
  for (size_t i = 0; i < y_.size(); ++i) {
    if (!y_[i].allFinite()) {
      throw SimulationError(Fmt("t = %.3f s: worker %zu's joint acceleration is not finite; the controller diverged "
                                "(check the gains and time_step in '%s')",
                                t, i + 1, config_.source.c_str()));
    }
  }
  if (world_tick) DetectContacts(t);
}

void CellSimulation::Advance() {
  const double t_next = time() + dt_;
  const auto& joints = robot_model_->joints();
  for (size_t i = 0; i < robots_.size(); ++i) {
    RobotState& r = robots_[i];
    r.q_dot += dt_ * y_[i];
    for (size_t j = 0; j < joints.size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const twin::JointInfo& info = joints[j];
      // Velocity limit.
      const bool v_hit = std::abs(r.q_dot(jj)) > info.velocity;
      if (v_hit) r.q_dot(jj) = std::copysign(info.velocity, r.q_dot(jj));
      if (v_hit && t_next - r.last_velocity_limit[j] > kLimitRearm_s) {
        ++limit_hits_;
        if (events_) {
          events_->Emit(t_next, "velocity_limit", Fmt("worker %zu joint %s at %.4f %s", i + 1, info.name.c_str(),
                                                      r.q_dot(jj), info.prismatic ? "m/s" : "rad/s"));
        }
      }
      if (v_hit) r.last_velocity_limit[j] = t_next;
      // Position limit: stop at the limit.
      double q_new = r.q(jj) + dt_ * r.q_dot(jj);
      const bool p_hit = q_new < info.lower || q_new > info.upper;
      if (p_hit) {
        q_new = std::clamp(q_new, info.lower, info.upper);
        r.q_dot(jj) = 0.0;
      }
      if (p_hit && t_next - r.last_position_limit[j] > kLimitRearm_s) {
        ++limit_hits_;
        if (events_) {
          events_->Emit(t_next, "position_limit",
                        Fmt("worker %zu joint %s at %.4f %s", i + 1, info.name.c_str(), q_new, info.prismatic ? "m" : "rad"));
        }
      }
      if (p_hit) r.last_position_limit[j] = t_next;
      r.q(jj) = q_new;
    }
  }
  ++tick_;
}

void CellSimulation::UpdateLoads(double t) {
  // Pick up / put down when the leader's path parameter reaches mid-dwell.
  const double s_r = controller_->safety().status().s_r;
  while (next_load_action_ < load_actions_.size() && s_r >= load_actions_[next_load_action_].s &&
         controller_->safety().status().mode != control::SafetyMode::kImpedance) {
    const LoadAction& a = load_actions_[next_load_action_++];
    const std::string& name = config_.loads[static_cast<size_t>(a.load)].name;
    if (a.grasp) {
      attached_load_ = a.load;
      X_fit_load_ = FitGraspFrame().inverse() * X_W_loads_[static_cast<size_t>(a.load)];
      if (events_) events_->Emit(t, "grasp", Fmt("%s picked up (s_r = %.3f s)", name.c_str(), s_r));
    } else {
      if (attached_load_ == a.load) attached_load_ = -1;
      if (events_) events_->Emit(t, "release", Fmt("%s put down (s_r = %.3f s)", name.c_str(), s_r));
    }
  }
  // A carried load follows the grippers: the rigid fit of its grasp points to the TCPs.
  if (attached_load_ >= 0) X_W_loads_[static_cast<size_t>(attached_load_)] = FitGraspFrame() * X_fit_load_;
}

Eigen::Isometry3d CellSimulation::FitGraspFrame() const {
  Eigen::Matrix3Xd tcp(3, grasp_points_.cols());
  for (Eigen::Index i = 0; i < tcp.cols(); ++i) tcp.col(i) = x_.segment<3>(6 * i);
  return Eigen::Isometry3d(Eigen::umeyama(grasp_points_, tcp, false));
}

void CellSimulation::PoseWorld() {
  if (!world_) return;
  // The link frames of this tick's kinematics (Evaluate computed them at q).
  for (size_t i = 0; i < robots_.size(); ++i) {
    world_->SetRobotLinkPoses(static_cast<int>(i), robot_model_->EvalLinkPoses(*workspaces_[i]));
  }
  for (size_t l = 0; l < X_W_loads_.size(); ++l) world_->SetLoadPose(static_cast<int>(l), X_W_loads_[l]);
  world_->SetHumanPose(human_pose_);
}

void CellSimulation::UpdateWorld() {
  if (!world_) return;
  PoseWorld();
  DetectContacts(time());
}

void CellSimulation::DetectContacts(double t) {
  const auto& contacts = world_->DetectContacts();
  const double dt_world = dt_ * static_cast<double>(world_every_);
  for (const twin::Contact& c : contacts) {
    contact_ticks_[c.kind] += world_every_;
    const auto key = std::make_pair(c.body_a, c.body_b);
    auto it = contact_last_.find(key);
    const bool onset = it == contact_last_.end() || t - it->second > kLimitRearm_s + dt_world;
    contact_last_[key] = t;
    if (!onset) continue;
    ++contact_onsets_[c.kind];
    if (events_) {
      const auto& A = world_->bodies()[static_cast<size_t>(c.body_a)];
      const auto& B = world_->bodies()[static_cast<size_t>(c.body_b)];
      events_->Emit(t, "contact_" + c.kind,
                    Fmt("%s <-> %s: depth %.1f mm at (%.3f, %.3f, %.3f)", A.name.c_str(), B.name.c_str(),
                        1e3 * c.depth, c.p_W.x(), c.p_W.y(), c.p_W.z()));
    }
  }
}

double CellSimulation::TaskError() const {
  Eigen::VectorXd sigma;
  task_->Apply(x_, &sigma);
  return (controller_->safety().sigma_r() - sigma).norm();
}

double CellSimulation::ObserverError() const { return controller_->ObserverError(x_); }

}  // namespace safecell::runner
