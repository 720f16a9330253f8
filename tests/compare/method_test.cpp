#include "asymtre/compare/method.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "tests/centralized/random_scenario.hpp"

namespace asymtre::compare {
namespace {

using nlohmann::json;

std::string input_error(const ParamSet& set, const json& given) {
  try {
    (void)set.validate(given, "m");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamSet, FillsDefaultsAndRejectsWhatIsNotDeclared) {
  ParamSet s;
  s.number("x", 0.5, 0, 1, "a fraction").integer("k", 3, 1, 10, "a count").boolean("b", nullptr, "a flag").string("o", nullptr, "text");
  const Params p = s.validate(json{{"k", 7}}, "m");
  EXPECT_EQ(p.number("x"), 0.5);
  EXPECT_EQ(p.integer("k"), 7);
  EXPECT_FALSE(p.has("b"));
  EXPECT_THROW((void)p.boolean("b"), std::logic_error);  // unset: reading it is a bug
  EXPECT_EQ(input_error(s, {{"y", 1}}), "--param y: unknown parameter for m (known: x, k, b, o)");
  EXPECT_EQ(input_error(s, {{"x", 1.5}}), "--param x: must be in [0.0, 1.0], got 1.5");
  EXPECT_EQ(input_error(s, {{"x", "a"}}), "--param x: expected a number, got \"a\"");
  EXPECT_EQ(input_error(s, {{"k", 2.5}}), "--param k: expected an integer in [1, 10], got 2.5");
  EXPECT_EQ(input_error(s, {{"k", 11}}), "--param k: must be in [1, 10], got 11");
  EXPECT_EQ(input_error(s, {{"k", 18446744073709551615ULL}}), "--param k: expected an integer in [1, 10], got 18446744073709551615");
  EXPECT_EQ(input_error(s, {{"b", 1}}), "--param b: expected true or false, got 1");
  EXPECT_EQ(input_error(s, {{"o", 3}}), "--param o: expected a string, got 3");
  EXPECT_EQ(input_error(s, {{"o", std::string(1000, 'z')}}), "");
  // A long value is cut in the message.
  const std::string long_msg = input_error(s, {{"x", std::string(1'000'000, 'q')}});
  EXPECT_LT(long_msg.size(), 120u);
  EXPECT_NE(long_msg.find("…"), std::string::npos);
  // Bytes that are not UTF-8 (found by the CLI fuzzer: the message itself threw) are shown replaced.
  EXPECT_EQ(input_error(s, {{"x", std::string("\xb0.5")}}), "--param x: expected a number, got \"\xef\xbf\xbd.5\"");
  EXPECT_THROW(s.number("x", 0, 0, 1, "again"), std::logic_error);
}

// A method that returns what it is told to, for the registry and the judgement.
class Fake final : public Method {
 public:
  Fake(std::string id, std::function<Summary(const core::Problem&)> fn) : id_(std::move(id)), fn_(std::move(fn)) {}
  std::string id() const override { return id_; }
  std::string description() const override { return "fake " + id_; }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  Summary solve(const core::Problem& p, const Params&, const Trial&) const override { return fn_(p); }

 private:
  std::string id_;
  std::function<Summary(const core::Problem&)> fn_;
  ParamSet params_;
};

Summary with(core::TeamSolution t) {
  Summary s;
  s.solution = std::move(t);
  return s;
}

core::Problem simple() { return core::Problem(core::parse_scenario(core::transport_simple_json())); }

TEST(MethodRegistry, OneRegistrationPerMethod) {
  MethodRegistry r;
  auto failed = [](const core::Problem& p) { return with(core::TeamSolution::all_failed(p.size())); };
  r.add(std::make_unique<Fake>("zeta", failed));
  r.add(std::make_unique<Fake>("alpha", failed));
  EXPECT_EQ(r.ids(), (std::vector<std::string>{"zeta", "alpha"}));  // registration order
  ASSERT_NE(r.find("alpha"), nullptr);
  EXPECT_EQ(r.find("alpha")->description(), "fake alpha");
  EXPECT_EQ(r.find("beta"), nullptr);
  EXPECT_THROW(r.add(std::make_unique<Fake>("zeta", failed)), std::logic_error);
  EXPECT_THROW(r.add(std::make_unique<Fake>("", failed)), std::logic_error);
  EXPECT_NE(r.describe().find("  alpha: fake alpha\n"), std::string::npos);
}

TEST(RunMethod, StatusComesFromCoresJudgement) {
  const core::Problem p = simple();
  const Fake failed("f", [](const core::Problem& q) { return with(core::TeamSolution::all_failed(q.size())); });
  EXPECT_EQ(run_method(failed, p, json::object(), {}).status, Status::kFailed);
  const Fake budget("b", [](const core::Problem& q) {
    Summary s = with(core::TeamSolution::all_failed(q.size()));
    s.termination = {Termination::Kind::kBudget, "out of budget"};
    return s;
  });
  const Result b = run_method(budget, p, json::object(), {});
  EXPECT_EQ(b.status, Status::kBudgetExhausted);
  EXPECT_EQ(b.to_json(p)["reason"], "out of budget");
  // A method that claims a robot runs a schema it does not have is judged invalid.
  const Fake liar("l", [](const core::Problem& q) {
    core::TeamSolution t = core::TeamSolution::all_failed(q.size());
    t.robots[1] = core::Assignment{{q.scenario().find_schema("PS1"), q.scenario().find_schema("PS2"), q.scenario().find_schema("MS1")}, {}};
    return with(t);
  });
  const Result r = run_method(liar, p, json::object(), {});
  EXPECT_EQ(r.status, Status::kInvalid);
  EXPECT_FALSE(r.evaluation.valid);
  EXPECT_EQ(r.to_json(p)["status"], "invalid");
  EXPECT_THROW((void)run_method(liar, p, json{{"x", 1}}, {}), core::InputError);
}

TEST(BuiltinMethods, TheIdsOfDesignSectionOneAndTheSearch) {
  EXPECT_EQ(builtin_methods().ids(),
            (std::vector<std::string>{"asymtre-d", "central", "replicated", "central-fallback", "exact", "search", "exact-mip"}));
  for (const auto& id : builtin_methods().ids()) {
    const Method* m = builtin_methods().find(id);
    EXPECT_EQ(m->simulated(), id != "exact" && id != "search" && id != "exact-mip") << id;
    for (const auto& spec : m->params().specs()) EXPECT_FALSE(spec.doc.empty()) << id << " " << spec.name;
  }
}

// Held-out style: random type libraries (tests/centralized/random_scenario.hpp) and jittered
// random teams of the paper's types. Every method gives a solution core accepts, and without
// faults no robot believes it is solved when it is not.
TEST(BuiltinMethods, EveryMethodOnRandomScenariosIsValidWithoutBeliefMismatch) {
  std::vector<core::Scenario> scenarios;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) scenarios.push_back(centralized::testing::random_scenario(seed));
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    core::RandomTeamOptions o;
    o.n = 9;
    o.seed = seed;
    o.cost_jitter = 0.3;
    o.probability_jitter = 0.1;
    scenarios.push_back(core::random_team(base, o));
  }
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const core::Problem p(scenarios[i]);
    const Result exact = run_method(*builtin_methods().find("exact"), p, json::object(), {});
    ASSERT_EQ(exact.summary.details["proof"], "proven_optimal") << i;
    for (const auto& id : builtin_methods().ids()) {
      Trial t;
      t.seed = 100 + i;
      const Result r = run_method(*builtin_methods().find(id), p, json::object(), t);
      EXPECT_TRUE(r.evaluation.valid) << id << " scenario " << i;
      EXPECT_NE(r.status, Status::kInvalid) << id << " scenario " << i;
      EXPECT_EQ(r.belief_mismatch(), 0) << id << " scenario " << i;
      EXPECT_GE(core::compare(exact.evaluation, r.evaluation), 0) << id << " beats the proven optimum on scenario " << i;
      bool needs_help = false;
      for (int x = 0; x < p.size(); ++x) needs_help = needs_help || (!p.self_sufficient(x) && !p.potential(x).empty());
      if (builtin_methods().find(id)->simulated() && (needs_help || id != std::string("asymtre-d"))) {
        EXPECT_GT(r.summary.figures.messages, 0u) << id << " scenario " << i;
      }
    }
  }
}

