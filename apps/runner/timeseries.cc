#include "runner/timeseries.h"
#include "perception/watcher_observer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace safecell::runner {

namespace {

const char* const kColumns =
    "t,state,s_n,s_r,ds,ds_dot,ds_ddot,f,d,d_dot,d_ddot,p_r_x,p_r_y,p_r_z,p_n_x,p_n_y,p_n_z,p_o_x,p_o_y,p_o_z,"
    "task_error,observer_error,f_min,s_r_dot,A1,A2,bound_lo,bound_hi,f_r_x,f_r_y,f_r_z,beta1,beta2,"
    "p_c_x,p_c_y,p_c_z,v_o_x,v_o_y,v_o_z,a_o_x,a_o_y,a_o_z,sigma_min_min,damped_workers,estimator_error,"
    "estimator_rate_error,p_o_true_x,p_o_true_y,p_o_true_z,v_o_true_x,v_o_true_y,v_o_true_z,a_o_true_x,a_o_true_y,"
    "a_o_true_z,operator_valid,estimate_age,p_o_std,sep_distance,sep_required,sep_margin,stop_margin,rate_cap,release_margin";

constexpr double kUnknownField = std::numeric_limits<double>::quiet_NaN();

// ",value" with %.9g; ",inf" / ",-inf" for an unbounded value (a scaling
// bound); "," alone when the value is unknown (NaN).
void Field(std::ostream& out, double v) {
  out << ',';
  if (std::isnan(v)) return;
  if (std::isinf(v)) {
    out << (v > 0 ? "inf" : "-inf");
    return;
  }
  // std::to_chars is printf's %.9g to the byte (the standard defines it so,
  // in the "C" locale), without printf's format parsing and locale.
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 9);
  out.write(buf, r.ptr - buf);
}

void WriteValidation(std::ostream& out, const sim::CellSimulation& sim) {
  const sim::ValidationStage* v = sim.validation();
  const size_t n = sim.config().workers.size();
  if (!v) {
    out << std::string(3 + n + 6, ',');
    return;
  }
  const sim::ValidationOutput& o = v->output();
  Field(out, o.human_clearance);
  const auto& h = o.clearance.human;
  out << ',' << (h.valid ? v->clearance().BodyName(h.body_a) : "") << ','
      << (h.valid ? v->clearance().BodyName(h.body_b) : "");
  for (size_t i = 0; i < n; ++i) {
    const auto& p = o.clearance.robot_human[i];
    Field(out, p.valid ? p.distance : sim::kUnknown);
  }
  const int load = sim.loads().attached_load();
  double clr_load = sim::kUnknown;
  if (load >= 0 && static_cast<size_t>(load) < o.clearance.load_human.size()) {
    const auto& p = o.clearance.load_human[static_cast<size_t>(load)];
    if (p.valid) clr_load = p.distance;
  }
  Field(out, clr_load);
  Field(out, o.station_clearance);
  const sim::MoverSsm* w = o.worst >= 0 ? &o.movers[static_cast<size_t>(o.worst)] : nullptr;
  Field(out, w ? w->terms.S_p : sim::kUnknown);
  Field(out, w ? w->margin : sim::kUnknown);
  Field(out, w ? w->v_r_toward : sim::kUnknown);
  Field(out, w ? w->v_h_toward : sim::kUnknown);
}

}  // namespace

std::string TimeseriesHeader(const sim::CellSimulation& sim) {
  std::string h = kColumns;
  // The validation's columns (empty fields: unknown or not computed).
  h += ",clr_human,clr_pair_a,clr_pair_b";
  for (const auto& w : sim.config().workers) h += ",clr_" + w.name;
  h += ",clr_load,clr_station,ssm_sp,ssm_margin,v_r_toward,v_h_toward";
  if (sim.watchers()) {
    for (int i = 0; i < sim.watchers()->num_cameras(); ++i) h += ",det_" + sim.watchers()->camera(i).config().name;
    for (int i = 0; i < sim.watchers()->num_cameras(); ++i) h += ",vest_px_" + sim.watchers()->camera(i).config().name;
  }
  // Every person after the first (the operator's are the p_o / true columns
  // above): what the leader was told, the truth, her own clearance.
  for (int p = 1; p < sim.num_persons(); ++p) {
    const std::string& n = sim.config().persons[static_cast<size_t>(p)].name;
    for (const char* c : {"_x", "_y", "_z", "_valid", "_true_x", "_true_y", "_true_z", "_clr"}) h += "," + n + c;
  }
  return h;
}

