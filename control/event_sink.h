#pragma once
// Where modules report discrete events (state transitions, damping, limit
// hits, dropped messages). The run writes them to events.csv.

#include <string>

namespace safecell::control {

class EventSink {
 public:
  virtual ~EventSink() = default;
  // t in seconds of simulated time; kind is a short snake_case tag.
  virtual void Emit(double t, const std::string& kind, const std::string& detail) = 0;
};

// Discards everything: for tests and benchmarks that do not look at events.
class NullEventSink final : public EventSink {
 public:
  void Emit(double, const std::string&, const std::string&) override {}
};

}  // namespace safecell::control
