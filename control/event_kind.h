#pragma once
// The kinds of event a run reports (events.csv's `kind` column), as an
// enum with one name each, so that a misspelt kind is a compile error and
// every kind is counted (summary.json's `events`; MuJoCo's mjtWarning table
// is the model). Std only.

#include <array>

namespace safecell::control {

enum class EventKind {
  // control/
  kTransition,           // a safety layer's mode change, with its cause
  kOperatorLost,         // no estimate of a person any more
  kOperatorFound,        // an estimate again
  kSeparationViolated,   // the protective rule is short
  kSeparationRestored,
  kPathRelease,          // the protective layer may return to its path
  kPathReleaseWithdrawn,
  kDampingOn,            // the damped pseudo-inverse of a worker
  kDampingOff,
  kMessageDropped,       // the bus lost a message
  kTaskStart,            // the start gate opens: the agents agree (control/start_gate.h)
  kStartHeld,            // ... still closed at its timeout
  // sim/
  kGainCondition,        // (15) at the start
  kGrasp,                // a load picked up
  kRelease,              // a load put down
  kOrientationChart,     // near the ZYX chart's singularity
  kVelocityLimit,        // a joint at its velocity limit
  kPositionLimit,        // ... at its position limit
  kViewBlocked,          // a person's chest behind a solid in a watcher's view
  kViewClear,
  kTrackSwap,            // the estimates' identities swapped (against the truth)
  // perception/
  kTrackBorn,
  kTrackConfirmed,
  kTrackDeleted,
  kEstimateDropped,      // the perception link lost an estimate
  kWatcherFault,         // a declared camera fault begins
  kWatcherFaultEnd,
  kFrameDropped,
  // The world's contacts (sim/world_stage.h, docs/CONTACTS.md), in twin::ContactKind's order.
  kContactRobotHuman,
  kContactLoadHuman,
  kContactRobotRobot,
  kContactRobotStation,
  kContactRobotLoad,
  kContactHumanStation,
  kContactLoadStation,
  kContactLoadLoad,
  kContactCritical,      // a standing contact whose robot began to move
  // The validation (sim/validation_stage.h).
  kClearanceUnknown,
  kClearanceFallback,
  kSsmViolation,
  kBeliefVsTruth,
};
inline constexpr int kNumEventKinds = static_cast<int>(EventKind::kBeliefVsTruth) + 1;

// events.csv's name of each kind, in the enum's order.
inline constexpr std::array<const char*, kNumEventKinds> kEventKindNames = {
    "transition",      "operator_lost",     "operator_found",      "separation_violated", "separation_restored",
    "path_release",    "path_release_withdrawn", "damping_on",     "damping_off",         "message_dropped",
    "task_start",      "start_held",
    "gain_condition",  "grasp",             "release",             "orientation_chart",   "velocity_limit",
    "position_limit",  "view_blocked",      "view_clear",          "track_swap",          "track_born",
    "track_confirmed", "track_deleted",     "estimate_dropped",    "watcher_fault",       "watcher_fault_end",
    "frame_dropped",   "contact_robot-human", "contact_load-human", "contact_robot-robot", "contact_robot-station",
    "contact_robot-load", "contact_human-station", "contact_load-station", "contact_load-load", "contact_critical",
    "clearance_unknown", "clearance_fallback", "ssm_violation",    "belief_vs_truth",
};

inline const char* ToString(EventKind kind) { return kEventKindNames[static_cast<size_t>(kind)]; }

}  // namespace safecell::control
