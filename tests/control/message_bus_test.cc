#include "control/message_bus.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace safecell::control {
namespace {

AgentMessage Msg(double value) {
  AgentMessage m;
  m.z = Vector::Constant(2, value);
  m.w = Vector::Constant(2, -value);
  m.xh = Vector::Constant(3, 2.0 * value);
  return m;
}

class CountingSink : public EventSink {
 public:
  void Emit(double, EventKind kind, const std::string&) override { count += kind == EventKind::kMessageDropped; }
  int count = 0;
};

// Agent 1 publishes its tick number; agent 0 reads what arrives.
std::vector<double> Received(int delay, double drop, std::uint64_t seed, int ticks, CountingSink* sink) {
  const CommGraph g(2, {{0, 1}});
  MessageBus bus(g, BusParams{delay, drop, seed}, {Msg(-1.0), Msg(-1.0)});
  std::vector<double> seen;
  for (int k = 0; k < ticks; ++k) {
    seen.push_back(bus.Inbox(0, 0).z(0));
    bus.Publish(k, 0, Msg(k));
    bus.Publish(k, 1, Msg(k));
    bus.Deliver(k, k * 1e-3, sink);
  }
  return seen;
}

TEST(MessageBus, DeliversAfterTheConfiguredDelay) {
  CountingSink sink;
  // One tick: in tick k the agent reads what its neighbour used in tick k-1.
  EXPECT_EQ(Received(1, 0.0, 0, 4, &sink), (std::vector<double>{-1, 0, 1, 2}));
  // Three ticks: the initial state until tick 3, then tick k-3.
  EXPECT_EQ(Received(3, 0.0, 0, 6, &sink), (std::vector<double>{-1, -1, -1, 0, 1, 2}));
  EXPECT_EQ(sink.count, 0);
}

TEST(MessageBus, DropsKeepTheLastMessageAndAreSeeded) {
  CountingSink a, b;
  const auto ra = Received(1, 0.3, 42, 200, &a);
  const auto rb = Received(1, 0.3, 42, 200, &b);
  EXPECT_EQ(ra, rb);  // same seed, same drops
  EXPECT_GT(a.count, 200 * 2 * 0.3 * 0.6);
  EXPECT_LT(a.count, 200 * 2 * 0.3 * 1.4);
  // A dropped message leaves the previous one: the sequence never goes
  // backwards, and repeats where a drop happened.
  int repeats = 0;
  for (size_t k = 1; k < ra.size(); ++k) {
    EXPECT_GE(ra[k], ra[k - 1]);
    repeats += ra[k] == ra[k - 1];
  }
  EXPECT_GT(repeats, 20);
}

TEST(MessageBus, RejectsBadParameters) {
  const CommGraph g(2, {{0, 1}});
  EXPECT_THROW(MessageBus(g, BusParams{0, 0.0, 0}, {Msg(0), Msg(0)}), std::invalid_argument);
  EXPECT_THROW(MessageBus(g, BusParams{1, 1.0, 0}, {Msg(0), Msg(0)}), std::invalid_argument);
}

}  // namespace
}  // namespace safecell::control

namespace safecell::control {
namespace {

// Every event kind has one name of its own (a misspelt kind cannot count 0).
TEST(EventKinds, EachHasItsOwnName) {
  std::set<std::string> names;
  for (int k = 0; k < kNumEventKinds; ++k) {
    const std::string n = ToString(static_cast<EventKind>(k));
    EXPECT_FALSE(n.empty()) << k;
    EXPECT_EQ(n.find_first_of(" ,\""), std::string::npos) << n;
    EXPECT_TRUE(names.insert(n).second) << "twice: " << n;
  }
  EXPECT_STREQ(ToString(EventKind::kBeliefVsTruth), "belief_vs_truth");
  EXPECT_STREQ(ToString(EventKind::kContactRobotHuman), "contact_robot-human");
  EXPECT_STREQ(ToString(EventKind::kContactLoadLoad), "contact_load-load");
}

}  // namespace
}  // namespace safecell::control
