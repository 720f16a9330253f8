#include "asymtre/compare/trial_runner.hpp"

#include <set>

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {
namespace {

using nlohmann::json;

core::Scenario simple() { return core::parse_scenario(core::transport_simple_json()); }

ExperimentSpec spec_of(std::vector<SpecMethod> methods, std::vector<std::uint64_t> seeds = {1}) {
  ExperimentSpec s;
  s.base = simple();
  s.methods = std::move(methods);
  s.seeds = std::move(seeds);
  s.order = "identity";
  return s;
}

// A faults axis of the given values ({"name", "faults", "loss"?, "change"?}).
void faults_axis(ExperimentSpec& s, std::vector<json> values) {
  SweepAxis a;
  a.name = "faults";
  a.target = AxisTarget::kFaults;
  a.values = std::move(values);
  s.sweep.push_back(std::move(a));
}

// The formulas of trial_row.hpp on a hand-made judged run: 5 robots, robot 2 left the team,
// robot 4 died, 3 robots judged solved.
TEST(TrialRow, EveryFigureHasOneFormula) {
  const core::Problem p(simple());
  Trial t;
  t.change = distributed::TeamChange{distributed::TeamChangeKind::kLeave, 2, -1, 12.0};
  Result r;
  r.method = "m";
  r.seed = 9;
  r.status = Status::kPartial;
  r.evaluation.valid = true;
  r.evaluation.solved = 3;
  r.evaluation.quality = 0.5;
  r.summary.alive = {1, 1, 1, 1, 0};
  r.summary.figures.messages = 10;
  r.summary.figures.bytes = 115;
  Reference ref;
  ref.proven = true;
  ref.quality = 0.8;
  const TrialRow row = make_row(p, t, r, &ref);
  EXPECT_EQ(row.team, 4);                                // n - the leaver
  EXPECT_DOUBLE_EQ(row.solved_fraction, 3.0 / 4.0);      // solved / team
  EXPECT_EQ(row.survivors, 3);                           // neither the leaver nor the dead
  EXPECT_DOUBLE_EQ(row.survivors_solved_fraction, 1.0);  // min(1, 3 / 3)
  EXPECT_TRUE(row.survivors_success);
  EXPECT_FALSE(row.gap.has_value());  // a team change: no gap
  const json j = row.to_json();
  EXPECT_DOUBLE_EQ(j["mean_message_size"].get<double>(), 11.5);
  for (const auto& k : required_row_fields()) EXPECT_TRUE(j.contains(k)) << k;
  // Without the change: the gap against the proven optimum, and the clamp at work (4 judged
  // solved, one of them dead: survivors 4, fraction 1, not 5/4).
  r.evaluation.solved = 5;
  r.summary.alive = {1, 1, 1, 1, 0};
  const TrialRow whole = make_row(p, Trial{}, r, &ref);
  EXPECT_EQ(whole.team, 5);
  EXPECT_EQ(whole.survivors, 4);
  EXPECT_DOUBLE_EQ(whole.survivors_solved_fraction, 1.0);
  ASSERT_TRUE(whole.gap.has_value());
  EXPECT_NEAR(*whole.gap, (0.8 - 0.5) / 0.8, 1e-12);
}

TEST(TrialRunner, LosslessPlannersAreOptimalAgainstTheReference) {
  ExperimentSpec s = spec_of({{"central", "central", {{"operations", 1'000'000'000'000}}},
                              {"replicated", "replicated", {{"operations", 1'000'000'000'000}}},
                              {"asymtre-d", "asymtre-d", json::object()}},
                             {1, 2});
  s.reference_nodes = 100000;
  ASSERT_EQ(s.trials(), 6u);
  std::size_t rows = 0;
  for (std::size_t i = 0; i < s.trials(); ++i, ++rows) {
    const TrialRow row = run_trial(s, i);
    EXPECT_TRUE(row.valid) << row.method;
    EXPECT_EQ(row.belief_mismatch, 0) << row.method;
    EXPECT_TRUE(row.invariant_violations.empty()) << row.method;
    ASSERT_TRUE(row.gap.has_value()) << row.method;
    if (row.method != "asymtre-d") {
      EXPECT_NEAR(*row.gap, 0.0, 1e-9) << row.method;
    }
    // The method-specific figures come from the method, none from elsewhere.
    EXPECT_EQ(row.method_figures.reply_spread.has_value(), row.method == "asymtre-d") << row.method;
    EXPECT_EQ(row.method_figures.agreement.has_value(), row.method != "asymtre-d") << row.method;
    EXPECT_TRUE(row.method_figures.collisions.has_value()) << row.method;
  }
  EXPECT_EQ(rows, s.trials());
}

TEST(TrialRunner, RowsDoNotDependOnWhatRanBefore) {
  const ExperimentSpec s = spec_of({{"asymtre-d", "asymtre-d", json::object()}}, {1, 2, 3});
  json a = run_trial(s, 2).to_json(), b;
  (void)run_trial(s, 0);
  b = run_trial(s, 2).to_json();
  a.erase("timing");
  b.erase("timing");
  EXPECT_EQ(a, b);
}

// Table V's "base station dies collecting" strikes before central's base has planned; plain
// central is then left without a plan, the fallback elects a new base.
TEST(TrialRunner, BaseDeathCollectingStrikesBeforeThePlan) {
  ExperimentSpec s = spec_of({{"central", "central", json::object()}, {"central-fallback", "central-fallback", json::object()}}, {1, 2, 3});
  s.retransmission = distributed::RetransmissionPolicy::central_default();
  faults_axis(s, {json{{"name", "base_death"}, {"faults", {{"base_death", {{"at", "mid_negotiation"}}}}}}});
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const core::Problem problem(simple());
    Trial t;
    t.seed = seed;
    t.retransmission = s.retransmission;
    t.faults.base_death = distributed::When{distributed::Moment::kFirstReply, 0.0};
    std::optional<double> died, planned;
    t.trace = [&](const distributed::TraceEvent& e) {
      if (e.event == distributed::TraceKind::kDie && !died) died = distributed::to_seconds(e.time);
      if (e.event == distributed::TraceKind::kSend && !planned)
        if (const auto* m = std::get_if<distributed::capwire::Message>(&e.message))
          if (std::holds_alternative<distributed::capwire::SolutionPlan>(*m)) planned = distributed::to_seconds(e.time);
    };
    (void)run_method(*builtin_methods().find("central"), problem, json::object(), t);
    ASSERT_TRUE(died) << seed;
    EXPECT_FALSE(planned) << seed << ": the base planned at " << *planned << " s, died at " << *died << " s";
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const TrialRow plain = run_trial(s, i), fallback = run_trial(s, 3 + i);
    EXPECT_EQ(plain.solved, 0) << i;
    EXPECT_TRUE(plain.invariant_violations.empty()) << i;
    EXPECT_EQ(fallback.solved, fallback.survivors) << i;
    EXPECT_EQ(plain.point["faults"], "base_death");
  }
}

TEST(TrialRunner, RandomRobotsAndTeamChangesAreDrawnFromTheSeed) {
  const core::Scenario s = simple();
  const json faults{{"deaths", {{{"robot", "random"}, {"at", "after_confirm"}}}}};
  std::set<std::string> victims;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const json a = draw_random_robots(faults, s, seed), b = draw_random_robots(faults, s, seed);
    EXPECT_EQ(a, b);
    ASSERT_GE(s.find_robot(a["deaths"][0]["robot"].get<std::string>()), 0);
    victims.insert(a["deaths"][0]["robot"].get<std::string>());
  }
  EXPECT_GE(victims.size(), 3u);  // 20 draws over 5 robots
  const auto c = draw_team_change(json{{"kind", "sensor_loss"}, {"at", 12}}, s, 4, "v");
  ASSERT_TRUE(c);
  EXPECT_GE(c->robot, 1);  // never central's base
  EXPECT_GE(c->sensor, 0);
  EXPECT_EQ(c->at, 12.0);
  EXPECT_FALSE(draw_team_change(json(nullptr), s, 4, "v"));
  for (const auto& [bad, message] : std::vector<std::pair<json, std::string>>{
           {json{{"kind", "explode"}, {"at", 1}}, "v.kind: \"explode\" is not one of sensor_loss, join, leave"},
           {json{{"kind", "join"}, {"at", 0}}, "v.at: required, seconds in (0, 1000000.0]"},
           {json{{"kind", "join"}, {"at", 1}, {"who", 2}}, "v.who: unknown key (known: kind, at)"},
           {json{{"at", 1}}, "v.kind: required, a string"},
           {json(3), "v: must be {\"kind\": \"sensor_loss\" | \"join\" | \"leave\", \"at\": seconds}"}}) {
    try {
      (void)draw_team_change(bad, s, 1, "v");
      ADD_FAILURE() << bad.dump();
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
}

TEST(TrialRunner, AFaultsValueCarriesLossAndATeamChange) {
  ExperimentSpec s = spec_of({{"central", "central", json::object()}}, {1});
  faults_axis(s, {json{{"name", "loss"}, {"faults", json::object()}, {"loss", 0.3}},
                  json{{"name", "leave"}, {"faults", json::object()}, {"change", {{"kind", "leave"}, {"at", 12}}}}});
  const TrialRow lossy = run_trial(s, 0), leave = run_trial(s, 1);
  EXPECT_FALSE(lossy.team_changed);
  EXPECT_TRUE(lossy.quality_fault_free.has_value());  // a faulted trial has its fault-free twin
  EXPECT_TRUE(leave.team_changed);
  EXPECT_EQ(leave.team, 4);
  EXPECT_GT(leave.maintenance_messages, 0u);
}

// A method of the caller's own registry runs through the same runner.
class Idle final : public Method {
 public:
  std::string id() const override { return "idle"; }
  std::string description() const override { return "does nothing"; }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  Summary solve(const core::Problem& problem, const Params&, const Trial&) const override {
    Summary s;
    s.solution.robots.resize(static_cast<std::size_t>(problem.size()));
    s.figures.operations = 7;
    return s;
  }

 private:
  ParamSet params_;
};

// Teams nobody here wrote: random schema libraries (alternatives, chains, caps, several motor
// schemas) under no fault and 10 % loss, every registered method. Every trial must come back as
// a row (a runner that drops rows fails here), valid, with no broken invariant; without loss no
// robot may believe wrongly.
TEST(TrialRunner, RandomLibrariesAreValidForEveryMethod) {
  const MethodRegistry& registry = builtin_methods();
  std::size_t rows = 0, lossless = 0;
  for (std::uint64_t lib = 1; lib <= 8; ++lib) {
    ExperimentSpec s;
    s.base = core::random_library(lib);
    for (const std::string& id : registry.ids()) s.methods.push_back({id, id, json::object()});
    s.seeds = {1, 2};
    faults_axis(s, {{{"name", "none"}, {"faults", json::object()}}, {{"name", "loss10"}, {"faults", json::object()}, {"loss", 0.1}}});
    ASSERT_EQ(s.trials(), registry.ids().size() * 2 * 2);
    for (std::size_t i = 0; i < s.trials(); ++i) {
      const TrialRow row = run_trial(s, i);
      ++rows;
      const std::string where = "library " + std::to_string(lib) + " trial " + std::to_string(i) + " " + row.method;
      EXPECT_FALSE(row.method.empty()) << where;
      EXPECT_TRUE(row.valid) << where;
      EXPECT_TRUE(row.invariant_violations.empty()) << where << ": " << row.invariant_violations.front();
      if (row.point.value("faults", "") == "none") {
        ++lossless;
        EXPECT_EQ(row.belief_mismatch, 0) << where;
      }
    }
  }
  EXPECT_EQ(rows, builtin_methods().ids().size() * 8 * 2 * 2);
  EXPECT_EQ(lossless, rows / 2);
}

TEST(TrialRunner, RunsAMethodOfAnotherRegistry) {
  MethodRegistry registry;
  registry.add(std::make_unique<Idle>());
  const ExperimentSpec s = spec_of({{"mine", "idle", json::object()}});
  const TrialRow row = run_trial(s, 0, registry);
  EXPECT_EQ(row.method, "mine");
  EXPECT_EQ(row.operations, 7u);
  EXPECT_EQ(row.solved, 0);
  EXPECT_THROW((void)run_trial(spec_of({{"central", "central", json::object()}}), 0, registry), core::InputError);
}

}  // namespace
}  // namespace asymtre::compare
