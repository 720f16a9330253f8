#include "asymtre/centralized/exact.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>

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

core::Problem jittered(int n, std::uint64_t seed) { return core::Problem(core::testing::jittered_transport_team(n, seed)); }

// The memo only skips nodes whose subtree holds nothing better than one already searched, so in
// one depth-first pass (no widening) it finds the same solutions in the same order, in a subset
// of the nodes; and it equals brute force.
TEST(ExactSearch, MemoSearchesASubsetOfTheTreeAndKeepsTheOptimum) {
  ExactSearch::Options on;
  on.level2_node_budget = 0;
  ExactSearch::Options off = on;
  off.use_level2_memo = false;
  std::int64_t hits = 0;
  int fewer = 0;
  for (int n : {6, 7})
    for (std::uint64_t seed = 1; seed <= 60; ++seed) {
      SCOPED_TRACE("n=" + std::to_string(n) + " seed=" + std::to_string(seed));
      const core::Problem p = jittered(n, seed);
      const ExactSearch::Summary a = ExactSearch::solve(p, on), b = ExactSearch::solve(p, off);
      const BruteForceResult bf = brute_force(p);
      ASSERT_EQ(a.status, ExactSearch::Status::kProvenOptimal);
      ASSERT_EQ(b.status, ExactSearch::Status::kProvenOptimal);
      EXPECT_EQ(a.evaluation.solved, bf.evaluation.solved);
      EXPECT_NEAR(a.evaluation.quality, bf.evaluation.quality, 1e-9);
      EXPECT_EQ(a.evaluation.quality, b.evaluation.quality);  // the very same solution
      EXPECT_EQ(b.memo_hits, 0);
      EXPECT_LE(a.nodes, b.nodes);
      hits += a.memo_hits;
      fewer += a.nodes < b.nodes ? 1 : 0;
    }
  EXPECT_GE(hits, 10);  // it does fire on these small teams
  EXPECT_GE(fewer, 5);
}

// Teams of 11 to 21 whose hard level-2 searches repeat a remaining problem many times.
TEST(ExactSearch, MemoClosesRepeatedLevel2StatesOfLargerTeams) {
  ExactSearch::Options on;
  on.level2_node_budget = 0;
  ExactSearch::Options off = on;
  off.use_level2_memo = false;
  for (const auto& [n, seed] : {std::pair{11, 4}, std::pair{12, 4}, std::pair{20, 4}, std::pair{21, 5}}) {
    SCOPED_TRACE("n=" + std::to_string(n) + " seed=" + std::to_string(seed));
    const core::Problem p = jittered(n, static_cast<std::uint64_t>(seed));
    const ExactSearch::Summary a = ExactSearch::solve(p, on), b = ExactSearch::solve(p, off);
    ASSERT_EQ(a.status, ExactSearch::Status::kProvenOptimal);
    ASSERT_EQ(b.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(a.evaluation.quality, b.evaluation.quality);
    EXPECT_GT(a.memo_hits, 0);
    EXPECT_LT(a.nodes, b.nodes);
    // The memo at least halves the nodes at n = 20.
    if (n == 20) {
      EXPECT_LT(2 * a.nodes, b.nodes);
    }
  }
}

// With a large penalty (λ = 0.2) the team-wide test that no Q_r is floored fails on most of these
// teams, and the per-choice-vector test (exact.cpp level2_floor_ok) lets the pair relaxation and
// the memo run in some of their level-2 searches anyway (36 of the 295 where the team-wide test
// fails, over these 100 teams, counted when it was written); the optimum must not change.
TEST(ExactSearch, FlooredRobotsTestedPerChoiceVectorEqualBruteForce) {
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    SCOPED_TRACE("seed=" + std::to_string(seed));
    core::Scenario s = core::testing::jittered_transport_team(7, seed);
    s.parameters.coalition_penalty = 0.2;
    const core::Problem p(std::move(s));
    const ExactSearch::Summary ex = ExactSearch::solve(p, {});
    const BruteForceResult bf = brute_force(p);
    ASSERT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(ex.evaluation.solved, bf.evaluation.solved);
    EXPECT_NEAR(ex.evaluation.quality, bf.evaluation.quality, 1e-9);
  }
}

TEST(BruteForce, RejectsLargeTeams) {
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), 2));
  EXPECT_THROW(brute_force(p), std::invalid_argument);
}

}  // namespace
}  // namespace asymtre::centralized
