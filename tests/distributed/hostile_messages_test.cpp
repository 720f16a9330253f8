// Issue 10 item 5: forged or inconsistent messages injected through the runtime
// (SimulatorOptions::injections -> Simulator::inject) are rejected, counted per reason at the
// robot that received them, and change none of its commitments: the run ends exactly as the
// same run without them (assembled solution, beliefs, holds, plans, re-negotiations).
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "tests/distributed/judged_run.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <memory>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::distributed {
namespace {

core::Problem simple_team() { return core::Problem(core::parse_scenario(core::transport_simple_json())); }

// transport_simple, fault free: r2 and r3 take what they need from r5, r4 from r1 (ids 0..4).
constexpr RobotId r1 = 0, r2 = 1, r3 = 2, r4 = 3, r5 = 4;

std::uint64_t rejected_at(const SimulationSummary& s, RobotId robot, Rejection why) {
  return s.robots.at(static_cast<std::size_t>(robot)).rejected[static_cast<std::size_t>(why)];
}
std::uint64_t total(const SimulationSummary& s) { return std::accumulate(s.rejected.begin(), s.rejected.end(), std::uint64_t{0}); }

// One delivery seen in a run's trace (bytes copied).
struct Seen {
  Time time;
  RobotId from, to;
  Bytes bytes;
};
struct Recorder {
  std::vector<Seen> delivered;
  TraceHook hook() {
    return [this](const TraceRecord& r) {
      if (r.kind == TraceKind::kDeliver) delivered.push_back({r.time, r.from, r.to, Bytes(r.bytes.begin(), r.bytes.end())});
    };
  }
  // The first delivery at `to` from `from` whose bytes satisfy `pred`.
  const Seen& first(RobotId from, RobotId to, const std::function<bool(std::span<const std::uint8_t>)>& pred) const {
    for (const Seen& s : delivered)
      if (s.from == from && s.to == to && pred(s.bytes)) return s;
    throw std::logic_error("no such delivery in the baseline run");
  }
};

template <class T>
bool is_wire(std::span<const std::uint8_t> b) {
  const wire::DecodeResult r = wire::decode(b);
  const wire::Message* m = wire::message_if(r);
  return m && std::holds_alternative<T>(*m);
}
template <class T>
bool is_cap(std::span<const std::uint8_t> b) {
  const capwire::DecodeResult r = capwire::decode(b);
  const capwire::Message* m = capwire::message_if(r);
  return m && std::holds_alternative<T>(*m);
}

// One hostile case: what is injected and the counter it must raise at the receiver.
struct Case {
  std::string name;
  Injection injection;
  std::optional<Rejection> expect;  // nullopt: dropped by the runtime before the robot (dead)
  bool screened;                    // rejected by the runtime: the agent never sees it
};
Case hostile(std::string name, Injection injection, Rejection expect, bool screened = false) {
  return Case{std::move(name), std::move(injection), expect, screened};
}

// The network counters a case moves: one more rejection of its reason at its addressee, or (no
// reason: it reached a dead robot) one more dead drop and no rejection at all.
void expect_counted(const SimulationSummary& base, const SimulationSummary& r, const Case& c) {
  if (c.expect) {
    EXPECT_EQ(rejected_at(r, c.injection.to, *c.expect), rejected_at(base, c.injection.to, *c.expect) + 1);
  } else {
    EXPECT_EQ(total(r), total(base));
    EXPECT_EQ(r.dead_drops + r.sender_dead_drops, base.dead_drops + base.sender_dead_drops + 1);
  }
}
// What the addressee's agent took in: one more, unless the link screened it or it was dropped.
std::uint64_t received_with(std::uint64_t had, const Case& c) { return had + ((c.screened || !c.expect) ? 0 : 1); }
Case lost(std::string name, Injection injection) { return Case{std::move(name), std::move(injection), std::nullopt, false}; }

// Every robot's commitments at a moment: what it believes (its assignment, what it provides to
// whom, whether it still waits), the offers it holds (ASyMTRe-D) and the plan it holds
// (central, replicated). The dead report nothing.
struct Commitments {
  std::vector<std::optional<Belief>> beliefs;
  std::vector<std::size_t> holds;
  std::vector<std::optional<core::TeamSolution>> plans;
  friend bool operator==(const Commitments&, const Commitments&) = default;
};
using Reader = std::function<Commitments(const Simulator&)>;
using Maker = std::function<Reader(Simulator&)>;  // adds the team's agents; how to read them

// Runs a team to `at` and on to the end: its commitments at both moments.
std::pair<Commitments, Commitments> observe(const SimulatorOptions& so, const Maker& make, Time at) {
  Simulator sim(so);
  const Reader read = make(sim);
  RunLimits to;
  to.until = at;
  sim.run(to);
  Commitments after = read(sim);
  sim.run();
  Commitments end = read(sim);
  sim.stop();
  return {std::move(after), std::move(end)};
}

// The run with the injection keeps every commitment of the run without it, 100 ms after the
// injection (what it would have changed at once) and at the end.
void expect_same_commitments(const SimulatorOptions& sim, const Maker& make, const Injection& injection) {
  const Time at = injection.at + milliseconds(100);
  SimulatorOptions with = sim;
  with.injections.push_back(injection);
  const auto [base_after, base_end] = observe(sim, make, at);
  const auto [after, end] = observe(with, make, at);
  EXPECT_TRUE(after == base_after) << "commitments changed right after the injection";
  EXPECT_TRUE(end == base_end) << "commitments changed by the end";
}

Maker asymtre_d_team(const core::Problem& p, const AsymtreDOptions& o) {
  return [&p, o](Simulator& sim) {
    auto stats = std::make_shared<std::deque<AgentStats>>(static_cast<std::size_t>(p.size()));
    std::vector<AsymtreDAgent*> agents;
    for (int r = 0; r < p.size(); ++r)
      agents.push_back(&sim.emplace_agent<AsymtreDAgent>(knowledge_of(p, r), o, Time{0}, (*stats)[static_cast<std::size_t>(r)]));
    return Reader([stats, agents](const Simulator& s) {
      Commitments c;
      for (std::size_t r = 0; r < agents.size(); ++r) {
        c.beliefs.push_back(s.alive(static_cast<RobotId>(r)) ? std::optional(agents[r]->belief()) : std::nullopt);
        c.holds.push_back(agents[r]->open_holds());
      }
      return c;
    });
  };
}

Reader planning_reader(std::shared_ptr<void> keep, std::vector<PlanningAgent*> agents) {
  return [keep = std::move(keep), agents = std::move(agents)](const Simulator& s) {
    Commitments c;
    for (std::size_t r = 0; r < agents.size(); ++r) {
      c.beliefs.push_back(s.alive(static_cast<RobotId>(r)) ? agents[r]->belief() : std::nullopt);
      c.plans.push_back(agents[r]->held());
    }
    return c;
  };
}

// As run_central with the base on robot 0 and no team change.
Maker central_team(const core::Problem& p, const CentralOptions& o) {
  return [&p, o](Simulator& sim) {
    auto opts = std::make_shared<CentralOptions>(o);  // the nodes keep a reference
    auto stats = std::make_shared<std::deque<NodeStats>>(static_cast<std::size_t>(p.size()));
    std::vector<PlanningAgent*> agents;
    for (int r = 0; r < p.size(); ++r) {
      NodeStats& st = (*stats)[static_cast<std::size_t>(r)];
      auto agent = r == 0 ? make_central_base(knowledge_of(p, r), true, *opts, p.size(), kForever, st)
                          : make_central_robot(knowledge_of(p, r), *opts, 0, kForever, st);
      agents.push_back(agent.get());
      sim.add_agent(std::move(agent));
    }
    return planning_reader(std::make_shared<std::pair<decltype(opts), decltype(stats)>>(opts, stats), agents);
  };
}

Maker replicated_team(const core::Problem& p, const ReplicatedOptions& o) {
  return [&p, o](Simulator& sim) {
    auto opts = std::make_shared<ReplicatedOptions>(o);
    auto stats = std::make_shared<std::deque<NodeStats>>(static_cast<std::size_t>(p.size()));
    std::vector<PlanningAgent*> agents;
    for (int r = 0; r < p.size(); ++r) {
      auto agent = make_replicated_robot(knowledge_of(p, r), *opts, p.size(), false, kForever, (*stats)[static_cast<std::size_t>(r)]);
      agents.push_back(agent.get());
      sim.add_agent(std::move(agent));
    }
    return planning_reader(std::make_shared<std::pair<decltype(opts), decltype(stats)>>(opts, stats), agents);
  };
}

// ---- ASyMTRe-D --------------------------------------------------------------------------------

AsymtreDOptions executing() {
  AsymtreDOptions o;
  o.execution.enabled = true;  // streams every 0.5 s, silence after 1.5 s
  o.execution.duration = 8.0;
  return o;
}

void expect_same_end(const JudgedNegotiation& base, const JudgedNegotiation& r) {
  EXPECT_EQ(r.solution, base.solution);
  EXPECT_EQ(r.believed_solved, base.believed_solved);
  EXPECT_EQ(r.waiting, base.waiting);
  EXPECT_EQ(r.open_holds, base.open_holds);
  EXPECT_EQ(r.belief_mismatch, base.belief_mismatch);
  EXPECT_EQ(r.renegotiations, base.renegotiations);
  EXPECT_EQ(r.detections, base.detections);
  EXPECT_EQ(r.withdrawals, base.withdrawals);
  EXPECT_EQ(r.evaluation.solved, base.evaluation.solved);
}

void run_cases(const core::Problem& p, const AsymtreDOptions& o, const SimulatorOptions& sim, const JudgedNegotiation& base,
               const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SimulatorOptions with = sim;
    with.injections.push_back(c.injection);
    const JudgedNegotiation r = judged_asymtre_d(p, o, with);
    const auto to = static_cast<std::size_t>(c.injection.to);
    expect_counted(base.network, r.network, c);
    if (c.expect) {
      EXPECT_EQ(total(r.network), total(base.network) + 1);
      EXPECT_EQ(r.stats()["rejected_messages"][to_string(*c.expect)].get<std::uint64_t>(),
                base.network.rejected[static_cast<std::size_t>(*c.expect)] + 1);
    }
    EXPECT_EQ(r.robots[to].received, received_with(base.robots[to].received, c));
    expect_same_end(base, r);
    expect_same_commitments(sim, asymtre_d_team(p, o), c.injection);
  }
}

