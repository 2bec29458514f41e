#pragma once
// The workers' network: each agent publishes its (z, w, xh) once per tick;
// each graph link delivers it `delay_ticks` ticks later, or drops it with a
// seeded probability, in which case the receiver keeps the last message it
// had from that neighbour. Delivery is per directed link.

#include <cstdint>
#include <random>
#include <vector>

#include "control/event_sink.h"
#include "control/graph.h"
#include "control/types.h"

namespace safecell::control {

struct AgentMessage {
  Vector z;   // (m)  estimate of zeta_d
  Vector w;   // (m)  estimate of zeta_dot_d
  Vector xh;  // (Np) estimate of x
};

struct BusParams {
  int delay_ticks = 1;            // >= 1
  double drop_probability = 0.0;  // in [0, 1)
  std::uint64_t seed = 0;
};

class MessageBus {
 public:
  // `initial[i]` is agent i's state at t0; every inbox starts with it (the
  // agents exchanged their initial states before the run).
  MessageBus(const CommGraph& graph, const BusParams& params, const std::vector<AgentMessage>& initial);

  // Agent i's latest message from its k-th neighbour (graph.neighbours(i)[k]).
  const AgentMessage& Inbox(int i, int k) const { return inbox_[static_cast<size_t>(i)][static_cast<size_t>(k)]; }

  // Agent i publishes the state it used in tick `tick`.
  void Publish(long tick, int i, const AgentMessage& msg);

  // Ends tick `tick`: delivers, on each link, the message published
  // delay_ticks - 1 ticks ago, so that it is read in tick `tick + 1`.
  void Deliver(long tick, double t, EventSink* events);

  long dropped() const { return dropped_; }
  long delivered() const { return delivered_; }

 private:
  const CommGraph& graph_;
  BusParams params_;
  std::vector<std::vector<AgentMessage>> history_;  // [sender][tick % delay]
  std::vector<std::vector<AgentMessage>> inbox_;    // [receiver][neighbour slot]
  std::mt19937_64 rng_;
  std::bernoulli_distribution drop_;
  long dropped_ = 0;
  long delivered_ = 0;
};

}  // namespace safecell::control
