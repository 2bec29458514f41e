#pragma once
// Stage 8, validation (truth vs belief): the true link-level clearance
// between every robot link and load and every body part of the person (FCL
// on the exact convex parts, twin/cell_clearance.h), each robot's and the
// carried load's clearance to the stations, the ISO/TS 15066 protective
// separation distance S_p and margin for each mover (each robot, the carried
// load), and the controller's belief beside it. Reads: the posed world, the
// operator estimate (its covariance: Z_d), the leader's status. Writes:
// ValidationOutput for the log, the run's extremes, events at onsets.
//
// Speeds come from the bodies' poses one validation tick apart: the robot's
// (or load's) witness point fixed in its body, differenced (exact for the
// kinematic plant up to O(dt)); the person's body part by its frame origin.
//
// Never safe by accident: a clearance that cannot be computed is unknown
// (NaN in the output, counted, an event at onset), never a large distance.
//
// When the queries run (the minimum stays exact): every tick, each body's
// displacement is bounded (|d origin| + the chord its farthest vertex
// sweeps: sim/motion_bound.h), and summed since the last query per
// group (each robot, the loads, the person). The clearance of a pair can
// have dropped by at most its two groups' sums, so it is still at least
// last - sums. The query runs when that lower bound could reach what
// matters: the minimum so far (so the run's minimum is exact), the
// verdict's threshold, or an upper bound of S_p at this tick (speeds from
// the same displacement bounds, so no SSM violation can be missed); and at
// least every `check_every` ticks (the log's period), on the first tick, and
// every tick after an unknown answer. Each mover group (a robot, the carried
// load) is judged on its own bound, with each person's travel since that
// group's own last query: a tick queries only the groups that could matter,
// the others keep their last answers (which the bound says are still
// lower bounds away from mattering); the log's ticks query every group.

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "control/event_sink.h"
#include "control/operator_estimate.h"
#include "control/safety_layer.h"
#include "sim/cell_model.h"
#include "sim/clock.h"
#include "twin/cell_clearance.h"
#include "twin/cell_world.h"
#include "validation/ssm.h"

namespace safecell::sim {

inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

// The SSM of one mover (a robot, or the carried load) against the persons:
// the pair with the person whose margin is the smallest.
struct MoverSsm {
  std::string name;                 // "wo1", or the load's name
  twin::SignedDistancePair pair;    // body_a the mover's body, body_b the body part (world body ids)
  double v_r_toward = kUnknown;     // m/s, the mover's witness point toward the person
  double v_h_toward = kUnknown;     // m/s, her body (pelvis frame) toward the mover (measured)
  double v_limb_toward = kUnknown;  // m/s, the limb part's frame toward the mover (measured; 0 torso)
  double limb_room = kUnknown;      // m, how much closer the limb can reach than her body (0 torso)
  bool moving = false;              // the witness point is faster than ssm.standstill_speed
  validation::SsmTerms terms;
  double margin = kUnknown;         // m, clearance - S_p
};

struct ValidationOutput {
  bool checked = false;                 // the clearances were queried this tick, every group or some (else: bounded, see above)
  bool known = false;                   // every clearance of this tick is known
  twin::CellClearance clearance;        // this tick's clearances (loads: the carried one only)
  double human_clearance = kUnknown;    // m, clearance.human's distance (robots and the carried load); NaN unknown
  double station_clearance = kUnknown;  // m, robots' links vs stations
  double z_d = kUnknown;                // m, the sensing uncertainty the SSM assumed this tick
  int over_z_d = 0;                     // persons whose estimate was farther from her chest than z_d (watchers)
  std::vector<MoverSsm> movers;         // (N robots [+ the carried load])
  int worst = -1;                       // index in movers of the smallest SSM margin, -1 if unknown
  bool violation = false;               // a moving mover with a negative margin
  bool belief_vs_truth = false;         // a violation while the leader believes the person safe
};

// The run's extremes, as summary.json reports them.
struct ValidationTotals {
  struct Extreme {
    double value = std::numeric_limits<double>::infinity();  // +inf until a known value arrives
    double t = kUnknown;
    int body_a = -1, body_b = -1;
    Eigen::Vector3d p_WA = Eigen::Vector3d::Constant(kUnknown), p_WB = Eigen::Vector3d::Constant(kUnknown);
    bool known() const { return std::isfinite(value); }
    void Offer(double v, double time, const twin::SignedDistancePair& p);
  };
  Extreme human;                       // the minimum human clearance
  // ... of a mover that was moving (faster than the standstill speed at its
  // witness point): the verdict's criterion. A robot at standstill that she
  // walks into is not an SSM failure (ISO/TS 15066; docs/CONTACTS.md).
  Extreme human_moving;
  std::vector<Extreme> robot_human;    // (N)
  std::vector<Extreme> load_human;     // (loads)
  std::vector<Extreme> person_human;   // (persons) each person's minimum clearance (robots and the carried load)
  Extreme robot_station, load_station;  // load_station: while carried (touches at pick-up and put-down by design)
  Extreme ssm_margin;                   // the worst SSM margin (over moving movers)
  double ssm_sp_at_worst = kUnknown;
  long ticks_checked = 0, unknown_ticks = 0;  // ticks queried; ticks whose answer was unknown
  long ticks_bounded = 0;                    // ticks not queried: the bound proved nothing could matter
  long violation_ticks = 0, violations = 0;            // ticks and onsets
  long belief_ticks = 0, belief_events = 0;            // ticks and onsets
  // With the watchers, per person and tick: her estimate farther from her
  // chest than Z_d; and of those, the ticks whose true SSM margin (the
  // least over the movers that move, as the SSM criterion; an unknown one
  // counts) was smaller than that error: where the sensing error could have
  // hidden a violation.
  long over_z_d = 0, over_z_d_uncovered = 0;
  long over_z_d_on_script = 0;  // ... of over_z_d, within her script's time (a random walk's: before its exit)
  double over_z_d_worst_excess = 0.0;  // m, the largest error - margin among the uncovered (0 none)
  std::vector<Eigen::Isometry3d> X_W_bodies_at_worst;  // every world body's pose at the minimum human clearance
};

// A person's belief beside her truth: stage 5's estimate that follows her
// (PerceptionScoring::estimate_of_person) and stage 1's chest.
struct PersonBelief {
  const control::OperatorEstimate* estimate = nullptr;
  const twin::OperatorState* truth = nullptr;
  bool on_script = true;  // within her script's time (twin::OperatorScript::Within)
};

class ValidationStage {
 public:
  // `check_every`: ticks between forced queries (>= 1; the log's period).
  ValidationStage(const CellModel& model, const twin::CellWorld& world, long check_every);
  // The world must be posed for this tick (stage 4).
  // With the watchers, a tick on which a person's estimate is farther from
  // her chest than Z_d is always queried: its true SSM margin is then known
  // and compared with the error (ValidationTotals::over_z_d_uncovered).
  void Run(const Clock& clock, int attached_load, const std::vector<control::OperatorEstimate>& estimates,
           const std::vector<PersonBelief>& persons, const control::SafetyStatus& leader, double f_min,
           control::EventSink* events);
  // The output of this tick's query; when `checked` is false, that of the last query.
  const ValidationOutput& output() const { return out_; }
  const ValidationTotals& totals() const { return totals_; }
  const twin::CellClearanceQuery& clearance() const { return clearance_; }
  const char* backend() const { return twin::ToString(clearance_.query().backend()); }

