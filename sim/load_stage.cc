#include "sim/load_stage.h"

#include "control/format.h"

namespace safecell::sim {

LoadStage::LoadStage(const CellModel& model) : model_(model), X_W_loads_(model.X_W_loads0) {}

void LoadStage::Run(double t, const LoadCommand& command, const Eigen::VectorXd& x, control::EventSink* events) {
  const auto& actions = model_.load_actions;
  while (next_action_ < actions.size() && command.s_r >= actions[next_action_].s && !command.avoiding) {
    const LoadAction& a = actions[next_action_++];
    const std::string& name = model_.config.loads[static_cast<size_t>(a.load)].name;
    if (a.grasp) {
      attached_load_ = a.load;
      X_fit_load_ = FitGraspFrame(x).inverse() * X_W_loads_[static_cast<size_t>(a.load)];
      if (events) events->Emit(t, control::EventKind::kGrasp, Fmt("%s picked up (s_r = %.3f s)", name.c_str(), command.s_r));
    } else {
      if (attached_load_ == a.load) attached_load_ = -1;
      if (events) events->Emit(t, control::EventKind::kRelease, Fmt("%s put down (s_r = %.3f s)", name.c_str(), command.s_r));
    }
  }
  if (attached_load_ >= 0) X_W_loads_[static_cast<size_t>(attached_load_)] = FitGraspFrame(x) * X_fit_load_;
}

Eigen::Isometry3d LoadStage::FitGraspFrame(const Eigen::VectorXd& x) const {
  const Eigen::Matrix3Xd& grasp = model_.grasp_points_L;
  Eigen::Matrix3Xd tcp(3, grasp.cols());
  for (Eigen::Index i = 0; i < tcp.cols(); ++i) tcp.col(i) = x.segment<3>(6 * i);
  return Eigen::Isometry3d(Eigen::umeyama(grasp, tcp, false));
}

}  // namespace safecell::sim
