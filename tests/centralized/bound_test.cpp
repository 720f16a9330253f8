// The bounds of centralized/bound.hpp against brute force, and the exact search's best-bound
// reporting when stopped early.
#include "asymtre/centralized/bound.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <vector>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "tests/centralized/random_scenario.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

constexpr std::uint64_t kMaster = 20240717;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Random type libraries (as in the property test) and random teams of the paper's types with k,
// caps and penalties; small enough for brute force in Debug+ASan (a few seconds in all).
struct Instance {
  core::Problem problem;
  BruteForceResult optimum;
};

std::vector<Instance> build_instances() {
  std::vector<core::Problem> out;
  for (std::uint64_t i = 0; out.size() < 160; ++i) {
    core::Problem p(testing::random_scenario(core::derive_seed(kMaster, {i})));
    if (testing::choice_space(p) <= 1500.0) out.push_back(std::move(p));
  }
  const core::Scenario base = core::testing::transport_simple();
  for (std::uint64_t i = 0; i < 80; ++i) {
    const std::uint64_t seed = core::derive_seed(kMaster, {0x7472616e, i});
    core::Rng rng(seed);
    core::RandomTeamOptions o;
    o.n = 2 + static_cast<int>(rng.below(5));
    o.seed = seed;
    o.cost_jitter = o.probability_jitter = rng.bernoulli(0.5) ? 0.3 : 0.0;
    core::Scenario s = core::random_team(base, o);
    const int ks[] = {0, 1, 2, 2, 3};
    s.parameters.max_to_help = ks[rng.below(5)];
    if (const std::uint64_t cap = rng.below(3); cap > 0) s.parameters.max_coalition_size = static_cast<int>(cap) + 1;
    const double penalties[] = {0.0, 0.05, 0.2};
    s.parameters.coalition_penalty = penalties[rng.below(3)];
    out.emplace_back(std::move(s));
  }
  std::vector<Instance> with_optimum;
  for (core::Problem& p : out) {
    BruteForceResult bf = brute_force(p);
    with_optimum.push_back({std::move(p), std::move(bf)});
  }
  return with_optimum;
}

// Brute force once for the whole suite.
const std::vector<Instance>& instances() {
  static const std::vector<Instance> all = build_instances();
  return all;
}

std::vector<int> choices(const core::Problem& p, const core::TeamSolution& sol) {
  std::vector<int> c(static_cast<std::size_t>(p.size()), -1);
  for (core::RobotIdx r = 0; r < p.size(); ++r)
    if (const auto& a = sol.robots[static_cast<std::size_t>(r)]) c[static_cast<std::size_t>(r)] = core::find_potential(p, r, *a);
  return c;
}

// Σ over solved robots of min(|coalition| − 1, floor_at): what the lower bound must not exceed.
double actual(const core::TeamSolution& sol, const core::Evaluation& ev, double floor_at) {
  double total = 0.0;
  for (std::size_t r = 0; r < sol.robots.size(); ++r)
    if (sol.robots[r]) total += std::min(static_cast<double>(ev.coalition_size[static_cast<std::size_t>(ev.coalition[r])] - 1), floor_at);
  return total;
}

// Valid team solutions of several shapes: the optimum, and greedy ones for random orderings.
std::vector<core::TeamSolution> solutions(const Instance& in, std::uint64_t seed) {
  const core::Problem& p = in.problem;
  std::vector<core::TeamSolution> out{in.optimum.best};
  std::vector<core::RobotIdx> order = heuristic_order(p);
  out.push_back(configure(p, order).solution);
  core::Rng rng(seed);
  for (int t = 0; t < 6; ++t) {
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    out.push_back(configure(p, order).solution);
  }
  return out;
}

TEST(PenaltyBound, NeverAboveTheActualPenaltyOfAValidSolution) {
  int checked = 0, positive = 0;
  const std::vector<Instance>& ps = instances();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const core::Problem& p = ps[i].problem;
    SCOPED_TRACE("instance " + std::to_string(i));
    for (const core::TeamSolution& sol : solutions(ps[i], i)) {
      const core::Evaluation ev = core::evaluate(p, sol);
      ASSERT_TRUE(ev.valid);
      const std::vector<int> c = choices(p, sol);
      for (double floor_at : {kInf, 0.0, 0.5, 1.0, 2.0, 3.5}) {
        const double lb = coalition_penalty_lower_bound(p, c, floor_at);
        EXPECT_LE(lb, actual(sol, ev, floor_at) + 1e-9) << "floor " << floor_at;
        ++checked;
        positive += lb > 0.0 ? 1 : 0;
      }
    }
  }
  std::printf("[ bound    ] %d checks, %d with a positive penalty bound\n", checked, positive);
  EXPECT_GT(positive, checked / 10);  // the bound is not trivially 0
}

