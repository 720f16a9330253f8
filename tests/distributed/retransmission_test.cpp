#include "asymtre/distributed/retransmission.hpp"
#include "tests/distributed/judged_run.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {
namespace {

TEST(RetransmissionPolicy, ValidateNamesThePathAndTheRange) {
  EXPECT_EQ(RetransmissionPolicy{}.validate(), "");
  EXPECT_EQ(RetransmissionPolicy::central_default(), (RetransmissionPolicy{20, 0.05, true}));
  EXPECT_EQ(RetransmissionPolicy::replicated_default(), (RetransmissionPolicy{0, 0.05, false}));
  EXPECT_EQ((RetransmissionPolicy{-1, 0.05, true}).validate(), "retransmission.count: must be in [0, 1000], got -1");
  EXPECT_EQ((RetransmissionPolicy{1001, 0.05, true}).validate("points[2].retransmission"),
            "points[2].retransmission.count: must be in [0, 1000], got 1001");
  EXPECT_EQ((RetransmissionPolicy{3, 0.0, true}).validate(), "retransmission.interval: must be in [0.001, 1e6] seconds, got 0.0");
  EXPECT_EQ((RetransmissionPolicy{3, 2e6, false}).validate(), "retransmission.interval: must be in [0.001, 1e6] seconds, got 2000000.0");
  EXPECT_EQ((RetransmissionPolicy{3, std::numeric_limits<double>::quiet_NaN(), true}).validate(),
            "retransmission.interval: must be in [0.001, 1e6] seconds, got a non-finite number");
  EXPECT_EQ((RetransmissionPolicy{0, 0.001, false}).validate(), "");
  EXPECT_DOUBLE_EQ((RetransmissionPolicy{4, 0.25, true}).span(), 1.0);
}

TEST(RetransmissionPolicy, ParsesJsonAndRejectsBadFieldsByPath) {
  const auto p = parse_retransmission(nlohmann::json::parse(R"({"count": 3, "acknowledged": false})"), "trial.retransmission");
  EXPECT_EQ(p, (RetransmissionPolicy{3, 0.05, false}));
  EXPECT_EQ(p.to_json(), nlohmann::json::parse(R"({"count": 3, "interval": 0.05, "acknowledged": false})"));
  auto message = [](const char* text) {
    try {
      parse_retransmission(nlohmann::json::parse(text), "x.retransmission");
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(R"({"count": 1.5})"), "x.retransmission.count: must be an integer");
  EXPECT_EQ(message(R"({"count": -2})"), "x.retransmission.count: must be in [0, 1000], got -2");
  EXPECT_EQ(message(R"({"count": 4294967297})"), "x.retransmission.count: must be in [0, 1000], got 4294967297");
  EXPECT_EQ(message(R"({"interval": "fast"})"), "x.retransmission.interval: must be a number of seconds");
  EXPECT_EQ(message(R"({"interval": 0.0001})"), "x.retransmission.interval: must be in [0.001, 1e6] seconds, got 0.0001");
  EXPECT_EQ(message(R"({"acknowledged": 1})"), "x.retransmission.acknowledged: must be true or false");
  EXPECT_EQ(message(R"({"tries": 1})"), "x.retransmission: unknown key \"tries\" (count, interval, acknowledged)");
  EXPECT_EQ(message(R"([1])"), "x.retransmission: must be an object {count, interval, acknowledged}");
}

// A sender that resends one message under a policy to robot 1, which counts what arrives and
// (optionally) acknowledges the k-th copy.
class Sender : public Agent {
 public:
  RetransmissionPolicy policy;
  int acked_after = -1;  // copies robot 1 must receive before it acknowledges (-1: never)
  Retransmitter tx;
  bool acked = false;
  std::vector<int> attempts;
  void start(Runtime& rt) override {
    if (rt.self() != 0) return;
    tx.start(
        rt, policy,
        [this, &rt](int attempt) {
          attempts.push_back(attempt);
          rt.send(1, Bytes{1});
        },
        [this] { return acked; });
  }
  void on_message(RobotId, std::span<const std::uint8_t>) override {}
};
class Receiver : public Agent {
 public:
  Runtime* rt = nullptr;
  int ack_at = -1;
  std::vector<Time> times;
  Sender* sender = nullptr;
  void start(Runtime& r) override { rt = &r; }
  void on_message(RobotId, std::span<const std::uint8_t>) override {
    times.push_back(rt->now());
    if (static_cast<int>(times.size()) == ack_at) sender->acked = true;  // the acknowledgement, modelled out of band
  }
};

TEST(Retransmitter, SendsOncePlusCountCopiesIntervalApartWhenUnacknowledged) {
  Simulator sim(SimulatorOptions{});
  auto& s = sim.emplace_agent<Sender>();
  auto& r = sim.emplace_agent<Receiver>();
  s.policy = {4, 0.01, false};
  r.sender = &s;
  r.ack_at = 1;  // ignored: the policy is not acknowledged
  sim.run();
  EXPECT_EQ(s.attempts, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(s.tx.retransmissions(), 4U);
  ASSERT_EQ(r.times.size(), 5U);
  for (std::size_t i = 1; i < r.times.size(); ++i) EXPECT_EQ(r.times[i] - r.times[i - 1], milliseconds(10));
}

TEST(Retransmitter, AcknowledgedStopsAtTheAcknowledgement) {
  Simulator sim(SimulatorOptions{});
  auto& s = sim.emplace_agent<Sender>();
  auto& r = sim.emplace_agent<Receiver>();
  s.policy = {10, 0.01, true};
  r.sender = &s;
  r.ack_at = 3;
  sim.run();
  EXPECT_EQ(r.times.size(), 3U);
  EXPECT_EQ(s.tx.retransmissions(), 2U);
  EXPECT_FALSE(s.tx.active());
}

core::Problem simple() { return core::Problem(core::parse_scenario(core::transport_simple_json())); }

std::uint64_t by_type(const JudgedPlanning& r, const char* kind) { return r.stats()["by_type"][kind]["messages"].get<std::uint64_t>(); }

// Every copy is lost: each of the four robots resends its capability exactly `count` times and
// nobody is acknowledged; the base (robot 0) plans alone after the collect window and, knowing
// no robot that could acknowledge its plan, sends it once.
TEST(Retransmission, CentralResendsExactlyCountTimesOnADeadLink) {
  const core::Problem p = simple();
  CentralOptions o;
  o.retransmission = {3, 0.05, true};
  SimulatorOptions sim;
  sim.network.loss_probability = 1.0;
  const JudgedPlanning r = judged_central(p, o, sim);
  EXPECT_EQ(r.stats()["retransmissions"], 4 * 3);
  EXPECT_EQ(by_type(r, "Capability"), 4U * (1 + 3));
  EXPECT_EQ(by_type(r, "SolutionPlan"), 1U);
  EXPECT_EQ(by_type(r, "CapabilityAck"), 0U);
  EXPECT_EQ(r.stats()["retransmission"], nlohmann::json::parse(R"({"count": 3, "interval": 0.05, "acknowledged": true})"));
  for (int robot = 1; robot < 5; ++robot) EXPECT_EQ(r.nodes[static_cast<std::size_t>(robot)].retransmissions, 3U) << robot;
}

// On a lossy link every resend is one copy more than the first send: per robot, capabilities
// sent = announcements + retransmissions, exactly, and all are solved in the end.
TEST(Retransmission, CentralResendsMatchWhatWasSentUnderLoss) {
  const core::Problem p = simple();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SimulatorOptions sim;
    sim.seed = seed;
    sim.network.loss_probability = 0.4;
    const JudgedPlanning r = judged_central(p, CentralOptions{}, sim);
    std::uint64_t resends = 0;
    for (int robot = 1; robot < 5; ++robot) {
      const NodeStats& n = r.nodes[static_cast<std::size_t>(robot)];
      EXPECT_EQ(n.sent[capwire::kind_index(capwire::Kind::kCapability)], 1 + n.retransmissions) << seed << " robot " << robot;
      resends += n.retransmissions;
    }
    const NodeStats& base = r.nodes[0];
    EXPECT_EQ(base.sent[capwire::kind_index(capwire::Kind::kSolutionPlan)], base.plans + base.retransmissions) << seed;
    EXPECT_GT(resends + base.retransmissions, 0U) << seed;
    EXPECT_EQ(r.evaluation.solved, 5) << seed;
  }
}

TEST(Retransmission, UnacknowledgedCentralSendsBlindCopiesAndNoAcks) {
  const core::Problem p = simple();
  CentralOptions o;
  o.retransmission = {2, 0.05, false};
  const JudgedPlanning r = judged_central(p, o, SimulatorOptions{});
  EXPECT_EQ(by_type(r, "Capability"), 4U * 3);
  EXPECT_EQ(by_type(r, "SolutionPlan"), 3U);
  EXPECT_EQ(by_type(r, "CapabilityAck"), 0U);
  EXPECT_EQ(by_type(r, "SolutionAck"), 0U);
  EXPECT_EQ(r.evaluation.solved, 5);
}

TEST(Retransmission, ReplicatedAcknowledgedBroadcasts) {
  const core::Problem p = simple();
  ReplicatedOptions o;
  o.retransmission = {4, 0.05, true};
  // Lossless: every robot's one broadcast is acknowledged by the four others, no resend.
  const JudgedPlanning ok = judged_replicated(p, o, SimulatorOptions{});
  EXPECT_EQ(by_type(ok, "Capability"), 5U);
  EXPECT_EQ(by_type(ok, "CapabilityAck"), 20U);
  EXPECT_EQ(ok.stats()["retransmissions"], 0);
  EXPECT_TRUE(ok.agreement);
  // Dead medium: every robot resends exactly `count` times.
  SimulatorOptions dead;
  dead.network.loss_probability = 1.0;
  const JudgedPlanning lost = judged_replicated(p, o, dead);
  EXPECT_EQ(lost.stats()["retransmissions"], 5 * 4);
  EXPECT_EQ(by_type(lost, "Capability"), 5U * 5);
  // The historical default: one unacknowledged broadcast each.
  const JudgedPlanning legacy = judged_replicated(p, ReplicatedOptions{}, dead);
  EXPECT_EQ(by_type(legacy, "Capability"), 5U);
  EXPECT_EQ(legacy.stats()["retransmission"]["acknowledged"], false);
}

TEST(Retransmission, ProtocolOptionsRejectABadPolicyByPath) {
  CentralOptions c;
  c.retransmission.count = -1;
  EXPECT_EQ(c.validate(5), "retransmission.count: must be in [0, 1000], got -1");
  ReplicatedOptions r;
  r.retransmission.interval = 0.0;
  EXPECT_EQ(r.validate(), "retransmission.interval: must be in [0.001, 1e6] seconds, got 0.0");
}

}  // namespace
}  // namespace asymtre::distributed