TEST(HostileMessages, FaultFreeRunsRejectNothing) {
  const core::Problem p = simple_team();
  const JudgedNegotiation a = judged_asymtre_d(p, executing(), SimulatorOptions{});
  EXPECT_EQ(total(a.network), 0u);
  const nlohmann::json rejected = a.stats()["rejected_messages"];  // a copy: the stats object is a temporary
  for (const auto& [reason, n] : rejected.items()) EXPECT_EQ(n.get<std::uint64_t>(), 0u) << reason;
  EXPECT_EQ(rejected.size(), static_cast<std::size_t>(kRejections));
  CentralOptions co;
  co.execution = executing().execution;
  EXPECT_EQ(total(judged_central(p, co, SimulatorOptions{}).network), 0u);
  ReplicatedOptions ro;
  ro.execution = executing().execution;
  EXPECT_EQ(total(judged_replicated(p, ro, SimulatorOptions{}).network), 0u);
}

TEST(HostileMessages, AsymtreDRejectsForgedAndInconsistentMessagesAndKeepsItsCommitments) {
  const core::Problem p = simple_team();
  const AsymtreDOptions o = executing();
  Recorder rec;
  const JudgedNegotiation base = judged_asymtre_d(p, o, SimulatorOptions{}, StartOrder{}, rec.hook());
  ASSERT_TRUE(base.evaluation.success);
  ASSERT_EQ(base.solution.robots[r2]->receive.at(0).from, r5);

  // What r2 asked and was offered in the round it confirmed r5, from the baseline trace.
  const Seen& request = rec.first(r2, r5, is_wire<wire::ComplexRequest>);
  const Seen& offer = rec.first(r5, r2, is_wire<wire::ComplexReply>);
  const wire::DecodeResult decoded = wire::decode(request.bytes);
  const std::uint32_t round = std::get<wire::ComplexRequest>(*wire::message_if(decoded)).request_id;
  const Seen& simple = rec.first(r2, r5, is_wire<wire::SimpleRequest>);
  const wire::DecodeResult sd = wire::decode(simple.bytes);
  const std::uint32_t simple_round = std::get<wire::SimpleRequest>(*wire::message_if(sd)).request_id;
  ASSERT_LT(simple_round, round);
  const Time during = seconds(5.0);  // execution phase: every robot settled, streams flowing

  const std::vector<Case> cases = {
      hostile("unknown sender: a radio outside the team confirms r5",
              {during, 42, r5, wire::encode(wire::Confirmation{42, r5, round, 0}), false}, Rejection::kUnknownSender, true),
      hostile("r3 claims to be r2 and withdraws r2 from r5", {during, r3, r5, wire::encode(wire::Cancellation{r2, r5, 0, 0}), false},
              Rejection::kSpoofedSender, true),
      hostile("a unicast to r5 naming r4 as its addressee", {during, r2, r5, wire::encode(wire::Confirmation{r2, r4, round, 0}), true},
              Rejection::kMisaddressed, true),
      hostile("a confirmation addressed to a robot outside the team",
              {during, r2, r5, wire::encode(wire::Confirmation{r2, 77, round, 0}), false}, Rejection::kMisaddressed, true),
      hostile("malformed bytes", {during, r2, r5, Bytes{wire::kWireVersion, 0x05, 0x01}, false}, Rejection::kMalformed),
      hostile("a confirmation for a request r1 never made", {during, r1, r5, wire::encode(wire::Confirmation{r1, r5, 999, 0}), true},
              Rejection::kUnsolicited),
      hostile("a confirmation for a round r2 did not ask r5 in",
              {during, r2, r5, wire::encode(wire::Confirmation{r2, r5, round + 7, 0}), true}, Rejection::kUnsolicited),
      hostile("an offer to r2 after its round closed", {during, r5, r2, wire::encode(wire::ComplexReply{r5, r2, round, 0, 0.9F}), false},
              Rejection::kUnsolicited),
      // r5 holds its offer for r2 until r2 confirms (0.75 s later): a confirmation of another
      // round must not release it.
      hostile("a confirmation of r2's earlier round while r5 holds its offer",
              {offer.time + 1, r2, r5, wire::encode(wire::Confirmation{r2, r5, simple_round, 0}), true}, Rejection::kUnsolicited),
      hostile("a replayed complex request of r2 at r5", {request.time + 1, r2, r5, request.bytes, false}, Rejection::kDuplicate),
      hostile("a replayed offer of r5 while r2 ranks", {offer.time + 1, r5, r2, offer.bytes, false}, Rejection::kDuplicate),
      hostile("a stream to r2 from r3, which is not its helper", {during, r3, r2, wire::encode(wire::Stream{r3, r2, round}), true},
              Rejection::kNotOurHelper),
      hostile("a stream broadcast to r2 naming r3 as its addressee", {during, r5, r2, wire::encode(wire::Stream{r5, r3, round}), false},
              Rejection::kMisaddressed),
  };
  run_cases(p, o, SimulatorOptions{}, base, cases);
}