void WriteTimeseriesRow(std::ostream& out, const sim::CellSimulation& sim, double task_error) {
  const auto& st = sim.controller().safety().status();
  const auto& op = sim.scoring().estimate_of_person(0);
  Eigen::Vector3d p_c = Eigen::Vector3d::Zero();  // true centroid of the end-effectors
  double sigma_min = std::numeric_limits<double>::infinity();
  int damped = 0;
  for (int i = 0; i < sim.controller().num_workers(); ++i) {
    p_c += sim.x().segment<3>(6 * i);
    sigma_min = std::min(sigma_min, sim.controller().step_info(i).local.sigma_min);
    damped += sim.controller().step_info(i).local.mu > 0.0;
  }
  p_c /= sim.controller().num_workers();
  // The reference estimators' errors, all agents stacked: ||z_i - zeta_d||
  // and ||w_i - zeta_dot_d||. The sign function chatters in discrete time
  // (|w| ~ k1 dt per component): these columns show how much.
  double ez = 0.0, ew = 0.0;
  for (int i = 0; i < sim.controller().num_workers(); ++i) {
    ez += (sim.controller().agent(i).state().z - sim.controller().zeta_d()).squaredNorm();
    ew += (sim.controller().agent(i).state().w - sim.controller().zeta_dot_d()).squaredNorm();
  }
  // What the leader was told of the operator: unknown while it had no estimate.
  auto belief = [&](double v) { return op.valid ? v : kUnknownField; };
  auto vec = [&](const Eigen::Vector3d& v, bool known) {
    for (int k = 0; k < 3; ++k) Field(out, known ? v(k) : kUnknownField);
  };
  char t[32];
  const auto t_end = std::to_chars(t, t + sizeof(t), sim.time(), std::chars_format::fixed, 3);  // %.3f
  out.write(t, t_end.ptr - t);
  out << ',' << control::ToString(st.mode);
  for (double v : {st.s_n, st.s_r, st.ds, st.ds_dot, st.ds_ddot, st.f, st.d, st.d_dot, st.d_ddot}) Field(out, v);
  vec(st.p_r, true);
  vec(st.p_n, true);
  vec(op.p_WO, op.valid);
  for (double v : {task_error, sim.ObserverError(), sim.controller().safety().f_min(), st.s_r_dot, st.A1, st.A2,
                   st.bound_lo, st.bound_hi}) {
    Field(out, v);
  }
  vec(st.f_r, true);
  Field(out, st.beta1);
  Field(out, st.beta2);
  vec(p_c, true);
  vec(op.v_WO, op.valid);
  vec(op.a_WO, op.valid);
  Field(out, sigma_min);
  out << ',' << damped;
  Field(out, std::sqrt(ez));
  Field(out, std::sqrt(ew));
  const auto& tr = sim.operator_truth();
  vec(tr.p_WC, true);
  vec(tr.v_WC, true);
  vec(tr.a_WC, true);
  out << ',' << (op.valid ? 1 : 0);
  Field(out, belief(sim.time() - op.t_capture));
  Field(out, belief(std::sqrt(op.position_cov.trace())));
  // The protective layer's rule (empty in the paper's mode).
  for (double v : {st.sep_distance, st.sep_required, st.sep_margin, st.stop_margin, st.rate_cap, st.release_margin}) Field(out, v);
  WriteValidation(out, sim);
  if (sim.watchers()) {
    for (int i = 0; i < sim.watchers()->num_cameras(); ++i) out << ',' << (sim.watchers()->detected(i) ? 1 : 0);
    // The vest's blob in each camera's last frame: 0 when not seen, small when partly hidden.
    for (int i = 0; i < sim.watchers()->num_cameras(); ++i) out << ',' << sim.watchers()->last_detection(i).area_px;
  }
  for (int p = 1; p < sim.num_persons(); ++p) {
    const auto& e = sim.scoring().estimate_of_person(p);
    vec(e.p_WO, e.valid);
    out << ',' << (e.valid ? 1 : 0);
    vec(sim.operator_truth(p).p_WC, true);
    double clr = kUnknownField;
    if (const sim::ValidationStage* v = sim.validation()) {
      // The least over the robots and the carried load, of the last query.
      const auto& c = v->output().clearance;
      bool known = !c.robot_person.empty();
      double least = std::numeric_limits<double>::infinity();
      auto take = [&](const std::vector<twin::SignedDistancePair>& per_person) {
        if (static_cast<size_t>(p) >= per_person.size() || !per_person[static_cast<size_t>(p)].valid) {
          known = false;
        } else {
          least = std::min(least, per_person[static_cast<size_t>(p)].distance);
        }
      };
      for (const auto& r : c.robot_person) take(r);
      const int l = sim.loads().attached_load();
      if (l >= 0 && static_cast<size_t>(l) < c.load_person.size() && c.load_computed[static_cast<size_t>(l)]) {
        take(c.load_person[static_cast<size_t>(l)]);
      }
      if (known) clr = least;
    }
    Field(out, clr);
  }
  out << '\n';
}

}  // namespace safecell::runner
