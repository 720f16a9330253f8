#include "asymtre/distributed/central_protocol.hpp"
#include "tests/distributed/judged_run.hpp"

#include <set>

#include <gtest/gtest.h>

#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/planning_node.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "tests/distributed/runtime_fixture.hpp"

namespace asymtre::distributed {
namespace {

core::Problem simple(int copies = 1) {
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  return core::Problem(copies == 1 ? base : core::replicate_team(base, copies));
}

CentralOptions unlimited_central() {
  CentralOptions o;
  o.search = centralized::AnytimeSearch::Options{};  // run until exhausted / proven optimal
  return o;
}

TEST(KnowledgeBase, FullKnowledgePosesTheSameModel) {
  const core::Problem p = simple();
  KnowledgeBase kb;
  for (int r = 0; r < p.size(); ++r) kb.update(capability_of(p.scenario(), r));
  const KnownProblem known = pose_problem(p.scenario(), kb);
  ASSERT_TRUE(known.problem);
  ASSERT_EQ(known.problem->size(), p.size());
  for (int r = 0; r < p.size(); ++r) {
    EXPECT_EQ(known.problem->potential(r), p.potential(r)) << r;
    for (int s = 0; s < static_cast<int>(p.scenario().schemas.size()); ++s) EXPECT_DOUBLE_EQ(known.problem->utility(r, s), p.utility(r, s));
  }
}

// find() reads an index by robot id for ids in [0, 2^16), the map otherwise; a copy or an
// assignment indexes its own entries (the original may change or die), a move keeps them.
TEST(KnowledgeBase, LookupsByIdSurviveCopiesAndUpdates) {
  const core::Problem p = simple();
  KnowledgeBase kb;
  const capwire::Capability c3 = capability_of(p.scenario(), 3);
  EXPECT_EQ(kb.find(3), nullptr);
  EXPECT_TRUE(kb.update(c3));
  capwire::Capability far = capability_of(p.scenario(), 1);
  far.robot = 1 << 20;
  capwire::Capability negative = capability_of(p.scenario(), 2);
  negative.robot = -5;
  EXPECT_TRUE(kb.update(far));
  EXPECT_TRUE(kb.update(negative));
  ASSERT_NE(kb.find(3), nullptr);
  EXPECT_EQ(*kb.find(3), c3);
  ASSERT_NE(kb.find(1 << 20), nullptr);
  EXPECT_EQ(*kb.find(1 << 20), far);
  ASSERT_NE(kb.find(-5), nullptr);
  EXPECT_EQ(*kb.find(-5), negative);
  EXPECT_EQ(kb.find(2), nullptr);
  EXPECT_EQ(kb.find(70000), nullptr);
  KnowledgeBase copy = kb;
  {
    // NOLINTNEXTLINE(performance-unnecessary-copy-initialization): the copy is the subject
    const KnowledgeBase gone = kb;
    copy = gone;  // assigned from one that dies
  }
  capwire::Capability newer = c3;
  ++newer.epoch;
  newer.departed = true;
  EXPECT_TRUE(kb.update(newer));
  EXPECT_FALSE(kb.update(c3)) << "older than what is held";
  EXPECT_EQ(kb.find(3)->epoch, 1u);
  EXPECT_EQ(kb.present(), 2u);
  ASSERT_NE(copy.find(3), nullptr);
  EXPECT_EQ(*copy.find(3), c3) << "the copy is its own";
  EXPECT_EQ(copy.present(), 3u);
  const KnowledgeBase moved = std::move(copy);
  ASSERT_NE(moved.find(3), nullptr);
  EXPECT_EQ(*moved.find(3), c3);
  EXPECT_EQ(*moved.find(-5), negative);
}

// Read on every capability and heartbeat: kept as capabilities arrive, not recounted.
TEST(KnowledgeBase, PresentCountAndDigestFollowEveryUpdate) {
  const core::Problem p = simple();
  KnowledgeBase kb;
  EXPECT_EQ(kb.present(), 0u);
  for (int r = 0; r < p.size(); ++r) kb.update(capability_of(p.scenario(), r));
  EXPECT_EQ(kb.present(), 5u);
  const std::uint64_t full = kb.digest().hash;
  capwire::Capability gone = *kb.find(2);
  gone.departed = true;
  EXPECT_FALSE(kb.update(gone)) << "same epoch: not newer";
  ++gone.epoch;
  ASSERT_TRUE(kb.update(gone));
  EXPECT_EQ(kb.present(), 4u);
  EXPECT_NE(kb.digest().hash, full) << "the cached digest was dropped by the update";
  EXPECT_EQ(kb.digest().entries.at(2).epoch, 1u);
  capwire::Capability back = gone;
  back.departed = false;
  ++back.epoch;
  ASSERT_TRUE(kb.update(back));
  EXPECT_EQ(kb.present(), 5u);
  KnowledgeBase fresh;  // the digest is a function of the entries alone
  for (const auto& [robot, c] : kb.entries()) fresh.update(c);
  EXPECT_EQ(fresh.digest().hash, kb.digest().hash);
  EXPECT_TRUE(fresh == kb);
}

TEST(CentralProtocol, LosslessSimpleCaseMatchesExact) {
  const core::Problem p = simple();
  const JudgedPlanning r = judged_central(p, unlimited_central(), SimulatorOptions{});
  ASSERT_TRUE(r.evaluation.valid);
  const auto exact = centralized::ExactSearch::solve(p, {});
  ASSERT_EQ(exact.status, centralized::ExactSearch::Status::kProvenOptimal);
  EXPECT_EQ(core::compare(r.evaluation, exact.evaluation), 0);
  EXPECT_TRUE(r.without_plan.empty());
  // n-1 capabilities, n-1 capability acks, 1 plan, n-1 plan acks.
  const auto st = r.stats();
  EXPECT_EQ(st["by_type"]["Capability"]["messages"], 4);
  EXPECT_EQ(st["by_type"]["CapabilityAck"]["messages"], 4);
  EXPECT_EQ(st["by_type"]["SolutionPlan"]["messages"], 1);
  EXPECT_EQ(st["by_type"]["SolutionAck"]["messages"], 4);
  EXPECT_GT(r.time_to_solution, 0.0);
}

TEST(CentralProtocol, RetransmissionCompletesUnderLoss) {
  const core::Problem p = simple(2);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SimulatorOptions sim;
    sim.seed = seed;
    sim.network.loss_probability = 0.3;
    const JudgedPlanning r = judged_central(p, CentralOptions{}, sim);
    EXPECT_TRUE(r.evaluation.valid) << seed;
    EXPECT_TRUE(r.without_plan.empty()) << "seed " << seed;
    EXPECT_GT(r.stats()["retransmissions"].get<int>(), 0) << seed;
    EXPECT_EQ(r.evaluation.solved, p.size()) << seed;
  }
}

TEST(CentralProtocol, BaseStationDeathFailsEveryRobot) {
  const core::Problem p = simple();
  SimulatorOptions sim;
  sim.network.outages.push_back({0, 1, std::nullopt});  // dies at 1 us, before planning
  const JudgedPlanning r = judged_central(p, CentralOptions{}, sim);
  EXPECT_TRUE(r.evaluation.valid);
  EXPECT_EQ(r.evaluation.solved, 0);
  EXPECT_FALSE(r.evaluation.success);
}

TEST(CentralProtocol, StationNodeIsNotPartOfTheTeam) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.station_node = true;
  const JudgedPlanning r = judged_central(p, o, SimulatorOptions{});
  EXPECT_EQ(r.nodes.size(), 6U);
  EXPECT_EQ(r.stats()["by_type"]["Capability"]["messages"], 5);
  EXPECT_TRUE(r.evaluation.success);
}

