#include "asymtre/distributed/execution.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {
namespace {

ExecutionOptions opts(double period, double timeout, double duration) {
  ExecutionOptions o;
  o.enabled = true;
  o.period = period;
  o.detection_timeout = timeout;
  o.duration = duration;
  return o;
}

// Robot 0 streams to robot 1 from `add_at` (one byte per message), removes it at `remove_at`.
class Streamer final : public Agent {
 public:
  Streamer(const ExecutionOptions& o, Time add_at, Time remove_at)
      : sender_(o,
                [this](RobotId r) {
                  emitted.push_back(rt_->now());
                  rt_->send(r, Bytes{0x42});
                }),
        add_at_(add_at),
        remove_at_(remove_at) {}
  void start(Runtime& rt) override {
    rt_ = &rt;
    sender_.attach(rt);
    rt.schedule(add_at_, [this] { sender_.add(1); });
    if (remove_at_ < kForever) rt.schedule(remove_at_, [this] { sender_.remove(1); });
  }
  void on_message(RobotId, std::span<const std::uint8_t>) override {}
  std::vector<Time> emitted;
  StreamSender sender_;

 private:
  Runtime* rt_ = nullptr;
  Time add_at_, remove_at_;
};

// Robot 1 expects robot 0 from time 0 and records when it is reported silent.
class Watcher final : public Agent {
 public:
  explicit Watcher(const ExecutionOptions& o) : monitor_(o, [this](RobotId p) { silent.emplace_back(rt_->now(), p); }) {}
  void start(Runtime& rt) override {
    rt_ = &rt;
    monitor_.attach(rt);
    monitor_.expect(0);
  }
  void on_message(RobotId from, std::span<const std::uint8_t>) override { heard.push_back(monitor_.heard(from)); }
  std::vector<std::pair<Time, RobotId>> silent;
  std::vector<bool> heard;
  StreamMonitor monitor_;

