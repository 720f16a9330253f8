// The simulator applying fault schedules (the description: tests/core/fault_schedule_test.cpp).
#include "asymtre/distributed/faults.hpp"
#include "tests/distributed/judged_run.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/wire.hpp"
#include "tests/core/fixtures.hpp"
#include "tests/distributed/runtime_fixture.hpp"

namespace asymtre::distributed {
namespace {

// r1 (I), r2, r3 (II), r4 (III), r5 (IV).
const core::Scenario& team() {
  static const core::Scenario s = core::testing::transport_simple();
  return s;
}

// A robot that broadcasts one byte every `period` and marks moments on a script.
class Beacon : public Agent {
 public:
  explicit Beacon(Time period) : period_(period) {}
  void start(Runtime& rt) override {
    rt_ = &rt;
    tick();
  }
  void on_message(RobotId from, std::span<const std::uint8_t>) override { heard.push_back({rt_->now(), from}); }
  void on_sensor_failure(int sensor) override { lost.push_back({rt_->now(), sensor}); }
  std::vector<std::pair<Time, RobotId>> heard;
  std::vector<std::pair<Time, int>> lost;
  std::function<void(Runtime&, int)> on_tick;

 private:
  void tick() {
    if (on_tick) on_tick(*rt_, ticks_);
    ++ticks_;
    rt_->broadcast(Bytes{1});
    rt_->schedule(period_, [this] { tick(); });
  }
  Runtime* rt_ = nullptr;
  Time period_;
  int ticks_ = 0;
};

struct Beacons {
  Beacons(SimulatorOptions o, int n) : sim(std::move(o)) {
    for (int i = 0; i < n; ++i) robots.push_back(&sim.emplace_agent<Beacon>(milliseconds(100)));
  }
  int heard(int r, RobotId from, Time lo, Time hi) const {
    int c = 0;
    for (const auto& [t, f] : robots[static_cast<std::size_t>(r)]->heard) c += f == from && t >= lo && t < hi;
    return c;
  }
  Simulator sim;
  std::vector<Beacon*> robots;
};

TEST(FaultSimulation, PartitionCutsAndHeals) {
  SimulatorOptions o;
  o.faults.partitions.push_back({{0}, 0.35, 0.75});
  Beacons b(o, 3);
  b.sim.run({seconds(1.0), UINT64_MAX, {}});
  // Robot 0 is cut off from 1 and 2 for broadcasts sent in [0.35, 0.75): ticks at 0.4 .. 0.7.
  EXPECT_EQ(b.heard(1, 0, seconds(0.35), seconds(0.75)), 0);
  EXPECT_EQ(b.heard(0, 2, seconds(0.35), seconds(0.75)), 0);
  EXPECT_EQ(b.heard(1, 2, seconds(0.35), seconds(0.75)), 4);  // same side
  EXPECT_EQ(b.heard(1, 0, seconds(0.75), seconds(1.0)), 2);   // healed: sent at 0.8 and 0.9
  const SimulationSummary s = b.sim.summary();
  EXPECT_EQ(s.partition_drops, 4u * 4u);  // 4 ticks x (0->1, 0->2, 1->0, 2->0)
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].kind, AppliedFault::Kind::kPartitionStart);
  EXPECT_DOUBLE_EQ(s.faults[1].at, 0.75);
}

TEST(FaultSimulation, LatencySpikeDelaysCopiesSentDuringIt) {
  SimulatorOptions o;
  o.faults.spikes.push_back({0.25, 0.2, 0.03});  // sends at 0.3 and 0.4 are delayed 30 ms
  Beacons b(o, 2);
  b.sim.run({seconds(0.6), UINT64_MAX, {}});
  std::vector<Time> at;
  for (const auto& [t, f] : b.robots[1]->heard) at.push_back(t);
  const Time base = o.network.airtime(1) + o.network.processing_delay;
  ASSERT_GE(at.size(), 6u);
  EXPECT_EQ(at[2], milliseconds(200) + base);
  EXPECT_EQ(at[3], milliseconds(330) + base);
  EXPECT_EQ(at[4], milliseconds(430) + base);
  EXPECT_EQ(at[5], milliseconds(500) + base);
}

TEST(FaultSimulation, BurstLossMatchesGilbertElliott) {
  SimulatorOptions o;
  o.seed = 7;
  o.faults.burst = BurstLoss{0.1, 0.4, 0.0, 1.0};  // stationary loss 0.2, mean burst 2.5
  Beacons b(o, 2);
  b.sim.run({seconds(500.0), UINT64_MAX, {}});
  const SimulationSummary s = b.sim.summary();
  const double rate = static_cast<double>(s.losses) / static_cast<double>(s.losses + s.deliveries);
  EXPECT_NEAR(rate, 0.2, 0.02);  // 10 000 copies: sd of the estimate ~0.009 with bursts
  // Losses come in runs: mean run length on 1 -> 0 near 2.5.
  int runs = 0, lost = 0;
  Time expect = o.network.airtime(1) + o.network.processing_delay;
  for (const auto& [t, f] : b.robots[0]->heard) {
    const bool gap = t != expect;
    const int missing = static_cast<int>((t - expect) / milliseconds(100));
    if (gap) {
      ++runs;
      lost += missing;
    }
    expect = t + milliseconds(100);
  }
  ASSERT_GT(runs, 0);
  EXPECT_NEAR(static_cast<double>(lost) / runs, 2.5, 0.4);
}