TEST(CentralProtocol, SensorLossIsMaintained) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.change = TeamChange{TeamChangeKind::kSensorLoss, 3, p.scenario().find_sensor("camera"), 2.0};
  ASSERT_EQ(o.change->validate(p.scenario()), "");
  const JudgedPlanning r = judged_central(p, o, SimulatorOptions{});
  EXPECT_TRUE(r.evaluation.valid);
  // Update + ack, re-plan, plan broadcast + acks.
  EXPECT_EQ(r.maintenance_messages, 2U + 1U + 4U);
  EXPECT_EQ(r.maintenance_replans, 1U);
}

TEST(CentralProtocol, RejectsBadOptions) {
  const core::Problem p = simple();
  CentralOptions o;
  o.base = 9;
  EXPECT_THROW(judged_central(p, o, SimulatorOptions{}), std::invalid_argument);
  o.base = 0;
  o.retransmission.interval = 0.0;
  EXPECT_EQ(o.validate(5), "retransmission.interval: must be in [0.001, 1e6] seconds, got 0.0");
  o.retransmission.interval = 0.05;
  o.fallback = true;
  EXPECT_EQ(o.validate(5), "fallback: needs the execution phase (execution.enabled) to detect a silent base");
  o.execution.enabled = true;
  o.execution.detection_timeout = 0.1;
  EXPECT_EQ(o.validate(5), "execution.detection_timeout: must be longer than the period (every stream message would be late)");
}

TEST(ReplicatedProtocol, LosslessAllAgreeOnTheOptimum) {
  const core::Problem p = simple();
  ReplicatedOptions o;
  o.search = centralized::AnytimeSearch::Options{};
  const JudgedPlanning r = judged_replicated(p, o, SimulatorOptions{});
  EXPECT_TRUE(r.agreement);
  EXPECT_EQ(r.distinct_solutions, 1);
  const auto exact = centralized::ExactSearch::solve(p, {});
  EXPECT_EQ(core::compare(r.evaluation, exact.evaluation), 0);
  EXPECT_EQ(r.stats()["by_type"]["Capability"]["messages"], 5);
}