// Messages addressed to a robot while it is dead are lost with it; after its revival, answers
// to the requests of its previous life are not outstanding any more.
TEST(HostileMessages, AsymtreDRepliesToADeadRobotNeverReachItsNewLife) {
  const core::Problem p = simple_team();
  const AsymtreDOptions o = executing();
  SimulatorOptions sim;
  sim.network.outages.push_back({r4, seconds(3.0), seconds(4.0)});
  Recorder rec;
  const JudgedNegotiation base = judged_asymtre_d(p, o, sim, StartOrder{}, rec.hook());
  const Seen& old_offer = rec.first(r1, r4, is_wire<wire::ComplexReply>);
  ASSERT_LT(old_offer.time, seconds(3.0));
  // Its first request after revival, and the reply window that opens then.
  const Seen* again = nullptr;
  for (const Seen& s : rec.delivered)
    if (s.from == r4 && s.time > seconds(4.0) && is_wire<wire::ComplexRequest>(s.bytes)) {
      again = &s;
      break;
    }
  ASSERT_NE(again, nullptr);
  const std::vector<Case> cases = {
      lost("an offer delivered to r4 while it is dead", {seconds(3.5), r1, r4, old_offer.bytes, true}),
      lost("a forged stream from r4 while it is dead", {seconds(3.5), r4, r1, wire::encode(wire::Stream{r4, r1, 1}), true}),
      hostile("the offer of its previous life, replayed while its new round is open", {again->time + 1, r1, r4, old_offer.bytes, false},
              Rejection::kUnsolicited),
  };
  run_cases(p, o, sim, base, cases);
}

