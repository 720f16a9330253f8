#include "asymtre/compare/harness.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "asymtre/compare/stats.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {
namespace {

TEST(Aggregate, HandMadeRows) {
  std::vector<TrialRow> rows;
  const double q[] = {1.0, 0.8, 0.6};
  for (int i = 0; i < 3; ++i) {
    TrialRow r;
    r.method = "central";
    r.scenario = "s";
    r.fault = "none";
    r.n = 5;
    r.valid = true;
    r.success = i != 2;
    r.quality = q[i];
    r.messages = static_cast<std::uint64_t>(10 * (i + 1));
    if (i < 2) r.gap = 0.1 * i;
    rows.push_back(r);
  }
  TrialRow other = rows[0];
  other.method = "replicated";
  rows.push_back(other);
  const auto aggs = aggregate(rows);
  ASSERT_EQ(aggs.size(), 2U);
  const Aggregate& a = aggs[0];
  EXPECT_EQ(a.method, "central");
  EXPECT_EQ(a.trials, 3U);
  EXPECT_NEAR(a.quality.mean, 0.8, 1e-12);
  EXPECT_NEAR(a.quality.stddev, 0.2, 1e-12);
  EXPECT_NEAR(a.quality.ci95_half, 4.302652730 * 0.2 / std::sqrt(3.0), 1e-8);  // t(0.975, 2)
  EXPECT_NEAR(a.success.mean, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(a.messages.mean, 20.0, 1e-12);
  EXPECT_EQ(a.gap.count, 2U);
  EXPECT_NEAR(a.gap.mean, 0.05, 1e-12);
  EXPECT_EQ(aggs[1].trials, 1U);
}

HarnessSpec small_spec(int copies) {
  HarnessSpec spec;
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  spec.scenarios.push_back({"simple", copies == 1 ? base : core::replicate_team(base, copies)});
  spec.seeds = {1, 2};
  spec.faults = standard_faults();
  return spec;
}

TEST(Harness, EverySolutionValidAndLosslessCentralIsOptimal) {
  HarnessSpec spec = small_spec(1);
  for (auto& m : spec.methods)
    if (m.method != "asymtre-d") m.params["operations"] = 1'000'000'000'000;  // run to proof
  const HarnessResult r = run_harness(spec);
  ASSERT_EQ(r.rows.size(), 1U * 4 * standard_faults().size() * 2);
  ASSERT_TRUE(r.references[0].proven);
  for (const auto& row : r.rows) {
    EXPECT_TRUE(row.valid) << row.method << " " << row.fault << " " << row.seed;
    if (row.fault == "none") {
      EXPECT_EQ(row.belief_mismatch, 0) << row.method << " " << row.seed;
    }
    if (row.fault == "none" && row.method != "asymtre-d") {
      ASSERT_TRUE(row.gap);
      EXPECT_NEAR(*row.gap, 0.0, 1e-9) << row.method;
    }
  }
}

TEST(Harness, RandomScenariosAreValidForEveryMethod) {
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  HarnessSpec spec;
  for (std::uint64_t s = 1; s <= 3; ++s) {
    core::RandomTeamOptions ro;
    ro.n = 7;
    ro.seed = s;
    ro.cost_jitter = 0.3;
    spec.scenarios.push_back({"random" + std::to_string(s), core::random_team(base, ro)});
  }
  FaultSchedule loss;
  loss.name = "loss10";
  loss.loss = 0.1;
  spec.faults = {FaultSchedule{}, loss};
  const HarnessResult r = run_harness(spec);
  for (const auto& row : r.rows) EXPECT_TRUE(row.valid) << row.method << " " << row.scenario << " " << row.fault;
}

TEST(Harness, ResultsDoNotDependOnThreadCount) {
  HarnessSpec spec = small_spec(2);
  spec.faults = maintenance_faults();
  spec.faults.push_back(standard_faults()[1]);
  const HarnessResult one = run_harness(spec);
  spec.threads = 3;
  const HarnessResult three = run_harness(spec);
  ASSERT_EQ(one.rows.size(), three.rows.size());
  for (std::size_t i = 0; i < one.rows.size(); ++i) {
    nlohmann::json a = one.rows[i].to_json(), b = three.rows[i].to_json();
    a.erase("cpu_seconds");
    b.erase("cpu_seconds");
    EXPECT_EQ(a, b) << i;
  }
  const auto rep = report_json(spec, one, Provenance{});
  EXPECT_EQ(rep["version"], kReportVersion);
  EXPECT_EQ(rep["trials"].size(), one.rows.size());
}

// Table V's "base station dies collecting" line strikes before central's base has planned (at
// 0.5 s it struck after the plan was out: with every robot known the base plans within 1 ms).
TEST(Harness, BaseDeathCollectingStrikesBeforeThePlan) {
  const auto faults = standard_faults();
  const auto f = std::find_if(faults.begin(), faults.end(), [](const FaultSchedule& x) { return x.name == "base_death"; });
  ASSERT_NE(f, faults.end());
  const core::Problem problem(core::parse_scenario(core::transport_simple_json()));
  const ScenarioCase sc{"simple", problem.scenario()};
  const Reference ref = compute_reference(problem, 100000);
  const auto policy = distributed::RetransmissionPolicy::central_default();  // Table V's
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Trial t;
    t.seed = seed;
    t.retransmission = policy;
    t.faults.base_death = distributed::When{f->kill_moment, f->kill_at};
    std::optional<double> died, planned;
    t.trace = [&](const distributed::TraceEvent& e) {
      if (e.event == distributed::TraceKind::Die && !died) died = distributed::to_seconds(e.time);
      if (e.event == distributed::TraceKind::Send && !planned)
        if (const auto* m = std::get_if<distributed::capwire::Message>(&e.message))
          if (std::holds_alternative<distributed::capwire::SolutionPlan>(*m)) planned = distributed::to_seconds(e.time);
    };
    (void)run_method(*builtin_methods().find("central"), problem, nlohmann::json::object(), t);
    ASSERT_TRUE(died) << seed;
    EXPECT_FALSE(planned) << seed << ": the base planned at " << *planned << " s, died at " << *died << " s";
    // Plain central is then left without a plan; the fallback elects a new base.
    const TrialRow plain = run_trial(sc, ref, {"central", "central", nlohmann::json::object()}, *f, seed, false, policy);
    EXPECT_EQ(plain.solved, 0) << seed;
    EXPECT_TRUE(plain.invariant_violations.empty()) << seed;
    const TrialRow fallback = run_trial(sc, ref, {"central-fallback", "central-fallback", nlohmann::json::object()}, *f, seed, false, policy);
    EXPECT_EQ(fallback.solved, fallback.alive) << seed;
  }
}

TEST(Harness, BadSpecsAreRejected) {
  HarnessSpec spec = small_spec(1);
  spec.methods = {{"telepathy", "telepathy", nlohmann::json::object()}};
  EXPECT_NE(spec.validate().find("methods[0].method: unknown method \"telepathy\""), std::string::npos) << spec.validate();
  spec.methods = {{"c", "central", {{"loss", 2}}}};
  EXPECT_EQ(spec.validate(), "methods[0].params: --param loss: must be in [0.0, 1.0], got 2");
  spec.methods = {{"c", "central", nlohmann::json::object()}, {"c", "replicated", nlohmann::json::object()}};
  EXPECT_EQ(spec.validate(), "methods[1].label: \"c\" used twice");
  spec = small_spec(1);
  spec.faults[0].loss = 2.0;
  EXPECT_NE(spec.validate().find("loss"), std::string::npos);
  EXPECT_THROW(run_harness(spec), std::invalid_argument);
}

}  // namespace
}  // namespace asymtre::compare