// Drops the first capability robot `from` sends to robot `to` — the simulator has no per-link
// loss, so the test wraps the trace to find the seed where exactly that copy is lost.
TEST(ReplicatedProtocol, DroppedCapabilityIsDetectedAsDisagreementAndFixedByConsistency) {
  const core::Problem p = simple();
  // Find a seed where the loss hits some capability copy at 15 % loss.
  for (std::uint64_t seed = 1; seed < 200; ++seed) {
    SimulatorOptions sim;
    sim.seed = seed;
    sim.network.loss_probability = 0.15;
    int capability_drops = 0, other_drops = 0;
    TraceHook hook = [&](const TraceRecord& rec) {
      if (rec.kind == TraceKind::kDrop) ++capability_drops;
      (void)other_drops;
    };
    ReplicatedOptions o;
    const JudgedPlanning r = judged_replicated(p, o, sim, hook);
    if (capability_drops != 1) continue;
    // Exactly one capability copy lost: one robot plans without it.
    EXPECT_FALSE(r.agreement) << seed;
    EXPECT_EQ(r.distinct_solutions, 2);
    EXPECT_EQ(r.disagreeing_robots, 1);
    ReplicatedOptions fixed = o;
    fixed.consistency_rounds = 2;
    const JudgedPlanning f = judged_replicated(p, fixed, sim);
    EXPECT_GT(f.consistency_messages, 0U);
    if (f.network.losses <= 1) {
      EXPECT_TRUE(f.agreement) << seed;
    }
    return;
  }
  FAIL() << "no seed drops exactly one capability copy";
}

TEST(ReplicatedProtocol, RandomScenariosGiveValidSolutions) {
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    core::RandomTeamOptions ro;
    ro.n = 8;
    ro.seed = seed;
    ro.cost_jitter = 0.2;
    ro.probability_jitter = 0.1;
    const core::Problem p(core::random_team(base, ro));
    SimulatorOptions sim;
    sim.seed = seed;
    sim.network.loss_probability = 0.1;
    const JudgedPlanning rep = judged_replicated(p, ReplicatedOptions{}, sim);
    EXPECT_TRUE(rep.evaluation.valid) << seed;
    const JudgedPlanning cen = judged_central(p, CentralOptions{}, sim);
    EXPECT_TRUE(cen.evaluation.valid) << seed;
  }
}

// --- detection and recovery -------------------------------------------------------------

ExecutionOptions short_mission() {
  ExecutionOptions e;
  e.enabled = true;  // heartbeats every 0.5 s, silent after 1.5 s
  e.duration = 10.0;
  return e;
}

// A robot that provides information to another in the fault-free plan of `r`.
RobotId some_helper(const core::TeamSolution& plan, RobotId other_than) {
  for (const auto& a : plan.robots)
    if (a)
      for (const auto& rc : a->receive)
        if (rc.from != other_than) return rc.from;
  return kBroadcast;
}

// How many robots of `p` without robot `dead` can be solved (the optimum of the survivors).
int solvable_without(const core::Problem& p, RobotId dead) {
  KnowledgeBase kb;
  for (int r = 0; r < p.size(); ++r)
    if (r != dead) kb.update(capability_of(p.scenario(), r));
  const KnownProblem known = pose_problem(p.scenario(), kb, p.c_max());
  return centralized::ExactSearch::solve(*known.problem, {}).evaluation.solved;
}

// Survivors that still rely on `dead` in the assembled solution.
int relying_on(const core::TeamSolution& s, RobotId dead) {
  int n = 0;
  for (const auto& a : s.robots)
    if (a)
      for (const auto& rc : a->receive) n += rc.from == dead ? 1 : 0;
  return n;
}

TEST(CentralRecovery, HelperDeathDuringExecutionIsDetectedAndReplannedWithoutIt) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.execution = short_mission();
  const JudgedPlanning before = judged_central(p, o, SimulatorOptions{});
  ASSERT_TRUE(before.evaluation.success);
  EXPECT_EQ(before.detections, 0U);
  EXPECT_TRUE(before.failed_explicitly.empty());
  const RobotId helper = some_helper(before.solution, 0);
  ASSERT_NE(helper, kBroadcast);

  SimulatorOptions sim;
  sim.faults.deaths.push_back({helper, When{Moment::kExecuting, 2.0}, std::nullopt});
  const JudgedPlanning r = judged_central(p, o, sim);
  ASSERT_EQ(r.network.faults.size(), 1U);
  const double died = r.network.faults[0].at;
  EXPECT_GT(died, 2.0);
  EXPECT_EQ(r.nodes[0].replans_on_detection, 1U);  // the base dropped it once
  EXPECT_EQ(r.nodes[0].plans, 2U);
  EXPECT_EQ(r.evaluation.solved, solvable_without(p, helper));
  EXPECT_TRUE(r.evaluation.valid);
  EXPECT_EQ(relying_on(r.solution, helper), 0);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_TRUE(r.waiting.empty());
  // Detected 1.0-1.5 s after the death (its last heartbeat was at most a period earlier),
  // then one search and one delivery.
  EXPECT_GT(r.time_to_solution, died + 1.0);
  EXPECT_LT(r.time_to_solution, died + 1.5 + 0.1);
}