// ---- central, central-fallback, replicated ---------------------------------------------------

ExecutionOptions short_mission() {
  ExecutionOptions e;
  e.enabled = true;
  e.duration = 8.0;
  return e;
}

void expect_same_end(const JudgedPlanning& base, const JudgedPlanning& r) {
  EXPECT_EQ(r.solution, base.solution);
  EXPECT_EQ(r.believed_solved, base.believed_solved);
  EXPECT_EQ(r.waiting, base.waiting);
  EXPECT_EQ(r.mismatched, base.mismatched);
  EXPECT_EQ(r.failed_explicitly, base.failed_explicitly);
  EXPECT_EQ(r.detections, base.detections);
  EXPECT_EQ(r.replans_on_detection, base.replans_on_detection);
  ASSERT_EQ(r.nodes.size(), base.nodes.size());
  for (std::size_t i = 0; i < r.nodes.size(); ++i) EXPECT_EQ(r.nodes[i].plans, base.nodes[i].plans) << "node " << i;
  EXPECT_EQ(r.evaluation.solved, base.evaluation.solved);
}

void run_planning_cases(const std::function<JudgedPlanning(const SimulatorOptions&)>& run, const Maker& team, const SimulatorOptions& sim,
                        const JudgedPlanning& base, const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SimulatorOptions with = sim;
    with.injections.push_back(c.injection);
    const JudgedPlanning r = run(with);
    const auto to = static_cast<std::size_t>(c.injection.to);
    expect_counted(base.network, r.network, c);
    // (A duplicate plan is acknowledged again, and the base counts that duplicate too.)
    if (c.expect) {
      EXPECT_EQ(r.stats()["rejected_messages"][to_string(*c.expect)].get<std::uint64_t>(),
                r.network.rejected[static_cast<std::size_t>(*c.expect)]);
    }
    EXPECT_EQ(r.nodes[to].received, received_with(base.nodes[to].received, c));
    expect_same_end(base, r);
    expect_same_commitments(sim, team, c.injection);
  }
}