// The level-1 form: robots not yet fixed are kUndecided (or kUndecidedSolved when the solution
// solves them). For every valid solution, any such masking of its choices must still bound its
// actual penalty from below.
TEST(PenaltyBound, PartialChoicesNeverAboveAnyCompletion) {
  int checked = 0, positive = 0;
  const std::vector<Instance>& ps = instances();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const core::Problem& p = ps[i].problem;
    SCOPED_TRACE("instance " + std::to_string(i));
    core::Rng rng(core::derive_seed(kMaster, {0x706172, i}));
    for (const core::TeamSolution& sol : solutions(ps[i], i)) {
      const core::Evaluation ev = core::evaluate(p, sol);
      ASSERT_TRUE(ev.valid);
      const std::vector<int> full = choices(p, sol);
      for (int t = 0; t < 4; ++t) {
        std::vector<int> c = full;
        const bool solved_marker = t % 2 == 1;
        for (std::size_t r = 0; r < c.size(); ++r)
          if (rng.bernoulli(0.5)) c[r] = solved_marker && full[r] >= 0 ? kUndecidedSolved : kUndecided;
        for (double floor_at : {kInf, 1.0, 2.5}) {
          const double lb = coalition_penalty_lower_bound(p, c, floor_at);
          EXPECT_LE(lb, actual(sol, ev, floor_at) + 1e-9) << "floor " << floor_at << " mask " << t;
          ++checked;
          positive += lb > 0.0 ? 1 : 0;
        }
      }
    }
  }
  std::printf("[ bound    ] %d partial checks, %d with a positive penalty bound\n", checked, positive);
  EXPECT_GT(positive, checked / 20);
}

// The pair relaxation (bound.hpp) never below a valid solution's Σ Q_r: for the optimum and greedy
// solutions in which every receiver has one item and no Q_r is floored, with a random part of
// the solution's own edges already assigned (coalitions of several robots, open and closed).
struct PairCounts {
  int checked = 0, tight = 0, tighter = 0;  // tighter: the flow (siblings per coalition) below the assignment
  int large = 0;                            // checks of solutions with a coalition of 4 or more
};