TEST(CentralRecovery, BaseDeathLeavesCentralWithoutAPlanAndTheFallbackElectsANewBase) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.execution = short_mission();
  SimulatorOptions sim;
  sim.base = 0;
  sim.faults.base_death = When{std::nullopt, 0.0001};  // before it plans
  const JudgedPlanning plain = judged_central(p, o, sim);
  EXPECT_EQ(plain.evaluation.solved, 0);
  EXPECT_TRUE(plain.waiting.empty());  // nobody is left waiting: each says why it failed
  ASSERT_EQ(plain.failed_explicitly, (std::vector<int>{1, 2, 3, 4}));
  for (const auto& why : plain.failure_reasons) EXPECT_EQ(why, "the base station fell silent before sending a plan");
  EXPECT_EQ(plain.elections, 0U);

  o.fallback = true;
  const JudgedPlanning fb = judged_central(p, o, sim);
  EXPECT_EQ(fb.method, "central-fallback");
  EXPECT_EQ(fb.nodes[1].elections, 1U);  // the lowest live id claims the role
  EXPECT_EQ(fb.elections, 1U);
  EXPECT_EQ(fb.evaluation.solved, solvable_without(p, 0));
  EXPECT_TRUE(fb.evaluation.valid);
  EXPECT_TRUE(fb.mismatched.empty());
  EXPECT_TRUE(fb.waiting.empty());
  EXPECT_EQ(relying_on(fb.solution, 0), 0);
}

TEST(CentralRecovery, BaseDeathDuringExecutionWithAndWithoutFallback) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.execution = short_mission();
  o.station_node = true;  // the base is not a robot: its death takes no information away
  SimulatorOptions sim;
  sim.base = 5;
  sim.faults.base_death = When{Moment::kExecuting, 1.0};
  sim.faults.deaths.push_back({3, When{std::nullopt, 4.0}, std::nullopt});  // and later a robot
  const JudgedPlanning plain = judged_central(p, o, sim);
  // Nobody re-plans: robot 3's receivers (if any) give it up and say so.
  EXPECT_EQ(plain.nodes[5].plans, 1U);
  EXPECT_EQ(relying_on(plain.solution, 3), 0);
  EXPECT_TRUE(plain.mismatched.empty());
  EXPECT_TRUE(plain.waiting.empty());
  o.fallback = true;
  const JudgedPlanning fb = judged_central(p, o, sim);
  EXPECT_EQ(fb.elections, 1U);
  EXPECT_EQ(fb.nodes[0].elections, 1U);
  EXPECT_EQ(fb.evaluation.solved, solvable_without(p, 3));
  EXPECT_GE(fb.evaluation.solved, plain.evaluation.solved);
  EXPECT_TRUE(fb.mismatched.empty());
  EXPECT_EQ(relying_on(fb.solution, 3), 0);
}

TEST(CentralRecovery, SensorFailureReannouncesAndReplans) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.execution = short_mission();
  SimulatorOptions sim;
  sim.faults.sensor_failures.push_back({4, p.scenario().find_sensor("camera"), When{std::nullopt, 3.0}});
  const JudgedPlanning r = judged_central(p, o, sim);
  EXPECT_EQ(r.nodes[4].sent[capwire::kind_index(capwire::Kind::kCapability)], 2U);  // first, then after the failure
  EXPECT_EQ(r.nodes[0].plans, 2U);
  EXPECT_TRUE(r.mismatched.empty());
}

TEST(ReplicatedRecovery, SurvivorsReplanAfterADeathAndAgree) {
  const core::Problem p = simple();
  ReplicatedOptions o;
  o.search = centralized::AnytimeSearch::Options{};
  o.execution = short_mission();
  const JudgedPlanning before = judged_replicated(p, o, SimulatorOptions{});
  ASSERT_TRUE(before.evaluation.success);
  const RobotId helper = some_helper(before.solution, kBroadcast);
  ASSERT_NE(helper, kBroadcast);
  SimulatorOptions sim;
  sim.faults.deaths.push_back({helper, When{Moment::kExecuting, 2.0}, std::nullopt});
  const JudgedPlanning r = judged_replicated(p, o, sim);
  EXPECT_TRUE(r.agreement);
  EXPECT_EQ(r.detections, 4U);  // every survivor noticed once
  EXPECT_EQ(r.replans_on_detection, 4U);
  EXPECT_EQ(r.evaluation.solved, solvable_without(p, helper));
  EXPECT_EQ(relying_on(r.solution, helper), 0);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_TRUE(r.waiting.empty());
  // A robot that comes back is heard again and planned with again.
  SimulatorOptions back = sim;
  back.faults.deaths[0].revive_after = 3.0;
  const JudgedPlanning rv = judged_replicated(p, o, back);
  EXPECT_TRUE(rv.agreement);
  EXPECT_TRUE(rv.evaluation.success);
}

// Views that differ after a lost capability copy are repaired during execution: heartbeats carry
// a digest of what each robot knows, and a differing one starts the digest/request exchange.
// Heartbeats sent while capabilities are still arriving carry partial views; answering each
// with a full digest was n(n-1) digests of n entries on a lossless deployment (2450 at n = 50).
TEST(ReplicatedRecovery, NoDigestStormAtDeployment) {
  ReplicatedOptions o;
  o.execution = short_mission();
  const JudgedPlanning r = judged_replicated(simple(10), o, SimulatorOptions{});
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_TRUE(r.agreement);
  EXPECT_EQ(r.stats()["by_type"]["Digest"]["messages"], 0);
  EXPECT_GT(r.stats()["by_type"]["Heartbeat"]["messages"], 0);
}

