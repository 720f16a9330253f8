// The DDS runtime's own rules (distributed/dds_runtime.hpp): its options, the loopback
// configuration and ROS 2-style names, and one robot alone in its domain (a team of processes
// is tested through `asymtre team run`, tests/experiments/team_test.cpp).
#include "asymtre/distributed/dds_runtime.hpp"

#include <unistd.h>

#include <chrono>
#include <stdexcept>

#include <gtest/gtest.h>

namespace {

using namespace asymtre::distributed;

DdsOptions valid() {
  DdsOptions o;
  o.team_size = 5;
  o.self = 2;
  o.domain_id = static_cast<int>(::getpid() % 200) + 20;
  o.team_key = static_cast<std::uint32_t>(::getpid());
  return o;
}

TEST(DdsOptions, ValidatesEveryField) {
  EXPECT_EQ(valid().validate(), "");
  auto with = [](auto change) {
    DdsOptions o = valid();
    change(o);
    return o.validate();
  };
  EXPECT_EQ(with([](DdsOptions& o) { o.team_size = 1; }), "team_size: 1 is outside [2, 100]");
  EXPECT_EQ(with([](DdsOptions& o) { o.team_size = 101; }), "team_size: 101 is outside [2, 100]");
  EXPECT_EQ(with([](DdsOptions& o) { o.self = 5; }), "self: robot 5 is not in a team of 5");
  EXPECT_EQ(with([](DdsOptions& o) { o.domain_id = 233; }), "domain_id: 233 is outside [0, 232]");
  EXPECT_EQ(with([](DdsOptions& o) { o.clock_rate = 0; }), "clock_rate: 0 is outside [0.01, 100]");
  EXPECT_EQ(with([](DdsOptions& o) { o.lease = 0.01; }), "lease: 0.01 is outside [0.05, 60]");
  EXPECT_EQ(with([](DdsOptions& o) { o.discovery_timeout = 1e9; }), "discovery_timeout: 1e+09 is outside [0.1, 600]");
  EXPECT_EQ(with([](DdsOptions& o) { o.linger = -1; }), "linger: -1 is outside [0, 60]");
  EXPECT_EQ(with([](DdsOptions& o) { o.deadline = std::nan(""); }), "deadline: nan is outside [0.1, 86400]");
}

TEST(DdsOptions, TheRuntimeRefusesInvalidOptions) {
  struct Idle final : Agent {
    void start(Runtime&) override {}
    void on_message(RobotId, std::span<const std::uint8_t>) override {}
  } agent;
  DdsOptions o = valid();
  o.self = -1;
  EXPECT_THROW(DdsRuntime(o, agent), std::invalid_argument);
}

TEST(DdsNames, FollowRos2Conventions) {
  EXPECT_EQ(broadcast_topic(), "rt/asymtre/broadcast");
  EXPECT_EQ(inbox_topic(3), "rt/asymtre/r3/inbox");
  EXPECT_EQ(presence_topic(), "rt/asymtre/presence");
  EXPECT_EQ(team_partition(42), "asymtre_42");
}

TEST(DdsNames, LoopbackConfigurationRaisesTheParticipantIndex) {
  const std::string c = loopback_config(10);
  EXPECT_NE(c.find("<NetworkInterface name=\"lo\"/>"), std::string::npos) << c;
  EXPECT_NE(c.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << c;
  EXPECT_NE(c.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos) << c;
  // The default (9) would allow ten processes per host: raised above the team size.
  EXPECT_NE(c.find("<MaxAutoParticipantIndex>22</MaxAutoParticipantIndex>"), std::string::npos) << c;
}

// One robot whose team never shows up: it starts after the discovery timeout (and says the
// team was incomplete), its agent runs on the real clock, its sends are counted, and it ends by
// itself once it is idle.
TEST(DdsRuntimeAlone, StartsAfterTheDiscoveryTimeoutAndEndsWhenIdle) {
  struct OneTimer final : Agent {
    Runtime* rt = nullptr;
    int fired = 0, stopped = 0;
    Time started_at = -1, fired_at = -1;
    void start(Runtime& r) override {
      rt = &r;
      started_at = mission_time(r);
      r.schedule(milliseconds(100), [this] {
        ++fired;
        fired_at = mission_time(*rt);
        rt->broadcast({1, 2, 3});
        rt->send(0, {4, 5});
        rt->send(2, {6});  // itself: dropped
      });
    }
    void on_message(RobotId, std::span<const std::uint8_t>) override {}
    void on_stop() override { ++stopped; }
  } agent;
  DdsOptions o = valid();
  o.discovery_timeout = 0.3;
  o.linger = 0.1;
  o.deadline = 20;
  DdsRuntime rt(o, agent);
  const auto t0 = std::chrono::steady_clock::now();
  const DdsSummary s = rt.run();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(s.team_discovered);
  EXPECT_GE(s.discovery_seconds, 0.3);
  EXPECT_EQ(s.reason, "team idle");
  EXPECT_LT(took, 10.0);
  EXPECT_GE(agent.started_at, 0);
  EXPECT_LT(agent.started_at, milliseconds(50));  // the mission starts as the agent starts
  EXPECT_EQ(agent.fired, 1);
  EXPECT_GE(agent.fired_at, milliseconds(100));
  EXPECT_EQ(agent.stopped, 1);
  EXPECT_EQ(s.stats.messages_sent, 2u);
  EXPECT_EQ(s.stats.bytes_sent, 5u);
  EXPECT_EQ(s.stats.timers_fired, 1u);
  EXPECT_TRUE(s.losses.empty());
  EXPECT_GT(s.mission_start_unix_us, 0);
}

}  // namespace
