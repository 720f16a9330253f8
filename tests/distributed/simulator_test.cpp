#include "asymtre/distributed/simulator.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace asymtre::distributed {
namespace {

struct Received {
  Time time;
  RobotId from;
  Bytes bytes;
  friend bool operator==(const Received&, const Received&) = default;
};

// An agent driven by a test script.
class ScriptAgent : public Agent {
 public:
  std::function<void(Runtime&)> script;
  std::function<void(Runtime&, RobotId, std::span<const std::uint8_t>)> reaction;
  std::vector<Received> received;
  Runtime* rt = nullptr;
  int starts = 0, revives = 0, stops = 0;

  void start(Runtime& runtime) override {
    rt = &runtime;
    ++starts;
    if (script) script(runtime);
  }
  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    received.push_back({rt->now(), from, Bytes(bytes.begin(), bytes.end())});
    if (reaction) reaction(*rt, from, bytes);
  }
  void on_revive(Runtime& runtime) override {
    ++revives;
    rt = &runtime;
  }
  void on_stop() override { ++stops; }
};

Bytes msg(std::size_t n, std::uint8_t fill = 0xab) { return Bytes(n, fill); }

struct Team {
  explicit Team(SimulatorOptions options, int n) : sim(std::move(options)) {
    for (int i = 0; i < n; ++i) agents.push_back(&sim.emplace_agent<ScriptAgent>());
  }
  ScriptAgent& operator[](int i) { return *agents[static_cast<std::size_t>(i)]; }
  Simulator sim;
  std::vector<ScriptAgent*> agents;
};

TEST(Network, AirtimeIsExactAndRoundsUp) {
  NetworkOptions net;
  EXPECT_EQ(net.airtime(11), 8);  // 88 bits at 11 Mb/s
  EXPECT_EQ(net.airtime(1), 1);   // 0.73 us -> 1 tick
  EXPECT_EQ(net.airtime(1000), 728);
  EXPECT_EQ(net.airtime(0), 0);
  net.header_bytes = 11;
  EXPECT_EQ(net.airtime(11), 16);
}

TEST(Simulator, LoneBroadcastArrivesAfterAirtimePlusProcessingEverywhereButAtTheSender) {
  Team t({}, 3);
  t[0].script = [](Runtime& rt) { rt.broadcast(msg(11)); };
  const SimulationSummary s = t.sim.run();
  EXPECT_TRUE(t[0].received.empty());
  ASSERT_EQ(t[1].received.size(), 1u);
  EXPECT_EQ(t[1].received[0], (Received{108, 0, msg(11)}));
  EXPECT_EQ(t[2].received[0].time, 108);
  EXPECT_EQ(s.messages_sent, 1u);
  EXPECT_EQ(s.bytes_sent, 11u);
  EXPECT_EQ(s.deliveries, 2u);
  EXPECT_EQ(s.final_time, 108);
  EXPECT_EQ(s.medium_busy, 8);
  EXPECT_EQ(s.robots[0].messages_sent, 1u);
  EXPECT_EQ(s.robots[1].messages_received, 1u);
  EXPECT_EQ(s.robots[2].bytes_received, 11u);
}

TEST(Simulator, SimultaneousBroadcastsShareTheMediumInTurn) {
  SimulatorOptions o;
  o.network.processing_delay = 0;
  Team t(o, 3);
  t[0].script = [](Runtime& rt) { rt.broadcast(msg(11, 0)); };
  t[1].script = [](Runtime& rt) { rt.broadcast(msg(11, 1)); };
  t.sim.run();
  ASSERT_EQ(t[2].received.size(), 2u);
  EXPECT_EQ(t[2].received[0], (Received{8, 0, msg(11, 0)}));
  EXPECT_EQ(t[2].received[1], (Received{16, 1, msg(11, 1)})) << "second waits one airtime";
  EXPECT_EQ(t[1].received[0].time, 8);
  EXPECT_EQ(t[0].received[0].time, 16);
}

