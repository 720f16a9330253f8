// The MIP certified optimum (CBC) against brute force and against the branch and bound: both
// exact methods must agree (solved count, and quality to 1e-9) on every random instance.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/centralized/solver_exact.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "tests/centralized/random_scenario.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

constexpr std::uint64_t kMaster = 20261216;
// The agreement checks are about proofs, not speed: a budget far above what the slowest instance
// (transport team 17, n = 7, k = 2, no cap) needs under the sanitizers on a busy machine keeps
// CBC from stopping early (paper/MEASUREMENTS.md "Figures behind code decisions").
const MipExact::Options kAgreementBudget{30.0};

// Team `i` of a family (`tag`) of jittered transport teams of n_min .. n_min + n_span - 1 robots;
// `rng` is left on the team's stream for the caller's further draws (k, cap, lambda).
core::Scenario jittered_team(std::uint64_t tag, int i, int n_min, int n_span, core::Rng& rng) {
  const std::uint64_t seed = core::derive_seed(kMaster, {tag, static_cast<std::uint64_t>(i)});
  rng = core::Rng(seed);
  core::RandomTeamOptions o;
  o.n = n_min + static_cast<int>(rng.below(static_cast<std::uint64_t>(n_span)));
  o.seed = seed;
  o.cost_jitter = o.probability_jitter = 0.3;
  return core::random_team(core::testing::transport_simple(), o);
}

TEST(MipExact, SimpleTeamIsProvenAndMatchesTheBranchAndBound) {
  const core::Problem p(core::testing::transport_simple());
  const MipExact::Summary mip = MipExact::solve(p, {});
  ASSERT_TRUE(mip.evaluation.valid);
  EXPECT_EQ(mip.status, MipExact::Status::kProvenOptimal);
  EXPECT_EQ(mip.status_name, "proven_optimal");
  const ExactSearch::Summary bb = ExactSearch::solve(p, {});
  EXPECT_EQ(mip.evaluation.solved, bb.evaluation.solved);
  EXPECT_NEAR(mip.evaluation.quality, bb.evaluation.quality, 1e-9);
  EXPECT_EQ(mip.bound_solved, mip.evaluation.solved);
  EXPECT_NEAR(mip.bound_quality, mip.evaluation.quality, 1e-12);
  ASSERT_TRUE(mip.gap.has_value());
  EXPECT_EQ(*mip.gap, 0.0);
  EXPECT_GT(mip.columns, 0);
  EXPECT_GT(mip.rows, 0);
}

TEST(MipExact, RejectsABadBudget) {
  const core::Problem p(core::testing::transport_simple());
  MipExact::Options o;
  o.max_seconds = 0.0;
  EXPECT_THROW(MipExact::solve(p, o), std::invalid_argument);
  o.max_seconds = std::nan("");
  EXPECT_FALSE(o.validate().empty());
  EXPECT_EQ(o.validate(), "max_seconds: must be > 0 and finite");
  o.max_seconds = 1.0;
  o.start_orderings = 0;
  EXPECT_EQ(o.validate(), "start_orderings: must be >= 1");
}

TEST(MipExact, CertifiedGap) {
  EXPECT_FALSE(certified_gap(3, 1.0, 4, 1.0).has_value());
  EXPECT_DOUBLE_EQ(*certified_gap(4, 0.9, 4, 1.0), 0.1 / 1.0);
  EXPECT_EQ(*certified_gap(4, 0.0, 4, 0.0), 0.0);
  EXPECT_EQ(*certified_gap(4, 1.0, 4, 1.0), 0.0);
}

// Random type libraries (any k, caps 2/3, penalties 0/0.05/0.2) and the paper's types with
// jitter: brute force, the branch and bound and the MIP on the same instance.
TEST(MipExact, AgreesWithBruteForceAndTheBranchAndBoundOnRandomInstances) {
  constexpr int kInstances = 60;
  testing::RandomScenarioOptions small;
  small.max_robots = 5;  // brute force stays fast under ASan
  int accepted = 0;
  for (std::uint64_t attempt = 0; accepted < kInstances; ++attempt) {
    const std::uint64_t seed = core::derive_seed(kMaster, {attempt});
    const core::Problem p(testing::random_scenario(seed, small));
    if (testing::choice_space(p) > 2000.0) continue;
    ++accepted;
    SCOPED_TRACE("seed " + std::to_string(seed));
    const BruteForceResult bf = brute_force(p);
    const ExactSearch::Summary bb = ExactSearch::solve(p, {});
    const MipExact::Summary mip = MipExact::solve(p, kAgreementBudget);
    ASSERT_TRUE(mip.evaluation.valid);
    EXPECT_EQ(mip.status, MipExact::Status::kProvenOptimal);
    EXPECT_EQ(mip.evaluation.solved, bf.evaluation.solved);
    EXPECT_NEAR(mip.evaluation.quality, bf.evaluation.quality, 1e-9);
    EXPECT_EQ(mip.evaluation.solved, bb.evaluation.solved);
    EXPECT_NEAR(mip.evaluation.quality, bb.evaluation.quality, 1e-9);
  }
}

