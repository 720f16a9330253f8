// The paper (Sec. II.E, Table V) says the anytime search over all robot orderings finds the
// optimum given enough time. With greedy configuration per ordering it does not: these are
// shrunk counter-examples from the property test (paper/centralized.md explains them).
#include <gtest/gtest.h>

#include <algorithm>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/centralized/exact.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

// The paper's simple case (r1 I, r2 II, r3 II, r4 III, r5 IV) with k = 1, a maximum coalition
// size of 3 (centralized ASyMTRe's "maximum cooperation size"), no penalty, and r1's CS1 a
// little more expensive (cost 1.5 instead of 1), so its service is strictly worse than the
// same F1 -> F2 transfer from the IV or from a helped II.
core::Scenario capped_transport() {
  auto b = core::testing::transport_builder();
  core::Parameters p;
  p.w = 0.5;
  p.max_to_help = 1;
  p.max_coalition_size = 3;
  p.coalition_penalty = 0.0;
  b.parameters(p);
  b.robot("r1", "I").robot("r2", "II").robot("r3", "II").robot("r4", "III").robot("r5", "IV");
  b.override_schema("r1", "CS1", 1.5, 0.9);
  return b.build();
}

TEST(PaperClaim, AllOrderingsMissTheOptimumOnTheCappedTransportTeam) {
  const core::Problem p(capped_transport());
  const AnytimeSearch::Summary any = AnytimeSearch::solve(p, {});
  ASSERT_TRUE(any.evaluation.valid);
  EXPECT_EQ(any.termination, TerminationKind::kExhausted);
  EXPECT_EQ(any.orderings, 3);  // II, II, III as a multiset
  EXPECT_EQ(any.evaluation.solved, 4);

  const ExactSearch::Summary ex = ExactSearch::solve(p, {});
  ASSERT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
  EXPECT_EQ(ex.evaluation.solved, 5);
  EXPECT_EQ(brute_force(p).evaluation.solved, 5);
  // The optimum: IV -> II and the chain I -> III -> II (sizes 2 and 3).
  const auto& iii = ex.best.robots[3];
  ASSERT_TRUE(iii);
  ASSERT_EQ(iii->receive.size(), 1u);
  EXPECT_EQ(iii->receive[0].from, 0);

  // Every one of the 5! robot orderings, not only the class orderings, fails one robot.
  std::vector<core::RobotIdx> order = heuristic_order(p);
  std::sort(order.begin(), order.end());
  do {
    EXPECT_EQ(configure(p, order).solved, 4);
  } while (std::next_permutation(order.begin(), order.end()));
}

// Three robots: a type that only sends F1 (r2: cheap PS0, Q 0.3), one whose own Q is 0 anyway
// (r4), and one that needs F1 (r5). The receiver greedily takes the better service from r2,
// dragging r2 into a penalized coalition; the optimum takes r4, whose Q is floored at 0.
core::Scenario penalty_externality() {
  core::ScenarioBuilder b("penalty-externality");
  b.info("F1", true)
      .info("done")
      .ps("PS0", {}, {{}}, {"F1"}, 0, 1.0)
      .ps("PS2", {"E0"}, {{}}, {"F1"}, 3, 1.0)
      .cs("CS0", {"comm"}, {{"F1", "F1"}}, 2, 1.0)
      .ms("MS0", {}, {{"F1"}}, {"done"}, 3, 0.9)
      .type("T0", {"comm"}, {"PS0", "CS0", "MS0"})
      .type("T1", {"comm"}, {"CS0", "MS0"})
      .type("T2", {"E0", "comm"}, {"PS2", "CS0", "MS0"})
      .robot("r2", "T0")
      .robot("r4", "T2")
      .robot("r5", "T1")
      .task({"MS0"});
  core::Parameters p;
  p.w = 0.3;
  p.max_to_help = 1;
  p.coalition_penalty = 0.2;
  b.parameters(p);
  return b.build();
}

TEST(PaperClaim, GreedyIgnoresThePenaltyItImposesOnItsProvider) {
  const core::Problem p(penalty_externality());
  const AnytimeSearch::Summary any = AnytimeSearch::solve(p, {});
  const ExactSearch::Summary ex = ExactSearch::solve(p, {});
  ASSERT_TRUE(any.evaluation.valid);
  EXPECT_EQ(any.termination, TerminationKind::kExhausted);
  EXPECT_EQ(any.evaluation.solved, 3);
  EXPECT_EQ(ex.evaluation.solved, 3);
  EXPECT_NEAR(any.evaluation.quality, 0.2 / 3, 1e-12);  // r2 0.1, r5 0.1
  EXPECT_NEAR(ex.evaluation.quality, 0.3 / 3, 1e-12);   // r2 0.3, r4 and r5 floored at 0
  EXPECT_NEAR(brute_force(p).evaluation.quality, 0.1, 1e-12);
  EXPECT_EQ(ex.best.robots[2]->receive[0].from, 1);
}

}  // namespace
}  // namespace asymtre::centralized