// Under 30 % loss a lost confirmation leaves robots believing they are helped: the framework
// must show it (fixing it is the faults issue's job).
TEST(BuiltinMethods, BeliefMismatchUnderLossIsCounted) {
  const core::Problem p = simple();
  int mismatched_runs = 0, successes = 0, repaired_mismatches = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Trial t;
    t.seed = seed;
    t.network.loss_probability = 0.3;
    // With the execution phase (the default) lost confirmations are repaired: no mismatch.
    repaired_mismatches += run_method(*builtin_methods().find("asymtre-d"), p, json::object(), t).belief_mismatch();
    // The paper's protocol (negotiation only) leaves them.
    const Result r = run_method(*builtin_methods().find("asymtre-d"), p, json{{"execution", false}}, t);
    EXPECT_TRUE(r.evaluation.valid) << seed;
    const json j = r.to_json(p);
    EXPECT_EQ(j["belief_mismatch"], j["mismatched"].size()) << seed;
    // Every mismatched robot believes it is solved and is failed in the assembly.
    for (core::RobotIdx m : r.mismatched) {
      EXPECT_FALSE(r.solution.robots[static_cast<std::size_t>(m)]) << seed;
      EXPECT_TRUE(r.summary.figures.robots[static_cast<std::size_t>(m)].believes_solved) << seed;
    }
    mismatched_runs += r.belief_mismatch() > 0 ? 1 : 0;
    successes += r.evaluation.success ? 1 : 0;
  }
  EXPECT_GT(mismatched_runs, 0);
  EXPECT_LT(successes, 40);
  EXPECT_GE(successes + mismatched_runs, 40) << "every failed run here is a lost-message mismatch";
  EXPECT_EQ(repaired_mismatches, 0);
}

