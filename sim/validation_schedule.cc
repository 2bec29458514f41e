// ValidationStage's schedule: when the clearances are queried, and for
// which mover groups (sim/validation_stage.h's "When the queries run"). Each
// tick every body's displacement is bounded (sim/motion_bound.h) and summed
// per group since that group's last query; a group is queried when its bound
// could reach a minimum so far, a person's own minimum, the threshold, an
// upper bound of S_p or the worst margin. In a file of its own: the query
// and its figures are in validation_stage.cc.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/motion_bound.h"
#include "sim/validation_stage.h"

namespace safecell::sim {

ValidationStage::Need ValidationStage::NeedsQuery(const Clock& clock, int attached_load, double z_d, bool force) {
  const auto& bodies = world_.bodies();
  const int n = model_.num_workers;
  // This tick's displacement bound of every group: for a rigid body, no
  // point moves farther than its origin's displacement plus the chord its
  // farthest vertex sweeps (sim/motion_bound.h).
  std::fill(step_.begin(), step_.end(), 0.0);
  const bool first = X_W_tick_.size() != bodies.size();
  for (size_t b = 0; b < bodies.size() && !first; ++b) {
    if (group_of_[b] < 0) continue;
    const double delta = RigidDisplacementBound(X_W_tick_[b], bodies[b].X_WB, rho_[b]);
    double& g = step_[static_cast<size_t>(group_of_[b])];
    g = std::max(g, delta);
  }
  for (size_t g = 0; g < travel_.size(); ++g) travel_[g] += step_[g];
  for (auto& per_person : person_travel_) {
    for (size_t p = 0; p < per_person.size(); ++p) per_person[p] += step_[static_cast<size_t>(n + 1) + p];
  }
  X_W_prev_.swap(X_W_tick_);  // one tick ago: the speeds of this tick's query (no copy)
  X_W_tick_.resize(bodies.size());
  for (size_t b = 0; b < bodies.size(); ++b) X_W_tick_[b] = bodies[b].X_WB;
  if (first || must_query_ || force || clock.Due(check_every_) || attached_load != queried_load_) return Need::kAll;

  // What a pair must stay above for this tick not to matter.
  const validation::SsmParams& sp = model_.config.validation.ssm;
  const double dt = clock.dt;
  // The persons' speed bound: the fastest of them this tick.
  double v_h_bound = 0.0;
  for (size_t g = static_cast<size_t>(n + 1); g < step_.size(); ++g) v_h_bound = std::max(v_h_bound, step_[g] / dt);
  const double threshold = model_.config.validation.min_human_clearance;
  const twin::CellClearance& c = out_.clearance;
  // True when the pair could now be below its minimum so far (each minimum
  // the summary reports stays exact), the threshold, or S_p.
  // Mover group m's pair (`last`, over every person; `per_person`) can have
  // closed by at most m's travel and the farthest any person went since m's
  // last query.
  auto could_matter = [&](size_t m, const twin::SignedDistancePair& last,
                          const std::vector<twin::SignedDistancePair>& per_person, double v_r_bound,
                          double min_so_far) {
    if (!last.valid) return true;
    const double travel_mover = travel_[m];
    const std::vector<double>& travel_person = person_travel_[m];
    double d_person = 0.0;
    for (const double d : travel_person) d_person = std::max(d_person, d);
    // Each person's own minimum (summary.json's per_person) stays exact too:
    // her pair can have closed by the mover's travel and her own. (With one
    // person this is the check below: her minimum is the run's.)
    for (size_t p = 0; p < per_person.size() && p < totals_.person_human.size(); ++p) {
      const twin::SignedDistancePair& pp = per_person[p];
      const double travel_p = p < travel_person.size() ? travel_person[p] : d_person;
      if (!pp.valid || !(pp.distance - travel_mover - travel_p > totals_.person_human[p].value)) return true;
    }
    const double lower = last.distance - travel_mover - d_person;
    // Her approach bounded from above: her body at the larger of the ISO
    // 13855 speeds and any part's speed, a limb at the larger of its own
    // and that, within twice the longest reach (d - d_root <= R).
    validation::HumanApproach h;
    h.v_body = std::max({sp.human_speed, sp.human_speed_near, v_h_bound});
    h.limb = true;
    h.v_limb = std::max(sp.limb_speed, v_h_bound);
    h.limb_room = 2.0 * max_reach_;
    const double sp_upper = validation::ProtectiveSeparation(sp, h, v_r_bound, z_d).S_p;
    // ... and when its margin could be below the worst margin so far.
    return !(lower > std::max({threshold, min_so_far, totals_.human_moving.value, sp_upper})) ||
           !(lower - sp_upper > totals_.ssm_margin.value);
  };
  bool any = false;
  std::fill(wanted_robots_.begin(), wanted_robots_.end(), 0);
  wanted_load_ = false;
  for (int i = 0; i < n && i < static_cast<int>(c.robot_human.size()); ++i) {
    const auto k = static_cast<size_t>(i);
    bool want = could_matter(k, c.robot_human[k], c.robot_person[k], step_[k] / dt, totals_.robot_human[k].value);
    // The station minimum stays exact too (stations do not move).
    if (!want && k < c.robot_station.size()) {
      const auto& st = c.robot_station[k];
      want = !st.valid || !(st.distance - travel_[k] > totals_.robot_station.value);
    }
    wanted_robots_[k] = want ? 1 : 0;
    any = any || want;
  }
  if (attached_load >= 0 && static_cast<size_t>(attached_load) < c.load_human.size()) {
    const auto l = static_cast<size_t>(n);
    const auto a = static_cast<size_t>(attached_load);
    bool want = could_matter(l, c.load_human[a], c.load_person[a], step_[l] / dt, totals_.load_human[a].value);
    if (!want && static_cast<size_t>(attached_load) < c.load_station.size()) {
      const auto& st = c.load_station[static_cast<size_t>(attached_load)];
      want = !st.valid || !(st.distance - travel_[l] > totals_.load_station.value);
    }
    wanted_load_ = want;
    any = any || want;
  }
  return any ? Need::kSome : Need::kNone;
}

}  // namespace safecell::sim
