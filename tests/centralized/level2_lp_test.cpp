// The level-2 LP forced on every level-2 search (node budget 1, LP from the first
// pass): the exact search must still equal brute force on random small scenarios (caps, k, failed
// robots and floors included), and on a jittered team of 20 equal the search without the LP.
#include <gtest/gtest.h>

#include <cstdio>

#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/random.hpp"
#include "tests/centralized/random_scenario.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

ExactSearch::Options forced_lp() {
  ExactSearch::Options o;
  o.level2_node_budget = 1;
  o.level2_lp_after = 1;
  return o;
}

TEST(Level2Lp, ForcedLpEqualsBruteForce) {
  constexpr std::uint64_t kMaster = 20261218;
  int closed_by_lp = 0, tried = 0;
  for (int i = 0; tried < 300 && i < 20000; ++i) {
    const std::uint64_t seed = core::derive_seed(kMaster, {static_cast<std::uint64_t>(i)});
    const core::Problem p(testing::random_scenario(seed));
    if (testing::choice_space(p) > 3000.0) continue;
    ++tried;
    SCOPED_TRACE("seed " + std::to_string(seed));
    const BruteForceResult bf = brute_force(p);
    const ExactSearch::Summary ex = ExactSearch::solve(p, forced_lp());
    ASSERT_TRUE(ex.evaluation.valid);
    EXPECT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(ex.evaluation.solved, bf.evaluation.solved);
    EXPECT_NEAR(ex.evaluation.quality, bf.evaluation.quality, 1e-9);
    closed_by_lp += ex.level2_lp_closed > 0 ? 1 : 0;
  }
  // The LP path is exercised, not skipped (measured: 9 of 300). Not 1000 instances: brute force
  // alone takes minutes on instance 319 (its provider enumeration, not the choice space).
  EXPECT_GE(closed_by_lp, 5);
  std::printf("closed by the LP in %d of %d instances\n", closed_by_lp, tried);
}

TEST(Level2Lp, ForcedLpEqualsDfsOnAJitteredTeam) {
  const core::Problem p(core::testing::jittered_transport_team(20, 4));
  ExactSearch::Options dfs;
  dfs.use_level2_lp = false;
  const ExactSearch::Summary a = ExactSearch::solve(p, dfs);
  const ExactSearch::Summary b = ExactSearch::solve(p, forced_lp());
  ASSERT_EQ(a.status, ExactSearch::Status::kProvenOptimal);
  ASSERT_EQ(b.status, ExactSearch::Status::kProvenOptimal);
  EXPECT_GT(b.level2_lp_closed, 0);
  EXPECT_EQ(a.evaluation.solved, b.evaluation.solved);
  EXPECT_NEAR(a.evaluation.quality, b.evaluation.quality, 1e-9);
}

}  // namespace
}  // namespace asymtre::centralized