TEST(BuiltinMethods, SimulatedMethodsShareTheTrialsNetworkAndTrace) {
  const core::Problem p = simple();
  for (const auto& id : {"asymtre-d", "central", "replicated"}) {
    Trial t;
    std::size_t sends = 0, decoded = 0;
    t.trace = [&](const distributed::TraceEvent& e) {
      if (e.event != distributed::TraceKind::kSend) return;
      ++sends;
      decoded += e.type.empty() ? 0 : 1;
    };
    const Result r = run_method(*builtin_methods().find(id), p, json::object(), t);
    EXPECT_EQ(sends, r.summary.figures.messages) << id;
    EXPECT_EQ(decoded, sends) << id << ": every message of every protocol decodes in the typed trace";
    // The same loss for every method, from the trial: lossy runs lose messages.
    t.network.loss_probability = 1.0;
    const Result lost = run_method(*builtin_methods().find(id), p, json::object(), t);
    EXPECT_EQ(lost.summary.details["network"]["deliveries"], 0) << id;
  }
}

// A simulation has an event budget: hostile timeouts cannot make an event storm run forever.
TEST(BuiltinMethods, SimulationsStopAtTheirEventBudget) {
  const core::Problem p = simple();
  const Result r = run_method(*builtin_methods().find("asymtre-d"), p, json{{"max_events", 50}}, {});
  EXPECT_EQ(r.status, Status::kBudgetExhausted);
  EXPECT_EQ(r.summary.termination.message, "stopped by its event budget (max_events) after 50 events");
  EXPECT_EQ(r.summary.details["network"]["events"], 50);
  for (const char* id : {"central", "replicated"}) {
    const Result c =
        run_method(*builtin_methods().find(id), core::Problem(core::replicate_team(p.scenario(), 4)), json{{"max_events", 10}}, {});
    EXPECT_EQ(c.status, Status::kBudgetExhausted) << id;
  }
  // A wall-clock budget too (the one machine-dependent limit, said in the reason).
  const Result w =
      run_method(*builtin_methods().find("replicated"), core::Problem(core::replicate_team(p.scenario(), 40)), json{{"budget_ms", 1}}, {});
  EXPECT_EQ(w.status, Status::kBudgetExhausted);
  EXPECT_EQ(w.summary.termination.message.rfind("stopped by its wall-clock budget (budget_ms)", 0), 0u) << w.summary.termination.message;
  // And a memory budget: messages in flight (receiver copies) at most.
  for (const auto& id : {"asymtre-d", "central", "replicated"}) {
    const Result m =
        run_method(*builtin_methods().find(id), core::Problem(core::replicate_team(p.scenario(), 4)), json{{"max_in_flight", 10}}, {});
    EXPECT_EQ(m.status, Status::kBudgetExhausted) << id;
    EXPECT_EQ(m.summary.termination.message.rfind("stopped by its memory budget (max_in_flight messages in flight)", 0), 0u)
        << m.summary.termination.message;
  }
}

