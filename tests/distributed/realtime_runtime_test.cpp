#include "asymtre/distributed/realtime_runtime.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <vector>

#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {
namespace {

using Clock = std::chrono::steady_clock;

class Probe final : public Agent {
 public:
  std::function<void(Runtime&)> script;
  std::vector<std::pair<Time, RobotId>> received;
  Runtime* rt = nullptr;
  Time started_at = -1;
  void start(Runtime& runtime) override {
    rt = &runtime;
    started_at = runtime.now();
    if (script) script(runtime);
  }
  void on_message(RobotId from, std::span<const std::uint8_t>) override { received.emplace_back(rt->now(), from); }
};

SimulatorOptions realtime(double rate = 1.0) {
  SimulatorOptions o;
  o.realtime = RealtimeOptions{rate};
  o.max_wall_seconds = 10.0;
  return o;
}

TEST(RealtimeTeam, TimersFireInDueOrderOnTheRealClockAndCancelIsSafe) {
  RealtimeTeam team(realtime());
  Probe& p = team.emplace_agent<Probe>();
  std::vector<int> order;
  std::vector<Time> fired_after;
  TimerId cancelled = kNoTimer, fired = kNoTimer;
  p.script = [&](Runtime& rt) {
    const Time t0 = rt.now();
    fired = rt.schedule(milliseconds(30), [&, t0] {
      order.push_back(30);
      fired_after.push_back(rt.now() - t0);
    });
    rt.schedule(milliseconds(10), [&, t0] {
      order.push_back(10);
      fired_after.push_back(rt.now() - t0);
    });
    cancelled = rt.schedule(milliseconds(20), [&] { order.push_back(20); });
    EXPECT_NE(fired, cancelled);
    EXPECT_TRUE(rt.cancel(cancelled));
    EXPECT_FALSE(rt.cancel(cancelled));
    EXPECT_FALSE(rt.cancel(kNoTimer));
  };
  const auto wall0 = Clock::now();
  const SimulationSummary s = team.run();
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  EXPECT_EQ(s.reason, StopReason::kQuiet);
  EXPECT_EQ(order, (std::vector<int>{10, 30}));
  ASSERT_EQ(fired_after.size(), 2u);
  EXPECT_GE(fired_after[0], milliseconds(10));  // never early
  EXPECT_GE(fired_after[1], milliseconds(30));
  EXPECT_GE(wall, 0.03);                        // real time passed
  EXPECT_FALSE(team.runtime(0).cancel(fired));  // already fired
}

TEST(RealtimeTeam, EveryRobotHasAClockOfItsOwnAndTheMissionStartsOnIt) {
  SimulatorOptions o = realtime();
  o.seed = 3;
  RealtimeTeam team(o);
  Probe& a = team.emplace_agent<Probe>();
  Probe& b = team.emplace_agent<Probe>();
  team.run();
  const Time skew = a.rt->now() - b.rt->now();  // two reads, microseconds apart
  EXPECT_GT(std::abs(skew), seconds(1.0));      // no shared epoch
  // The mission start is one instant, read on two clocks.
  EXPECT_NEAR(static_cast<double>(a.rt->mission_start() - b.rt->mission_start()), static_cast<double>(skew), 1e5);
  EXPECT_GE(a.started_at, a.rt->mission_start());
  EXPECT_LT(a.started_at - a.rt->mission_start(), seconds(1.0));
}

TEST(RealtimeTeam, ClockRateScalesEveryRobotsClock) {
  RealtimeTeam team(realtime(50.0));
  Probe& p = team.emplace_agent<Probe>();
  Time fired_at = -1;
  p.script = [&](Runtime& rt) { rt.schedule(seconds(1.0), [&] { fired_at = rt.now(); }); };
  const auto wall0 = Clock::now();
  team.run();
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  EXPECT_GE(fired_at - p.started_at, seconds(1.0));
  EXPECT_GE(wall, 0.02);  // 1 s of agent time is 20 ms of real time
  EXPECT_LT(wall, 0.9);
}

TEST(RealtimeTeam, ComputeChargesTheRealWorkNotTheModelledCost) {
  RealtimeTeam team(realtime());
  Probe& p = team.emplace_agent<Probe>();
  Time before = -1, after = -1;
  p.script = [&](Runtime& rt) {
    before = rt.now();
    const auto until = Clock::now() + std::chrono::milliseconds(20);
    while (Clock::now() < until) {}  // the work itself
    rt.compute(seconds(100.0), [&] { after = rt.now(); });
  };
  const SimulationSummary s = team.run();
  EXPECT_EQ(s.reason, StopReason::kQuiet);
  EXPECT_GE(after - before, milliseconds(20));
  EXPECT_LT(after - before, seconds(5.0));  // not the 100 s a model would charge
}

TEST(RealtimeTeam, MessagesArriveScreenedAndNothingFromOrToTheDead) {
  SimulatorOptions o = realtime();
  o.network.outages.push_back({2, 0, std::nullopt});  // robot 2 dead from the start
  o.injections.push_back({milliseconds(5), 9, 0, wire::encode(wire::Message{wire::SimpleReply{9, 0, 1, 0}}), true});
  RealtimeTeam team(o);
  Probe& a = team.emplace_agent<Probe>();
  Probe& b = team.emplace_agent<Probe>();
  team.emplace_agent<Probe>();
  b.script = [](Runtime& rt) {
    rt.broadcast(Bytes{1, 2, 3});
    rt.send(0, wire::encode(wire::Message{wire::SimpleReply{2, 0, 1, 0}}));  // speaks for robot 2
    rt.send(0, wire::encode(wire::Message{wire::SimpleReply{1, 0, 1, 0}}));
  };
  const SimulationSummary s = team.run();
  ASSERT_EQ(a.received.size(), 2u);
  EXPECT_EQ(a.received[0].second, 1);
  EXPECT_EQ(s.rejected[static_cast<std::size_t>(Rejection::kSpoofedSender)], 1u);
  EXPECT_EQ(s.rejected[static_cast<std::size_t>(Rejection::kUnknownSender)], 1u);
  EXPECT_EQ(s.dead_drops, 1u);  // the broadcast copy for robot 2
  EXPECT_EQ(s.messages_sent, 3u);
  EXPECT_FALSE(team.alive(2));
}

TEST(RealtimeTeam, DeathAtAMomentStrikesAndTheRobotRevives) {
  SimulatorOptions o = realtime(10.0);
  o.faults.deaths.push_back({1, When{Moment::kFirstReply, 0.0}, 0.5});
  RealtimeTeam team(o);
  team.emplace_agent<Probe>();
  Probe& b = team.emplace_agent<Probe>();
  int ticks_after_death = 0;
  b.script = [&](Runtime& rt) {
    rt.mark(Moment::kFirstReply);
    rt.schedule(milliseconds(100), [&] { ++ticks_after_death; });  // dies with the robot
  };
  const SimulationSummary s = team.run();
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].kind, AppliedFault::Kind::kDeath);
  EXPECT_EQ(s.faults[1].kind, AppliedFault::Kind::kRevival);
  EXPECT_GE(s.faults[1].at - s.faults[0].at, 0.5);
  EXPECT_EQ(ticks_after_death, 1);  // the revived robot's start scheduled a new one; the old died
  EXPECT_TRUE(team.alive(1));
}

TEST(RealtimeTeam, WhatOnlyTheSimulatorModelsIsRefused) {
  SimulatorOptions o = realtime();
  o.faults.partitions.push_back({{0}, 0.5, std::nullopt});
  try {
    RealtimeTeam team(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("faults.partitions is the simulator's alone", 0), 0u) << e.what();
  }
  SimulatorOptions bad = realtime(0.0);
  EXPECT_THROW(RealtimeTeam{bad}, std::invalid_argument);
}

TEST(RealtimeTeam, AWallLimitEndsARunThatNeverGoesQuiet) {
  SimulatorOptions o = realtime();
  o.max_wall_seconds = 0.1;
  RealtimeTeam team(o);
  Probe& p = team.emplace_agent<Probe>();
  std::function<void()> again = [&] { p.rt->schedule(milliseconds(5), again); };
  p.script = [&](Runtime&) { again(); };
  const auto wall0 = Clock::now();
  const SimulationSummary s = team.run();
  EXPECT_EQ(s.reason, StopReason::kWallLimit);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - wall0).count(), 2.0);
  team.stop();
}

}  // namespace
}  // namespace asymtre::distributed