capwire::Capability capability(const core::Problem& p, RobotId r) { return own_capability(knowledge_of(p, r)); }

// The cases both central variants share (base = r1).
std::vector<Case> central_cases(const core::Problem& p, const Recorder& rec) {
  const Time during = seconds(5.0);
  capwire::Capability lesser = capability(p, r4);  // r4 "loses" its sensors, claimed by r3
  lesser.epoch = 5;
  lesser.sensors.clear();
  capwire::Capability stranger = capability(p, r4);
  stranger.robot = 42;
  const Seen& plan = rec.first(r1, r2, is_cap<capwire::SolutionPlan>);
  const capwire::DecodeResult d = capwire::decode(plan.bytes);
  capwire::SolutionPlan other = std::get<capwire::SolutionPlan>(*capwire::message_if(d));
  other.plan += 10;
  for (auto& e : other.robots) e.assigned = false;
  return {
      hostile("unknown sender: a capability over a link outside the team", {during, 42, r1, capwire::encode(stranger), true},
              Rejection::kUnknownSender, true),
      hostile("r3 announces a capability in r4's name", {during, r3, r1, capwire::encode(lesser), true}, Rejection::kSpoofedSender),
      hostile("a capability sent to a robot that is not the base", {during, r4, r2, capwire::encode(capability(p, r4)), true},
              Rejection::kUnsolicited),
      hostile("an acknowledgement of a capability r2 never sent", {during, r1, r2, capwire::encode(capwire::CapabilityAck{r2, 9}), true},
              Rejection::kUnsolicited),
      hostile("an acknowledgement of a plan the base never sent", {during, r3, r1, capwire::encode(capwire::SolutionAck{77}), true},
              Rejection::kUnsolicited),
      hostile("a plan from a robot that is not the base", {during, r3, r2, capwire::encode(other), true}, Rejection::kUnsolicited),
      hostile("an acknowledgement naming another robot", {during, r1, r2, capwire::encode(capwire::CapabilityAck{r3, 0}), true},
              Rejection::kMisaddressed),
      hostile("the base's plan delivered again", {plan.time + seconds(0.5), r1, r2, plan.bytes, true}, Rejection::kDuplicate),
      hostile("malformed bytes", {during, r1, r2, Bytes{wire::kWireVersion, 0x12, 0x80}, true}, Rejection::kMalformed),
      hostile("a negotiation message at a central node", {during, r1, r2, wire::encode(wire::Confirmation{r1, r2, 1, 0}), true},
              Rejection::kMalformed),
      lost("a plan to r4 while it is dead", {seconds(3.5), r1, r4, plan.bytes, true}),
      lost("a capability forged from r4 while it is dead", {seconds(3.5), r4, r1, capwire::encode(capability(p, r4)), true}),
  };
}