TEST(FaultSimulation, KillAtAMomentAndSenderDeadDrops) {
  SimulatorOptions o;
  o.faults.deaths.push_back({1, When{Moment::kFirstReply, 0.0}, 0.5});
  Beacons b(o, 3);
  b.robots[1]->on_tick = [](Runtime& rt, int tick) {
    if (tick == 2) rt.mark(Moment::kFirstReply);  // at 0.2 s, before its broadcast
  };
  b.sim.run({seconds(1.0), UINT64_MAX, {}});
  EXPECT_EQ(b.heard(0, 1, 0, seconds(0.2)), 2);
  EXPECT_EQ(b.heard(0, 1, seconds(0.2), seconds(0.7)), 0);
  EXPECT_EQ(b.sim.marked_at(1, Moment::kFirstReply), milliseconds(200));
  EXPECT_EQ(b.sim.marked_at(1, Moment::kExecuting), kForever);
  const SimulationSummary s = b.sim.summary();
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].kind, AppliedFault::Kind::kDeath);
  EXPECT_EQ(s.faults[0].when, "mid_negotiation");
  EXPECT_DOUBLE_EQ(s.faults[0].at, 0.2);
  EXPECT_EQ(s.faults[1].kind, AppliedFault::Kind::kRevival);
  EXPECT_DOUBLE_EQ(s.faults[1].at, 0.7);
  EXPECT_TRUE(s.faults_not_applied.empty());
}

// Death and revival inside one detection timeout, every protocol: the team never
// suspects the robot (no detection), yet every survivor and the revived robot end solved as
// without the fault — the revived robot's new incarnation, not its silence, tells the team.
TEST(FaultSimulation, RevivalInsideTheDetectionTimeoutEveryProtocol) {
  const core::Problem p(team());
  ExecutionOptions e;
  e.enabled = true;  // period 0.5 s, detection timeout 1.5 s
  e.duration = 10.0;
  for (const RobotId victim : {0, 4}) {
    SimulatorOptions sim;
    sim.faults.deaths.push_back({victim, When{Moment::kConfirmed, 0.0}, 1.0});
    CentralOptions c;
    c.execution = e;
    for (const bool fallback : {false, true}) {
      c.fallback = fallback;
      const JudgedPlanning r = judged_central(p, c, sim);
      EXPECT_EQ(r.network.faults.size(), 2U);
      EXPECT_EQ(r.evaluation.solved, 5) << "central fallback " << fallback << " victim " << victim;
      EXPECT_EQ(r.detections, 0U);
      EXPECT_EQ(r.restarts, 4U);
      EXPECT_TRUE(r.mismatched.empty());
    }
    ReplicatedOptions ro;
    ro.execution = e;
    const JudgedPlanning rr = judged_replicated(p, ro, sim);
    EXPECT_EQ(rr.evaluation.solved, 5) << "replicated victim " << victim;
    EXPECT_EQ(rr.restarts, 4U);
    EXPECT_TRUE(rr.mismatched.empty());
    AsymtreDOptions ao;
    ao.execution = e;
    const JudgedNegotiation a = judged_asymtre_d(p, ao, sim);
    EXPECT_EQ(a.evaluation.solved, 5) << "asymtre-d victim " << victim;  // it re-negotiates
    EXPECT_EQ(a.belief_mismatch, 0);
  }
}

TEST(FaultSimulation, NothingFromADeadRobotArrives) {
  SimulatorOptions o;
  o.network.processing_delay = milliseconds(50);  // copies sent at 0.1 arrive at 0.15
  o.network.outages.push_back({1, milliseconds(120), std::nullopt});
  Beacons b(o, 2);
  b.sim.run({seconds(0.5), UINT64_MAX, {}});
  EXPECT_EQ(b.heard(0, 1, 0, seconds(0.5)), 1);  // only the copy of t = 0
  EXPECT_EQ(b.sim.summary().sender_dead_drops, 1u);
}

