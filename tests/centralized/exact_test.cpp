#include "asymtre/centralized/exact.hpp"

#include <gtest/gtest.h>

#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/core/generator.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

TEST(ExactSearch, SimpleCaseMatchesBruteForce) {
  for (int k : {0, 1, 2, 3}) {
    const core::Problem p(core::testing::transport_simple(k));
    const ExactSearch::Summary ex = ExactSearch::solve(p, {});
    const BruteForceResult bf = brute_force(p);
    ASSERT_TRUE(ex.evaluation.valid);
    EXPECT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(ex.status_name, "proven_optimal");
    EXPECT_EQ(ex.evaluation.solved, bf.evaluation.solved) << "k=" << k;
    EXPECT_NEAR(ex.evaluation.quality, bf.evaluation.quality, 1e-9) << "k=" << k;
    EXPECT_EQ(ex.bound_solved, ex.evaluation.solved);
    EXPECT_GT(ex.nodes, 0);
  }
  // k = 2 and even k = 1 solve all five (k = 1: IV -> II and the chain I -> III -> II, Fig. 3
  // right); the paper's 50 % at k = 1 is the distributed protocol's, over its orderings.
  EXPECT_TRUE(ExactSearch::solve(core::Problem(core::testing::transport_simple(2)), {}).evaluation.success);
  EXPECT_TRUE(ExactSearch::solve(core::Problem(core::testing::transport_simple(1)), {}).evaluation.success);
}

TEST(ExactSearch, ProvesCopiesOfTheSimpleTeam) {
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), 3));
  const ExactSearch::Summary ex = ExactSearch::solve(p, {});
  EXPECT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
  EXPECT_TRUE(ex.evaluation.success);
  // Without the seed and the symmetry breaking: the same optimum.
  ExactSearch::Options plain;
  plain.seed_with_greedy = false;
  const ExactSearch::Summary ex2 = ExactSearch::solve(core::Problem(core::replicate_team(core::testing::transport_simple(2), 2)), plain);
  plain.use_symmetry = false;
  const ExactSearch::Summary ex3 = ExactSearch::solve(core::Problem(core::replicate_team(core::testing::transport_simple(2), 2)), plain);
  EXPECT_EQ(core::compare(ex2.evaluation, ex3.evaluation), 0);
  EXPECT_GE(ex3.nodes, ex2.nodes);
}

TEST(ExactSearch, BudgetExhaustedKeepsAValidIncumbentAndABound) {
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), 4));
  // The legacy configuration: the level-1 and capacity bounds prove 4 copies within the budget.
  ExactSearch::Options o = ExactSearch::Options::legacy();
  o.use_penalty_bound = false;  // with it, 4 copies are proven within 100 nodes
  o.termination = iteration_budget(100);
  const ExactSearch::Summary ex = ExactSearch::solve(p, o);
  EXPECT_EQ(ex.status, ExactSearch::Status::kBudgetExhausted);
  EXPECT_EQ(ex.termination, TerminationKind::kIterationBudget);
  EXPECT_TRUE(ex.evaluation.valid);
  EXPECT_GE(ex.bound_solved, ex.evaluation.solved);
  EXPECT_GE(ex.bound_quality + 1e-12, ex.evaluation.quality);
  EXPECT_LE(ex.nodes, 100 + 64);
}

TEST(BruteForce, RejectsLargeTeams) {
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), 2));
  EXPECT_THROW(brute_force(p), std::invalid_argument);
}

}  // namespace
}  // namespace asymtre::centralized