// The check of PairBound.NeverBelowAValidSolution for one instance: both forms of the
// relaxation (siblings per provider, the assignment; per coalition, the flow), and every
// reduced-cost-forced bound of each.
void check_pair_bound(const Instance& in, std::uint64_t seed, PairCounts& counts) {
  const core::Problem& p = in.problem;
  const int n = p.size();
  const std::size_t nn = static_cast<std::size_t>(n);
  const auto& params = p.scenario().parameters;
  const double lambda = params.coalition_penalty;
  std::uint64_t t = 0;
  for (const core::TeamSolution& sol : solutions(in, core::derive_seed(kMaster, {0x70616972, seed}))) {
    const core::Evaluation ev = core::evaluate(p, sol);
    ASSERT_TRUE(ev.valid);
    const std::vector<int> c = choices(p, sol);
    // Receivers with one item; provider per receiver; no Q_r floored.
    std::vector<core::RobotIdx> parent(nn, core::kNoRobot);
    std::vector<double> pre(nn, 0.0);
    bool applies = true;
    for (core::RobotIdx r = 0; r < n && applies; ++r) {
      const auto& a = sol.robots[static_cast<std::size_t>(r)];
      if (!a) continue;
      pre[static_cast<std::size_t>(r)] = p.local_utility(r, c[static_cast<std::size_t>(r)]);
      if (a->receive.size() > 1) applies = false;
      for (const core::Receipt& rc : a->receive) {
        parent[static_cast<std::size_t>(r)] = rc.from;
        pre[static_cast<std::size_t>(r)] += p.service(rc.from, c[static_cast<std::size_t>(rc.from)], p.find_item(rc.item))->utility;
      }
      const int size = ev.coalition_size[static_cast<std::size_t>(ev.coalition[static_cast<std::size_t>(r)])];
      if (pre[static_cast<std::size_t>(r)] < lambda * (size - 1)) applies = false;
    }
    if (!applies) continue;
    const bool large = std::any_of(ev.coalition_size.begin(), ev.coalition_size.end(), [](int s) { return s >= 4; });
    const double value = ev.quality * n;
    for (int mask = 0; mask < 6; ++mask, ++t) {
      core::Rng rng(core::derive_seed(kMaster, {0x6d61736b, seed, t}));
      // Assigned edges: none (mask 0) or each with probability 1/2; coalitions by union-find.
      std::vector<char> assigned(nn, 0);
      std::vector<int> comp(nn), used(nn, 0);
      std::iota(comp.begin(), comp.end(), 0);
      const auto find = [&](int x) {
        while (comp[static_cast<std::size_t>(x)] != x) x = comp[static_cast<std::size_t>(x)];
        return x;
      };
      for (core::RobotIdx r = 0; r < n; ++r)
        if (parent[static_cast<std::size_t>(r)] != core::kNoRobot && mask > 0 && rng.bernoulli(0.5)) {
          assigned[static_cast<std::size_t>(r)] = 1;
          ++used[static_cast<std::size_t>(parent[static_cast<std::size_t>(r)])];
          comp[static_cast<std::size_t>(find(r))] = find(parent[static_cast<std::size_t>(r)]);
        }
      PairRelaxation x;
      x.lambda = lambda;
      x.cap = params.max_coalition_size;
      std::vector<int> index(nn, -1);
      x.comp.resize(nn);
      x.solved.resize(nn);
      x.capacity.resize(nn);
      for (core::RobotIdx r = 0; r < n; ++r) {
        const int root = find(r);
        if (index[static_cast<std::size_t>(root)] < 0) {
          index[static_cast<std::size_t>(root)] = static_cast<int>(x.comps.size());
          x.comps.push_back({0, 0, false, false});
        }
        x.comp[static_cast<std::size_t>(r)] = index[static_cast<std::size_t>(root)];
        x.solved[static_cast<std::size_t>(r)] = c[static_cast<std::size_t>(r)] >= 0 ? 1 : 0;
        x.capacity[static_cast<std::size_t>(r)] = params.max_to_help - used[static_cast<std::size_t>(r)];
        ++x.comps[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(r)])].size;
        x.comps[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(r)])].solved += x.solved[static_cast<std::size_t>(r)];
      }
      double fixed = 0.0;
      for (core::RobotIdx r = 0; r < n; ++r) {
        if (c[static_cast<std::size_t>(r)] < 0) continue;
        const int size = x.comps[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(r)])].size;
        fixed -= lambda * (size - 1);
        if (parent[static_cast<std::size_t>(r)] == core::kNoRobot || assigned[static_cast<std::size_t>(r)]) {
          fixed += pre[static_cast<std::size_t>(r)];
          continue;
        }
        fixed += p.local_utility(r, c[static_cast<std::size_t>(r)]);
        const int item = p.potential(r)[static_cast<std::size_t>(c[static_cast<std::size_t>(r)])].receive.front();
        PairRelaxation::Row row;
        row.comp = x.comp[static_cast<std::size_t>(r)];
        bool all_solved = true;
        for (core::RobotIdx q = 0; q < n; ++q)
          if (const auto& sv = p.service(q, c[static_cast<std::size_t>(q)], item); sv && q != r) {
            row.candidates.push_back({q, sv->utility});
            all_solved = all_solved && c[static_cast<std::size_t>(q)] >= 0;
          }
        x.comps[static_cast<std::size_t>(row.comp)].open = true;
        x.comps[static_cast<std::size_t>(row.comp)].root_candidates_solved = all_solved;
        x.rows.push_back(std::move(row));
      }
      double bounds[2] = {0.0, 0.0};
      for (const bool per_coalition : {false, true}) {
        x.coalition_siblings = per_coalition;
        std::vector<double> cost;
        double ub = fixed + pair_relaxation_bound(x, &cost);
        // The flow says +infinity when it adds nothing to the assignment (one provider per coalition).
        if (per_coalition && ub == kInf) {
          bounds[1] = bounds[0];
          continue;
        }
        bounds[per_coalition ? 1 : 0] = ub;
        EXPECT_GE(ub + 1e-9, value) << "per coalition " << per_coalition << " mask " << mask;
        // Forcing a row onto its own provider in the solution: the reduced cost keeps it admissible.
        std::size_t row_index = 0;
        for (core::RobotIdx r = 0; r < n; ++r) {
          if (c[static_cast<std::size_t>(r)] < 0 || parent[static_cast<std::size_t>(r)] == core::kNoRobot ||
              assigned[static_cast<std::size_t>(r)])
            continue;
          EXPECT_GE(ub - cost[row_index * nn + static_cast<std::size_t>(parent[static_cast<std::size_t>(r)])] + 1e-9, value)
              << "per coalition " << per_coalition << " mask " << mask << " robot " << r;
          ++row_index;
        }
      }
      ++counts.checked;
      counts.large += large ? 1 : 0;
      counts.tight += std::fabs(bounds[1] - value) < 1e-6 ? 1 : 0;
      counts.tighter += bounds[1] < bounds[0] - 1e-9 ? 1 : 0;
    }
  }
}

