#include "asymtre/distributed/asymtre_d.hpp"
#include "tests/distributed/judged_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "tests/centralized/random_scenario.hpp"
#include "tests/core/fixtures.hpp"
#include "tests/distributed/runtime_fixture.hpp"

namespace asymtre::distributed {
namespace {

using core::RobotIdx;

// A peer that sends scripted messages at given times and records what it receives, so one real
// agent can be driven through each protocol step in isolation.
class ScriptedPeer final : public Agent {
 public:
  struct Step {
    Time at;
    wire::Message message;
    std::optional<RobotId> to;  // nullopt = broadcast
  };
  struct Received {
    Time at;
    RobotId from;
    wire::Message message;
  };
  explicit ScriptedPeer(std::vector<Step> script) : script_(std::move(script)) {}
  void start(Runtime& rt) override {
    rt_ = &rt;
    self_ = rt.self();
    for (const Step& s : script_)
      rt.schedule(s.at, [this, s] {
        if (s.to) rt_->send(*s.to, wire::encode(s.message));
        else rt_->broadcast(wire::encode(s.message));
      });
  }
  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const auto r = wire::decode(bytes);
    ASSERT_NE(wire::message_if(r), nullptr);
    inbox.push_back({rt_->now(), from, *wire::message_if(r)});
  }
  // Messages of type M this peer received; for replies, confirmations and cancellations only
  // those addressed to it (the protocol broadcasts them all).
  template <class M>
  std::vector<std::pair<Time, M>> got() const {
    std::vector<std::pair<Time, M>> out;
    for (const auto& r : inbox)
      if (const M* m = std::get_if<M>(&r.message)) {
        if constexpr (requires { m->to; })
          if (m->to != self_) continue;
        out.emplace_back(r.at, *m);
      }
    return out;
  }
  std::vector<Received> inbox;

 private:
  std::vector<Step> script_;
  Runtime* rt_ = nullptr;
  RobotId self_ = -1;
};

class ProtocolStep : public ::testing::Test {
 protected:
  // Team: the listed types, robot i is "r<i>".
  void team(std::initializer_list<const char*> types, int k = 2) {
    auto b = core::testing::transport_builder();
    core::Parameters p;
    p.max_to_help = k;
    p.coalition_penalty = 0.05;
    b.parameters(p);
    int i = 0;
    for (const char* t : types) b.robot("r" + std::to_string(i++), t);
    problem_ = std::make_unique<core::Problem>(b.build());
    sim_ = std::make_unique<Simulator>(SimulatorOptions{});
  }
  wire::Item item(const char* info, const char* sent) const {
    const core::Scenario& s = problem_->scenario();
    return {static_cast<std::uint32_t>(s.find_information(info)), static_cast<std::uint32_t>(s.find_information(sent)),
            static_cast<std::uint32_t>(s.find_schema("CS1"))};
  }
  AsymtreDAgent& real(AsymtreDOptions o = {}) {
    stats_.emplace_back();
    return sim_->emplace_agent<AsymtreDAgent>(knowledge_of(*problem_, sim_->size()), o, 0, stats_.back());
  }
  ScriptedPeer& peer(std::vector<ScriptedPeer::Step> script = {}) {
    stats_.emplace_back();
    return sim_->emplace_agent<ScriptedPeer>(std::move(script));
  }
  static double at_s(Time t) { return to_seconds(t); }

