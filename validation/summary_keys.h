#pragma once
// summary.json's keys: the one spelling of each, shared by the writer
// (apps/runner/summary_json.cc, SummaryJson) and the reader
// (validation/summary_reader.cc, ParseSummary, for `safecell report`), so a
// key renamed on one side is renamed on the other. Grouped as the file nests
// them: the top level, then a namespace per object, named after its key; a
// comment gives the unit or meaning where the name does not say it
// (docs/OUTPUTS.md, VALIDATION.md, PERCEPTION.md, CONTACTS.md, SHIELD.md,
// PROTECTIVE.md). Unknown values are null, never a stand-in number.
//
// The table at the end (kObjects) is the whole schema: every object the file
// can hold, where it sits, and every key it can hold (each namespace's
// kKeys), keys only one side uses included. Dynamic keys (a robot's, a
// person's or a watcher's name, a contact or event kind, a clearance backend
// and its failure reasons) are kAnyKey there, a list's items kEachItem.
// tests/validation/summary_keys_test.cc checks that a written summary.json
// holds every key of the table and no other: a key added to the writer
// needs its entry here.

#include <array>
#include <cstddef>

namespace safecell::validation::summary_keys {

// ---- the top level ----
inline constexpr char kScenario[] = "scenario";  // the scenario's name
inline constexpr char kSeed[] = "seed";
inline constexpr char kDurationS[] = "duration_s";  // simulated
inline constexpr char kPhases[] = "phases";         // list: each stretch of a safety mode other than nominal (phases::)
inline constexpr char kFMin[] = "f_min";            // the paper's threshold on f
inline constexpr char kFMinObserved[] = "f_min_observed";                  // the least f
inline constexpr char kFMinObservedScaling[] = "f_min_observed_scaling";  // ... over scaling ticks with an estimate
inline constexpr char kWorstScalingUndershoot[] = "worst_scaling_undershoot";  // max(f_min - f) over those ticks
inline constexpr char kTaskCompleted[] = "task_completed";  // the reference reached the path's end, the cell tracks it
inline constexpr char kCompletionTimeS[] = "completion_time_s";  // first t with s_r at the path's end; -1: never
inline constexpr char kNominalCompletionTimeS[] = "nominal_completion_time_s";
inline constexpr char kTaskStartS[] = "task_start_s";  // the start gate's opening; null: it never opened
inline constexpr char kTaskErrorFinal[] = "task_error_final";  // the task's tracking error (position m and angle rad)
inline constexpr char kTaskErrorMax[] = "task_error_max";
inline constexpr char kObserverErrorInitial[] = "observer_error_initial";  // the distributed observer's error
inline constexpr char kObserverErrorFinal[] = "observer_error_final";
inline constexpr char kGainCondition[] = "gain_condition";  // gain_condition::, the sufficient gain condition (15)
inline constexpr char kLimitHits[] = "limit_hits";          // joint position/velocity limit hits
inline constexpr char kJointSpeedShareMax[] = "joint_speed_share_max";  // max |q_dot| / v_max of any joint, from the plant
inline constexpr char kDampingEvents[] = "damping_events";  // the pseudo-inverse's damping switched on
inline constexpr char kEvents[] = "events";  // events.csv's rows by kind (control/event_kind.h), every kind, 0 included
inline constexpr char kMessagesDropped[] = "messages_dropped";
inline constexpr char kMessagesDelivered[] = "messages_delivered";
// m, the paper's d (the leader's reference centroid to the chest estimate),
// not a clearance: that is clearance.min_human_m. Null when never known.
inline constexpr char kMinCentroidChestDistanceM[] = "min_centroid_chest_distance_m";
inline constexpr char kSafetyMethod[] = "safety_method";  // "paper", "protective", "shield", or "off"
inline constexpr char kShield[] = "shield";               // shield::; null under another method
inline constexpr char kSeparationRule[] = "separation_rule";  // separation_rule::, the protective layer's rule
inline constexpr char kWorld[] = "world";                     // the Bullet world ran (contacts)
inline constexpr char kContactsByPerson[] = "contacts_by_person";  // per person: contacts_by_person::; null: no world
inline constexpr char kContacts[] = "contacts";  // per kind (twin::ToString(ContactKind)): contacts::; null: no world
inline constexpr char kPerception[] = "perception";          // perception::
inline constexpr char kClearance[] = "clearance";            // clearance::, true clearances; null: no validation
inline constexpr char kSsm[] = "ssm";                        // ssm::, ISO/TS 15066 SSM; null: no validation
inline constexpr char kBeliefVsTruth[] = "belief_vs_truth";  // belief_vs_truth::; null: no validation
inline constexpr char kVerdict[] = "verdict";                // verdict::
inline constexpr char kProgram[] = "program";                // program::, the build that ran
inline constexpr char kDate[] = "date";                      // when the run finished, UTC (ISO 8601)
inline constexpr char kScenarioFile[] = "scenario_file";
inline constexpr char kCell[] = "cell";  // cell::, the cell's layout for the report's top view
inline constexpr char kScenarioSha256[] = "scenario_sha256";  // of the resolved scenario
inline constexpr char kTicks[] = "ticks";                     // control ticks run
inline constexpr char kWallTimeS[] = "wall_time_s";
inline constexpr char kRealTimeFactor[] = "real_time_factor";  // simulated over wall time
// Every key of the top level (each namespace's kKeys: its object's).
inline constexpr const char* kKeys[] = {
    kScenario, kSeed, kDurationS, kPhases, kFMin, kFMinObserved, kFMinObservedScaling, kWorstScalingUndershoot,
    kTaskCompleted, kCompletionTimeS, kNominalCompletionTimeS, kTaskStartS, kTaskErrorFinal, kTaskErrorMax,
    kObserverErrorInitial, kObserverErrorFinal, kGainCondition, kLimitHits, kJointSpeedShareMax, kDampingEvents, kEvents,
    kMessagesDropped, kMessagesDelivered, kMinCentroidChestDistanceM, kSafetyMethod, kShield, kSeparationRule,
    kWorld, kContactsByPerson, kContacts, kPerception, kClearance, kSsm, kBeliefVsTruth, kVerdict, kProgram,
    kDate, kScenarioFile, kCell, kScenarioSha256, kTicks, kWallTimeS, kRealTimeFactor
};

namespace phases {  // phases[]
inline constexpr char kState[] = "state";  // "scaling", "impedance", "avoidance", "failsafe", "standstill"
inline constexpr char kTStart[] = "t_start";  // s
inline constexpr char kTEnd[] = "t_end";      // s
inline constexpr const char* kKeys[] = {kState, kTStart, kTEnd};
}  // namespace phases

namespace gain_condition {  // k_sigma < k_o lambda_L / (2 N^2)
inline constexpr char kLambdaL[] = "lambda_L";  // lambda_min(L (x) I + Pi*) of Theorem 1
inline constexpr char kBound[] = "bound";       // k_o lambda_L / (2 N^2)
inline constexpr char kKSigma[] = "k_sigma";
inline constexpr char kSatisfied[] = "satisfied";
inline constexpr const char* kKeys[] = {kLambdaL, kBound, kKSigma, kSatisfied};
}  // namespace gain_condition

namespace shield {  // the shield's interventions
inline constexpr char kFailsafes[] = "failsafes";       // failsafes committed (no step verified)
inline constexpr char kFailsafeS[] = "failsafe_s";      // s in FAILSAFE (the ramps)
inline constexpr char kStandstillS[] = "standstill_s";  // s in STANDSTILL (held)
// rad/s or m/s: the largest |q_dot| of any robot joint on a standstill tick (the plant).
inline constexpr char kStandstillMaxJointSpeed[] = "standstill_max_joint_speed";
inline constexpr char kStandstillMovingS[] = "standstill_moving_s";  // s held with a joint faster than 1e-6
inline constexpr const char* kKeys[] = {
    kFailsafes, kFailsafeS, kStandstillS, kStandstillMaxJointSpeed, kStandstillMovingS
};
}  // namespace shield

namespace separation_rule {  // D >= S_p while the formation moves on its path
inline constexpr char kMinMarginM[] = "min_margin_m";  // the least D - S_p; null: never known
inline constexpr char kShortS[] = "short_s";  // s with D - S_p short beyond the estimate's uncertainty and 1 mm
inline constexpr char kShortMovingS[] = "short_moving_s";  // ... while moving on its path
inline constexpr const char* kKeys[] = {kMinMarginM, kShortS, kShortMovingS};
}  // namespace separation_rule

namespace contacts {  // contacts.KIND (docs/CONTACTS.md)
inline constexpr char kCount[] = "count";  // contact episodes (onsets)
inline constexpr char kTicks[] = "ticks";  // control ticks in contact
// robot-human, load-human: the robot's (or carried load's) point there moved
// faster than 1 mm/s / she walked into it at standstill.
inline constexpr char kCritical[] = "critical";
inline constexpr char kStanding[] = "standing";
// robot-station, robot-load, load-station, load-load: the carry's own
// pick-up and put-down / anything else.
inline constexpr char kPlanned[] = "planned";
inline constexpr char kUnplanned[] = "unplanned";
inline constexpr const char* kKeys[] = {kCount, kTicks, kCritical, kStanding, kPlanned, kUnplanned};
}  // namespace contacts

namespace contacts_by_person {  // contacts_by_person.NAME: her contacts' classes
inline constexpr char kCritical[] = "critical";
inline constexpr char kStanding[] = "standing";
inline constexpr const char* kKeys[] = {kCritical, kStanding};
}  // namespace contacts_by_person

namespace perception {  // the estimates against the truth; unknown (null) without a valid estimate
inline constexpr char kMode[] = "mode";  // "ideal" or "watchers"
inline constexpr char kPositionRmseM[] = "position_rmse_m";
inline constexpr char kVelocityRmseMS[] = "velocity_rmse_m_s";
inline constexpr char kAccelerationRmseMS2[] = "acceleration_rmse_m_s2";
inline constexpr char kMaxPositionErrorM[] = "max_position_error_m";
inline constexpr char kMeanLatencyS[] = "mean_latency_s";  // the estimates' mean age
inline constexpr char kTimeLostS[] = "time_lost_s";        // s x persons without a valid estimate
inline constexpr char kDetectionRate[] = "detection_rate";  // per watcher: frames with a detection / frames
inline constexpr char kFrames[] = "frames";                 // per watcher: frames taken (the rate's denominator)
inline constexpr char kWatchers[] = "watchers";             // per watcher: watchers::
inline constexpr char kLink[] = "link";                     // watchers only: link::
inline constexpr char kTrackBirths[] = "track_births";  // watchers only: persons in look-alike vests (0 when distinct)
inline constexpr char kIdSwaps[] = "id_swaps";          // watchers only: identity swaps of look-alike tracks
inline constexpr char kConsistency[] = "consistency";  // consistency::; null when no tick had a usable covariance
inline constexpr char kFusedTwoViews[] = "fused_two_views";  // track updates fused from two views
inline constexpr char kFusedOneView[] = "fused_one_view";    // ... from one
// Watchers only: views whose blob was smaller than the vest's predicted
// footprint, widened / with too little of it, not used.
inline constexpr char kPartialViews[] = "partial_views";
inline constexpr char kDroppedViews[] = "dropped_views";
// Watchers only: estimates whose covariance the bias analysis would have
// made not positive, sent with the filter's own (perception/bias_consider.h).
inline constexpr char kBiasExcessDropped[] = "bias_excess_dropped";
inline constexpr char kOverZD[] = "over_z_d";  // over_z_d::; null unless watchers with the validation
inline constexpr const char* kKeys[] = {
    kMode, kPositionRmseM, kVelocityRmseMS, kAccelerationRmseMS2, kMaxPositionErrorM, kMeanLatencyS, kTimeLostS,
    kDetectionRate, kFrames, kWatchers, kLink, kTrackBirths, kIdSwaps, kConsistency, kFusedTwoViews,
    kFusedOneView, kPartialViews, kDroppedViews, kBiasExcessDropped, kOverZD
};

namespace watchers {  // perception.watchers.NAME: what it failed to deliver
inline constexpr char kFramesDropped[] = "frames_dropped";
inline constexpr char kFramesDark[] = "frames_dark";
inline constexpr char kFramesFrozen[] = "frames_frozen";
inline constexpr char kTimeBlindS[] = "time_blind_s";
inline constexpr char kTimeFrozenS[] = "time_frozen_s";
inline constexpr char kExposureMs[] = "exposure_ms";  // at the end (the auto-exposure's state)
inline constexpr char kTimeHiddenS[] = "time_hidden_s";  // per person: s her chest was behind a fixed solid
inline constexpr char kFramesSearchedWhole[] = "frames_searched_whole";
inline constexpr char kFramesSearchedPredicted[] = "frames_searched_predicted";  // lost: only where predicted
inline constexpr char kFramesMotionBlurred[] = "frames_motion_blurred";
inline constexpr char kSubframesPerBlurredFrame[] = "subframes_per_blurred_frame";  // null: no frame blurred
inline constexpr char kMaxImageMotionPx[] = "max_image_motion_px";  // over an exposure; null: no frame blurred
inline constexpr const char* kKeys[] = {
    kFramesDropped, kFramesDark, kFramesFrozen, kTimeBlindS, kTimeFrozenS, kExposureMs, kTimeHiddenS,
    kFramesSearchedWhole, kFramesSearchedPredicted, kFramesMotionBlurred, kSubframesPerBlurredFrame,
    kMaxImageMotionPx
};
}  // namespace watchers

namespace link {  // perception.link: estimates to the leader
inline constexpr char kSent[] = "sent";
inline constexpr char kDropped[] = "dropped";  // those the link lost
inline constexpr const char* kKeys[] = {kSent, kDropped};
}  // namespace link

namespace consistency {  // perception.consistency: the plan NEES (2 dof) and exceedances
inline constexpr char kSamples[] = "samples";    // ticks with a valid estimate and a usable covariance
inline constexpr char kSingular[] = "singular";  // ticks whose covariance was not (not used)
inline constexpr char kNeesMean[] = "nees_mean";  // 2 when consistent
inline constexpr char kNeesDof[] = "nees_dof";
inline constexpr char kNEff[] = "n_eff";  // effective independent samples of the mean
inline constexpr char kStandingSamples[] = "standing_samples";  // of the samples, those at a standstill
inline constexpr char kStandingSpots[] = "standing_spots";  // the distinct spots she stood at (one draw each)
inline constexpr char kNeesMeanStanding[] = "nees_mean_standing";  // over the standstill's samples; null when none
// The moving samples alone (a run holds many draws there): their mean, n_eff, band.
inline constexpr char kNeesMeanMoving[] = "nees_mean_moving";  // null when none
inline constexpr char kNEffMoving[] = "n_eff_moving";
inline constexpr char kNeesBand95Moving[] = "nees_band_95_moving";
inline constexpr char kInsideBandMoving[] = "inside_band_moving";
inline constexpr char kNeesBand95[] = "nees_band_95";  // [lo, hi]: the mean's 95 % band at n_eff
inline constexpr char kInsideBand[] = "inside_band";
inline constexpr char kExceedKSigma[] = "exceed_k_sigma";                // by k: fraction with NEES > k^2
inline constexpr char kExceedKSigmaRadius[] = "exceed_k_sigma_radius";  // by k: fraction with |e| > k sigma_max
inline constexpr char kExceedGaussian[] = "exceed_gaussian";             // by k: a Gaussian's, exp(-k^2 / 2)
inline constexpr const char* kByK[] = {"1", "2", "3"};                   // the keys of the three above: k = 1, 2, 3
inline constexpr const char* kKeys[] = {
    kSamples, kSingular, kNeesMean, kNeesDof, kNEff, kStandingSamples, kStandingSpots, kNeesMeanStanding,
    kNeesMeanMoving, kNEffMoving, kNeesBand95Moving, kInsideBandMoving, kNeesBand95, kInsideBand, kExceedKSigma, kExceedKSigmaRadius,
    kExceedGaussian
};
}  // namespace consistency

namespace over_z_d {  // per person and tick: her estimate farther from her chest than Z_d
inline constexpr char kTicks[] = "ticks";
inline constexpr char kTrackedTicks[] = "tracked_ticks";  // person-ticks with a valid estimate
inline constexpr char kFraction[] = "fraction";           // ticks / tracked_ticks
inline constexpr char kUncovered[] = "uncovered";  // ... of them with the true SSM margin below the error
inline constexpr char kWorstExcessM[] = "worst_excess_m";  // the largest error - margin of those; null: none or unknown
// The same within her script's time (a random walk's ends at its exit:
// her stand there after it left out, as the calibration counts).
inline constexpr char kTicksOnScript[] = "ticks_on_script";
inline constexpr char kTrackedTicksOnScript[] = "tracked_ticks_on_script";
inline constexpr char kFractionOnScript[] = "fraction_on_script";
inline constexpr const char* kKeys[] = {kTicks,          kTrackedTicks,         kFraction,        kUncovered,
                                        kWorstExcessM,   kTicksOnScript,        kTrackedTicksOnScript,
                                        kFractionOnScript};
}  // namespace over_z_d
}  // namespace perception

namespace clearance {  // true link-level clearances, m, s
inline constexpr char kBackend[] = "backend";  // "fcl" or "bullet"
inline constexpr char kMinHumanM[] = "min_human_m";  // a person vs any robot link or load
inline constexpr char kMinHumanTS[] = "min_human_t_s";
inline constexpr char kMinHumanPair[] = "min_human_pair";  // [robot or load body, body part]
inline constexpr char kMinHumanWitnessRobot[] = "min_human_witness_robot";  // [x, y, z], the robot/load side
inline constexpr char kMinHumanMoving[] = "min_human_moving";  // minimum::, of the movers that moved
inline constexpr char kMinHumanWitnessHuman[] = "min_human_witness_human";  // [x, y, z], the person's side
inline constexpr char kPerRobot[] = "per_robot";    // per worker: minimum:: (null: unknown)
inline constexpr char kPerPerson[] = "per_person";  // per person: minimum:: (null: unknown)
inline constexpr char kLoad[] = "load";             // minimum::, the carried load (null: unknown)
inline constexpr char kMinStationM[] = "min_station_m";  // a robot link vs a station
inline constexpr char kMinStationTS[] = "min_station_t_s";
inline constexpr char kMinStationPair[] = "min_station_pair";
inline constexpr char kMinCarriedLoadStationM[] = "min_carried_load_station_m";  // touches at pick-up, put-down
inline constexpr char kUnknownTicks[] = "unknown_ticks";  // ticks whose answer was unknown
inline constexpr char kFailures[] = "failures";           // failures::
inline constexpr char kTicksChecked[] = "ticks_checked";  // ticks queried
inline constexpr char kTicksBounded[] = "ticks_bounded";  // not queried: the bound proved nothing could matter
inline constexpr const char* kKeys[] = {
    kBackend, kMinHumanM, kMinHumanTS, kMinHumanPair, kMinHumanWitnessRobot, kMinHumanMoving,
    kMinHumanWitnessHuman, kPerRobot, kPerPerson, kLoad, kMinStationM, kMinStationTS, kMinStationPair,
    kMinCarriedLoadStationM, kUnknownTicks, kFailures, kTicksChecked, kTicksBounded
};

namespace minimum {  // a smallest distance over the run and where it was
inline constexpr char kMinM[] = "min_m";
inline constexpr char kTS[] = "t_s";
inline constexpr char kPair[] = "pair";  // [robot or load body, human or station body]
inline constexpr const char* kKeys[] = {kMinM, kTS, kPair};
}  // namespace minimum

namespace failures {  // failed shape-pair queries
inline constexpr char kByBackend[] = "by_backend";  // per backend, per reason (twin::ToString(ClearanceFailure))
inline constexpr char kFallback[] = "fallback";     // the second backend; null: none
inline constexpr char kAnsweredByFallback[] = "answered_by_fallback";
inline constexpr char kUnanswered[] = "unanswered";  // by neither
inline constexpr const char* kKeys[] = {kByBackend, kFallback, kAnsweredByFallback, kUnanswered};
}  // namespace failures
}  // namespace clearance

namespace ssm {  // speed and separation monitoring (ISO/TS 15066): margin = clearance - S_p
inline constexpr char kWorstMarginM[] = "worst_margin_m";
inline constexpr char kWorstTS[] = "worst_t_s";
inline constexpr char kWorstSpM[] = "worst_sp_m";  // S_p at the worst margin
inline constexpr char kViolations[] = "violations";  // onsets
inline constexpr char kViolationTimeS[] = "violation_time_s";
inline constexpr char kParams[] = "params";  // params::
inline constexpr const char* kKeys[] = {kWorstMarginM, kWorstTS, kWorstSpM, kViolations, kViolationTimeS, kParams};

namespace params {  // validation::SsmParams
inline constexpr char kHumanSpeedMS[] = "human_speed_m_s";  // ISO 13855 walking approach speed, the floor of v_h
inline constexpr char kHumanSpeedNearMS[] = "human_speed_near_m_s";  // ISO 13855 within 0.5 m
inline constexpr char kLimbSpeedMS[] = "limb_speed_m_s";
inline constexpr char kReactionTimeS[] = "reaction_time_s";  // T_r
inline constexpr char kRobotDecelerationMS2[] = "robot_deceleration_m_s2";
inline constexpr char kIntrusionCM[] = "intrusion_c_m";  // C
inline constexpr char kZD[] = "z_d";                     // how Z_d was set (text)
inline constexpr char kZRM[] = "z_r_m";                  // Z_r
inline constexpr char kStandstillSpeedMS[] = "standstill_speed_m_s";  // a robot point slower is at standstill
inline constexpr const char* kKeys[] = {
    kHumanSpeedMS, kHumanSpeedNearMS, kLimbSpeedMS, kReactionTimeS, kRobotDecelerationMS2, kIntrusionCM, kZD,
    kZRM, kStandstillSpeedMS
};
}  // namespace params
}  // namespace ssm

namespace belief_vs_truth {  // the leader believes her safe while a violation holds
inline constexpr char kEvents[] = "events";  // onsets
inline constexpr char kTimeS[] = "time_s";
inline constexpr const char* kKeys[] = {kEvents, kTimeS};
}  // namespace belief_vs_truth

namespace verdict {
inline constexpr char kResult[] = "result";  // "PASS" or "FAIL"
inline constexpr char kCriteria[] = "criteria";  // list: criteria::
inline constexpr const char* kKeys[] = {kResult, kCriteria};

namespace criteria {  // verdict.criteria[]
inline constexpr char kName[] = "name";
inline constexpr char kThreshold[] = "threshold";  // text
inline constexpr char kValue[] = "value";          // text, the measured value
inline constexpr char kPass[] = "pass";            // null: not measured
inline constexpr char kJudged[] = "judged";        // false: a reported row, not a criterion
inline constexpr const char* kKeys[] = {kName, kThreshold, kValue, kPass, kJudged};
}  // namespace criteria
}  // namespace verdict

namespace program {  // the build (cmake/BuildInfo.cmake)
inline constexpr char kName[] = "name";
inline constexpr char kVersion[] = "version";
inline constexpr char kGit[] = "git";  // the commit; null: built without git
inline constexpr char kBuildType[] = "build_type";
inline constexpr const char* kKeys[] = {kName, kVersion, kGit, kBuildType};
}  // namespace program

namespace cell {  // m, world frame, centred at the origin
inline constexpr char kFloorSize[] = "floor_size";  // [x, y]
inline constexpr char kStations[] = "stations";     // list: stations::
inline constexpr char kOccluders[] = "occluders";   // list: occluders::
inline constexpr char kWatchers[] = "watchers";     // list: watchers::
inline constexpr char kWorkers[] = "workers";       // list of their names
inline constexpr const char* kKeys[] = {kFloorSize, kStations, kOccluders, kWatchers, kWorkers};

namespace stations {
inline constexpr char kName[] = "name";
inline constexpr char kKind[] = "kind";  // "picking", "depositing", "operator_base", "waypoint"
inline constexpr char kX[] = "x";
inline constexpr char kY[] = "y";
inline constexpr char kSize[] = "size";  // the side of the square top; null: no solid (operator base, waypoint)
inline constexpr const char* kKeys[] = {kName, kKind, kX, kY, kSize};
}  // namespace stations

namespace occluders {
inline constexpr char kName[] = "name";
inline constexpr char kX[] = "x";  // its footprint's centre
inline constexpr char kY[] = "y";
inline constexpr char kSizeX[] = "size_x";  // along its own axes
inline constexpr char kSizeY[] = "size_y";
inline constexpr char kHeight[] = "height";
inline constexpr char kYawDeg[] = "yaw_deg";
inline constexpr const char* kKeys[] = {kName, kX, kY, kSizeX, kSizeY, kHeight, kYawDeg};
}  // namespace occluders

namespace watchers {
inline constexpr char kName[] = "name";
inline constexpr char kX[] = "x";
inline constexpr char kY[] = "y";
inline constexpr char kZ[] = "z";
inline constexpr const char* kKeys[] = {kName, kX, kY, kZ};
}  // namespace watchers
}  // namespace cell

// ---- the table: where each object sits and its keys ----

inline constexpr char kAnyKey[] = "*";     // a dynamic key: a name or a kind
inline constexpr char kEachItem[] = "[]";  // every item of a list
inline constexpr const char* kAnyKeys[] = {kAnyKey};  // an object of dynamic keys only

using KeyPath = std::array<const char*, 5>;  // from the top, its unused tail nullptr

struct Object {
  KeyPath path;
  const char* const* keys;
  std::size_t count;
};
template <std::size_t N>
constexpr Object At(const KeyPath& path, const char* const (&keys)[N]) {
  return {path, keys, N};
}

// Every object summary.json can hold (a section may also be null: unknown),
// with every key it can hold: the whole schema.
inline constexpr Object kObjects[] = {
    At({}, kKeys),
    At({kPhases, kEachItem}, phases::kKeys),
    At({kGainCondition}, gain_condition::kKeys),
    At({kEvents}, kAnyKeys),
    At({kShield}, shield::kKeys),
    At({kSeparationRule}, separation_rule::kKeys),
    At({kContactsByPerson}, kAnyKeys),
    At({kContactsByPerson, kAnyKey}, contacts_by_person::kKeys),
    At({kContacts}, kAnyKeys),
    At({kContacts, kAnyKey}, contacts::kKeys),
    At({kPerception}, perception::kKeys),
    At({kPerception, perception::kDetectionRate}, kAnyKeys),
    At({kPerception, perception::kFrames}, kAnyKeys),
    At({kPerception, perception::kWatchers}, kAnyKeys),
    At({kPerception, perception::kWatchers, kAnyKey}, perception::watchers::kKeys),
    At({kPerception, perception::kWatchers, kAnyKey, perception::watchers::kTimeHiddenS}, kAnyKeys),
    At({kPerception, perception::kLink}, perception::link::kKeys),
    At({kPerception, perception::kConsistency}, perception::consistency::kKeys),
    At({kPerception, perception::kConsistency, perception::consistency::kExceedKSigma},
       perception::consistency::kByK),
    At({kPerception, perception::kConsistency, perception::consistency::kExceedKSigmaRadius},
       perception::consistency::kByK),
    At({kPerception, perception::kConsistency, perception::consistency::kExceedGaussian},
       perception::consistency::kByK),
    At({kPerception, perception::kOverZD}, perception::over_z_d::kKeys),
    At({kClearance}, clearance::kKeys),
    At({kClearance, clearance::kMinHumanMoving}, clearance::minimum::kKeys),
    At({kClearance, clearance::kPerRobot}, kAnyKeys),
    At({kClearance, clearance::kPerRobot, kAnyKey}, clearance::minimum::kKeys),
    At({kClearance, clearance::kPerPerson}, kAnyKeys),
    At({kClearance, clearance::kPerPerson, kAnyKey}, clearance::minimum::kKeys),
    At({kClearance, clearance::kLoad}, clearance::minimum::kKeys),
    At({kClearance, clearance::kFailures}, clearance::failures::kKeys),
    At({kClearance, clearance::kFailures, clearance::failures::kByBackend}, kAnyKeys),
    At({kClearance, clearance::kFailures, clearance::failures::kByBackend, kAnyKey}, kAnyKeys),
    At({kSsm}, ssm::kKeys),
    At({kSsm, ssm::kParams}, ssm::params::kKeys),
    At({kBeliefVsTruth}, belief_vs_truth::kKeys),
    At({kVerdict}, verdict::kKeys),
    At({kVerdict, verdict::kCriteria, kEachItem}, verdict::criteria::kKeys),
    At({kProgram}, program::kKeys),
    At({kCell}, cell::kKeys),
    At({kCell, cell::kStations, kEachItem}, cell::stations::kKeys),
    At({kCell, cell::kOccluders, kEachItem}, cell::occluders::kKeys),
    At({kCell, cell::kWatchers, kEachItem}, cell::watchers::kKeys),
};

}  // namespace safecell::validation::summary_keys