TEST(HostileMessages, CentralAndCentralFallbackRejectForgedMessagesAndKeepTheirPlans) {
  const core::Problem p = simple_team();
  for (const bool fallback : {false, true}) {
    SCOPED_TRACE(fallback ? "central-fallback" : "central");
    CentralOptions o;
    o.execution = short_mission();
    o.fallback = fallback;
    // r4 is dead from 3 s to 3.7 s (shorter than the detection timeout: nobody suspects it); it
    // comes back a new incarnation, so the base plans once more, the same plan.
    SimulatorOptions sim;
    sim.network.outages.push_back({r4, seconds(3.0), seconds(3.7)});
    Recorder rec;
    const JudgedPlanning base = judged_central(p, o, sim, rec.hook());
    ASSERT_TRUE(base.evaluation.success);
    ASSERT_EQ(base.nodes[0].plans, 2u);
    ASSERT_EQ(base.nodes[0].restarts, 1u);
    std::vector<Case> cases = central_cases(p, rec);
    // Plain central holds no elections: a base-station heartbeat from another robot is not its base's.
    // (central-fallback takes it as an election claim: a team member's claim is trusted.)
    if (!fallback)
      cases.push_back(hostile("a base heartbeat from a robot that is not the base",
                              {seconds(5.0), r3, r2, capwire::encode(capwire::Heartbeat{1, 0, true}), false}, Rejection::kUnsolicited));
    run_planning_cases([&](const SimulatorOptions& s) { return judged_central(p, o, s); }, central_team(p, o), sim, base, cases);
  }
}