TEST(PairBound, NeverBelowAValidSolution) {
  PairCounts counts;
  const std::vector<Instance>& ps = instances();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    SCOPED_TRACE("instance " + std::to_string(i));
    check_pair_bound(ps[i], i, counts);
  }
  std::printf("[ bound    ] pair relaxation: %d checks, %d tight, flow below the assignment on %d\n", counts.checked, counts.tight,
              counts.tighter);
  EXPECT_GT(counts.checked, 500);
  EXPECT_GT(counts.tight, counts.checked / 10);
}

// Instances whose brute-force optimum has a coalition of 4 or more robots, where the relaxation
// is not exact (uncles, great-grandparents, siblings under different providers of one coalition):
// jittered transport teams of 6 and 7 with k = 2 or 3, no cap, small penalties.
const std::vector<Instance>& large_coalition_instances() {
  static const std::vector<Instance> all = [] {
    std::vector<Instance> out;
    const core::Scenario base = core::testing::transport_simple();
    for (std::uint64_t i = 0; i < 400 && out.size() < 24; ++i) {
      const std::uint64_t seed = core::derive_seed(kMaster, {0x6c61726765, i});
      core::Rng rng(seed);
      core::RandomTeamOptions o;
      o.n = 6 + static_cast<int>(rng.below(2));
      o.seed = seed;
      o.cost_jitter = o.probability_jitter = 0.3;
      core::Scenario s = core::random_team(base, o);
      s.parameters.max_to_help = 2 + static_cast<int>(rng.below(2));
      s.parameters.max_coalition_size = std::nullopt;
      const double penalties[] = {0.0, 0.01, 0.02, 0.05};
      s.parameters.coalition_penalty = penalties[rng.below(4)];
      core::Problem p(std::move(s));
      BruteForceResult bf = brute_force(p);
      const auto& sizes = bf.evaluation.coalition_size;
      if (std::any_of(sizes.begin(), sizes.end(), [](int z) { return z >= 4; })) out.push_back({std::move(p), std::move(bf)});
    }
    return out;
  }();
  return all;
}

TEST(PairBound, NeverBelowAValidSolutionWithCoalitionsOfFourOrMore) {
  const std::vector<Instance>& ps = large_coalition_instances();
  ASSERT_GE(ps.size(), 12u);
  PairCounts counts;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    SCOPED_TRACE("large-coalition instance " + std::to_string(i));
    check_pair_bound(ps[i], 0x4000 + i, counts);
  }
  std::printf(
      "[ bound    ] coalitions of 4+: %zu instances, %d checks (%d of solutions with a 4+ coalition), "
      "flow below the assignment on %d\n",
      ps.size(), counts.checked, counts.large, counts.tighter);
  EXPECT_GT(counts.large, 50);
}

TEST(ExactSearch, EqualsBruteForceWhereTheOptimumHasCoalitionsOfFourOrMore) {
  const std::vector<Instance>& ps = large_coalition_instances();
  ASSERT_GE(ps.size(), 12u);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    SCOPED_TRACE("large-coalition instance " + std::to_string(i));
    ExactSearch::Options per_provider, widen1;
    per_provider.use_coalition_siblings = false;
    widen1.level2_node_budget = 1;
    for (const ExactSearch::Options& o : {ExactSearch::Options{}, per_provider, widen1}) {
      const ExactSearch::Summary ex = ExactSearch::solve(ps[i].problem, o);
      ASSERT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
      EXPECT_EQ(core::compare(ex.evaluation, ps[i].optimum.evaluation), 0);
    }
  }
}

