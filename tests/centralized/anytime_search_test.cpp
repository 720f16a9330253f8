#include "asymtre/centralized/anytime_search.hpp"

#include <gtest/gtest.h>

#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/generator.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

TEST(AnytimeSearch, PotentialHelpersAndHeuristicOrder) {
  const core::Problem p(core::testing::transport_simple());
  // r1 I, r2 II, r3 II, r4 III, r5 IV. A II needs F1 (as F2 from a IV or a helped III): 2
  // helpers. A III needs F1 (IV, III's...) or F2 (from I, II, IV): all 4 others.
  const std::vector<int> pn = potential_helpers(p);
  EXPECT_EQ(pn[1], 2);
  EXPECT_EQ(pn[2], 2);
  EXPECT_EQ(pn[3], 4);
  // Self-sufficient robots (I, IV) are configured up front and are not in the ordering.
  EXPECT_EQ(heuristic_order(p), (std::vector<core::RobotIdx>{1, 2, 3}));
}

TEST(AnytimeSearch, SimpleCaseK2SolvesEveryone) {
  const core::Problem p(core::testing::transport_simple(2));
  const AnytimeSearch::Summary s = AnytimeSearch::solve(p, {});
  ASSERT_TRUE(s.evaluation.valid);
  EXPECT_TRUE(s.evaluation.success);
  EXPECT_EQ(s.orderings, 3);  // {II, II, III}: 3!/2!
  EXPECT_DOUBLE_EQ(s.ordering_space, 3.0);
  EXPECT_EQ(s.termination, TerminationKind::kExhausted);
  EXPECT_EQ(s.termination_name, "exhausted");
  EXPECT_GT(s.operations, 0);
  ASSERT_FALSE(s.trace.empty());
  for (std::size_t i = 1; i < s.trace.size(); ++i) {
    EXPECT_GE(s.trace[i].operations, s.trace[i - 1].operations);
    EXPECT_TRUE(s.trace[i].solved > s.trace[i - 1].solved ||
                (s.trace[i].solved == s.trace[i - 1].solved && s.trace[i].quality > s.trace[i - 1].quality));
  }
  EXPECT_NEAR(s.trace.back().quality, s.evaluation.quality, 1e-12);
  const ExactSearch::Summary ex = ExactSearch::solve(p, {});
  EXPECT_EQ(core::compare(s.evaluation, ex.evaluation), 0);
}

TEST(AnytimeSearch, NaiveEnumeratesEveryPermutation) {
  const core::Problem p(core::testing::transport_simple(2));
  AnytimeSearch::Options o;
  o.use_symmetry = false;
  o.stop_at_proven_optimum = false;
  const AnytimeSearch::Summary s = AnytimeSearch::solve(p, o);
  EXPECT_EQ(s.orderings, 6);
  EXPECT_DOUBLE_EQ(s.ordering_space, 6.0);
}

TEST(AnytimeSearch, TerminationConditionsStopIt) {
  const core::Problem p(core::Problem(core::replicate_team(core::testing::transport_simple(1), 3)));
  AnytimeSearch::Options o;
  o.termination = first_solution();
  AnytimeSearch::Summary s = AnytimeSearch::solve(p, o);
  EXPECT_EQ(s.orderings, 1);
  EXPECT_EQ(s.termination, TerminationKind::kFirstSolution);
  EXPECT_TRUE(s.evaluation.valid);

  o.termination = never();
  o.max_orderings = 4;
  s = AnytimeSearch::solve(p, o);
  EXPECT_LE(s.orderings, 4);
  EXPECT_TRUE(s.termination == TerminationKind::kIterationBudget || s.termination == TerminationKind::kProvenOptimal);

  o.max_orderings.reset();
  o.termination = operation_budget(1);
  s = AnytimeSearch::solve(p, o);
  EXPECT_EQ(s.orderings, 1);  // the first ordering always completes

  o.max_orderings = 0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_THROW(AnytimeSearch::solve(p, o), std::invalid_argument);
}

TEST(AnytimeSearch, StopsAtAProvenOptimum) {
  // Every robot self-sufficient: the first ordering meets the bound.
  auto b = core::testing::transport_builder();
  b.robot("a", "I").robot("b", "IV").robot("c", "IV");
  const core::Problem p(b.build());
  const AnytimeSearch::Summary s = AnytimeSearch::solve(p, {});
  EXPECT_EQ(s.termination, TerminationKind::kProvenOptimal);
  EXPECT_TRUE(s.evaluation.success);
}

TEST(AnytimeSearch, KZeroFailsEveryoneWhoNeedsHelp) {
  const core::Problem p(core::testing::transport_simple(0));
  const AnytimeSearch::Summary s = AnytimeSearch::solve(p, {});
  ASSERT_TRUE(s.evaluation.valid);
  EXPECT_EQ(s.evaluation.solved, 2);  // the I and the IV
}

}  // namespace
}  // namespace asymtre::centralized