 private:
  // The velocity of the point p_W fixed in world body b, from its pose a validation tick ago.
  Eigen::Vector3d PointVelocity(int body, const Eigen::Vector3d& p_W, double dt) const;
  // What this tick must query: nothing (the bound proves no pair matters),
  // some mover groups (wanted_robots_, wanted_load_: each group on its own
  // bound), or every group (the first tick, after an unknown answer, the
  // log's tick, a person over Z_d, a load grasped or released since).
  enum class Need { kNone, kSome, kAll };
  // Accumulates this tick's displacement bounds and decides.
  Need NeedsQuery(const Clock& clock, int attached_load, double z_d, bool force);
  void Query(const Clock& clock, int attached_load, double z_d, const control::SafetyStatus& leader, double f_min,
             bool all, control::EventSink* events);

  const CellModel& model_;
  const twin::CellWorld& world_;
  twin::CellClearanceQuery clearance_;
  ValidationOutput out_;
  ValidationTotals totals_;
  std::vector<Eigen::Isometry3d> X_W_prev_;  // every world body's pose one tick ago (empty on the first)
  // The bound's bookkeeping.
  long check_every_ = 1;
  std::vector<int> group_of_;               // world body -> 0..N-1 robot, N loads, N+1+p person p, -1 static
  std::vector<double> rho_;                 // world body -> its farthest vertex from the body origin, m
  // Her reachable occupancy (control/human_reach.h), per world body of a person:
  std::vector<int> pelvis_of_;   // the body whose frame is her body's (-1: not a body part)
  std::vector<int> root_of_;     // a limb part's root joint body (upper arm: shoulder; thigh: hip); -1 torso
  std::vector<double> reach_of_;  // m, the limb's reach from its root joint (0 torso)
  double max_reach_ = 0.0;        // m, the longest limb's
  std::vector<Eigen::Isometry3d> X_W_tick_;  // every world body's pose at the last tick
  std::vector<double> travel_;              // per group: the displacement bound summed since its last query, m
  // Per mover group (robot, the loads) and person: her displacement bound
  // summed since that group's last query, m (a group queried alone keeps
  // the others' records).
  std::vector<std::vector<double>> person_travel_;
  std::vector<char> wanted_robots_;         // this tick's robots to query (Need::kSome)
  bool wanted_load_ = false;                // ... and the carried load
  int queried_load_ = -2;                   // the carried load at the last whole query (-1 none)
  std::vector<double> step_;                // per group: this tick's displacement bound, m
  bool must_query_ = true;                  // first tick, or the last answer was unknown
  bool unknown_before_ = false, violation_before_ = false, belief_before_ = false;
  bool stopping_before_ = false;    // the leader in a committed failsafe on the last tick
  std::vector<double> z_d_person_;  // m, this tick's Z_d of each person (her pairs' S_p)
  std::vector<double> z_d_at_stop_; // m, each person's Z_d on the tick that failsafe was committed
  std::vector<std::pair<double, bool>> over_error_;  // this tick: the errors of the persons over Z_d (and whether on her script)
  static constexpr int kMaxFallbackEvents = 20;
  int fallback_events_ = 0;
};

}  // namespace safecell::sim