// Every switch of the branch and bound (legacy configuration included) reaches the brute-force
// optimum.
TEST(ExactSearch, EveryConfigurationEqualsBruteForce) {
  const std::vector<Instance>& ps = instances();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const core::Problem& p = ps[i].problem;
    SCOPED_TRACE("instance " + std::to_string(i));
    ExactSearch::Options no_l1, no_l2, no_seed, no_pair, per_provider, widen1, widen3, no_memo;
    no_pair.use_pair_bound = false;
    no_memo.use_level2_memo = false;
    per_provider.use_coalition_siblings = false;
    widen1.level2_node_budget = 1;  // every level-2 search left open in the first passes
    widen3.level2_node_budget = 3;
    widen3.seed_orderings = 0;
    no_l1.use_level1_penalty_bound = true;  // the switch that is off by default, on
    no_l2.use_level2_capacity_bound = false;
    no_seed.seed_orderings = 0;
    for (const ExactSearch::Options& o :
         {ExactSearch::Options{}, ExactSearch::Options::legacy(), no_l1, no_l2, no_seed, no_pair, per_provider, widen1, widen3, no_memo}) {
      const ExactSearch::Summary ex = ExactSearch::solve(p, o);
      ASSERT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
      EXPECT_EQ(core::compare(ex.evaluation, ps[i].optimum.evaluation), 0);
      ASSERT_TRUE(ex.gap.has_value());
      EXPECT_EQ(*ex.gap, 0.0);
    }
  }
  ExactSearch::Options bad;
  bad.seed_orderings = -1;
  EXPECT_EQ(bad.validate(), "seed_orderings: must be >= 0");
}

// The team bound the exact search prunes with, for the optimum's own choices: per robot the
// best service per item, minus λ times the penalty bound with the floor at the least Q_r before
// the penalty. It must not be below the brute-force optimum.
TEST(PenaltyBound, TeamBoundNeverBelowTheBruteForceOptimum) {
  int tight = 0;
  const std::vector<Instance>& ps = instances();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const core::Problem& p = ps[i].problem;
    SCOPED_TRACE("instance " + std::to_string(i));
    const BruteForceResult& bf = ps[i].optimum;
    const std::vector<int> c = choices(p, bf.best);
    const double lambda = p.scenario().parameters.coalition_penalty;
    double best_sum = 0.0, least = kInf;
    for (core::RobotIdx r = 0; r < p.size(); ++r) {
      const int own = c[static_cast<std::size_t>(r)];
      if (own < 0) continue;
      double hi = p.local_utility(r, own), lo = hi;
      for (int item : p.potential(r)[static_cast<std::size_t>(own)].receive) {
        double b = -kInf, w = kInf;
        for (core::RobotIdx q = 0; q < p.size(); ++q)
          if (const auto& sv = p.service(q, c[static_cast<std::size_t>(q)], item); sv && q != r) {
            b = std::max(b, sv->utility);
            w = std::min(w, sv->utility);
          }
        ASSERT_GT(b, -kInf);
        hi += b;
        lo += w;
      }
      best_sum += hi;
      least = std::min(least, lo);
    }
    const double penalty = lambda > 0.0 ? lambda * coalition_penalty_lower_bound(p, c, least / lambda) : 0.0;
    const double ub = best_sum - penalty;
    EXPECT_GE(ub + 1e-9, bf.evaluation.quality * p.size());
    tight += std::fabs(ub - bf.evaluation.quality * p.size()) < 1e-9 ? 1 : 0;
  }
  std::printf("[ bound    ] team bound equals the optimum on %d of %zu instances\n", tight, ps.size());
  EXPECT_GT(tight, 0);
}