TEST(ReplicatedRecovery, LostCapabilitiesAreRepairedDuringExecution) {
  const core::Problem p = simple();
  int disagreed_without = 0, disagreed_with = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SimulatorOptions sim;
    sim.seed = seed;
    sim.network.loss_probability = 0.15;
    ReplicatedOptions o;
    disagreed_without += judged_replicated(p, o, sim).agreement ? 0 : 1;
    o.execution = short_mission();
    const JudgedPlanning r = judged_replicated(p, o, sim);
    disagreed_with += r.agreement ? 0 : 1;
    EXPECT_TRUE(r.mismatched.empty()) << seed;
  }
  EXPECT_GE(disagreed_without, 3);
  EXPECT_LE(disagreed_with, 1);
}

}  // namespace
}  // namespace asymtre::distributed

namespace asymtre::distributed {
namespace {

// A station node is programmed with the library and the team's parameters, and no robot.
TEST(RobotKnowledge, AStationHasKnowledgeOfItsOwn) {
  const core::Problem p = simple();
  const RobotKnowledge k = station_knowledge(p, 5);
  EXPECT_EQ(k.validate(), "");
  EXPECT_TRUE(k.is_station());
  EXPECT_TRUE(k.library.team.empty());
  EXPECT_EQ(k.self, 5);
  EXPECT_EQ(k.team_size, 5);
  EXPECT_EQ(k.c_max, p.c_max());
  EXPECT_EQ(k.library.schemas.size(), p.scenario().schemas.size());
  EXPECT_FALSE(knowledge_of(p, 4).is_station());
  RobotKnowledge inside = k;
  inside.self = 2;  // a station inside the roster would speak for robot 2
  EXPECT_EQ(inside.validate(), "self: a station node's id must be >= team_size");
  RobotKnowledge outside = knowledge_of(p, 4);
  outside.self = 5;  // a robot outside the roster
  EXPECT_EQ(outside.validate(), "team_size: must be > self");
}

TEST(RobotKnowledge, OwnModelIsTheRobotsRowsOfTheTeamModel) {
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  core::RandomTeamOptions o;
  o.n = 12;
  o.seed = 5;
  o.cost_jitter = 0.4;
  o.probability_jitter = 0.2;
  const core::Problem team(core::random_team(base, o));
  for (int r = 0; r < team.size(); ++r) {
    const RobotKnowledge k = knowledge_of(team, r);
    ASSERT_EQ(k.validate(), "");
    EXPECT_EQ(k.library.team.size(), 1u);  // nothing about the others
    const core::Problem own = own_problem(k);
    EXPECT_EQ(own.items(), team.items());
    EXPECT_EQ(own.potential(0), team.potential(r)) << r;
    EXPECT_EQ(own.c_max(), team.c_max());
    for (int s = 0; s < static_cast<int>(base.schemas.size()); ++s) EXPECT_DOUBLE_EQ(own.utility(0, s), team.utility(r, s));
    for (int sol = -1; sol < static_cast<int>(team.potential(r).size()); ++sol)
      for (int item = 0; item < static_cast<int>(team.items().size()); ++item) {
        const auto& a = own.service(0, sol, item);
        const auto& b = team.service(r, sol, item);
        ASSERT_EQ(a.has_value(), b.has_value());
        if (a) {
          EXPECT_DOUBLE_EQ(a->utility, b->utility);
        }
      }
    EXPECT_EQ(own_capability(k), capability_of(team.scenario(), r));
  }
}

// Runs agents made by `make(robot, stats)` on a simulator of their own; the beliefs of the robots
// alive at the end, assembled.
template <class Make>
compare::TeamAssembly run_by_hand(const core::Problem& p, std::vector<NodeStats>& stats, Make make,
                                  const SimulatorOptions& so = SimulatorOptions{}) {
  Simulator sim(so);
  stats.assign(static_cast<std::size_t>(p.size()), {});
  std::vector<PlanningAgent*> agents;
  for (int r = 0; r < p.size(); ++r) {
    auto a = make(r, stats[static_cast<std::size_t>(r)]);
    agents.push_back(a.get());
    sim.add_agent(std::move(a));
  }
  sim.run();
  sim.stop();
  std::vector<std::optional<Belief>> beliefs;
  for (int r = 0; r < p.size(); ++r) beliefs.push_back(sim.alive(r) ? agents[static_cast<std::size_t>(r)]->belief() : std::nullopt);
  return compare::assemble_team(p, beliefs);
}

// Agents put on a simulator by hand, built only from what their robots know, give what the
// runner gives: nothing else reaches them.
TEST(Actors, CentralAndReplicatedNodesBuiltFromTheirOwnKnowledgeOnly) {
  const core::Problem p = simple(2);
  const int n = p.size();
  std::vector<NodeStats> stats;
  const CentralOptions co;
  const compare::TeamAssembly central = run_by_hand(p, stats, [&](int r, NodeStats& st) {
    return r == 0 ? make_central_base(knowledge_of(p, r), true, co, n, kForever, st)
                  : make_central_robot(knowledge_of(p, r), co, 0, kForever, st);
  });
  EXPECT_EQ(central.solution, judged_central(p, co, SimulatorOptions{}).solution);
  EXPECT_TRUE(central.evaluation.success);
  EXPECT_EQ(central.belief_mismatch(), 0);

  const ReplicatedOptions ro;
  const compare::TeamAssembly replicated =
      run_by_hand(p, stats, [&](int r, NodeStats& st) { return make_replicated_robot(knowledge_of(p, r), ro, n, false, kForever, st); });
  EXPECT_EQ(replicated.solution, judged_replicated(p, ro, SimulatorOptions{}).solution);
  EXPECT_TRUE(replicated.evaluation.success);
  // Every robot searched on its own (no shared cache): each paid for a search.
  for (const auto& s : stats) EXPECT_GT(s.operations, 0u);
}

// What both protocols keep of heartbeats is a vector by node id: a node never heard (an entry
// never written, or beyond the end of a vector sized on demand) is unconfirmed, exactly as a
// node absent from a map was; a confirmation counts only with the held key, at or after `since`.
// --- a node that dies and revives inside one detection timeout --------------------------

// The base (robot 0) dies as it holds its first plan, 0.2-0.4 ms in, and is back `after` seconds
// later, before anyone can notice its silence (1.5 s). It forgot what it knew (kb, plan); only
// its heartbeats' new incarnation tell the robots, which announce themselves again, and it plans
// with all of them. Before: it planned with itself alone at the end of its collect window and
// the robots held that plan to the end (1 of 5 solved, no detection, exit 0).
TEST(Incarnations, ARevivedBaseReplansWithEveryRobot) {
  const core::Problem p = simple();
  for (const double after : {0.01, 0.5, 1.0, 1.4}) {
    SimulatorOptions sim;
    sim.faults.deaths.push_back({0, When{Moment::kConfirmed, 0.0}, after});
    for (const bool fallback : {false, true}) {
      CentralOptions o = unlimited_central();
      o.execution = short_mission();
      o.fallback = fallback;
      const JudgedPlanning r = judged_central(p, o, sim);
      ASSERT_EQ(r.network.faults.size(), 2U) << after;  // the death and the revival
      EXPECT_EQ(r.evaluation.solved, 5) << after << " fallback " << fallback;
      EXPECT_EQ(r.detections, 0U) << after;  // nobody noticed the death itself
      EXPECT_EQ(r.elections, 0U) << after;
      EXPECT_EQ(r.restarts, 4U) << after;  // every robot heard the new incarnation once
      EXPECT_EQ(r.nodes[0].restarts, 0U);
      EXPECT_TRUE(r.mismatched.empty());
      EXPECT_TRUE(r.failed_explicitly.empty());
      // Its plan counter is stable: the plans after its revival are numbered above the first.
      EXPECT_GE(r.nodes[0].plans, 2U);
    }
  }
}

// A robot that revives inside the timeout lost its plan: the base hears its new incarnation and
// plans again (number + 1, which every robot hears); the robot holds the plan again.
TEST(Incarnations, TheBaseReplansForARevivedRobot) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.execution = short_mission();
  const JudgedPlanning before = judged_central(p, o, SimulatorOptions{});
  const RobotId helper = some_helper(before.solution, 0);
  ASSERT_NE(helper, kBroadcast);
  SimulatorOptions sim;
  sim.faults.deaths.push_back({helper, When{Moment::kExecuting, 2.0}, 1.0});
  const JudgedPlanning r = judged_central(p, o, sim);
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_EQ(r.detections, 0U);
  EXPECT_EQ(r.nodes[0].restarts, 1U);
  EXPECT_EQ(r.nodes[0].replans_on_detection, 1U);
  EXPECT_EQ(r.nodes[0].plans, 2U);
  EXPECT_EQ(r.restarts, 4U);  // the base and the three other robots
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_EQ(r.solution, before.solution);  // same knowledge, same plan
}

// Replicated: the revived robot forgot everything it knew; the others hear its new incarnation and
// send it their capabilities, and it plans the same plan as they do.
TEST(Incarnations, AReplicatedRobotRevivedInsideTheTimeoutRelearnsTheTeam) {
  const core::Problem p = simple();
  ReplicatedOptions o;
  o.execution = short_mission();
  for (const RobotId victim : {0, 4})
    for (const double after : {0.01, 1.0, 1.4}) {
      SimulatorOptions sim;
      sim.faults.deaths.push_back({victim, When{Moment::kConfirmed, 0.0}, after});
      const JudgedPlanning r = judged_replicated(p, o, sim);
      EXPECT_TRUE(r.evaluation.success) << victim << " " << after;
      EXPECT_TRUE(r.agreement) << victim << " " << after;
      EXPECT_EQ(r.detections, 0U);
      EXPECT_EQ(r.restarts, 4U);
      EXPECT_GE(r.nodes[static_cast<std::size_t>(victim)].plans, 2U);  // planned again from nothing
      EXPECT_TRUE(r.mismatched.empty());
    }
}

// A heartbeat of an older incarnation than one heard cannot come from a live node (the dead send
// nothing): it is refused and changes nothing.
TEST(Incarnations, AnOlderIncarnationIsRefused) {
  const core::Problem p = simple();
  CentralOptions o = unlimited_central();
  o.execution = short_mission();
  SimulatorOptions sim;
  // After the last heartbeat (10 s + 3 detection timeouts), over r3's own link to r2.
  sim.injections.push_back({seconds(15.0), 2, 1, capwire::encode(capwire::Heartbeat{0, 1, false, 5}), false});
  sim.injections.push_back({seconds(15.1), 2, 1, capwire::encode(capwire::Heartbeat{0, 1, false, 4}), false});
  const JudgedPlanning r = judged_central(p, o, sim);
  EXPECT_EQ(r.network.rejected[static_cast<std::size_t>(Rejection::kUnsolicited)], 1U);
  EXPECT_EQ(r.nodes[1].restarts, 1U);  // incarnation 5 heard once; 4 refused
  EXPECT_EQ(r.restarts, 1U);
  EXPECT_TRUE(r.evaluation.success);
}

TEST(Planning, UnconfirmedTreatsUnheardProvidersAsUnconfirmed) {
  core::TeamSolution plan;
  plan.robots.resize(4);
  plan.robots[1] = core::Assignment{{}, {core::Receipt{{}, 0}, core::Receipt{{}, 2}}};
  plan.robots[0] = core::Assignment{};
  const std::uint32_t key = 7, ok = key | planning::kConfirmedBit;
  const Time since = 100;
  using A = planning::Announced;
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, {}, since), 0);                 // nothing heard
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, std::vector<A>(4), since), 0);  // sized, never written
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, {A{ok, since}}, since), 2);     // 2 beyond the end
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, {A{ok, since}, {}, A{ok, since}}, since), kBroadcast);
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, {A{ok, since}, {}, A{ok, since - 1}}, since), 2);  // before the freeze
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, {A{key, since}, {}, A{ok, since}}, since), 0);     // not confirmed
  EXPECT_EQ(planning::unconfirmed(plan, 1, key, {A{ok + 1, since}, {}, A{ok, since}}, since), 0);  // another plan
  EXPECT_EQ(planning::unconfirmed(plan, 0, key, {}, since), kBroadcast);                           // receives nothing
  EXPECT_EQ(planning::unconfirmed(plan, 3, key, {}, since), kBroadcast);                           // holds no assignment
  EXPECT_EQ(planning::unconfirmed(plan, 9, key, {}, since), kBroadcast);                           // not in the plan
}