TEST(Simulator, ProcessingDelayAddsToEveryDeliveryAndBusyMediumDelaysLaterSends) {
  SimulatorOptions o;
  o.network.processing_delay = 250;
  Team t(o, 2);
  t[0].script = [](Runtime& rt) {
    rt.broadcast(msg(1100));                                // airtime 800
    rt.schedule(100, [&rt] { rt.broadcast(msg(11, 3)); });  // medium busy until 800 (fill 3: not a wire version)
  };
  t.sim.run();
  ASSERT_EQ(t[1].received.size(), 2u);
  EXPECT_EQ(t[1].received[0].time, 800 + 250);
  EXPECT_EQ(t[1].received[1].time, 808 + 250);
}

TEST(Simulator, UnicastUsesTheMediumButReachesOnlyItsDestination) {
  SimulatorOptions o;
  o.network.processing_delay = 0;
  Team t(o, 3);
  t[0].script = [](Runtime& rt) { rt.send(2, msg(11)); };
  t[1].script = [](Runtime& rt) { rt.broadcast(msg(11, 1)); };
  std::vector<TraceRecord> drops;
  t.sim.set_trace([&](const TraceRecord& r) {
    if (r.kind == TraceKind::kDrop) drops.push_back(r);
  });
  t[2].reaction = [](Runtime& rt, RobotId, std::span<const std::uint8_t>) {
    rt.send(2, msg(3));  // to self: an agent bug, dropped
    rt.send(9, msg(3));  // outside the team
  };
  const SimulationSummary s = t.sim.run();
  EXPECT_TRUE(t[1].received.empty());
  ASSERT_EQ(t[2].received.size(), 2u);
  EXPECT_EQ(t[2].received[0].time, 8);
  EXPECT_EQ(t[2].received[1].time, 16);
  EXPECT_EQ(t[0].received.size(), 1u);
  ASSERT_EQ(drops.size(), 4u);
  EXPECT_EQ(drops[0].reason, DropReason::kBadDestination);
  EXPECT_EQ(drops[1].to, 9);
  EXPECT_EQ(s.messages_sent, 2u) << "dropped bad sends never reach the medium";
}

TEST(Simulator, LossProbabilityIsStatisticallyRightAndExactUnderAFixedSeed) {
  auto run = [](std::uint64_t seed, double p) {
    SimulatorOptions o;
    o.seed = seed;
    o.network.loss_probability = p;
    Team t(o, 6);
    t[0].script = [](Runtime& rt) {
      for (int i = 0; i < 2000; ++i) rt.schedule(i * 1000, [&rt] { rt.broadcast(msg(11)); });
    };
    std::vector<std::pair<Time, RobotId>> lost;
    t.sim.set_trace([&](const TraceRecord& r) {
      if (r.kind == TraceKind::kDrop) lost.emplace_back(r.time, r.to);
    });
    const SimulationSummary s = t.sim.run();
    EXPECT_EQ(s.losses + s.deliveries, 10000u);
    EXPECT_EQ(s.losses, lost.size());
    return std::make_pair(s, lost);
  };
  const auto [s1, lost1] = run(7, 0.3);
  EXPECT_NEAR(static_cast<double>(s1.losses), 3000.0, 4 * 45.8);  // 4 sigma
  for (int r = 1; r < 6; ++r) EXPECT_NEAR(static_cast<double>(s1.robots[static_cast<std::size_t>(r)].messages_lost), 600.0, 4 * 20.5);
  const auto [s2, lost2] = run(7, 0.3);
  EXPECT_EQ(lost1, lost2) << "same seed, same losses";
  EXPECT_EQ(s1.losses, 3007u) << "pinned: changes mean the random streams changed";
  const auto [s3, lost3] = run(8, 0.3);
  EXPECT_NE(lost1, lost3);
  EXPECT_EQ(run(7, 0.0).first.losses, 0u);
  EXPECT_EQ(run(7, 1.0).first.deliveries, 0u);
}

