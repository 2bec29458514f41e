#pragma once
// Where modules report discrete events (state transitions, damping, limit
// hits, dropped messages). The run writes them to events.csv.

#include <string>

#include "control/event_kind.h"

namespace safecell::control {

class EventSink {
 public:
  virtual ~EventSink() = default;
  // t in seconds of simulated time.
  virtual void Emit(double t, EventKind kind, const std::string& detail) = 0;
};

// Discards everything: for tests and benchmarks that do not look at events.
class NullEventSink final : public EventSink {
 public:
  void Emit(double, EventKind, const std::string&) override {}
};

}  // namespace safecell::control