TEST(HostileMessages, ReplicatedRejectsForgedMessagesAndKeepsItsView) {
  const core::Problem p = simple_team();
  ReplicatedOptions o;
  o.execution = short_mission();
  SimulatorOptions sim;
  sim.network.outages.push_back({r4, seconds(3.0), seconds(3.7)});
  Recorder rec;
  const JudgedPlanning base = judged_replicated(p, o, sim, rec.hook());
  ASSERT_TRUE(base.evaluation.success);
  ASSERT_TRUE(base.agreement);
  const Time during = seconds(5.0);
  capwire::Capability lesser = capability(p, r4);
  lesser.epoch = 5;
  lesser.sensors.clear();
  capwire::Capability stranger = capability(p, r4);
  stranger.robot = 42;
  const Seen& announced = rec.first(r3, r2, is_cap<capwire::Capability>);
  capwire::Digest digest;
  digest.entries.push_back({50, 1});
  const std::vector<Case> cases = {
      hostile("unknown sender", {during, 42, r2, capwire::encode(capability(p, r3)), false}, Rejection::kUnknownSender, true),
      hostile("a capability of a robot outside the team", {during, r3, r2, capwire::encode(stranger), false}, Rejection::kUnknownSender),
      hostile("r3 forwards r4's capability nobody asked for", {during, r3, r2, capwire::encode(lesser), false}, Rejection::kUnsolicited),
      hostile("r3's announcement delivered again", {announced.time + seconds(0.1), r3, r2, announced.bytes, false}, Rejection::kDuplicate),
      hostile("an acknowledgement of a capability never sent", {during, r3, r2, capwire::encode(capwire::CapabilityAck{r2, 4}), true},
              Rejection::kUnsolicited),
      hostile("an acknowledgement naming another robot", {during, r3, r2, capwire::encode(capwire::CapabilityAck{r5, 0}), true},
              Rejection::kMisaddressed),
      hostile("a plan in a protocol without a base", {during, r3, r2, capwire::encode(capwire::SolutionPlan{9, {}}), true},
              Rejection::kUnsolicited),
      hostile("a base-station heartbeat", {during, r3, r2, capwire::encode(capwire::Heartbeat{3, 0, true}), false},
              Rejection::kUnsolicited),
      hostile("a digest naming a robot outside the team", {during, r3, r2, capwire::encode(digest), true}, Rejection::kUnknownSender),
      hostile("malformed bytes", {during, r3, r2, Bytes{wire::kWireVersion, 0x10}, false}, Rejection::kMalformed),
      lost("a capability to r4 while it is dead", {seconds(3.5), r3, r4, announced.bytes, false}),
  };
  run_planning_cases([&](const SimulatorOptions& s) { return judged_replicated(p, o, s); }, replicated_team(p, o), sim, base, cases);
}

// ---- the injection path itself ----------------------------------------------------------------

class Listener : public Agent {
 public:
  std::vector<RobotId> from;
  void start(Runtime&) override {}
  void on_message(RobotId f, std::span<const std::uint8_t>) override { from.push_back(f); }
};

TEST(HostileMessages, InjectionTakesTheReceivePathWithTheTrueLinkSource) {
  Simulator sim(SimulatorOptions{});
  Listener& a = sim.emplace_agent<Listener>();
  Listener& b = sim.emplace_agent<Listener>();
  std::vector<DropReason> drops;
  sim.set_trace([&](const TraceRecord& r) {
    if (r.kind == TraceKind::kDrop) drops.push_back(r.reason);
  });
  sim.inject(10, 1, 0, wire::encode(wire::Stream{1, 0, 3}), true);   // genuine: delivered as from 1
  sim.inject(20, 7, 0, wire::encode(wire::Stream{7, 0, 3}), true);   // no node 7
  sim.inject(30, 1, 0, wire::encode(wire::Stream{0, 1, 3}), false);  // claims to be robot 0
  sim.inject(40, 0, 1, Bytes{0xff, 0xff}, false);                    // not a negotiation message: the agent decides
  const SimulationSummary s = sim.run();
  EXPECT_EQ(a.from, (std::vector<RobotId>{1}));
  EXPECT_EQ(b.from, (std::vector<RobotId>{0}));
  EXPECT_EQ(drops, (std::vector<DropReason>{DropReason::kRejected, DropReason::kRejected}));
  EXPECT_EQ(rejected_at(s, 0, Rejection::kUnknownSender), 1u);
  EXPECT_EQ(rejected_at(s, 0, Rejection::kSpoofedSender), 1u);
  EXPECT_EQ(total(s), 2u);
  EXPECT_EQ(s.robots[0].messages_received, 1u);
  EXPECT_EQ(s.deliveries, 2u);
  EXPECT_THROW(sim.inject(sim.now() - 1, 0, 1, {}), std::invalid_argument);
  try {
    sim.inject(sim.now(), 0, 2, {});
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "inject: receiver 2 is not a node of the team of 2");
  }
  SimulatorOptions bad;
  bad.injections.push_back({0, 0, 5, {}, false});
  EXPECT_EQ(bad.validate(2), "injections[0].to: node 5 is not in the team of 2");
  bad.injections[0] = {-1, 0, 1, {}, false};
  EXPECT_EQ(bad.validate(2), "injections[0].at: -1 must be >= 0");
  EXPECT_STREQ(to_string(Rejection::kNotOurHelper), "not_our_helper");
}

}  // namespace
}  // namespace asymtre::distributed
