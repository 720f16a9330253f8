#include "asymtre/compare/invariants.hpp"

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {
namespace {

const core::Problem& simple() {
  static const core::Problem p(core::parse_scenario(core::transport_simple_json()));
  return p;
}

// The result as run_method leaves it: core's evaluation of its team solution.
Result evaluated(const core::Problem& p, Result r) {
  r.evaluation = core::evaluate(p, r.solution);
  return r;
}

// r5 (IV) alone, every other robot failed: valid, nobody relies on anybody.
Result one_solved() {
  Result s;
  s.solution = core::TeamSolution::all_failed(simple().size());
  for (int k = 0; k < static_cast<int>(simple().potential(4).size()); ++k)
    if (simple().potential(4)[static_cast<std::size_t>(k)].local()) {
      s.solution.robots[4] = core::make_assignment(simple(), 4, k, {});
      break;
    }
  return s;
}

TEST(Invariants, AHealthyRunBreaksNone) {
  const Result s = one_solved();
  EXPECT_TRUE(check_invariants(simple(), evaluated(simple(), s)).empty());
}

TEST(Invariants, EachBrokenOneIsNamed) {
  Result s = one_solved();
  s.waiting = {0, 1};
  s.mismatched = {2};
  s.summary.open_holds = 3;
  const auto v = check_invariants(simple(), evaluated(simple(), s));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], "robots left waiting (neither solved nor failed): r1, r2");
  EXPECT_EQ(v[1], "belief_mismatch 1: r3");
  EXPECT_EQ(v[2], "3 capacity holds outlive the run");
}

// A run its budget cut short has robots mid-negotiation: that is its status, not a broken
// invariant; what must hold at any moment still does.
TEST(Invariants, ABudgetStopIsNotLeftWaiting) {
  Result s = one_solved();
  s.waiting = {0, 1};
  s.mismatched = {2};
  s.summary.termination.kind = Termination::Kind::kBudget;
  const auto v = check_invariants(simple(), evaluated(simple(), s));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "belief_mismatch 1: r3");
}

// A death or sensor failure after the mission end cannot be detected in time (monitors stop
// there): a mismatch after one is counted, not a violation (soak seed 11 trial 616: asymtre-d's
// r4 died 1.1 s past the end, after confirming its receiver r5). One before the end still is.
TEST(Invariants, AMismatchAfterAFaultPastTheMissionEndIsNoViolation) {
  Result s = one_solved();
  s.mismatched = {2};
  s.summary.last_fault_at = 21.1;
  EXPECT_TRUE(check_invariants(simple(), evaluated(simple(), s), 20.0).empty());
  EXPECT_EQ(check_invariants(simple(), evaluated(simple(), s), 21.2), std::vector<std::string>{"belief_mismatch 1: r3"});
  EXPECT_EQ(check_invariants(simple(), evaluated(simple(), s)), std::vector<std::string>{"belief_mismatch 1: r3"});
  s.waiting = {0};  // only the mismatch is excused
  EXPECT_EQ(check_invariants(simple(), evaluated(simple(), s), 20.0),
            std::vector<std::string>{"robots left waiting (neither solved nor failed): r1"});
}

TEST(Invariants, ReliesOnADeadRobot) {
  const core::Problem& p = simple();
  // r2 (II) helped by r5 (IV), which is dead at the end.
  Result s;
  s.solution = core::TeamSolution::all_failed(p.size());
  bool placed = false;
  for (int k = 0; k < static_cast<int>(p.potential(1).size()) && !placed; ++k) {
    const auto& need = p.potential(1)[static_cast<std::size_t>(k)].receive;
    if (need.empty()) continue;
    s.solution.robots[1] = core::make_assignment(p, 1, k, std::vector<core::RobotIdx>(need.size(), 4));
    placed = true;
  }
  ASSERT_TRUE(placed);
  s.summary.alive = {1, 1, 1, 1, 0};
  const auto v = check_invariants(p, evaluated(p, s));
  ASSERT_GE(v.size(), 1u);
  EXPECT_EQ(v[0], "live robots rely on a dead one: r2");
}

TEST(Invariants, AnInvalidSolutionIsOne) {
  Result s = one_solved();
  s.solution.robots[1] = s.solution.robots[4];  // r2 (II) has no laser for what IV runs
  const auto v = check_invariants(simple(), evaluated(simple(), s));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].rfind("the team solution is invalid: ", 0), 0u) << v[0];
}

TEST(Invariants, DeathWatchSeesDeliveriesFromTheDead) {
  DeathWatch w(3);
  distributed::TraceRecord die;
  die.kind = distributed::TraceKind::kDie;
  die.from = 1;
  w.observe(die);
  distributed::TraceRecord d;
  d.kind = distributed::TraceKind::kDeliver;
  d.from = 1;
  d.to = 2;
  d.time = 1'500'000;
  w.observe(d);
  distributed::TraceRecord rev = die;
  rev.kind = distributed::TraceKind::kRevive;
  w.observe(rev);
  w.observe(d);  // alive again: fine
  ASSERT_EQ(w.violations().size(), 1u);
  EXPECT_EQ(w.violations()[0], "a message from dead robot #1 was delivered to #2 at 1.500000 s");
}

}  // namespace
}  // namespace asymtre::compare
