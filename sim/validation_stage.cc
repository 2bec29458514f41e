#include "sim/validation_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/human_reach.h"
#include "control/format.h"
#include "twin/human_body.h"

namespace safecell::sim {

namespace {

twin::ClearanceBackend Backend(const std::string& name) {
  return name == "bullet" ? twin::ClearanceBackend::kBullet : twin::ClearanceBackend::kFcl;
}

}  // namespace

void ValidationTotals::Extreme::Offer(double v, double time, const twin::SignedDistancePair& p) {
  if (!(v < value)) return;
  value = v;
  t = time;
  body_a = p.body_a;
  body_b = p.body_b;
  p_WA = p.p_WA;
  p_WB = p.p_WB;
}

ValidationStage::ValidationStage(const CellModel& model, const twin::CellWorld& world, long check_every)
    : model_(model), world_(world), clearance_(world, Backend(model.config.validation.backend)),
      check_every_(std::max(1L, check_every)) {
  totals_.robot_human.resize(static_cast<size_t>(clearance_.num_robots()));
  totals_.load_human.resize(static_cast<size_t>(clearance_.num_loads()));
  totals_.person_human.resize(static_cast<size_t>(clearance_.num_persons()));
  const int n = model.num_workers;
  for (const twin::WorldBody& b : world.bodies()) {
    int g = -1;
    if (b.kind == twin::BodyKind::kRobotLink) g = b.robot;
    if (b.kind == twin::BodyKind::kLoad) g = n;
    if (b.kind == twin::BodyKind::kHuman) g = n + 1 + b.robot;  // one group per person
    group_of_.push_back(g);
    double rho = 0.0;
    for (const auto& part : b.mesh.parts)
      for (const auto& v : part.vertices) rho = std::max(rho, v.norm());
    rho_.push_back(rho);
  }
  // Her body and limbs: the torso parts share the pelvis frame; a limb's
  // frame is at its proximal joint (twin/human_body.h).
  const size_t nb = world.bodies().size();
  pelvis_of_.assign(nb, -1);
  root_of_.assign(nb, -1);
  reach_of_.assign(nb, 0.0);
  for (size_t b = 0; b < nb; ++b) {
    const twin::WorldBody& body = world.bodies()[b];
    if (body.kind != twin::BodyKind::kHuman) continue;
    const auto part = static_cast<twin::HumanPart>(body.index);
    twin::HumanPart root_part = part;
    bool limb = true, arm = true;
    using HP = twin::HumanPart;
    switch (part) {
      case HP::kUpperArmL: case HP::kForearmL: case HP::kHandL: root_part = HP::kUpperArmL; break;
      case HP::kUpperArmR: case HP::kForearmR: case HP::kHandR: root_part = HP::kUpperArmR; break;
      case HP::kThighL: case HP::kShankL: case HP::kFootL: root_part = HP::kThighL, arm = false; break;
      case HP::kThighR: case HP::kShankR: case HP::kFootR: root_part = HP::kThighR, arm = false; break;
      default: limb = false;
    }
    pelvis_of_[b] = world.human_body(body.robot, HP::kPelvis);
    if (!limb) continue;
    root_of_[b] = world.human_body(body.robot, root_part);
    const double stature = model.config.persons[static_cast<size_t>(body.robot)].stature;
    const twin::HumanBodyDims d = twin::HumanBodyDims::FromStature(stature);
    // Joint to the limb's farthest surface: the segments' lengths, plus the
    // hand's girth (5 cm) for an arm, the whole foot length for a leg.
    reach_of_[b] = arm ? d.upper_arm + d.forearm + d.hand + 0.05
                       : d.thigh + d.shank + d.ankle_height + d.foot_length;
    max_reach_ = std::max(max_reach_, reach_of_[b]);
  }
  const int groups = n + 1 + std::max(1, world.num_persons());
  travel_.assign(static_cast<size_t>(groups), 0.0);
  step_.assign(static_cast<size_t>(groups), 0.0);
  person_travel_.assign(static_cast<size_t>(n + 1), std::vector<double>(static_cast<size_t>(groups - n - 1), 0.0));
  wanted_robots_.assign(static_cast<size_t>(n), 0);
}

Eigen::Vector3d ValidationStage::PointVelocity(int body, const Eigen::Vector3d& p_W, double dt) const {
  if (body < 0 || X_W_prev_.empty() || !(dt > 0.0)) return Eigen::Vector3d::Zero();
  const auto b = static_cast<size_t>(body);
  const Eigen::Vector3d p_B = world_.bodies()[b].X_WB.inverse() * p_W;  // the point, fixed in its body
  return (p_W - X_W_prev_[b] * p_B) / dt;
}

void ValidationStage::Run(const Clock& clock, int attached_load, const std::vector<control::OperatorEstimate>& estimates,
                          const std::vector<PersonBelief>& persons, const control::SafetyStatus& leader, double f_min,
                          control::EventSink* events) {
  // Z_d, each person's own (estimates[k] is the leader's estimate of person
  // k): the tracker's k sigma with the watchers (the root of her
  // covariance's trace), a stated constant with ideal perception; never
  // below the constant, and while she is not tracked (no estimate, or a
  // covariance that is not finite), what she can walk in the time the
  // watchers take to declare her lost is added. Her pairs are judged with
  // hers: another person's uncertainty (one leaving the cell at its edge,
  // say) is none about her. The bound's schedule takes the largest.
  const validation::SsmParams& sp = model_.config.validation.ssm;
  const bool watchers = model_.config.perception.mode == scenario::PerceptionMode::kWatchers;
  auto own_z_d = [&](const control::OperatorEstimate& estimate) {
    if (!watchers) return sp.position_uncertainty;
    const double z = control::SensingUncertainty(estimate, sp.uncertainty_sigmas, sp.position_uncertainty);
    if (estimate.valid && std::isfinite(z)) return z;
    return sp.position_uncertainty + sp.human_speed * model_.config.perception.lost_after;
  };
  const bool per_person = estimates.size() == persons.size();
  double z_d_all = sp.position_uncertainty;  // without one estimate per person: the largest for every pair
  for (size_t k = 0; k < estimates.size() && !per_person; ++k) z_d_all = std::max(z_d_all, own_z_d(estimates[k]));
  z_d_person_.resize(persons.size());
  for (size_t k = 0; k < persons.size(); ++k) z_d_person_[k] = per_person ? own_z_d(estimates[k]) : z_d_all;
  // Each person's error against her Z_d (the truth: validation's to read).
  over_error_.clear();
  for (size_t k = 0; k < persons.size(); ++k) {
    const PersonBelief& pb = persons[k];
    if (!watchers || !pb.estimate || !pb.truth || !pb.estimate->valid) continue;
    const double e = (pb.estimate->p_WO - pb.truth->p_WC).norm();
    if (e > z_d_person_[k]) over_error_.push_back({e, pb.on_script});
  }
  const int over = static_cast<int>(over_error_.size());
  // A committed stop (the shield's failsafe: every robot braking to rest on
  // the safety channel) is judged by the sensing it was committed with: a
  // Z_d that grows while the robots brake (a track re-initialised from one
  // view, her error unchanged) is no motion of hers they could have stopped
  // for. Her motion and theirs are judged as they are; the error against
  // Z_d (above) keeps the current one.
  const bool stopping = leader.mode == control::SafetyMode::kFailsafe;
  if (stopping && (!stopping_before_ || z_d_at_stop_.size() != z_d_person_.size())) z_d_at_stop_ = z_d_person_;
  stopping_before_ = stopping;
  double z_d = sp.position_uncertainty;
  for (size_t k = 0; k < z_d_person_.size(); ++k) {
    if (stopping) z_d_person_[k] = std::min(z_d_person_[k], z_d_at_stop_[k]);
    z_d = std::max(z_d, z_d_person_[k]);
  }
  const Need need = NeedsQuery(clock, attached_load, z_d, over > 0);
  if (need == Need::kNone) {
    // The bound proved no violation this tick; the next one is a new onset.
    out_.checked = false;
    out_.z_d = z_d;
    out_.over_z_d = 0;
    out_.violation = out_.belief_vs_truth = false;
    violation_before_ = belief_before_ = false;
    ++totals_.ticks_bounded;
    return;
  }
  Query(clock, attached_load, z_d, leader, f_min, need == Need::kAll, events);
  out_.over_z_d = over;
  if (over > 0) {
    // The least margin of the movers that move (a robot at standstill is no
    // SSM hazard, the verdict's criterion); an unknown one counts as short.
    double least = std::numeric_limits<double>::infinity();
    bool known = out_.known;
    for (const MoverSsm& m : out_.movers) {
      if (!m.moving) continue;
      if (std::isfinite(m.margin)) least = std::min(least, m.margin);
      else known = false;
    }
    for (const auto& [e, on_script] : over_error_) {
      ++totals_.over_z_d;
      totals_.over_z_d_on_script += on_script;
      if (!known || !(least >= e)) {
        ++totals_.over_z_d_uncovered;
        totals_.over_z_d_worst_excess =
            std::max(totals_.over_z_d_worst_excess, known ? e - least : std::numeric_limits<double>::infinity());
      }
    }
  }
}

void ValidationStage::Query(const Clock& clock, int attached_load, double z_d, const control::SafetyStatus& leader,
                            double f_min, bool all, control::EventSink* events) {
  const double t = clock.time();
  const double dt = X_W_prev_.empty() ? 0.0 : clock.dt;  // speeds over the last tick (none on the first)
  const validation::SsmParams& sp = model_.config.validation.ssm;
  ++totals_.ticks_checked;
  const auto load_group = static_cast<size_t>(model_.num_workers);
  if (all) {
    std::fill(wanted_robots_.begin(), wanted_robots_.end(), 1);
    wanted_load_ = true;
  }
  // The queried groups' bounds start again (a person's travel per group).
  auto restart = [&](size_t g) {
    travel_[g] = 0.0;
    std::fill(person_travel_[g].begin(), person_travel_[g].end(), 0.0);
  };
  for (size_t k = 0; k < wanted_robots_.size(); ++k) {
    if (wanted_robots_[k]) restart(k);
  }
  if (wanted_load_) restart(load_group);
  if (all) std::fill(travel_.begin(), travel_.end(), 0.0);

  // The clearances at the posed scene: every group, or the wanted ones
  // with the others' last answers kept (the bound proved they cannot matter).
  clearance_.Update();
  twin::CellClearance kept;
  if (!all) kept = std::move(out_.clearance);
  out_ = ValidationOutput{};
  out_.checked = true;
  // The robots and the carried load (a load resting on a station is part of
  // the cell, not a hazard; the world still reports a contact with it).
  if (all) {
    out_.clearance = clearance_.Compute(attached_load);
    queried_load_ = attached_load;
  } else {
    clearance_.Recompute(wanted_robots_, wanted_load_, &kept);
    out_.clearance = std::move(kept);
  }
  const twin::CellClearance& c = out_.clearance;
  const bool carrying = attached_load >= 0 && static_cast<size_t>(attached_load) < c.load_human.size();
  const auto load = static_cast<size_t>(std::max(attached_load, 0));
  const twin::SignedDistancePair& human = c.human;
  const bool human_known = human.valid;
  out_.human_clearance = human_known ? human.distance : kUnknown;
  double station = std::numeric_limits<double>::infinity();
  bool station_known = true;
  for (const auto& p : c.robot_station) {
    station_known = station_known && p.valid;
    if (p.valid) station = std::min(station, p.distance);
  }
  out_.station_clearance = station_known && std::isfinite(station) ? station : kUnknown;
  out_.known = c.all_valid();
  must_query_ = !out_.known;

  out_.z_d = z_d;

  // SSM for each mover against each person; the mover's entry is the
  // person with its smallest margin (a violation first: a moving pair with a
  // negative margin), unknown if any person's pair is.
  auto ssm_of = [&](const std::string& name, const twin::SignedDistancePair& p, size_t person) {
    MoverSsm m;
    m.name = name;
    m.pair = p;
    if (p.valid) {
      const Eigen::Vector3d v_A = PointVelocity(p.body_a, p.p_WA, dt);
      // Frame origins, not witness points: a part's frame may turn fast
      // where its mesh is symmetric (the avatar's limbs), and a point fixed
      // in it would then seem to fly; the origin moves as the limb does.
      auto origin_velocity = [&](int b) {
        return PointVelocity(b, world_.bodies()[static_cast<size_t>(b)].X_WB.translation(), dt);
      };
      const auto part = static_cast<size_t>(p.body_b);
      const int pelvis = pelvis_of_[part] >= 0 ? pelvis_of_[part] : p.body_b;
      const Eigen::Vector3d v_body = origin_velocity(pelvis);
      // nhat points from the person (B) to the mover (A): A closes along -nhat, B along +nhat.
      const Eigen::Vector3d n = p.nhat_BA_W;
      m.v_r_toward = -v_A.dot(n);
      m.v_h_toward = v_body.dot(n);
      m.moving = v_A.norm() > sp.standstill_speed;
      // Her reachable occupancy (control/human_reach.h): her body at the
      // ISO 13855 speed for this separation or faster when measured so; a
      // limb within its reach of its root joint.
      control::HumanReachParams reach;
      reach.body_speed = sp.human_speed;
      reach.body_speed_near = sp.human_speed_near;
      reach.limb_speed = sp.limb_speed;
      validation::HumanApproach h;
      h.v_body = control::BodyApproachSpeed(reach, p.distance, m.v_h_toward);
      m.v_limb_toward = 0.0;
      m.limb_room = 0.0;
      if (root_of_[part] >= 0) {
        const Eigen::Vector3d root = world_.bodies()[static_cast<size_t>(root_of_[part])].X_WB.translation();
        const double d_root = (p.p_WA - root).norm();
        m.v_limb_toward = origin_velocity(p.body_b).dot(n);
        m.limb_room = std::max(0.0, p.distance - d_root + reach_of_[part]);
        h.limb = true;
        h.v_limb = std::max(sp.limb_speed, m.v_limb_toward);
        h.limb_room = m.limb_room;
      }
      m.terms = validation::ProtectiveSeparation(
          sp, h, m.v_r_toward, person < z_d_person_.size() ? z_d_person_[person] : z_d);
      m.margin = p.distance - m.terms.S_p;
    }
    return m;
  };
  auto add_mover = [&](const std::string& name, const std::vector<twin::SignedDistancePair>& per_person) {
    for (size_t k = 0; k < per_person.size(); ++k) {
      if (!per_person[k].valid) {  // unknown: the failed pair (its ids), no margin
        out_.movers.push_back(ssm_of(name, per_person[k], k));
        return;
      }
    }
    auto violates = [](const MoverSsm& m) { return m.moving && m.margin < 0.0; };
    MoverSsm worst = ssm_of(name, per_person.front(), 0);
    for (size_t k = 1; k < per_person.size(); ++k) {
      MoverSsm m = ssm_of(name, per_person[k], k);
      if (violates(m) != violates(worst) ? violates(m) : m.margin < worst.margin) worst = m;
    }
    out_.movers.push_back(worst);
  };
  // The movers queried this tick (all on a whole query; a group left out
  // is proven clear of S_p by the bound).
  for (size_t i = 0; i < c.robot_person.size(); ++i) {
    if (i < wanted_robots_.size() && wanted_robots_[i]) add_mover(model_.config.workers[i].name, c.robot_person[i]);
  }
  if (carrying && wanted_load_) add_mover(model_.config.loads[load].name, c.load_person[load]);
  bool margins_known = true;
  int worst_known = -1;  // the smallest margin among the known ones (for the events)
  for (size_t k = 0; k < out_.movers.size(); ++k) {
    const MoverSsm& m = out_.movers[k];
    if (!m.pair.valid) {
      margins_known = false;
      continue;
    }
    if (worst_known < 0 || m.margin < out_.movers[static_cast<size_t>(worst_known)].margin) {
      worst_known = static_cast<int>(k);
    }
    out_.violation = out_.violation || (m.moving && m.margin < 0.0);
  }
  out_.worst = margins_known ? worst_known : -1;  // the worst margin is unknown when one mover's is
  const bool believes_safe = leader.believes_safe;
  out_.belief_vs_truth = out_.violation && believes_safe;

  // The run's extremes.
  if (!out_.known) ++totals_.unknown_ticks;
  if (human_known) {
    const bool better = human.distance < totals_.human.value;
    totals_.human.Offer(human.distance, t, human);
    if (better) {
      totals_.X_W_bodies_at_worst.clear();
      for (const auto& b : world_.bodies()) totals_.X_W_bodies_at_worst.push_back(b.X_WB);
    }
  }
  for (size_t i = 0; i < c.robot_human.size(); ++i) {
    if (c.robot_human[i].valid) totals_.robot_human[i].Offer(c.robot_human[i].distance, t, c.robot_human[i]);
  }
  auto offer_persons = [&](const std::vector<twin::SignedDistancePair>& per_person) {
    for (size_t p = 0; p < per_person.size() && p < totals_.person_human.size(); ++p) {
      if (per_person[p].valid) totals_.person_human[p].Offer(per_person[p].distance, t, per_person[p]);
    }
  };
  for (const auto& per_person : c.robot_person) offer_persons(per_person);
  if (carrying) offer_persons(c.load_person[load]);
  // A load counts while carried (resting, it is part of the cell, and the
  // bound does not watch it).
  if (carrying && c.load_human[load].valid) totals_.load_human[load].Offer(c.load_human[load].distance, t, c.load_human[load]);
  for (const auto& p : c.robot_station) {
    if (p.valid) totals_.robot_station.Offer(p.distance, t, p);
  }
  if (carrying && load < c.load_station.size() && c.load_station[load].valid) {
    totals_.load_station.Offer(c.load_station[load].distance, t, c.load_station[load]);
  }
  for (const MoverSsm& m : out_.movers) {
    if (m.pair.valid && m.moving) totals_.human_moving.Offer(m.pair.distance, t, m.pair);
    if (m.pair.valid && m.moving && m.margin < totals_.ssm_margin.value) {
      totals_.ssm_margin.Offer(m.margin, t, m.pair);
      totals_.ssm_sp_at_worst = m.terms.S_p;
    }
  }
  if (out_.violation) ++totals_.violation_ticks;
  if (out_.belief_vs_truth) ++totals_.belief_ticks;

  // Events at onsets, with the numbers.
  const MoverSsm* w = worst_known >= 0 ? &out_.movers[static_cast<size_t>(worst_known)] : nullptr;
  auto pair_text = [&](const MoverSsm& m) {
    return clearance_.BodyName(m.pair.body_a) + " <-> " + clearance_.BodyName(m.pair.body_b);
  };
  if (!out_.known && !unknown_before_ && events) {
    // Each pair neither backend answered, with both backends' reasons.
    std::string why;
    const auto& failures = clearance_.failures();
    for (size_t k = 0; k < failures.size() && k < 4; ++k) why += (k ? "; " : ": ") + clearance_.Describe(failures[k]);
    if (failures.size() > 4) why += Fmt("; and %d more", static_cast<int>(failures.size() - 4));
    events->Emit(t, control::EventKind::kClearanceUnknown,
                 Fmt("%d clearances unknown (never taken as safe)", c.unknown) + why);
  }
  unknown_before_ = !out_.known;
  // Pairs the first backend failed and the second answered: named (the
  // first kMaxFallbackEvents of the run), so a user sees what FCL could not do.
  for (const twin::ClearanceFailureRecord& r : clearance_.rescues()) {
    if (!events || fallback_events_ >= kMaxFallbackEvents) break;
    ++fallback_events_;
    events->Emit(t, control::EventKind::kClearanceFallback,
                 clearance_.Describe(r) + "; answered by " +
                     (clearance_.query().fallback() ? twin::ToString(clearance_.query().fallback()->backend()) : "?") +
                     (fallback_events_ == kMaxFallbackEvents ? " (the last such event; summary.json counts them all)"
                                                             : ""));
  }
  if (out_.violation && !violation_before_ && w) {
    ++totals_.violations;
    if (events) {
      events->Emit(t, control::EventKind::kSsmViolation,
                   Fmt("%s: clearance %.3f m < S_p %.3f m (margin %.3f m; v_r %.2f m/s, her body %.2f m/s toward, "
                       "S_h %.3f m with a limb's reach of %.3f m, Z_d %.3f m)",
                       pair_text(*w).c_str(), w->pair.distance, w->terms.S_p, w->margin, w->terms.v_r, w->terms.v_h,
                       w->terms.S_h, w->limb_room, w->terms.Z_d));
    }
  }
  violation_before_ = out_.violation;
  if (out_.belief_vs_truth && !belief_before_ && w) {
    ++totals_.belief_events;
    if (events) {
      events->Emit(t, control::EventKind::kBeliefVsTruth,
                   Fmt("the leader believes the person safe (%s, f = %.3f, f_min = %.3f, d = %.3f m) while the true "
                       "SSM margin is %.3f m (%s, clearance %.3f m)",
                       control::ToString(leader.mode), leader.f, f_min, leader.d, w->margin, pair_text(*w).c_str(),
                       w->pair.distance));
    }
  }
  belief_before_ = out_.belief_vs_truth;

}

}  // namespace safecell::sim