TEST(MipExact, AgreesWithTheBranchAndBoundOnJitteredTransportTeams) {
  constexpr int kTeams = 30;
  for (int i = 0; i < kTeams; ++i) {
    core::Rng rng(0);
    core::Scenario s = jittered_team(0x7472616e, i, 3, 6, rng);  // 3..8 robots
    const int ks[] = {0, 1, 2, 2, 3};
    s.parameters.max_to_help = ks[rng.below(5)];
    const std::uint64_t cap = rng.below(3);
    if (cap > 0) s.parameters.max_coalition_size = static_cast<int>(cap) + 1;
    // The paper's λ and none: with λ = 0.2 and the floor at 0 the MIP's relaxation is weak
    // (paper/centralized.md); the random-library test above covers λ = 0.2 on small teams.
    s.parameters.coalition_penalty = rng.bernoulli(0.5) ? 0.05 : 0.0;
    const core::Problem p(std::move(s));
    SCOPED_TRACE("transport team " + std::to_string(i) + " n " + std::to_string(p.size()));
    const ExactSearch::Summary bb = ExactSearch::solve(p, {});
    const MipExact::Summary mip = MipExact::solve(p, kAgreementBudget);
    ASSERT_EQ(bb.status, ExactSearch::Status::kProvenOptimal);
    ASSERT_EQ(mip.status, MipExact::Status::kProvenOptimal);
    EXPECT_EQ(mip.evaluation.solved, bb.evaluation.solved);
    EXPECT_NEAR(mip.evaluation.quality, bb.evaluation.quality, 1e-9);
  }
}

// The benchmark's random team (paper types, seed 7, cost and probability jitter 0.3).
core::Problem benchmark_team(int n) { return core::Problem(core::testing::jittered_transport_team(n, 7)); }

// lower = the incumbent, upper = the bound: the optimum (the branch and bound's proof) lies between.
void expect_interval_holds(const MipExact::Summary& mip, const ExactSearch::Summary& bb) {
  ASSERT_EQ(bb.status, ExactSearch::Status::kProvenOptimal);
  ASSERT_TRUE(mip.evaluation.valid);
  EXPECT_LE(mip.evaluation.solved, bb.evaluation.solved);
  EXPECT_GE(mip.bound_solved, bb.evaluation.solved);
  if (mip.evaluation.solved == bb.evaluation.solved) {
    EXPECT_LE(mip.evaluation.quality, bb.evaluation.quality + 1e-9);
  }
  if (mip.bound_solved == bb.evaluation.solved) {
    EXPECT_GE(mip.bound_quality, bb.evaluation.quality - 1e-9);
  }
  if (mip.gap) {
    EXPECT_GE(*mip.gap, 0.0);
  }
  if (mip.status == MipExact::Status::kProvenOptimal) {
    EXPECT_EQ(mip.evaluation.solved, bb.evaluation.solved);
    EXPECT_NEAR(mip.evaluation.quality, bb.evaluation.quality, 1e-9);
  }
}

// CBC's root at n = 30 (root LP, preprocessing, cut passes, strong branching) takes seconds; a
// 200 ms budget stops inside it and still returns a certified interval.
TEST(MipExact, ATightBudgetStopsInsideTheRootWithAValidInterval) {
  const core::Problem p = benchmark_team(30);
  const ExactSearch::Summary bb = ExactSearch::solve(p, {});
  MipExact::Options o;
  o.max_seconds = 0.2;
  const auto t0 = std::chrono::steady_clock::now();
  const MipExact::Summary mip = MipExact::solve(p, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Tolerance: the model is built before any deadline can act (about 50 ms at n = 30 in release,
  // several times that under sanitizers), and CBC unwinds after it.
  EXPECT_LT(wall, o.max_seconds + 0.3);
  EXPECT_EQ(mip.status, MipExact::Status::kBudgetExhausted);
  EXPECT_EQ(mip.status_name, "budget_exhausted");
  EXPECT_NE(mip.message.find("stopped by the time budget"), std::string::npos) << mip.message;
  ASSERT_TRUE(mip.gap.has_value());
  EXPECT_GT(*mip.gap, 0.0);
  EXPECT_TRUE(mip.start_quality.has_value());
  expect_interval_holds(mip, bb);
}

// Budgets from far too short to enough, on small jittered teams with λ up to 0.2: whatever the
// stop, incumbent ≤ optimum ≤ bound, and the run ends near its budget. (The 10 ms budgets do
// not reach CBC at all on some teams: then the bound must still hold, found under ASan.)
TEST(MipExact, EveryBudgetGivesAValidInterval) {
  const double budgets[] = {0.01, 0.03, 0.1, 0.3};
  int stopped = 0;
  for (int i = 0; i < 16; ++i) {
    core::Rng rng(0);
    core::Scenario s = jittered_team(0x62756467, i, 6, 7, rng);  // 6..12 robots
    s.parameters.max_to_help = 1 + static_cast<int>(rng.below(3));
    if (rng.bernoulli(0.3)) s.parameters.max_coalition_size = 3;
    s.parameters.coalition_penalty = rng.bernoulli(0.5) ? 0.2 : 0.05;
    const core::Problem p(std::move(s));
    const ExactSearch::Summary bb = ExactSearch::solve(p, {});
    for (double b : budgets) {
      SCOPED_TRACE("team " + std::to_string(i) + " n " + std::to_string(p.size()) + " budget " + std::to_string(b));
      MipExact::Options mo;
      mo.max_seconds = b;
      const MipExact::Summary mip = MipExact::solve(p, mo);
      if (mip.status == MipExact::Status::kBudgetExhausted) ++stopped;
      EXPECT_LT(mip.seconds, b + 0.5);  // the tolerance is for sanitizer builds on a busy machine
      EXPECT_TRUE(mip.start_quality.has_value());
      expect_interval_holds(mip, bb);
    }
  }
  EXPECT_GT(stopped, 0);  // the short budgets do stop CBC
}

}  // namespace
}  // namespace asymtre::centralized
