// Property: on random small scenarios the exact search equals plain brute force, and every
// returned solution is valid under core::evaluate. Also measures how often the anytime search
// over all orderings misses the optimum (the paper's claim, Sec. II.E; see paper/centralized.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "tests/centralized/random_scenario.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

constexpr std::uint64_t kMaster = 20240601;
constexpr int kInstances = 300;
constexpr double kMaxChoiceSpace = 3000.0;  // keeps brute force fast in Debug+ASan

// The i-th accepted instance: draws until the brute-force space is small enough.
core::Problem instance(int i, std::uint64_t* seed_out = nullptr) {
  for (std::uint64_t attempt = 0;; ++attempt) {
    const std::uint64_t seed = core::derive_seed(kMaster, {static_cast<std::uint64_t>(i), attempt});
    core::Problem p(testing::random_scenario(seed));
    if (testing::choice_space(p) <= kMaxChoiceSpace) {
      if (seed_out) *seed_out = seed;
      return p;
    }
  }
}

TEST(ExactProperty, EqualsBruteForceAndAnytimeGapIsMeasured) {
  int cooperative = 0, misses = 0, solved_misses = 0;
  std::map<int, int> by_k_total, by_k_miss;
  for (int i = 0; i < kInstances; ++i) {
    std::uint64_t seed = 0;
    const core::Problem p = instance(i, &seed);
    SCOPED_TRACE("instance " + std::to_string(i) + " seed " + std::to_string(seed));
    const BruteForceResult bf = brute_force(p);
    ASSERT_TRUE(bf.evaluation.valid);
    const ExactSearch::Summary ex = ExactSearch::solve(p, {});
    ASSERT_TRUE(ex.evaluation.valid) << ex.evaluation.violations.front().message;
    EXPECT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(ex.evaluation.solved, bf.evaluation.solved);
    EXPECT_NEAR(ex.evaluation.quality, bf.evaluation.quality, 1e-9);
    // Without the symmetry breaking the exact search must agree too.
    ExactSearch::Options plain;
    plain.use_symmetry = false;
    const ExactSearch::Summary ex2 = ExactSearch::solve(p, plain);
    EXPECT_EQ(core::compare(ex2.evaluation, ex.evaluation), 0);

    const AnytimeSearch::Summary any = AnytimeSearch::solve(p, {});
    ASSERT_TRUE(any.evaluation.valid);
    EXPECT_LE(core::compare(any.evaluation, ex.evaluation), 0);  // never above the optimum
    bool uses = false;
    for (const auto& a : ex.best.robots) uses = uses || (a && !a->receive.empty());
    cooperative += uses ? 1 : 0;
    const int k = p.scenario().parameters.max_to_help;
    ++by_k_total[k];
    if (core::compare(any.evaluation, ex.evaluation) < 0) {
      ++misses;
      ++by_k_miss[k];
      if (any.evaluation.solved < ex.evaluation.solved) ++solved_misses;
    }
  }
  std::printf(
      "[ property ] %d instances (%d optima with cooperation); anytime-all-orderings below the optimum on %d "
      "(%.1f%%), %d of them with fewer robots solved\n",
      kInstances, cooperative, misses, 100.0 * misses / kInstances, solved_misses);
  for (const auto& [k, total] : by_k_total) std::printf("[ property ]   k=%d: %d/%d below the optimum\n", k, by_k_miss[k], total);
  RecordProperty("anytime_misses", misses);
}

// The paper's own type library (transport task, types I-IV): random teams of 2..7 robots with
// cost/probability jitter (distinct classes), random k, caps and penalties.
TEST(ExactProperty, TransportTeamsEqualBruteForceAndAnytimeGapIsMeasured) {
  constexpr int kTeams = 150;
  const core::Scenario base = core::testing::transport_simple();
  int misses = 0, solved_misses = 0;
  for (int i = 0; i < kTeams; ++i) {
    const std::uint64_t seed = core::derive_seed(kMaster, {0x7472616e, static_cast<std::uint64_t>(i)});
    core::Rng rng(seed);
    core::RandomTeamOptions o;
    o.n = 2 + static_cast<int>(rng.below(6));
    o.seed = seed;
    o.cost_jitter = o.probability_jitter = rng.bernoulli(0.5) ? 0.3 : 0.0;
    core::Scenario s = core::random_team(base, o);
    const int ks[] = {0, 1, 1, 2, 3};
    s.parameters.max_to_help = ks[rng.below(5)];
    const std::uint64_t cap = rng.below(3);
    if (cap > 0) s.parameters.max_coalition_size = static_cast<int>(cap) + 1;
    const double penalties[] = {0.0, 0.05, 0.2};
    s.parameters.coalition_penalty = penalties[rng.below(3)];
    const core::Problem p(std::move(s));
    SCOPED_TRACE("transport team " + std::to_string(i));
    const BruteForceResult bf = brute_force(p);
    const ExactSearch::Summary ex = ExactSearch::solve(p, {});
    ASSERT_TRUE(ex.evaluation.valid);
    EXPECT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(ex.evaluation.solved, bf.evaluation.solved);
    EXPECT_NEAR(ex.evaluation.quality, bf.evaluation.quality, 1e-9);
    const AnytimeSearch::Summary any = AnytimeSearch::solve(p, {});
    ASSERT_TRUE(any.evaluation.valid);
    EXPECT_LE(core::compare(any.evaluation, ex.evaluation), 0);
    if (core::compare(any.evaluation, ex.evaluation) < 0) {
      ++misses;
      if (any.evaluation.solved < ex.evaluation.solved) ++solved_misses;
    }
  }
  std::printf(
      "[ property ] %d transport teams: anytime-all-orderings below the optimum on %d (%.1f%%), %d of them "
      "with fewer robots solved\n",
      kTeams, misses, 100.0 * misses / kTeams, solved_misses);
}

}  // namespace
}  // namespace asymtre::centralized
