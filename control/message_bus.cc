#include "control/message_bus.h"

#include <stdexcept>
#include <string>

namespace safecell::control {

MessageBus::MessageBus(const CommGraph& graph, const BusParams& params, const std::vector<AgentMessage>& initial)
    : graph_(graph), params_(params), rng_(params.seed), drop_(params.drop_probability) {
  if (params.delay_ticks < 1) {
    throw std::invalid_argument("MessageBus: delay_ticks must be >= 1, got " + std::to_string(params.delay_ticks));
  }
  if (!(params.drop_probability >= 0.0 && params.drop_probability < 1.0)) {
    throw std::invalid_argument("MessageBus: drop_probability must be in [0, 1), got " +
                                std::to_string(params.drop_probability));
  }
  const int n = graph.num_nodes();
  if (static_cast<int>(initial.size()) != n) {
    throw std::invalid_argument("MessageBus: expected " + std::to_string(n) + " initial messages, got " +
                                std::to_string(initial.size()));
  }
  history_.assign(static_cast<size_t>(n), std::vector<AgentMessage>(static_cast<size_t>(params.delay_ticks)));
  inbox_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int j : graph.neighbours(i)) inbox_[static_cast<size_t>(i)].push_back(initial[static_cast<size_t>(j)]);
    for (auto& h : history_[static_cast<size_t>(i)]) h = initial[static_cast<size_t>(i)];
  }
}

void MessageBus::Publish(long tick, int i, const AgentMessage& msg) {
  auto& slot = history_[static_cast<size_t>(i)][static_cast<size_t>(tick % params_.delay_ticks)];
  slot.z = msg.z;
  slot.w = msg.w;
  slot.xh = msg.xh;
}

void MessageBus::Deliver(long tick, double t, EventSink* events) {
  // Published in tick - (delay - 1): the oldest entry, overwritten next tick.
  const long src_tick = tick - (params_.delay_ticks - 1);
  if (src_tick < 0) return;  // nothing old enough yet: inboxes keep t0 states
  const size_t slot = static_cast<size_t>(src_tick % params_.delay_ticks);
  for (int i = 0; i < graph_.num_nodes(); ++i) {
    const auto& nb = graph_.neighbours(i);
    for (size_t k = 0; k < nb.size(); ++k) {
      if (params_.drop_probability > 0.0 && drop_(rng_)) {
        ++dropped_;
        if (events) {
          events->Emit(t, EventKind::kMessageDropped,
                       "link " + std::to_string(nb[k] + 1) + "->" + std::to_string(i + 1) + " (tick " +
                           std::to_string(src_tick) + ")");
        }
        continue;
      }
      const AgentMessage& src = history_[static_cast<size_t>(nb[k])][slot];
      AgentMessage& dst = inbox_[static_cast<size_t>(i)][k];
      dst.z = src.z;
      dst.w = src.w;
      dst.xh = src.xh;
      ++delivered_;
    }
  }
}

}  // namespace safecell::control