TEST(Simulator, DeadRobotNeitherReceivesNorFiresTimersAndRevives) {
  SimulatorOptions o;
  o.network.outages = {{.robot = 1, .die_at = 50, .revive_at = 1000}};
  Team t(o, 2);
  t[0].script = [](Runtime& rt) {
    rt.broadcast(msg(11, 1));                                // in flight at death: lost
    rt.schedule(500, [&rt] { rt.broadcast(msg(11, 2)); });   // receiver dead: lost
    rt.schedule(2000, [&rt] { rt.broadcast(msg(11, 3)); });  // after revival: delivered
  };
  int fired = 0;
  t[1].script = [&fired](Runtime& rt) {
    rt.schedule(300, [&] {
      ++fired;
      rt.broadcast(msg(5));
    });                                   // during death: dropped
    rt.schedule(1500, [&] { ++fired; });  // after revival: still dropped
  };
  std::vector<std::tuple<Time, TraceKind, RobotId, DropReason>> trace;
  t.sim.set_trace([&](const TraceRecord& r) { trace.emplace_back(r.time, r.kind, r.from, r.reason); });
  const SimulationSummary s = t.sim.run();
  EXPECT_EQ(fired, 0);
  ASSERT_EQ(t[1].received.size(), 1u);
  EXPECT_EQ(t[1].received[0], (Received{2108, 0, msg(11, 3)}));
  EXPECT_EQ(t[1].starts, 1);
  EXPECT_EQ(t[1].revives, 1);
  EXPECT_EQ(s.robots[1].deaths, 1u);
  EXPECT_EQ(s.robots[1].messages_sent, 0u);
  EXPECT_EQ(s.dead_drops, 2u);
  using K = TraceKind;
  using D = DropReason;
  const std::vector<std::tuple<Time, TraceKind, RobotId, DropReason>> expected = {
      {0, K::kSend, 0, D::kNone},    {50, K::kDie, 1, D::kNone},           {108, K::kDrop, 0, D::kReceiverDead},
      {500, K::kSend, 0, D::kNone},  {500, K::kDrop, 0, D::kReceiverDead}, {1000, K::kRevive, 1, D::kNone},
      {2000, K::kSend, 0, D::kNone}, {2108, K::kDeliver, 0, D::kNone}};
  EXPECT_EQ(trace, expected);
}

TEST(Simulator, DefaultReviveRestartsAndRobotDeadAtStartStartsOnRevival) {
  class Restarting : public Agent {
   public:
    int starts = 0;
    void start(Runtime&) override { ++starts; }
    void on_message(RobotId, std::span<const std::uint8_t>) override {}
  };
  SimulatorOptions o;
  o.network.outages = {{.robot = 0, .die_at = 0, .revive_at = 100}, {.robot = 1, .die_at = 10, .revive_at = 20}};
  Simulator sim(o);
  auto& a = sim.emplace_agent<Restarting>();
  auto& b = sim.emplace_agent<Restarting>();
  sim.run({.until = 50});
  EXPECT_EQ(a.starts, 0);
  EXPECT_FALSE(sim.alive(0));
  EXPECT_EQ(b.starts, 2) << "default on_revive calls start()";
  sim.run();
  EXPECT_EQ(a.starts, 1);
  EXPECT_TRUE(sim.alive(0));
}

TEST(Simulator, StaggeredStartTimes) {
  SimulatorOptions o;
  o.start_times = {30, 10};
  Team t(o, 2);
  std::vector<std::pair<RobotId, Time>> order;
  for (int i = 0; i < 2; ++i) t[i].script = [&order](Runtime& rt) { order.emplace_back(rt.self(), rt.now()); };
  t.sim.run();
  EXPECT_EQ(order, (std::vector<std::pair<RobotId, Time>>{{1, 10}, {0, 30}}));
}