  std::unique_ptr<core::Problem> problem_;
  std::unique_ptr<Simulator> sim_;
  std::deque<AgentStats> stats_;
};

TEST_F(ProtocolStep, NoReplyRepeatsRequestsEveryTThenFailsAtTheWindow) {
  team({"II", "IV"});
  AsymtreDOptions o;
  o.simple_requests = false;
  AsymtreDAgent& ii = real(o);
  ScriptedPeer& silent = peer();
  sim_->run();
  const auto reqs = silent.got<wire::ComplexRequest>();
  // Requests at 0, 0.75, ..., 9.0; the 13th round's ranking at 9.75 s is the last that fits
  // the 10 s window, so the robot reports failure then.
  ASSERT_EQ(reqs.size(), 13u);
  for (std::size_t i = 1; i < reqs.size(); ++i) EXPECT_EQ(reqs[i].first - reqs[i - 1].first, seconds(0.75));
  EXPECT_EQ(reqs[0].second.request_id + 12, reqs.back().second.request_id);  // a new round each time
  EXPECT_TRUE(ii.failed());
  EXPECT_EQ(ii.own(), -1);
  ASSERT_TRUE(stats_[0].failed_at);
  EXPECT_DOUBLE_EQ(*stats_[0].failed_at, 9.75);
}

TEST_F(ProtocolStep, LostReplyIsCoveredByTheRepeatedRequest) {
  team({"II", "IV"});
  AsymtreDOptions o;
  o.simple_requests = false;
  AsymtreDAgent& ii = real(o);
  // The helper's reply to round 1 never comes (lost); it answers round 2.
  ScriptedPeer& helper = peer({{seconds(0.76), wire::ComplexReply{1, 0, 2, 0, 0.3F}, 0}});
  sim_->run();
  EXPECT_EQ(ii.own(), 0);
  EXPECT_EQ(ii.providers(), std::vector<RobotIdx>{1});
  ASSERT_TRUE(stats_[0].solved_at);
  EXPECT_DOUBLE_EQ(*stats_[0].solved_at, 1.5);  // ranked at the end of round 2
  const auto conf = helper.got<wire::Confirmation>();
  ASSERT_EQ(conf.size(), 1u);
  EXPECT_EQ(conf[0].second.to, 1);
  EXPECT_EQ(conf[0].second.request_id, 2u);
}

TEST_F(ProtocolStep, ReplyToAnOldRoundIsIgnored) {
  team({"II", "IV"});
  AsymtreDOptions o;
  o.simple_requests = false;
  AsymtreDAgent& ii = real(o);
  peer({{seconds(0.76), wire::ComplexReply{1, 0, 1, 0, 0.3F}, 0}});  // round 1 is over at 0.75 s
  sim_->run();
  EXPECT_TRUE(ii.failed());
}

TEST_F(ProtocolStep, LostConfirmationHelperWithdrawsAfterConfirmationTimeout) {
  team({"II", "IV", "II"}, 1);
  ScriptedPeer& req = peer({{0, wire::ComplexRequest{0, 7, {item("F1", "F2")}}, std::nullopt}});
  AsymtreDAgent& iv = real();
  // A second requester asks while the only slot (k = 1) is held, and again after the release.
  ScriptedPeer& other = peer({{seconds(1.0), wire::ComplexRequest{2, 1, {item("F1", "F2")}}, std::nullopt},
                              {seconds(4.5), wire::ComplexRequest{2, 2, {item("F1", "F2")}}, std::nullopt}});
  sim_->run();
  const auto replies = req.got<wire::ComplexReply>();
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_NEAR(replies[0].second.utility, 2 * (0.35 - 1.0 / 3.0) + 0.45 - 1.0 / 6.0, 1e-6);
  const auto cancel = req.got<wire::Cancellation>();
  ASSERT_EQ(cancel.size(), 1u);
  // The hold started when the request arrived (just before the reply went out) and ran out
  // exactly 4 s later.
  EXPECT_GE(cancel[0].first - replies[0].first, seconds(4.0) - milliseconds(1));
  EXPECT_LE(cancel[0].first - replies[0].first, seconds(4.0));
  const auto other_replies = other.got<wire::ComplexReply>();
  ASSERT_EQ(other_replies.size(), 1u);  // none while held, one after the release
  EXPECT_EQ(other_replies[0].second.request_id, 2u);
  EXPECT_FALSE(iv.serves(0));
}

TEST_F(ProtocolStep, ConfirmationToAnotherRobotReleasesAtOnce) {
  team({"II", "IV", "II", "IV"}, 1);
  ScriptedPeer& req = peer(
      {{0, wire::ComplexRequest{0, 7, {item("F1", "F2")}}, std::nullopt}, {seconds(0.5), wire::Confirmation{0, 3, 7, 0}, std::nullopt}});
  AsymtreDAgent& iv = real();
  ScriptedPeer& other = peer({{seconds(0.6), wire::ComplexRequest{2, 1, {item("F1", "F2")}}, std::nullopt}});
  peer();  // r3, the confirmed one (scripted, silent)
  sim_->run();
  EXPECT_EQ(req.got<wire::Cancellation>().size(), 0u);    // released silently, no withdrawal
  ASSERT_EQ(other.got<wire::ComplexReply>().size(), 1u);  // the slot was free again at 0.6 s
  // r2 never confirmed: after 4 s r1 withdraws its offer to r2.
  ASSERT_EQ(other.got<wire::Cancellation>().size(), 1u);
  EXPECT_FALSE(iv.serves(0));
  EXPECT_FALSE(iv.serves(2));
}

TEST_F(ProtocolStep, ConfirmedHelperCommits) {
  team({"II", "IV"}, 1);
  ScriptedPeer& req = peer(
      {{0, wire::ComplexRequest{0, 7, {item("F1", "F2")}}, std::nullopt}, {seconds(0.5), wire::Confirmation{0, 1, 7, 0}, std::nullopt}});
  AsymtreDAgent& iv = real();
  sim_->run();
  EXPECT_TRUE(iv.serves(0));
  EXPECT_EQ(req.got<wire::Cancellation>().size(), 0u);
}

TEST_F(ProtocolStep, MaxToHelpRespectedUnderConcurrentRequests) {
  team({"IV", "II", "II", "II"}, 2);
  AsymtreDAgent& iv = real();
  std::vector<ScriptedPeer*> reqs;
  for (std::uint32_t r = 1; r <= 3; ++r)
    reqs.push_back(&peer({{0, wire::ComplexRequest{static_cast<RobotId>(r), 1, {item("F1", "F2")}}, std::nullopt},
                          {seconds(0.75), wire::Confirmation{static_cast<RobotId>(r), 0, 1, 0}, std::nullopt}}));
  sim_->run();
  // First come first served: r1 and r2's requests reach IV first and take both slots.
  EXPECT_EQ(reqs[0]->got<wire::ComplexReply>().size(), 1u);
  EXPECT_EQ(reqs[1]->got<wire::ComplexReply>().size(), 1u);
  EXPECT_EQ(reqs[2]->got<wire::ComplexReply>().size(), 0u);
  EXPECT_TRUE(iv.serves(1));
  EXPECT_TRUE(iv.serves(2));
  EXPECT_FALSE(iv.serves(3));                                // its unsolicited confirmation is refused ...
  EXPECT_EQ(reqs[2]->got<wire::Cancellation>().size(), 1u);  // ... with a cancellation
}

TEST_F(ProtocolStep, EqualUtilitiesGoFirstComeFirstServed) {
  for (int first : {1, 2}) {
    team({"II", "IV", "IV"});
    AsymtreDOptions o;
    o.simple_requests = false;
    AsymtreDAgent& ii = real(o);
    const int second = 3 - first;
    const Time t_first = milliseconds(10), t_second = milliseconds(20);
    peer({{first == 1 ? t_first : t_second, wire::ComplexReply{1, 0, 1, 0, 0.3F}, 0}});
    peer({{first == 2 ? t_first : t_second, wire::ComplexReply{2, 0, 1, 0, 0.3F}, 0}});
    sim_->run();
    ASSERT_EQ(ii.own(), 0);
    EXPECT_EQ(ii.providers(), std::vector<RobotIdx>{first}) << "second " << second;
  }
}

TEST_F(ProtocolStep, HigherUtilityWinsOverEarlierReply) {
  team({"II", "IV", "IV"});
  AsymtreDOptions o;
  o.simple_requests = false;
  AsymtreDAgent& ii = real(o);
  peer({{milliseconds(10), wire::ComplexReply{1, 0, 1, 0, 0.2F}, 0}});
  ScriptedPeer& best = peer({{milliseconds(20), wire::ComplexReply{2, 0, 1, 0, 0.3F}, 0}});
  sim_->run();
  EXPECT_EQ(ii.providers(), std::vector<RobotIdx>{2});
  EXPECT_EQ(best.got<wire::Confirmation>().size(), 1u);
}

TEST_F(ProtocolStep, SimpleRequestsCountHelpersAndDelayComplexRequests) {
  team({"II", "IV", "IV", "IV"});
  real();  // simple requests on
  std::vector<ScriptedPeer*> helpers;
  for (RobotId h = 1; h <= 3; ++h)
    helpers.push_back(&peer(h <= 2 ? std::vector<ScriptedPeer::Step>{{milliseconds(5), wire::SimpleReply{h, 0, 1, 0}, 0}}
                                   : std::vector<ScriptedPeer::Step>{}));
  sim_->run();
  const auto simple = helpers[2]->got<wire::SimpleRequest>();
  const auto complex = helpers[2]->got<wire::ComplexRequest>();
  ASSERT_GE(simple.size(), 1u);
  ASSERT_GE(complex.size(), 1u);
  // pn = 2 replies: complex requests go out t + 2 * 0.25 s after the simple ones.
  EXPECT_EQ(complex[0].first - simple[0].first, seconds(0.75) + 2 * seconds(0.25));
}

TEST_F(ProtocolStep, SelfSufficientRobotAsksNothing) {
  team({"IV", "II"});
  AsymtreDAgent& iv = real();
  ScriptedPeer& listener = peer();
  sim_->run();
  EXPECT_TRUE(listener.inbox.empty());
  EXPECT_EQ(iv.own(), problem_->best_local(0));
}

TEST_F(ProtocolStep, MalformedBytesAreIgnored) {
  team({"IV", "II"});
  AsymtreDAgent& iv = real();
  class Garbage final : public Agent {
   public:
    void start(Runtime& rt) override {
      rt.broadcast({wire::kWireVersion, 0x02, 0xff});
      rt.broadcast({});
      rt.broadcast({0x09, 0x09});
    }
    void on_message(RobotId, std::span<const std::uint8_t>) override {}
  };
  stats_.emplace_back();
  sim_->emplace_agent<Garbage>();
  sim_->run();
  EXPECT_EQ(stats_[0].received, 3u);
  EXPECT_EQ(iv.own(), problem_->best_local(0));
}

// ---- the whole team -----------------------------------------------------------------------------

core::Problem simple_case(int k) {
  core::Scenario s = core::parse_scenario(core::transport_simple_json());
  s.parameters.max_to_help = k;
  return core::Problem(std::move(s));
}

std::vector<std::vector<RobotIdx>> all_orders() {
  std::vector<RobotIdx> o{0, 1, 2, 3, 4};
  std::vector<std::vector<RobotIdx>> out;
  do out.push_back(o);
  while (std::next_permutation(o.begin(), o.end()));
  return out;
}

// Providers per robot, e.g. "r2<r5 r3<r5 r4<r1" (failed: "r2:x").
std::string structure(const core::Problem& p, const core::TeamSolution& t) {
  std::string out;
  for (std::size_t r = 0; r < t.robots.size(); ++r) {
    const auto& a = t.robots[r];
    const std::string& id = p.scenario().team[r].id;
    if (!a) {
      out += (out.empty() ? "" : " ") + id + ":x";
      continue;
    }
    if (a->receive.empty()) continue;
    out += (out.empty() ? "" : " ") + id + "<";
    for (const auto& rc : a->receive) out += p.scenario().team[static_cast<std::size_t>(rc.from)].id;
  }
  return out;
}

TEST(SimpleCase, DefaultOrderFormsFig3Left) {
  const core::Problem p = simple_case(2);
  const JudgedNegotiation r = judged_asymtre_d(p, {}, SimulatorOptions{});
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_EQ(structure(p, r.solution), "r2<r5 r3<r5 r4<r1");
  EXPECT_NEAR(r.evaluation.quality, 1.06, 1e-12);
}

struct Tally {
  int success = 0;
  std::map<std::string, int> structures;
  std::vector<double> quality;
};

Tally run_orders(const core::Problem& p, Time jitter, std::size_t from = 0, std::size_t to = 120) {
  Tally t;
  const auto orders = all_orders();
  for (std::size_t i = from; i < to; ++i) {
    SimulatorOptions so;
    so.seed = 1000 + i;
    if (jitter > 0) so.network.jitter = Jitter::uniform(jitter);
    const JudgedNegotiation r = judged_asymtre_d(p, {}, so, StartOrder{orders[i], 0.1});
    EXPECT_TRUE(r.evaluation.valid) << r.evaluation.violations.front().message;
    t.success += r.evaluation.success ? 1 : 0;
    ++t.structures[structure(p, r.solution)];
    t.quality.push_back(r.evaluation.quality);
  }
  return t;
}

// Sec. IV.B: 120 orderings, k = 2 and k = 1. Exact counts pinned (the simulator is
// deterministic); paper/asymtre_d.md explains them beside the paper's 100 % and 50 %.
TEST(SimpleCase, AllOrdersKTwoAlwaysSucceedsAndShowsBothFig3Coalitions) {
  Tally t = run_orders(simple_case(2), milliseconds(2));
  EXPECT_EQ(t.success, 120);
  EXPECT_GT(t.structures["r2<r5 r3<r5 r4<r1"], 0);                                      // Fig. 3 left
  EXPECT_GT(t.structures["r2<r4 r3<r5 r4<r1"] + t.structures["r2<r5 r3<r4 r4<r1"], 0);  // Fig. 3 right
}

TEST(SimpleCase, AllOrdersKOne) {
  const Tally jittered = run_orders(simple_case(1), milliseconds(2));
  EXPECT_EQ(jittered.success, 99);
  // Every failure is the paper's: the capable robots were all engaged helping others.
  for (const auto& [s, count] : jittered.structures) {
    if (s.find(":x") != std::string::npos) {
      EXPECT_NE(s.find("r4<r5"), std::string::npos) << s;
    }
  }
  const Tally exact = run_orders(simple_case(1), 0);
  EXPECT_EQ(exact.success, 120);
}

TEST(Determinism, SameSeedSameTraceDifferentSeedDifferentTrace) {
  const core::Problem p = simple_case(1);
  auto trace_of = [&](std::uint64_t seed) {
    SimulatorOptions so;
    so.seed = seed;
    so.network.jitter = Jitter::uniform(milliseconds(2));
    so.network.loss_probability = 0.1;
    TraceSink sink;
    judged_asymtre_d(p, {}, so, StartOrder{{3, 1, 0, 4, 2}, 0.1}, &sink);
    return sink.lines;
  };
  EXPECT_EQ(trace_of(5), trace_of(5));
  EXPECT_NE(trace_of(5), trace_of(6));
}

TEST(Determinism, AllOrdersSameOnOneOrTwoThreads) {
  const core::Problem p = simple_case(1);
  const Tally one = run_orders(p, milliseconds(2));
  Tally a, b;
  std::thread ta([&] { a = run_orders(p, milliseconds(2), 0, 60); });
  std::thread tb([&] { b = run_orders(p, milliseconds(2), 60, 120); });
  ta.join();
  tb.join();
  std::vector<double> two = a.quality;
  two.insert(two.end(), b.quality.begin(), b.quality.end());
  EXPECT_EQ(one.quality, two);
  EXPECT_EQ(one.success, a.success + b.success);
}

TEST(Results, StatsCountMessagesByPaperTag) {
  const core::Problem p = simple_case(2);
  const JudgedNegotiation r = judged_asymtre_d(p, {}, SimulatorOptions{});
  const nlohmann::json s = r.stats();
  std::uint64_t sum = 0;
  for (const char* tag : {"F1", "F2", "H1", "H2", "C", "A"}) sum += s["by_type"][tag]["messages"].get<std::uint64_t>();
  EXPECT_EQ(sum, s["messages"].get<std::uint64_t>());
  EXPECT_EQ(s["messages"].get<std::uint64_t>(), r.network.messages_sent);
  EXPECT_EQ(s["bytes"].get<std::uint64_t>(), r.network.bytes_sent);
  EXPECT_EQ(s["by_type"]["F1"]["messages"].get<int>(), 3);  // the three robots that need help
  EXPECT_GT(r.operations, 0u);
}

TEST(Results, RobotDeadAtTheEndFailsWithItsReceivers) {
  const core::Problem p = simple_case(2);
  SimulatorOptions so;
  so.network.outages = {{4, seconds(20.0), std::nullopt}};  // IV dies after the negotiation
  const JudgedNegotiation r = judged_asymtre_d(p, {}, so);
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_FALSE(r.evaluation.success);
  EXPECT_EQ(r.evaluation.solved, 2);  // r1 and r4; the IIs relied on r5
  EXPECT_EQ(r.believed_solved.size(), 4u);
}

TEST(Results, BadOptionsAreRejected) {
  const core::Problem p = simple_case(2);
  AsymtreDOptions o;
  o.pn_wait = -1;
  EXPECT_THROW(judged_asymtre_d(p, o, SimulatorOptions{}), std::invalid_argument);
  EXPECT_THROW(judged_asymtre_d(p, {}, SimulatorOptions{}, StartOrder{{0, 1, 2}, 0.1}), std::invalid_argument);
  EXPECT_THROW(judged_asymtre_d(p, {}, SimulatorOptions{}, StartOrder{{0, 1, 2, 3, 3}, 0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace asymtre::distributed

namespace asymtre::distributed {
namespace {

// Whatever the scenario — random type libraries, k, coalition caps, penalties — and whatever the
// network does, the assembled solution satisfies every constraint of the model.
TEST(RandomScenarios, SolutionsAlwaysPassTheValidator) {
  int success = 0, capped = 0;
  for (std::uint64_t seed = 1; seed <= 150; ++seed) {
    core::Scenario s = centralized::testing::random_scenario(seed);
    core::Rng rng(core::derive_seed(seed, {77}));
    s.parameters.max_to_help = static_cast<int>(rng.below(4));
    const int caps[] = {0, 2, 3};
    if (const int c = caps[rng.below(3)]; c > 0) {
      s.parameters.max_coalition_size = c;
      ++capped;
    }
    const core::Problem p(s);
    SimulatorOptions so;
    so.seed = seed;
    so.network.jitter = Jitter::uniform(milliseconds(2));
    if (seed % 3 == 0) so.network.loss_probability = 0.1;
    AsymtreDOptions o;
    o.simple_requests = seed % 2 == 0;
    const JudgedNegotiation r = judged_asymtre_d(p, o, so);
    ASSERT_TRUE(r.evaluation.valid) << "seed " << seed << ": " << r.evaluation.violations.front().kind << " "
                                    << r.evaluation.violations.front().message;
    success += r.evaluation.success ? 1 : 0;
  }
  EXPECT_GT(capped, 0);
  EXPECT_GT(success, 0);
}

}  // namespace
}  // namespace asymtre::distributed

namespace asymtre::distributed {
namespace {

// The paper: robots that report failure "can wait until other robots are finished with their
// current activity, and try again": with k = 1 every robot is eventually served.
TEST(SequentialHelp, FailedRobotsAreServedAfterAHelperIsReleased) {
  const core::Problem p = simple_case(1);
  const auto orders = all_orders();
  int failed_first = 0, served_later = 0;
  for (std::size_t i = 0; i < orders.size(); ++i) {
    SimulatorOptions so;
    so.seed = 1000 + i;
    so.network.jitter = Jitter::uniform(milliseconds(2));
    AsymtreDOptions o;
    o.sequential_help = true;
    o.execution_time = 30.0;
    const JudgedNegotiation r = judged_asymtre_d(p, o, so, StartOrder{orders[i], 0.1});
    ASSERT_TRUE(r.sequential);
    ASSERT_TRUE(r.evaluation.valid);
    EXPECT_TRUE(r.sequential->all_valid);
    EXPECT_TRUE(r.sequential->all_served) << "order " << i;
    if (!r.evaluation.success) {
      ++failed_first;
      ASSERT_EQ(r.sequential->solved_later.size(), 1u);
      EXPECT_GT(r.sequential->solved_later[0].second, 30.0);  // after the first release
      EXPECT_LT(r.sequential->solved_later[0].second, 40.0);
      ++served_later;
    }
  }
  EXPECT_EQ(failed_first, 21);  // the same 21 orders that fail without sequential help
  EXPECT_EQ(served_later, 21);
}

}  // namespace
}  // namespace asymtre::distributed

namespace asymtre::distributed {
namespace {

// ---- actors and their beliefs -------------------------------------------------------------------

// Sequential help: a receiver released and confirmed again (or confirmed again in a new round
// after a lost release) gets a full execution time from the new confirmation; the timer of the
// first help must not cut it off.
TEST_F(ProtocolStep, SequentialHelpTimerRestartsWhenTheReceiverIsConfirmedAgain) {
  for (const bool released : {true, false}) {
    team({"IV", "II"}, 1);
    AsymtreDOptions o;
    o.sequential_help = true;
    o.execution_time = 30.0;
    AsymtreDAgent& iv = real(o);
    std::vector<ScriptedPeer::Step> script{{0, wire::ComplexRequest{1, 1, {item("F1", "F2")}}, std::nullopt},
                                           {seconds(0.5), wire::Confirmation{1, 0, 1, 0}, std::nullopt},
                                           {seconds(6.0), wire::ComplexRequest{1, 2, {item("F1", "F2")}}, std::nullopt},
                                           {seconds(6.5), wire::Confirmation{1, 0, 2, 0}, std::nullopt}};
    if (released) script.push_back({seconds(5.0), wire::Cancellation{1, 0, 1, 0}, std::nullopt});
    ScriptedPeer& ii = peer(std::move(script));
    sim_->run(RunLimits{seconds(35.0), UINT64_MAX, {}});
    EXPECT_TRUE(iv.serves(1)) << "released " << released;  // the first help's end (30.5 s) is gone
    EXPECT_TRUE(ii.got<wire::HelpEnded>().empty()) << "released " << released;
    sim_->run();
    const auto ended = ii.got<wire::HelpEnded>();
    ASSERT_EQ(ended.size(), 1u) << "released " << released;
    EXPECT_GE(ended[0].first, seconds(36.5));
    EXPECT_LT(ended[0].first, seconds(36.6));
    EXPECT_EQ(ended[0].second.request_id, 2u);
    EXPECT_FALSE(iv.serves(1));
    EXPECT_EQ(stats_[0].sent[static_cast<std::size_t>(wire::MessageKind::kHelpEnded) - 1], 1u);
  }
}

TEST_F(ProtocolStep, BeliefNamesTheItemsConfirmedNotTheirPositions) {
  team({"II", "IV"}, 1);
  const core::ReceivedItem f1_as_f2{problem_->scenario().find_information("F1"), problem_->scenario().find_information("F2"),
                                    problem_->scenario().find_schema("CS1")};
  // Position 1 of the request is the one confirmed: the belief holds that item, not "1".
  peer({{0, wire::ComplexRequest{0, 7, {item("F2", "F1"), item("F1", "F2")}}, std::nullopt},
        {seconds(0.5), wire::Confirmation{0, 1, 7, 1}, std::nullopt}});
  AsymtreDAgent& iv = real();
  sim_->run();
  const Belief b = iv.belief();
  ASSERT_TRUE(b.own);
  EXPECT_EQ(*b.own, core::make_assignment(*problem_, 1, problem_->best_local(1), {}));
  EXPECT_EQ(b.provides, (std::vector<Provision>{{0, f1_as_f2}}));
}

// A robot without a solution of its own still provides what it derives locally (DESIGN §2).
TEST(Beliefs, FailedRobotStillListsWhatItProvides) {
  auto b = core::testing::transport_builder();
  b.type("L", {"laser", "comm"}, {"PS1", "CS1"});  // no MS1: it can never solve the task
  const core::Problem p(b.robot("l", "L").robot("c", "III").build());
  const JudgedNegotiation r = judged_asymtre_d(p, {}, SimulatorOptions{});
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_EQ(r.evaluation.solved, 1);
  ASSERT_TRUE(r.solution.robots[1]);
  EXPECT_EQ(r.solution.robots[1]->receive.at(0).from, 0);
  EXPECT_EQ(r.believed_solved, std::vector<int>{1});
  EXPECT_EQ(r.belief_mismatch, 0);
}

// The team placed on a simulator by hand, every agent built from knowledge_of() alone.
struct Actors {
  std::deque<AgentStats> stats;
  std::unique_ptr<Simulator> sim;
  std::vector<AsymtreDAgent*> agents;
  std::vector<std::optional<Belief>> beliefs() const {
    std::vector<std::optional<Belief>> out;
    for (const AsymtreDAgent* a : agents) out.push_back(sim->alive(a->self()) ? std::optional(a->belief()) : std::nullopt);
    return out;
  }
};

std::unique_ptr<Actors> run_actors(const core::Problem& p, const SimulatorOptions& so, const StartOrder& order) {
  auto out = std::make_unique<Actors>();
  out->sim = std::make_unique<Simulator>(so);
  std::vector<Time> delay(static_cast<std::size_t>(p.size()), 0);
  for (std::size_t i = 0; i < order.order.size(); ++i)
    delay[static_cast<std::size_t>(order.order[i])] = static_cast<Time>(i) * seconds(order.start_gap);
  for (int r = 0; r < p.size(); ++r) {
    const RobotKnowledge k = knowledge_of(p, r);
    out->stats.emplace_back();
    out->agents.push_back(
        &out->sim->emplace_agent<AsymtreDAgent>(k, AsymtreDOptions{}, delay[static_cast<std::size_t>(r)], out->stats.back()));
  }
  out->sim->run();
  out->sim->stop();
  return out;
}

TEST(Beliefs, AgentsBuiltFromKnowledgeAloneGiveRunAsymtreDsResult) {
  const core::Problem p = simple_case(2);
  const auto orders = all_orders();
  for (std::size_t i = 0; i < orders.size(); i += 7) {
    for (const double loss : {0.0, 0.3}) {
      SimulatorOptions so;
      so.seed = 1000 + i;
      so.network.jitter = Jitter::uniform(milliseconds(2));
      so.network.loss_probability = loss;
      const StartOrder order{orders[i], 0.1};
      const auto actors = run_actors(p, so, order);
      const JudgedNegotiation r = judged_asymtre_d(p, {}, so, order);
      const std::vector<std::optional<Belief>> beliefs = actors->beliefs();
      const compare::TeamAssembly a = compare::assemble_team(p, beliefs);
      EXPECT_EQ(a.solution, r.solution) << "order " << i << " loss " << loss;
      EXPECT_EQ(a.mismatched, r.mismatched);
      EXPECT_EQ(a.believed_solved, r.believed_solved);
      for (int k = 0; k < p.size(); ++k) {
        const auto& b = beliefs[static_cast<std::size_t>(k)];
        ASSERT_TRUE(b);
        EXPECT_EQ(b->solved(), actors->agents[static_cast<std::size_t>(k)]->own() >= 0);
      }
    }
  }
}

TEST(Beliefs, NoMismatchWithoutFaults) {
  for (int k : {1, 2}) {
    const core::Problem p = simple_case(k);
    const auto orders = all_orders();
    for (std::size_t i = 0; i < orders.size(); ++i) {
      SimulatorOptions so;
      so.seed = 1000 + i;
      so.network.jitter = Jitter::uniform(milliseconds(2));
      const JudgedNegotiation r = judged_asymtre_d(p, {}, so, StartOrder{orders[i], 0.1});
      EXPECT_EQ(r.belief_mismatch, 0) << "k " << k << " order " << i;
      EXPECT_EQ(static_cast<int>(r.believed_solved.size()), r.evaluation.solved);
      // The protocol's figures carry no judgement: that is the boundary's.
      const nlohmann::json s = r.stats();
      EXPECT_FALSE(s.contains("belief_mismatch"));
      EXPECT_FALSE(s.contains("mismatched"));
    }
  }
}

// Lost confirmations and cancellations leave robots believing in help that never comes; the
// assembly fails them (belief_mismatch) and what it returns still passes the validator.
TEST(Beliefs, LossMakesMismatchesAndAssembledSolutionsStayValid) {
  const core::Problem p = simple_case(2);
  const auto orders = all_orders();
  int with_mismatch = 0, success = 0, mismatched_robots = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SimulatorOptions so;
    so.seed = seed;
    so.network.jitter = Jitter::uniform(milliseconds(2));
    so.network.loss_probability = 0.3;
    const JudgedNegotiation r = judged_asymtre_d(p, {}, so, StartOrder{orders[(seed * 37) % orders.size()], 0.1});
    ASSERT_TRUE(r.evaluation.valid) << "seed " << seed << ": " << r.evaluation.violations.front().message;
    EXPECT_EQ(r.belief_mismatch, static_cast<int>(r.mismatched.size()));
    for (int m : r.mismatched) {
      EXPECT_TRUE(r.beliefs[static_cast<std::size_t>(m)] && r.beliefs[static_cast<std::size_t>(m)]->solved());
      EXPECT_FALSE(r.solution.robots[static_cast<std::size_t>(m)]);
      EXPECT_NE(std::find(r.believed_solved.begin(), r.believed_solved.end(), m), r.believed_solved.end());
    }
    with_mismatch += r.belief_mismatch > 0 ? 1 : 0;
    mismatched_robots += r.belief_mismatch;
    success += r.evaluation.success ? 1 : 0;
  }
  std::printf("loss 0.3, 40 seeds: %d with mismatch (%d robots), %d successful\n", with_mismatch, mismatched_robots, success);
  EXPECT_GT(with_mismatch, 0);
}

}  // namespace
}  // namespace asymtre::distributed

// ---- at scale (paper/asymtre_d.md "At scale") and serving while negotiating ---------------------

namespace asymtre::distributed {
namespace {

// Copies of the simple team, everyone starting at once, no jitter: on the shared medium every
// helper hears the complex requests in the same order, so with the paper's first come first
// served each round all helpers hold their k offers for the same first requesters and about k
// robots per type are served per round. The reply back-off spreads the offers.
TEST(AtScale, ReplyBackoffServesCopiesThatFirstComeFirstServedStarves) {
  const core::Problem p(core::replicate_team(core::parse_scenario(core::transport_simple_json()), 15));  // n = 75
  const JudgedNegotiation paper = judged_asymtre_d(p, AsymtreDOptions::paper(), SimulatorOptions{});
  ASSERT_TRUE(paper.evaluation.valid);
  EXPECT_LT(paper.evaluation.solved, 75);
  AsymtreDOptions o;
  o.reply_backoff = 0.2;
  const JudgedNegotiation r = judged_asymtre_d(p, o, SimulatorOptions{});
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_EQ(r.evaluation.solved, 75);
  EXPECT_EQ(r.belief_mismatch, 0);
  const JudgedNegotiation s = judged_asymtre_d(p, AsymtreDOptions::at_scale(), SimulatorOptions{});
  ASSERT_TRUE(s.evaluation.valid);
  EXPECT_EQ(s.evaluation.solved, 75);
  EXPECT_EQ(s.belief_mismatch, 0);
}

// Addressed replies: the same number of transmissions (the same airtime on the medium), but a
// reply reaches only its requester. Without jitter or loss the link streams are never drawn
// from, so the negotiation itself is the same.
TEST(AtScale, AddressedRepliesChangeDeliveriesNotDecisions) {
  const core::Problem p(core::replicate_team(core::parse_scenario(core::transport_simple_json()), 4));
  const JudgedNegotiation b = judged_asymtre_d(p, {}, SimulatorOptions{});
  AsymtreDOptions o;
  o.broadcast_replies = false;
  const JudgedNegotiation a = judged_asymtre_d(p, o, SimulatorOptions{});
  EXPECT_EQ(a.network.messages_sent, b.network.messages_sent);
  EXPECT_EQ(a.network.bytes_sent, b.network.bytes_sent);
  EXPECT_LT(a.network.deliveries, b.network.deliveries);
  EXPECT_EQ(a.solution, b.solution);
  EXPECT_EQ(a.time_to_solution, b.time_to_solution);
}

TEST(AtScale, BadOptionsAreRejected) {
  AsymtreDOptions o;
  o.reply_backoff = -1;
  EXPECT_NE(o.validate(), "");
  o.reply_backoff = 0.8;
  o.reply_timeout = 0.75;
  EXPECT_NE(o.validate().find("reply_backoff"), std::string::npos);
  o.reply_timeout.reset();  // the scenario's 0.75 s: the agent rejects it
  EXPECT_EQ(o.validate(), "");
  EXPECT_THROW(judged_asymtre_d(simple_case(2), o, SimulatorOptions{}), std::invalid_argument);
}

// Robot x (type V: laser, comm, CS2, no goal schema PS2) can only receive its goal F4 through
// CS2, which no other robot has: it can only be helped by itself. It can give both type III
// robots their F2 (its own F1, derived locally with PS1). The model allows 2/3.
core::Problem self_only_helper() {
  auto b = core::testing::transport_builder();
  b.cs("CS2", {"comm"}, {{"F4", "F4"}}, 1, 0.9)
      .type("V", {"laser", "comm"}, {"PS1", "CS1", "CS2", "MS1"})
      .robot("x", "V")
      .robot("a", "III")
      .robot("b", "III");
  return core::Problem(b.build());
}

TEST(ServeWhileNegotiating, ARobotWhoseNegotiationIsOpenServesWhatItDerivesLocally) {
  const core::Problem p = self_only_helper();
  ASSERT_FALSE(p.self_sufficient(0));
  // The paper: x serves only once it has reported failure (after its 10 s window), and by then
  // a and b have reported failure too.
  const JudgedNegotiation paper = judged_asymtre_d(p, AsymtreDOptions::paper(), SimulatorOptions{});
  ASSERT_TRUE(paper.evaluation.valid);
  EXPECT_EQ(paper.evaluation.solved, 0);
  ASSERT_TRUE(paper.robots[0].failed_at);
  EXPECT_DOUBLE_EQ(*paper.robots[0].failed_at, 9.75);

  AsymtreDOptions o;
  o.serve_while_negotiating = true;
  const JudgedNegotiation r = judged_asymtre_d(p, o, SimulatorOptions{});
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_EQ(r.evaluation.solved, 2);
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_FALSE(r.solution.robots[0]);  // x itself still fails: nobody has CS2
  for (std::size_t i : {1u, 2u}) {
    ASSERT_TRUE(r.solution.robots[i]);
    ASSERT_EQ(r.solution.robots[i]->receive.size(), 1u);
    EXPECT_EQ(r.solution.robots[i]->receive[0].from, 0);
  }
  ASSERT_TRUE(r.robots[1].solved_at);
  EXPECT_LT(*r.robots[1].solved_at, *r.robots[0].failed_at);  // served while x still negotiated
  EXPECT_EQ(structure(p, r.solution), "x:x a<x b<x");
}

// A robot that serves while it negotiates never takes help from a robot it (indirectly) helps:
// with loss, jitter, caps and random libraries every assembled solution is valid (acyclic).
TEST(ServeWhileNegotiating, HelpsGraphStaysAcyclicOnRandomScenarios) {
  int success = 0;
  for (std::uint64_t seed = 1; seed <= 80; ++seed) {
    core::Scenario s = centralized::testing::random_scenario(seed);
    core::Rng rng(core::derive_seed(seed, {78}));
    s.parameters.max_to_help = static_cast<int>(1 + rng.below(3));
    if (rng.below(3) == 0) s.parameters.max_coalition_size = 3;
    const core::Problem p(s);
    SimulatorOptions so;
    so.seed = seed;
    so.network.jitter = Jitter::uniform(milliseconds(2));
    if (seed % 3 == 0) so.network.loss_probability = 0.1;
    AsymtreDOptions o = AsymtreDOptions::at_scale();
    o.simple_requests = seed % 2 == 0;
    if (seed % 4 == 0) o.broadcast_replies = true;
    const JudgedNegotiation r = judged_asymtre_d(p, o, so);
    ASSERT_TRUE(r.evaluation.valid) << "seed " << seed << ": " << r.evaluation.violations.front().kind << " "
                                    << r.evaluation.violations.front().message;
    if (so.network.loss_probability == 0) {
      EXPECT_EQ(r.belief_mismatch, 0) << "seed " << seed;
    }
    success += r.evaluation.success ? 1 : 0;
  }
  EXPECT_GT(success, 0);
}

// The simple case is unchanged by the at-scale options in what it solves.
TEST(ServeWhileNegotiating, SimpleCaseAllOrdersStillSucceedWithKTwo) {
  const core::Problem p = simple_case(2);
  int ok = 0;
  std::uint64_t seed = 1000;
  for (const auto& order : all_orders()) {
    SimulatorOptions so;
    so.seed = seed++;
    so.network.jitter = Jitter::uniform(milliseconds(2));
    const JudgedNegotiation r = judged_asymtre_d(p, AsymtreDOptions::at_scale(), so, StartOrder{order, 0.1});
    ASSERT_TRUE(r.evaluation.valid);
    ok += r.evaluation.success ? 1 : 0;
  }
  EXPECT_EQ(ok, 120);
}

}  // namespace
}  // namespace asymtre::distributed

// ---- Execution phase and recovery ----------------------------------------------------

namespace asymtre::distributed {
namespace {

AsymtreDOptions executing() {
  AsymtreDOptions o;
  o.execution.enabled = true;  // period 0.5 s, detection 1.5 s, mission end 20 s
  return o;
}

core::Problem simple_team() {
  core::Scenario s = core::parse_scenario(core::transport_simple_json());
  return core::Problem(std::move(s));
}

TEST(Execution, OffLeavesTheNegotiationAsItWasAndOnStreamsUntilTheConfirmationEnd) {
  const core::Problem p = simple_team();
  const JudgedNegotiation off = judged_asymtre_d(p, {}, SimulatorOptions{});
  const JudgedNegotiation on = judged_asymtre_d(p, executing(), SimulatorOptions{});
  EXPECT_EQ(off.streams, 0u);
  EXPECT_EQ(structure(p, off.solution), "r2<r5 r3<r5 r4<r1");
  EXPECT_EQ(structure(p, on.solution), "r2<r5 r3<r5 r4<r1");  // the same negotiation
  EXPECT_EQ(on.time_to_solution, off.time_to_solution);
  // Three receivers, each streamed to every 0.5 s from its confirmation until 20 s, then two
  // detection timeouts more (to 23 s) with the confirmed bit, each robot once more as it is
  // confirmed: 6-7 more each.
  EXPECT_GT(on.streams, 3u * (35u + 6u));
  EXPECT_LT(on.streams, 3u * (41u + 8u));
  EXPECT_EQ(on.detections, 0u);
  EXPECT_EQ(on.renegotiations, 0u);
  EXPECT_GE(to_seconds(on.network.final_time), 22.5);
  EXPECT_LE(to_seconds(on.network.final_time), 23.0);
  EXPECT_EQ(on.belief_mismatch, 0);
  EXPECT_EQ(on.survivors_solved, 5);  // every robot confirmed
  EXPECT_EQ(on.stats()["by_type"]["S"]["messages"].get<std::uint64_t>(), on.streams);
}

// The type IV robot dies while it guides both type II robots: they hear nothing, confirm again,
// hear nothing again and re-negotiate; r4 (helped by r1) then guides them. Without the
// execution phase nobody notices (Results.RobotDeadAtTheEndFailsWithItsReceivers).
TEST(Execution, HelperDeathDuringExecutionSurvivorsAreSolvedAgain) {
  const core::Problem p = simple_team();
  SimulatorOptions so;
  so.network.outages = {{4, seconds(3.0), std::nullopt}};
  const JudgedNegotiation r = judged_asymtre_d(p, executing(), so);
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_EQ(structure(p, r.solution), "r2<r4 r3<r4 r4<r1 r5:x");
  EXPECT_EQ(r.survivors, 4);
  EXPECT_EQ(r.survivors_solved, 4);
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_EQ(r.detections, 4u);  // r2 and r3: silent, confirmed again, silent again
  EXPECT_EQ(r.renegotiations, 2u);
  ASSERT_TRUE(r.fault_at && r.recovery_time);
  EXPECT_EQ(*r.fault_at, 3.0);
  // Target: under 3 reply timeouts (0.75 s) after the detection timeout (two of them: the
  // second chance after confirming again).
  EXPECT_LT(*r.recovery_time, 2 * 1.5 + 3 * 0.75);
}

// r5 loses its camera: it still localises itself (laser) but can no longer see the type II
// robots, so it withdraws from both; they re-negotiate and r4 guides them. Judged on the team
// without that camera, everyone is solved.
TEST(Execution, HelperSensorFailureWithdrawsAndItsReceiversRenegotiate) {
  const core::Problem p = simple_team();
  const TeamChange loss{TeamChangeKind::kSensorLoss, 4, p.scenario().find_sensor("camera"), 3.0};
  const JudgedNegotiation r = judged_asymtre_d(p, executing(), SimulatorOptions{}, {}, loss, nullptr);
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_EQ(structure(p, r.solution), "r2<r4 r3<r4 r4<r1");
  EXPECT_EQ(r.withdrawals, 2u);
  EXPECT_EQ(r.renegotiations, 2u);
  EXPECT_EQ(r.detections, 0u);  // told, not detected
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_TRUE(r.team_changed);
  EXPECT_GT(r.maintenance_messages, 0u);
  EXPECT_GT(r.maintenance_operations, 0u);
  // Without the execution phase the withdrawal works the same (it is a cancellation).
  const JudgedNegotiation paper = judged_asymtre_d(p, {}, SimulatorOptions{}, {}, loss, nullptr);
  EXPECT_EQ(structure(p, paper.solution), "r2<r4 r3<r4 r4<r1");
}

// A robot whose own sensor fails re-negotiates for itself: r4 loses its camera, so it can no
// longer use r1's help (PS4 needs the camera); it cancels r1 and asks again with what is left.
TEST(Execution, OwnSensorFailureRenegotiatesForItself) {
  const core::Problem p = simple_team();
  const TeamChange loss{TeamChangeKind::kSensorLoss, 3, p.scenario().find_sensor("camera"), 3.0};
  const JudgedNegotiation r = judged_asymtre_d(p, executing(), SimulatorOptions{}, {}, loss, nullptr);
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_EQ(structure(p, r.solution), "r2<r5 r3<r5 r4:x");
  EXPECT_EQ(r.belief_mismatch, 0);
  // It asks again with what it has left, for one request window, then reports failure.
  ASSERT_TRUE(r.robots[3].failed_at);
  EXPECT_GT(*r.robots[3].failed_at, 3.0 + 9.0);
  EXPECT_LE(*r.robots[3].failed_at, 3.0 + 10.0);
  EXPECT_EQ(r.robots[3].sensor_failures, 1u);
}

TEST(Execution, LeaveAndJoinAreRealTeamChanges) {
  const core::Problem p = simple_team();
  // r5 leaves at 3 s: r2 and r3 are told (cancellations) and re-negotiate with r4.
  const JudgedNegotiation leave =
      judged_asymtre_d(p, executing(), SimulatorOptions{}, {}, TeamChange{TeamChangeKind::kLeave, 4, -1, 3.0}, nullptr);
  ASSERT_TRUE(leave.evaluation.valid);
  EXPECT_TRUE(leave.evaluation.success);  // judged on the team without r5
  EXPECT_EQ(structure(p, leave.solution), "r2<r4 r3<r4 r4<r1 r5:x");
  EXPECT_EQ(leave.survivors, 4);
  EXPECT_EQ(leave.belief_mismatch, 0);
  EXPECT_EQ(leave.detections, 0u);
  // r5 joins at 3 s: until then r2 and r3 take r4 (k = 2); nothing forces a change after.
  const JudgedNegotiation join =
      judged_asymtre_d(p, executing(), SimulatorOptions{}, {}, TeamChange{TeamChangeKind::kJoin, 4, -1, 3.0}, nullptr);
  ASSERT_TRUE(join.evaluation.valid);
  EXPECT_TRUE(join.evaluation.success);
  EXPECT_EQ(structure(p, join.solution), "r2<r4 r3<r4 r4<r1");
  EXPECT_GT(join.maintenance_messages, 0u);  // r5 settles alone; others see nothing to change
}

// Under 30 % loss every lost confirmation is repaired (the helper's first stream is the
// acknowledgement; a receiver that hears nothing confirms again, then re-requests): no robot
// ends believing it is solved when it is not, and the repair is exercised.
TEST(Execution, NoBeliefMismatchUnderLossAndLostConfirmationsAreRepaired) {
  const core::Problem p = simple_team();
  int success = 0, lost_confirmations = 0, paper_mismatches = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    SimulatorOptions so;
    so.seed = seed;
    so.network.loss_probability = 0.3;
    int lost = 0;
    const JudgedNegotiation r = judged_asymtre_d(p, executing(), so, {}, typed_trace([&lost](const TraceEvent& e) {
                                                   if (e.event != TraceKind::kDrop) return;
                                                   if (const auto* m = std::get_if<wire::Message>(&e.message))
                                                     if (const auto* c = std::get_if<wire::Confirmation>(m); c && c->to == e.to) ++lost;
                                                 }));
    EXPECT_TRUE(r.evaluation.valid) << "seed " << seed;
    EXPECT_EQ(r.belief_mismatch, 0) << "seed " << seed;
    success += r.evaluation.success ? 1 : 0;
    lost_confirmations += lost;
    paper_mismatches += judged_asymtre_d(p, {}, so).belief_mismatch > 0 ? 1 : 0;
  }
  EXPECT_GT(lost_confirmations, 5);
  EXPECT_GT(paper_mismatches, 0);  // the same seeds without the execution phase
  EXPECT_GE(success, 19);
}

// A helper that never streams (its confirmation was lost, or it is gone): the receiver confirms
// again after the detection timeout, then re-requests after a second one.
TEST_F(ProtocolStep, SilentHelperIsConfirmedAgainThenReRequested) {
  team({"II", "IV"});
  AsymtreDOptions o;
  o.simple_requests = false;
  o.execution.enabled = true;
  AsymtreDAgent& ii = real(o);
  ScriptedPeer& h = peer({{milliseconds(10), wire::ComplexReply{1, 0, 1, 0, 0.5F}, std::nullopt}});
  sim_->run(RunLimits{seconds(4.0), UINT64_MAX, {}});
  const auto confirmations = h.got<wire::Confirmation>();
  ASSERT_EQ(confirmations.size(), 2u);
  const Time confirmed = confirmations[0].first;
  EXPECT_NEAR(at_s(confirmations[1].first - confirmed), 1.5, 1e-3);  // the second chance
  const auto requests = h.got<wire::ComplexRequest>();
  ASSERT_EQ(requests.size(), 2u);  // the first round, then the re-request
  EXPECT_NEAR(at_s(requests[1].first - confirmed), 3.0, 1e-3);
  EXPECT_EQ(stats_[0].detections, 2u);
  EXPECT_EQ(stats_[0].renegotiations, 1u);
  EXPECT_FALSE(ii.belief().solved());
}

// Issue 22: a robot that takes two items from one helper (a "bare" tracking robot: its position
// P and the target's W, both from the scout) confirmed both; the helper serves only the first
// (the second confirmation was lost). Its streams name what it serves, so they do not count as
// heard: the receiver confirms both items again after the detection timeout and re-requests
// after a second one, instead of believing in W to the end. Streams naming both are heard.
TEST_F(ProtocolStep, AStreamThatLeavesAnItemOutIsNotHeard) {
  for (const std::uint64_t served : {std::uint64_t{0x1}, std::uint64_t{0x3}}) {
    core::Scenario sc = core::parse_scenario(core::tracking_json());
    sc.team.resize(2);
    sc.team[0].type = sc.find_type("bare");
    sc.team[1].type = sc.find_type("scout");
    sc.parameters.max_coalition_size.reset();  // streams to the receiver alone
    problem_ = std::make_unique<core::Problem>(std::move(sc));
    sim_ = std::make_unique<Simulator>(SimulatorOptions{});
    stats_.clear();
    AsymtreDOptions o;
    o.simple_requests = false;
    o.execution.enabled = true;
    AsymtreDAgent& bare = real(o);
    ASSERT_EQ(bare.wanted().size(), 2u);
    std::vector<ScriptedPeer::Step> script{{milliseconds(10), wire::ComplexReply{1, 0, 1, 0, 0.5F}, std::nullopt},
                                           {milliseconds(10), wire::ComplexReply{1, 0, 1, 1, 0.5F}, std::nullopt}};
    for (int i = 0; i < 7; ++i) script.push_back({milliseconds(800 + 500 * i), wire::Stream{1, 0, 1, served}, 0});
    ScriptedPeer& scout = peer(script);
    sim_->run(RunLimits{seconds(4.0), UINT64_MAX, {}});
    const auto confirmations = scout.got<wire::Confirmation>();
    const auto requests = scout.got<wire::ComplexRequest>();
    if (served == 0x3) {
      EXPECT_EQ(confirmations.size(), 2u);  // both items at 0.75 s, once
      EXPECT_EQ(requests.size(), 1u);
      EXPECT_EQ(stats_[0].detections, 0u);
      EXPECT_EQ(stats_[0].partial_streams, 0u);
      EXPECT_TRUE(bare.belief().solved());
      continue;
    }
    EXPECT_EQ(stats_[0].partial_streams, 6u);  // 0.8 s ... 3.3 s; the stream at 3.8 s is stale
    ASSERT_EQ(confirmations.size(), 4u);       // both at 0.75 s, both again at 2.25 s
    EXPECT_NEAR(at_s(confirmations[2].first), 2.25, 1e-3);
    ASSERT_EQ(requests.size(), 2u);  // then the re-request
    EXPECT_NEAR(at_s(requests[1].first), 3.75, 1e-3);
    EXPECT_EQ(stats_[0].detections, 2u);
    EXPECT_EQ(stats_[0].renegotiations, 1u);
    EXPECT_FALSE(bare.belief().solved());
  }
}

// A stream from a helper this robot does not rely on (it re-negotiated and that cancellation was
// lost) is answered with a cancellation, so the helper stops believing it provides.
TEST_F(ProtocolStep, StaleStreamIsAnsweredWithACancellation) {
  team({"II", "IV"});
  AsymtreDOptions o;
  o.execution.enabled = true;
  real(o);
  ScriptedPeer& h = peer({{milliseconds(10), wire::Stream{1, 0, 7}, 0}});
  sim_->run(RunLimits{seconds(0.2), UINT64_MAX, {}});
  const auto cancels = h.got<wire::Cancellation>();
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].second.request_id, 7u);
  EXPECT_EQ(stats_[0].stale_streams, 1u);
}

}  // namespace
}  // namespace asymtre::distributed

namespace asymtre::distributed {
namespace {

std::uint64_t confirmations_sent(const JudgedNegotiation& r) {
  std::uint64_t c = 0;
  for (const AgentStats& a : r.robots) c += a.sent[static_cast<std::size_t>(wire::MessageKind::kConfirmation) - 1];
  return c;
}

// The trial's retransmission policy applies to confirmations: blind (unacknowledged) copies go
// out 1 + count times; acknowledged ones stop at the provider's first stream.
TEST(Execution, ConfirmationsFollowTheRetransmissionPolicy) {
  const core::Problem p = simple_team();
  const JudgedNegotiation once = judged_asymtre_d(p, executing(), SimulatorOptions{});
  ASSERT_TRUE(once.evaluation.success);
  const std::uint64_t base = confirmations_sent(once);
  ASSERT_GT(base, 0u);
  AsymtreDOptions blind = executing();
  blind.confirmations = RetransmissionPolicy{3, 0.1, false};
  const JudgedNegotiation b = judged_asymtre_d(p, blind, SimulatorOptions{});
  EXPECT_EQ(confirmations_sent(b), 4 * base);
  EXPECT_EQ(structure(p, b.solution), structure(p, once.solution));
  EXPECT_EQ(b.belief_mismatch, 0);
  AsymtreDOptions acked = executing();
  acked.confirmations = RetransmissionPolicy{3, 0.1, true};
  const JudgedNegotiation a = judged_asymtre_d(p, acked, SimulatorOptions{});
  EXPECT_GE(confirmations_sent(a), base);
  EXPECT_LT(confirmations_sent(a), 4 * base);
  EXPECT_EQ(structure(p, a.solution), structure(p, once.solution));
  AsymtreDOptions bad = executing();
  bad.confirmations = RetransmissionPolicy{-1, 0.1, true};
  EXPECT_EQ(bad.validate(), "confirmations.count: must be in [0, 1000], got -1");
}

// --- the same agents on every runtime (runtime_fixture.hpp): protocol outcomes only ---------------

class AsymtreDOnEveryRuntime : public fixture::EveryRuntime {};
ASYMTRE_ON_EVERY_RUNTIME(AsymtreDOnEveryRuntime);

void expect_every_robot_solved(const JudgedNegotiation& r) {
  EXPECT_EQ(r.network.reason, StopReason::kQuiet);
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_EQ(r.believed_solved.size(), r.solution.robots.size());
  EXPECT_TRUE(r.waiting.empty());
}

TEST_P(AsymtreDOnEveryRuntime, SimpleCaseEveryRobotSolvedAndValidated) {
  expect_every_robot_solved(judged_asymtre_d(simple_case(2), {}, on_runtime()));
}

TEST_P(AsymtreDOnEveryRuntime, StaggeredStartOrdersEveryRobotSolved) {
  for (const std::vector<RobotIdx>& order : {std::vector<RobotIdx>{4, 3, 2, 1, 0}, std::vector<RobotIdx>{1, 3, 0, 4, 2}}) {
    SCOPED_TRACE(::testing::PrintToString(order));
    expect_every_robot_solved(judged_asymtre_d(simple_case(2), {}, on_runtime(), StartOrder{order, 0.1}));
  }
}

// The type IV robot dies while it guides both type II robots: the survivors detect it and
// re-negotiate; every survivor ends solved and believes what core finds.
TEST_P(AsymtreDOnEveryRuntime, HelperDeathDuringExecutionSurvivorsSolvedAgain) {
  SimulatorOptions so;
  so.network.outages = {{4, seconds(3.0), std::nullopt}};
  const JudgedNegotiation r = judged_asymtre_d(simple_case(2), executing(), on_runtime(so));
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_EQ(r.survivors, 4);
  EXPECT_EQ(r.survivors_solved, 4);
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_GT(r.detections, 0u);
}

TEST_P(AsymtreDOnEveryRuntime, NoBeliefMismatchUnderLoss) {
  SimulatorOptions so;
  so.seed = 7;
  so.network.loss_probability = 0.1;
  const JudgedNegotiation r = judged_asymtre_d(simple_case(2), executing(), on_runtime(so));
  EXPECT_TRUE(r.evaluation.valid);
  EXPECT_EQ(r.belief_mismatch, 0);
  EXPECT_GT(r.network.losses, 0u);
}

}  // namespace
}  // namespace asymtre::distributed
