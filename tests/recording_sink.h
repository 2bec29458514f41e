#pragma once
// An event sink for tests: keeps every event, in order, and counts them by kind.

#include <string>
#include <vector>

#include "control/event_sink.h"

namespace safecell::testing {

class RecordingSink : public control::EventSink {
 public:
  struct Event {
    double t;
    control::EventKind kind;
    std::string detail;
  };
  void Emit(double t, control::EventKind kind, const std::string& detail) override { events.push_back({t, kind, detail}); }

  int Count(control::EventKind kind) const {
    int n = 0;
    for (const Event& e : events) n += e.kind == kind;
    return n;
  }
  std::vector<Event> Of(control::EventKind kind) const {
    std::vector<Event> out;
    for (const Event& e : events)
      if (e.kind == kind) out.push_back(e);
    return out;
  }

  std::vector<Event> events;
};

}  // namespace safecell::testing