// compute() charges the stated cost in virtual time, as the timer the agent used to schedule
// itself; the mission starts at 0 on every robot, whenever its protocol starts.
TEST(Simulator, ComputeChargesTheModelledCostAndTheMissionStartsAtZero) {
  SimulatorOptions o;
  o.start_times = {0, seconds(2.0)};
  Team t(o, 2);
  Time continued = -1;
  t[0].script = [&](Runtime& rt) { rt.compute(seconds(1.5), [&] { continued = rt.now(); }); };
  t[1].script = [](Runtime& rt) {
    EXPECT_EQ(rt.mission_start(), 0);
    EXPECT_EQ(mission_time(rt), seconds(2.0));
  };
  const SimulationSummary s = t.sim.run();
  EXPECT_EQ(continued, seconds(1.5));
  EXPECT_EQ(t[0].rt->mission_start(), 0);
  EXPECT_EQ(s.robots[0].timers_fired, 1u);
  EXPECT_TRUE(t.sim.charges_modelled_cost());
}

TEST(Simulator, TimersCancelAndIdsAreSafe) {
  Team t({}, 1);
  int fired = 0;
  t[0].script = [&](Runtime& rt) {
    const TimerId a = rt.schedule(seconds(0.75), [&] { ++fired; });
    const TimerId b = rt.schedule(seconds(4.0), [&] { ++fired; });
    EXPECT_NE(a, kNoTimer);
    EXPECT_TRUE(rt.cancel(b));
    EXPECT_FALSE(rt.cancel(b));
    EXPECT_FALSE(rt.cancel(kNoTimer));
    rt.schedule(seconds(1.0), [&rt, a] { EXPECT_FALSE(rt.cancel(a)) << "already fired"; });
  };
  const SimulationSummary s = t.sim.run();
  EXPECT_EQ(fired, 1);
  EXPECT_EQ(s.final_time, seconds(1.0));
  EXPECT_EQ(s.robots[0].timers_fired, 2u);
}

TEST(Simulator, StopCallsOnStopOnceAndSilencesAgents) {
  Team t({}, 2);
  t[0].script = [](Runtime& rt) { rt.schedule(10, [&rt] { rt.broadcast(msg(1)); }); };
  t.sim.run({.until = 5});
  t.sim.stop();
  t.sim.stop();
  const SimulationSummary s = t.sim.run();
  EXPECT_EQ(t[0].stops, 1);
  EXPECT_EQ(t[1].stops, 1);
  EXPECT_EQ(s.messages_sent, 0u);
}

TEST(Simulator, PerRobotStreamsAreSeededAndDistinct) {
  SimulatorOptions o;
  o.seed = 99;
  Team t(o, 2);
  t.sim.run();
  const std::uint64_t a = t[0].rt->rng().next(), b = t[1].rt->rng().next();
  EXPECT_NE(a, b);
  EXPECT_EQ(a, core::Rng(core::derive_seed(99, {kRobotStream, 0})).next());
}

// A chatty random protocol: every robot rebroadcasts with random delays and message sizes.
std::vector<std::tuple<Time, TraceKind, RobotId, RobotId, Bytes>> chatter_trace(std::uint64_t seed, Jitter jitter, double loss) {
  SimulatorOptions o;
  o.seed = seed;
  o.network.jitter = jitter;
  o.network.loss_probability = loss;
  o.network.outages = {{.robot = 2, .die_at = seconds(0.01), .revive_at = seconds(0.02)}};
  Team t(o, 5);
  for (int i = 0; i < 5; ++i) {
    auto& agent = t[i];
    agent.script = [](Runtime& rt) {
      for (int k = 0; k < 20; ++k) {
        const auto delay = static_cast<Time>(rt.rng().below(50000));
        rt.schedule(delay, [&rt] { rt.broadcast(msg(1 + rt.rng().below(20), static_cast<std::uint8_t>(rt.self()))); });
      }
    };
    agent.reaction = [](Runtime& rt, RobotId from, std::span<const std::uint8_t>) {
      if (rt.rng().bernoulli(0.05)) rt.send(from, msg(6));
    };
  }
  std::vector<std::tuple<Time, TraceKind, RobotId, RobotId, Bytes>> trace;
  t.sim.set_trace([&](const TraceRecord& r) { trace.emplace_back(r.time, r.kind, r.from, r.to, Bytes(r.bytes.begin(), r.bytes.end())); });
  t.sim.run();
  return trace;
}