TEST(PenaltyBound, SeesThatCopiesOfTheSimpleTeamShareCoalitions) {
  // 6 copies: 12 II and 6 III receivers, 12 sources (I, IV). At least 6 coalitions of 3 and 6 of
  // 2: Σ (|coalition| − 1) = 6·3·2 + 6·2·1 = 48, exactly the optimum's.
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), 6));
  const ExactSearch::Summary ex = ExactSearch::solve(p, {});
  ASSERT_EQ(ex.status, ExactSearch::Status::kProvenOptimal);
  const std::vector<int> c = choices(p, ex.best);
  EXPECT_DOUBLE_EQ(coalition_penalty_lower_bound(p, c, kInf), 48.0);
  EXPECT_DOUBLE_EQ(actual(ex.best, ex.evaluation, kInf), 48.0);
  // A cap of 2 leaves no room for 18 receivers among 12 sources.
  core::Scenario s = core::replicate_team(core::testing::transport_simple(2), 6);
  s.parameters.max_coalition_size = 2;
  EXPECT_EQ(coalition_penalty_lower_bound(core::Problem(s), c, kInf), kInf);
}

TEST(ExactSearch, PenaltyBoundChangesNodesNotTheOptimum) {
  for (int copies : {1, 2}) {
    const core::Problem p(core::replicate_team(core::testing::transport_simple(2), copies));
    ExactSearch::Options off;
    off.use_penalty_bound = false;
    const ExactSearch::Summary a = ExactSearch::solve(p, {}), b = ExactSearch::solve(p, off);
    EXPECT_EQ(a.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(b.status, ExactSearch::Status::kProvenOptimal);
    EXPECT_EQ(core::compare(a.evaluation, b.evaluation), 0);
    EXPECT_LE(a.nodes, b.nodes);
  }
}

// Stopped early, the reported bound is the best over the unexplored branches: never below the
// optimum, never above the root bound, and (given enough nodes) tighter than the root bound.
TEST(ExactSearch, BudgetExhaustedReportsTheBestOpenBound) {
  const std::vector<Instance>& ps = instances();
  int tighter = 0, stopped = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const core::Problem& p = ps[i].problem;
    SCOPED_TRACE("instance " + std::to_string(i));
    const BruteForceResult& bf = ps[i].optimum;
    const TeamBound root = optimistic_bound(p);
    for (std::int64_t budget : {64, 128, 256, 1024}) {
      for (bool penalty : {true, false}) {
        ExactSearch::Options o;
        o.termination = iteration_budget(budget);
        o.use_penalty_bound = penalty;
        o.seed_with_greedy = budget != 128;
        o.level2_node_budget = budget >= 256 ? 2 : 0;  // a stop inside a later widening pass
        const ExactSearch::Summary ex = ExactSearch::solve(p, o);
        ASSERT_TRUE(ex.evaluation.valid);
        if (ex.status == ExactSearch::Status::kProvenOptimal) {
          EXPECT_EQ(core::compare(ex.evaluation, bf.evaluation), 0);
          continue;
        }
        ++stopped;
        EXPECT_GE(ex.bound_solved, bf.evaluation.solved);
        if (ex.bound_solved == bf.evaluation.solved) {
          EXPECT_GE(ex.bound_quality + 1e-9, bf.evaluation.quality);
        }
        EXPECT_LE(ex.bound_solved, root.solved_ub);
        if (ex.bound_solved == root.solved_ub) {
          EXPECT_LE(ex.bound_quality, root.quality_ub + 1e-9);
        }
        if (ex.bound_solved < root.solved_ub || ex.bound_quality < root.quality_ub - 1e-9) ++tighter;
      }
    }
  }
  std::printf("[ bound    ] %d early stops, %d with a bound tighter than the root bound\n", stopped, tighter);
  EXPECT_GT(stopped, 0);
  EXPECT_GT(tighter, 0);
}

TEST(ExactSearch, BudgetExhaustedOnCopiesBoundsTheKnownOptimum) {
  // 4 copies without the penalty bound: the proof takes many nodes; the optimum is 1.06.
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), 4));
  // The legacy configuration: the level-1 and capacity bounds prove 4 copies within the budget.
  ExactSearch::Options o = ExactSearch::Options::legacy();
  o.use_penalty_bound = false;
  o.termination = iteration_budget(2000);
  const ExactSearch::Summary ex = ExactSearch::solve(p, o);
  ASSERT_EQ(ex.status, ExactSearch::Status::kBudgetExhausted);
  EXPECT_EQ(ex.bound_solved, 20);
  EXPECT_GE(ex.bound_quality + 1e-9, 1.06);
  EXPECT_LE(ex.bound_quality, optimistic_bound(p).quality_ub + 1e-12);
  EXPECT_NE(ex.message.find("unexplored"), std::string::npos);
}

}  // namespace
}  // namespace asymtre::centralized