 private:
  Runtime* rt_ = nullptr;
};

TEST(Execution, OptionsAreValidatedWithTheFieldNamed) {
  EXPECT_EQ(opts(0.5, 1.5, 20).validate(), "");
  EXPECT_EQ(opts(0, 1.5, 20).validate(), "execution.period: must be in [0.001, 1000000] seconds");
  EXPECT_EQ(opts(0.5, 0.5, 20).validate(),
            "execution.detection_timeout: must be longer than the period (every stream message would be late)");
  EXPECT_EQ(opts(0.5, 1.5, -1).validate(), "execution.duration: must be in [0, 1000000] seconds");
  EXPECT_EQ(opts(0.5, 1.5, 20).end(), seconds(20));
}

TEST(Execution, SenderStreamsAtOnceThenEveryPeriodUntilTheMissionEnd) {
  Simulator sim(SimulatorOptions{});
  const ExecutionOptions o = opts(0.5, 1.5, 3.0);
  Streamer& s = sim.emplace_agent<Streamer>(o, seconds(1.0), kForever);
  Watcher& w = sim.emplace_agent<Watcher>(o);
  sim.run();
  // 1.0 (at once), 1.5, 2.0, 2.5; none at 3.0: the mission is over.
  EXPECT_EQ(s.emitted, (std::vector<Time>{seconds(1.0), seconds(1.5), seconds(2.0), seconds(2.5)}));
  EXPECT_EQ(s.sender_.sent(), 4u);
  // Expected from 0 and first heard at ~1.0: within the 1.5 s timeout, so never silent; the
  // check after the last message falls after the mission end and reports nothing.
  EXPECT_TRUE(w.silent.empty());
  EXPECT_EQ(w.heard, std::vector<bool>(4, true));
}

TEST(Execution, MonitorReportsASilentProviderOnceAtLastHeardPlusTheTimeout) {
  Simulator sim(SimulatorOptions{});
  const ExecutionOptions o = opts(0.5, 1.5, 20.0);
  Streamer& s = sim.emplace_agent<Streamer>(o, 0, seconds(2.2));  // streams 0, 0.5, ..., 2.0
  Watcher& w = sim.emplace_agent<Watcher>(o);
  sim.run();
  ASSERT_EQ(s.emitted.size(), 5u);
  ASSERT_EQ(w.silent.size(), 1u);
  // The last message left at 2.0 and arrived a few microseconds later (airtime).
  EXPECT_GE(w.silent[0].first, seconds(3.5));
  EXPECT_LT(w.silent[0].first, seconds(3.5) + milliseconds(1));
  EXPECT_EQ(w.silent[0].second, 0);
  EXPECT_EQ(w.monitor_.detections(), 1u);
  EXPECT_FALSE(w.monitor_.expecting(0));  // forgotten before the callback
}

TEST(Execution, ASilentProviderExpectedAgainGetsItsOwnTimeout) {
  Simulator sim(SimulatorOptions{});
  const ExecutionOptions o = opts(0.5, 1.5, 20.0);
  sim.emplace_agent<Streamer>(o, seconds(30.0), kForever);  // never streams within the mission
  Watcher& w = sim.emplace_agent<Watcher>(o);
  sim.events().schedule_at(seconds(1.5) + 1, [&w] { w.monitor_.expect(0, seconds(0.75)); });
  sim.run();
  ASSERT_EQ(w.silent.size(), 2u);
  EXPECT_EQ(w.silent[0].first, seconds(1.5));
  EXPECT_EQ(w.silent[1].first, seconds(2.25) + 1);
}

TEST(Execution, AMessageArrivingExactlyAtTheDeadlineIsLate) {
  Simulator sim(SimulatorOptions{});
  const ExecutionOptions o = opts(0.5, 1.5, 20.0);
  sim.emplace_agent<Streamer>(o, seconds(30.0), kForever);  // never streams within the mission
  Watcher& w = sim.emplace_agent<Watcher>(o);
  // Queued before the monitor's timer for the same tick: the silence is still reported first.
  sim.events().schedule_at(seconds(1.5), [&w] { w.heard.push_back(w.monitor_.heard(0)); });
  sim.events().schedule_at(seconds(1.5) + 1, [&w] { w.heard.push_back(w.monitor_.heard(0)); });
  sim.run();
  ASSERT_EQ(w.silent.size(), 1u);
  EXPECT_EQ(w.silent[0].first, seconds(1.5));
  EXPECT_EQ(w.heard, (std::vector<bool>{false, false}));
  EXPECT_EQ(w.monitor_.detections(), 1u);
}

TEST(Execution, OneTimerWatchesManyProvidersEachReportedAtItsOwnDeadline) {
  Simulator sim(SimulatorOptions{});
  const ExecutionOptions o = opts(0.5, 1.5, 20.0);
  sim.emplace_agent<Streamer>(o, seconds(30.0), kForever);
  Watcher& w = sim.emplace_agent<Watcher>(o);  // expects 0 from its start
  for (RobotId p = 2; p < 6; ++p) sim.emplace_agent<Streamer>(o, seconds(30.0), kForever);
  // Providers 2..5 expected 0.1 s apart, 3 heard once at 1.0 s, 4 forgotten at 0.5 s.
  sim.events().schedule_at(seconds(0.1), [&w] { w.monitor_.expect(2); });
  sim.events().schedule_at(seconds(0.2), [&w] { w.monitor_.expect(3); });
  sim.events().schedule_at(seconds(0.3), [&w] { w.monitor_.expect(4); });
  sim.events().schedule_at(seconds(0.4), [&w] { w.monitor_.expect(5); });
  sim.events().schedule_at(seconds(0.5), [&w] { w.monitor_.forget(4); });
  sim.events().schedule_at(seconds(1.0), [&w] { w.heard.push_back(w.monitor_.heard(3)); });
  sim.run();
  EXPECT_EQ(w.silent, (std::vector<std::pair<Time, RobotId>>{{seconds(1.5), 0}, {seconds(1.6), 2}, {seconds(1.9), 5}, {seconds(2.5), 3}}));
  EXPECT_EQ(w.heard, std::vector<bool>{true});
  EXPECT_EQ(w.monitor_.detections(), 4u);
  // One timer for the five watches, armed at the earliest deadline: it fired at 1.5, 1.6, 1.9 and
  // 2.5 only (3's first deadline, 1.7, had moved to 2.5 before the timer got there; 4's went).
  EXPECT_EQ(sim.summary().robots[1].timers_fired, 4u);
}

TEST(Execution, UnexpectedProvidersAreNotHeardAndNothingStartsAfterTheEnd) {
  Simulator sim(SimulatorOptions{});
  const ExecutionOptions o = opts(0.5, 1.5, 1.0);
  Streamer& s = sim.emplace_agent<Streamer>(o, seconds(2.0), kForever);  // after the end: never streams
  Watcher& w = sim.emplace_agent<Watcher>(o);
  sim.events().schedule_at(seconds(0.1), [&w] { w.monitor_.forget(0); });
  sim.run();
  EXPECT_TRUE(s.emitted.empty());
  EXPECT_FALSE(s.sender_.streams_to(1));
  EXPECT_TRUE(w.silent.empty());  // forgotten at 0.1
  EXPECT_FALSE(w.monitor_.expecting(0));
}

}  // namespace
}  // namespace asymtre::distributed