TEST(Simulator, SameSeedGivesIdenticalTracesDifferentSeedDiffers) {
  const auto a = chatter_trace(1, Jitter::uniform(200), 0.1);
  EXPECT_GT(a.size(), 400u);
  EXPECT_EQ(a, chatter_trace(1, Jitter::uniform(200), 0.1));
  EXPECT_NE(a, chatter_trace(2, Jitter::uniform(200), 0.1));
  EXPECT_EQ(chatter_trace(3, Jitter::exponential(100), 0.0), chatter_trace(3, Jitter::exponential(100), 0.0));
  EXPECT_EQ(chatter_trace(4, Jitter::normal(100, 50), 0.2), chatter_trace(4, Jitter::normal(100, 50), 0.2));
  for (std::size_t i = 1; i < a.size(); ++i) ASSERT_LE(std::get<0>(a[i - 1]), std::get<0>(a[i])) << "trace in time order";
}

TEST(Network, JitterDistributions) {
  core::Rng rng(5);
  double sum = 0;
  Time lo = kForever, hi = 0;
  for (int i = 0; i < 20000; ++i) {
    const Time j = Jitter::uniform(100).draw(rng);
    lo = std::min(lo, j);
    hi = std::max(hi, j);
    sum += static_cast<double>(j);
  }
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 100);
  EXPECT_NEAR(sum / 20000, 50.0, 1.5);
  sum = 0;
  for (int i = 0; i < 20000; ++i) sum += static_cast<double>(Jitter::exponential(200).draw(rng));
  EXPECT_NEAR(sum / 20000, 200.0, 8.0);
  int zeros = 0;
  for (int i = 0; i < 20000; ++i) {
    const Time j = Jitter::normal(0, 100).draw(rng);
    ASSERT_GE(j, 0) << "clipped at 0";
    zeros += j == 0;
  }
  EXPECT_NEAR(zeros, 10000, 400);
  EXPECT_EQ(Jitter::none().draw(rng), 0);
}

TEST(Network, OptionsValidationNamesTheField) {
  NetworkOptions n;
  EXPECT_EQ(n.validate(), "");
  n.loss_probability = 1.5;
  EXPECT_EQ(n.validate(), "network.loss_probability: 1.5 is not in [0, 1]");
  n = {};
  n.bandwidth_bps = 0;
  EXPECT_EQ(n.validate(), "network.bandwidth_bps: 0 must be finite and > 0");
  n = {};
  n.processing_delay = -1;
  EXPECT_EQ(n.validate(), "network.processing_delay: -1 must be >= 0");
  n = {};
  n.jitter = Jitter::normal(10, -2);
  EXPECT_EQ(n.validate(), "network.jitter.b: -2 must be >= 0");
  n = {};
  n.outages = {{.robot = 0, .die_at = 5, .revive_at = std::nullopt}, {.robot = 1, .die_at = 5, .revive_at = 5}};
  EXPECT_EQ(n.validate(), "network.outages[1].revive_at: 5 must be after die_at");
  n.outages[1].revive_at = 6;
  n.outages[0].robot = 3;
  EXPECT_EQ(n.validate(), "");
  EXPECT_EQ(n.validate(3), "network.outages[0].robot: 3 is not a robot of the team of 3");

  SimulatorOptions bad;
  bad.network.loss_probability = -0.1;
  EXPECT_THROW(Simulator{bad}, std::invalid_argument);
  SimulatorOptions o;
  o.network.outages = {{.robot = 4, .die_at = 1, .revive_at = std::nullopt}};
  Team t(o, 2);
  try {
    t.sim.run();
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "network.outages[0].robot: 4 is not a robot of the team of 2");
  }
  SimulatorOptions s;
  s.start_times = {0};
  EXPECT_EQ(s.validate(2), "start_times: 1 entries for a team of 2");
}

}  // namespace
}  // namespace asymtre::distributed