TEST(FaultSimulation, SensorFailureAndMomentsThatNeverCome) {
  SimulatorOptions o;
  o.faults.sensor_failures.push_back({2, 0, When{std::nullopt, 0.25}});
  o.faults.deaths.push_back({0, When{Moment::kConfirmed, 0.0}, std::nullopt});
  o.faults.base_death = When{std::nullopt, 0.1};
  Beacons b(o, 3);
  b.sim.run({seconds(0.5), UINT64_MAX, {}});
  ASSERT_EQ(b.robots[2]->lost.size(), 1u);
  EXPECT_EQ(b.robots[2]->lost[0], (std::pair<Time, int>{milliseconds(250), 0}));
  const SimulationSummary s = b.sim.summary();
  ASSERT_EQ(s.faults_not_applied.size(), 2u);
  EXPECT_EQ(s.faults_not_applied[0], "base_death: the method has no base station");
  EXPECT_EQ(s.faults_not_applied[1], "robot 0: fault at after_confirm not applied: the robot never reached that moment");
}

TEST(FaultSimulation, KilledBeforeNegotiationNeverStarts) {
  SimulatorOptions o;
  o.faults.deaths.push_back({1, When{Moment::kStart, 0.0}, std::nullopt});
  Beacons b(o, 2);
  b.sim.run({seconds(0.5), UINT64_MAX, {}});
  EXPECT_EQ(b.heard(0, 1, 0, seconds(1.0)), 0);
  EXPECT_FALSE(b.sim.alive(1));
}

TEST(FaultSimulation, ScheduleValidatedAgainstTheTeam) {
  SimulatorOptions o;
  o.faults.deaths.push_back({5, When{}, std::nullopt});
  Beacons b(o, 2);
  try {
    b.sim.run();
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "faults.deaths[0].robot: robot 5 is not in the team of 2");
  }
}

// --- the fault schedule on every runtime (runtime_fixture.hpp): protocol outcomes only -----------

class FaultsOnEveryRuntime : public fixture::EveryRuntime {};
ASYMTRE_ON_EVERY_RUNTIME(FaultsOnEveryRuntime);

// Death at the confirmation and revival inside one detection timeout, every protocol: every
// robot, the revived one included, ends solved and believes what core finds.
TEST_P(FaultsOnEveryRuntime, RevivalAfterTheConfirmationEveryProtocol) {
  const core::Problem p(team());
  ExecutionOptions e;
  e.enabled = true;
  e.duration = 10.0;
  SimulatorOptions so;
  so.faults.deaths.push_back({4, When{Moment::kConfirmed, 0.0}, 1.0});
  so = on_runtime(so);
  CentralOptions c;
  c.execution = e;
  const JudgedPlanning central = judged_central(p, c, so);
  EXPECT_EQ(central.network.faults.size(), 2U);
  EXPECT_EQ(central.evaluation.solved, 5);
  EXPECT_TRUE(central.mismatched.empty());
  ReplicatedOptions ro;
  ro.execution = e;
  const JudgedPlanning replicated = judged_replicated(p, ro, so);
  EXPECT_EQ(replicated.evaluation.solved, 5);
  EXPECT_TRUE(replicated.mismatched.empty());
  AsymtreDOptions ao;
  ao.execution = e;
  const JudgedNegotiation a = judged_asymtre_d(p, ao, so);
  EXPECT_EQ(a.evaluation.solved, 5);
  EXPECT_EQ(a.belief_mismatch, 0);
}

// A helper killed for good mid-negotiation (right after its first reply): the others form a
// valid team without it and nobody believes in help it never gives.
TEST_P(FaultsOnEveryRuntime, HelperKilledMidNegotiation) {
  const core::Problem p(team());
  SimulatorOptions so;
  so.faults.deaths.push_back({4, When{Moment::kFirstReply, 0.0}, std::nullopt});
  AsymtreDOptions ao;
  ao.execution.enabled = true;
  ao.execution.duration = 10.0;
  const JudgedNegotiation a = judged_asymtre_d(p, ao, on_runtime(so));
  ASSERT_TRUE(a.evaluation.valid);
  EXPECT_EQ(a.belief_mismatch, 0);
  EXPECT_EQ(a.survivors, 4);
  EXPECT_EQ(a.survivors_solved, 4);
}

// Forged replies over another robot's link, spread over the negotiation: every runtime's screen
// drops them before any agent sees them, and the team forms as without them.
TEST_P(FaultsOnEveryRuntime, ForgedRepliesAreScreenedOutAndChangeNothing) {
  const core::Problem p(team());
  SimulatorOptions so;
  for (int i = 0; i < 10; ++i) {
    const RobotId to = i % 2 == 0 ? 1 : 3;  // the robots that need help
    so.injections.push_back({milliseconds(50 + 100 * i), 2, to, wire::encode(wire::Message{wire::ComplexReply{4, to, 1, 0, 1.0F}}), true});
  }
  const JudgedNegotiation r = judged_asymtre_d(p, {}, on_runtime(so));
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_EQ(r.network.rejected[static_cast<std::size_t>(Rejection::kSpoofedSender)], 10u);
}

}  // namespace
}  // namespace asymtre::distributed