// Hand-built nodes match the runner under faults too (loss, a death mid-mission, several seeds):
// what a node keeps of heartbeats (vectors sized on demand) starts the same however it is built.
TEST(Actors, HandBuiltNodesMatchTheRunnerUnderFaults) {
  const core::Problem p = simple(3);
  const int n = p.size();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SimulatorOptions so;
    so.seed = seed;
    so.network.loss_probability = 0.1;
    so.faults.deaths.push_back({4, When{std::nullopt, 6.0}, std::nullopt});
    std::vector<NodeStats> stats;
    CentralOptions co;
    co.execution = short_mission();
    ReplicatedOptions ro;
    ro.execution = short_mission();
    const compare::TeamAssembly central = run_by_hand(
        p, stats,
        [&](int r, NodeStats& st) {
          return r == 0 ? make_central_base(knowledge_of(p, r), true, co, n, kForever, st)
                        : make_central_robot(knowledge_of(p, r), co, 0, kForever, st);
        },
        so);
    SimulatorOptions cso = so;
    cso.base = 0;
    const JudgedPlanning rc = judged_central(p, co, cso);
    EXPECT_EQ(central.solution, rc.solution) << "central, seed " << seed;
    EXPECT_EQ(central.mismatched, rc.mismatched) << seed;
    const compare::TeamAssembly replicated = run_by_hand(
        p, stats, [&](int r, NodeStats& st) { return make_replicated_robot(knowledge_of(p, r), ro, n, false, kForever, st); }, so);
    const JudgedPlanning rr = judged_replicated(p, ro, so);
    EXPECT_EQ(replicated.solution, rr.solution) << "replicated, seed " << seed;
    EXPECT_EQ(replicated.mismatched, rr.mismatched) << seed;
  }
}