// Trial::termination binds every method besides its own budgets (the searches poll it, their own
// tests show): CBC takes its wall time as the deadline, a simulation its wall time and its
// iteration budget as events.
TEST(BuiltinMethods, EveryMethodHonoursTheTrialsTermination) {
  const core::Problem p = simple();
  for (const char* id : {"asymtre-d", "central", "central-fallback", "replicated"}) {
    Trial t;
    t.termination = centralized::iteration_budget(40);
    const Result r = run_method(*builtin_methods().find(id), p, json::object(), t);
    EXPECT_EQ(r.status, Status::kBudgetExhausted) << id;
    EXPECT_EQ(r.summary.termination.message, "stopped by its event budget (max_events) after 40 events") << id;
    EXPECT_EQ(r.summary.details["network"]["events"], 40) << id;
    // The method's own, tighter budget still wins.
    EXPECT_EQ(run_method(*builtin_methods().find(id), p, json{{"max_events", 30}}, t).summary.details["network"]["events"], 30) << id;
  }
  const core::Problem big(core::replicate_team(p.scenario(), 40));
  for (const char* id : {"asymtre-d", "replicated"}) {
    Trial t;
    t.termination = centralized::wall_time(0.0);
    const Result w = run_method(*builtin_methods().find(id), big, json::object(), t);
    EXPECT_EQ(w.status, Status::kBudgetExhausted) << id;
    EXPECT_EQ(w.summary.termination.message.rfind("stopped by its wall-clock budget (budget_ms)", 0), 0u) << w.summary.termination.message;
  }
  // CBC's deadline: a 50-robot model is not closed within its default 10 s budget; with the
  // trial's 0.5 s it stops at half a second (a run that ignored it would take the 10 s).
  const core::Problem fifty(core::replicate_team(p.scenario(), 10));
  Trial wall;
  wall.termination = centralized::wall_time(0.5);
  const Result mip = run_method(*builtin_methods().find("exact-mip"), fifty, json::object(), wall);
  EXPECT_EQ(mip.status, Status::kBudgetExhausted) << mip.summary.termination.message;
  EXPECT_LT(mip.summary.figures.wall_seconds, 5.0);
}

// Every protocol's robot can be built for a runtime of its own (one process per robot), from the
// method's validated parameters; the other methods have no robots.
TEST(BuiltinMethods, EveryProtocolBuildsItsRobotsFromItsParameters) {
  const core::Problem problem(core::parse_scenario(core::transport_simple_json()));
  for (const std::string& id : builtin_methods().ids()) {
    const Method& m = *builtin_methods().find(id);
    const Params p = m.params().validate(nlohmann::json::object(), id, problem.scenario());
    std::optional<RobotNode> node = m.robot_node(problem, p, 1);
    ASSERT_EQ(node.has_value(), m.simulated()) << id;
    if (!node) continue;
    EXPECT_NE(node->agent, nullptr) << id;
    const RobotNode::Counters c = node->counters();
    EXPECT_EQ(c.messages, 0u) << id;  // nothing sent before its runtime starts it
    EXPECT_FALSE(c.solved_at.has_value()) << id;
  }
  const Method& central = *builtin_methods().find("central");
  const Params station = central.params().validate({{"station_node", true}}, "central", problem.scenario());
  EXPECT_THROW((void)central.robot_node(problem, station, 0), core::InputError);
}

}  // namespace
}  // namespace asymtre::compare