// assemble_team: a receipt counts only when the provider believes it provides; failures
// propagate down relay chains; believing robots that are failed are the mismatch.
TEST(AssembleTeam, ReceiptsNeedTheProvidersBeliefAndPropagate) {
  const core::Problem p = simple();
  const JudgedPlanning r = judged_central(p, unlimited_central(), SimulatorOptions{});
  ASSERT_TRUE(r.evaluation.success);
  std::vector<std::optional<Belief>> beliefs;
  for (int x = 0; x < p.size(); ++x) {
    Belief b;
    b.own = r.solution.robots[static_cast<std::size_t>(x)];
    for (int y = 0; y < p.size(); ++y)
      for (const auto& rc : r.solution.robots[static_cast<std::size_t>(y)]->receive)
        if (rc.from == x) b.provides.push_back({y, rc.item});
    beliefs.push_back(b);
  }
  compare::TeamAssembly all = compare::assemble_team(p, beliefs);
  EXPECT_EQ(all.solution, r.solution);
  EXPECT_EQ(all.belief_mismatch(), 0);
  // A helper that does not believe it helps: its receivers are failed, and they are the mismatch.
  int helper = -1;
  std::set<int> helped;
  for (int y = 0; y < p.size(); ++y)
    for (const auto& rc : r.solution.robots[static_cast<std::size_t>(y)]->receive) {
      if (helper < 0) helper = rc.from;
      if (rc.from == helper) helped.insert(y);
    }
  ASSERT_GE(helper, 0);
  auto forgetful = beliefs;
  forgetful[static_cast<std::size_t>(helper)]->provides.clear();
  const compare::TeamAssembly a = compare::assemble_team(p, forgetful);
  EXPECT_TRUE(a.evaluation.valid);
  EXPECT_EQ(std::set<int>(a.mismatched.begin(), a.mismatched.end()), helped);
  for (int y : helped) EXPECT_FALSE(a.solution.robots[static_cast<std::size_t>(y)]);
  // A dead helper reports nothing: the same receivers fail, the helper is not a mismatch.
  auto dead = beliefs;
  dead[static_cast<std::size_t>(helper)].reset();
  const compare::TeamAssembly d = compare::assemble_team(p, dead);
  EXPECT_EQ(std::set<int>(d.mismatched.begin(), d.mismatched.end()), helped);
  EXPECT_FALSE(d.solution.robots[static_cast<std::size_t>(helper)]);
}

// --- the same agents on every runtime (runtime_fixture.hpp): protocol outcomes only ---------------

class PlanningOnEveryRuntime : public fixture::EveryRuntime {};
ASYMTRE_ON_EVERY_RUNTIME(PlanningOnEveryRuntime);

void expect_every_robot_solved(const JudgedPlanning& r) {
  EXPECT_EQ(r.network.reason, StopReason::kQuiet);
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.evaluation.success);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_TRUE(r.without_plan.empty());
  EXPECT_TRUE(r.waiting.empty());
}

TEST_P(PlanningOnEveryRuntime, CentralEveryRobotSolvedAndValidated) {
  expect_every_robot_solved(judged_central(simple(), CentralOptions{}, on_runtime()));
}

TEST_P(PlanningOnEveryRuntime, CentralStationNodeWithKnowledgeOfItsOwn) {
  CentralOptions o;
  o.station_node = true;
  const JudgedPlanning r = judged_central(simple(), o, on_runtime());
  expect_every_robot_solved(r);
  ASSERT_EQ(r.nodes.size(), 6u);
  EXPECT_GT(r.nodes[5].plans, 0u);  // the station planned
}

TEST_P(PlanningOnEveryRuntime, ReplicatedEveryRobotAgreesAndIsSolved) {
  const JudgedPlanning r = judged_replicated(simple(), ReplicatedOptions{}, on_runtime());
  expect_every_robot_solved(r);
  EXPECT_TRUE(r.agreement);
}

TEST_P(PlanningOnEveryRuntime, ReplicatedConsistencyRoundsUnderLossStayValid) {
  SimulatorOptions so;
  so.seed = 3;
  so.network.loss_probability = 0.1;
  ReplicatedOptions o;
  o.consistency_rounds = 2;
  const JudgedPlanning r = judged_replicated(simple(), o, on_runtime(so));
  EXPECT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_GT(r.consistency_messages, 0u);
}

TEST_P(PlanningOnEveryRuntime, CentralHelperDeathDuringExecutionIsReplannedWithoutIt) {
  const core::Problem p = simple();
  CentralOptions o;
  o.execution = short_mission();
  const RobotId helper = 4;  // the type IV robot guides the type II robots in every optimum
  SimulatorOptions so;
  so.network.outages = {{helper, seconds(3.0), std::nullopt}};
  const JudgedPlanning r = judged_central(p, o, on_runtime(so));
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_EQ(r.evaluation.solved, solvable_without(p, helper));
  EXPECT_EQ(relying_on(r.solution, helper), 0);
  EXPECT_GT(r.detections, 0u);
}

TEST_P(PlanningOnEveryRuntime, CentralFallbackElectsANewBaseWhenTheBaseDies) {
  const core::Problem p = simple();
  CentralOptions o;
  o.execution = short_mission();
  o.fallback = true;
  SimulatorOptions so;
  so.network.outages = {{0, seconds(3.0), std::nullopt}};
  const JudgedPlanning r = judged_central(p, o, on_runtime(so));
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_GE(r.elections, 1u);
  EXPECT_EQ(r.evaluation.solved, solvable_without(p, 0));
}

TEST_P(PlanningOnEveryRuntime, ReplicatedSurvivorsReplanAfterADeath) {
  const core::Problem p = simple();
  ReplicatedOptions o;
  o.execution = short_mission();
  SimulatorOptions so;
  so.network.outages = {{4, seconds(3.0), std::nullopt}};
  const JudgedPlanning r = judged_replicated(p, o, on_runtime(so));
  ASSERT_TRUE(r.evaluation.valid);
  EXPECT_TRUE(r.mismatched.empty());
  EXPECT_TRUE(r.agreement);
  EXPECT_EQ(r.evaluation.solved, solvable_without(p, 4));
}

}  // namespace
}  // namespace asymtre::distributed
