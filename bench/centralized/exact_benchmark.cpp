// The exact methods: time to a proven optimum on N copies of the paper's simple team, and side
// by side on random teams of the transport types with per-robot jitter (little symmetry):
// brute force (n <= 7), the branch and bound without the pair relaxation and the LP level (ExactSearch::Options::legacy),
// the improved one, and the MIP on CBC. 10 s budget each; nodes, seconds, proven and the
// certified gap as counters (gap -1: the bound still solves more robots than the incumbent).
#include <benchmark/benchmark.h>

#include <utility>

#include "asymtre/centralized/brute_force.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/centralized/solver_exact.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/problem.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

constexpr double kBudgetSeconds = 10.0;

void report(benchmark::State& state, const ExactSearch::Summary& s, int n) {
  state.counters["n"] = n;
  state.counters["nodes"] = static_cast<double>(s.nodes);
  state.counters["seconds"] = s.seconds;
  state.counters["proven"] = s.status == ExactSearch::Status::kProvenOptimal ? 1 : 0;
  state.counters["solved"] = s.evaluation.solved;
  state.counters["quality"] = s.evaluation.quality;
  state.counters["bound"] = s.bound_quality;
  state.counters["gap"] = s.gap.value_or(-1.0);
  state.counters["memo_hits"] = static_cast<double>(s.memo_hits);
}

void BM_ExactProof_Copies(benchmark::State& state) {
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), static_cast<int>(state.range(0)) / 5));
  ExactSearch::Options o;
  o.termination = wall_time(kBudgetSeconds);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}
BENCHMARK(BM_ExactProof_Copies)->DenseRange(5, 30, 5)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// A random team of the paper's types with cost and probability jitter 0.3 (the target is about
// random teams, so the benchmarks below take several seeds).
core::Problem seeded_random_team(int n, std::uint64_t seed) { return core::Problem(core::testing::jittered_transport_team(n, seed)); }

// The random team of the issue: seed 7.
core::Problem random_team(int n) { return seeded_random_team(n, 7); }

void BM_ExactProof_RandomTeam(benchmark::State& state) {
  const core::Problem p = random_team(static_cast<int>(state.range(0)));
  ExactSearch::Options o;
  o.termination = wall_time(kBudgetSeconds);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}
BENCHMARK(BM_ExactProof_RandomTeam)->Arg(5)->Arg(8)->Arg(10)->Arg(12)->Arg(15)->Arg(20)->Arg(30)->Arg(50)->Unit(benchmark::kMillisecond);

// (n, seed), one 10 s run each, with the default options changed by `tweak`.
void run_seed(benchmark::State& state, void (*tweak)(ExactSearch::Options&)) {
  const core::Problem p = seeded_random_team(static_cast<int>(state.range(0)), static_cast<std::uint64_t>(state.range(1)));
  ExactSearch::Options o;
  o.termination = wall_time(kBudgetSeconds);
  tweak(o);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}

// n = 20, 30, 50 with seeds 1-8, one 10 s run each.
void seeds_1_to_8(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{20, 30, 50}, {1, 2, 3, 4, 5, 6, 7, 8}})->Unit(benchmark::kMillisecond)->Iterations(1);
}

void BM_ExactProof_Seeds(benchmark::State& state) {
  run_seed(state, [](ExactSearch::Options&) {});
}
BENCHMARK(BM_ExactProof_Seeds)->Apply(seeds_1_to_8);

// Many seeds, the sweep of paper/centralized.md "Session 5": n = 20 and 50 seeds 1-32, n = 30 seeds
// 1-64 (one 10 s run each; about 2.5 minutes in all).
void BM_ExactProof_Sweep(benchmark::State& state) {
  run_seed(state, [](ExactSearch::Options&) {});
}
void sweep_args(benchmark::internal::Benchmark* b) {
  for (const auto& [n, seeds] : {std::pair{20, 32}, std::pair{30, 64}, std::pair{50, 32}})
    for (int seed = 1; seed <= seeds; ++seed) b->Args({n, seed});
}
BENCHMARK(BM_ExactProof_Sweep)->Apply(sweep_args)->Unit(benchmark::kMillisecond)->Iterations(1);

// The pair relaxation with siblings per provider only (Options::use_coalition_siblings = false,
// the configuration before): compare with Seeds.
void BM_ExactProof_ProviderSiblings(benchmark::State& state) {
  run_seed(state, [](ExactSearch::Options& o) { o.use_coalition_siblings = false; });
}
BENCHMARK(BM_ExactProof_ProviderSiblings)->Apply(seeds_1_to_8);

// Without the level-2 memo (Options::use_level2_memo = false): compare with Seeds.
void BM_ExactProof_NoMemo(benchmark::State& state) {
  run_seed(state, [](ExactSearch::Options& o) { o.use_level2_memo = false; });
}
BENCHMARK(BM_ExactProof_NoMemo)->Apply(seeds_1_to_8);

// Iterative widening (Options::level2_node_budget; Seeds runs the default 10 000): (n, seed,
// first budget; 0 = off), one 10 s run each.
void BM_ExactProof_Widening(benchmark::State& state) {
  const core::Problem p = seeded_random_team(static_cast<int>(state.range(0)), static_cast<std::uint64_t>(state.range(1)));
  ExactSearch::Options o;
  o.termination = wall_time(kBudgetSeconds);
  o.level2_node_budget = state.range(2);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}
BENCHMARK(BM_ExactProof_Widening)
    ->ArgsProduct({{30}, {1, 2, 3, 4, 5, 6, 7, 8}, {0, 1'000, 100'000}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Side by side (one iteration each: the budgeted runs are long).
void BM_Exact_BruteForce(benchmark::State& state) {
  const core::Problem p = random_team(static_cast<int>(state.range(0)));
  BruteForceResult r;
  for (auto _ : state) r = brute_force(p);
  state.counters["n"] = p.size();
  state.counters["solutions"] = static_cast<double>(r.solutions);
  state.counters["quality"] = r.evaluation.quality;
}
BENCHMARK(BM_Exact_BruteForce)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Exact_LegacyBranchAndBound(benchmark::State& state) {
  const core::Problem p = random_team(static_cast<int>(state.range(0)));
  ExactSearch::Options o = ExactSearch::Options::legacy();
  o.termination = wall_time(kBudgetSeconds);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}

void BM_Exact_BranchAndBound(benchmark::State& state) {
  const core::Problem p = random_team(static_cast<int>(state.range(0)));
  ExactSearch::Options o;
  o.termination = wall_time(kBudgetSeconds);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}

void BM_Exact_Mip(benchmark::State& state) {
  const core::Problem p = random_team(static_cast<int>(state.range(0)));
  MipExact::Options o;
  o.max_seconds = kBudgetSeconds;
  MipExact::Summary s;
  for (auto _ : state) s = MipExact::solve(p, o);
  state.counters["n"] = p.size();
  state.counters["nodes"] = static_cast<double>(s.nodes);
  state.counters["seconds"] = s.seconds;
  state.counters["proven"] = s.status == MipExact::Status::kProvenOptimal ? 1 : 0;
  state.counters["solved"] = s.evaluation.solved;
  state.counters["quality"] = s.evaluation.quality;
  state.counters["bound"] = s.bound_quality;
  state.counters["gap"] = s.gap.value_or(-1.0);
  state.counters["rows"] = s.rows;
}

#define ASYMTRE_SIDE_BY_SIDE(bm) \
  BENCHMARK(bm)->Arg(10)->Arg(15)->Arg(20)->Arg(25)->Arg(30)->Arg(40)->Arg(50)->Unit(benchmark::kMillisecond)->Iterations(1)
ASYMTRE_SIDE_BY_SIDE(BM_Exact_LegacyBranchAndBound);
ASYMTRE_SIDE_BY_SIDE(BM_Exact_BranchAndBound);
ASYMTRE_SIDE_BY_SIDE(BM_Exact_Mip);

}  // namespace
}  // namespace asymtre::centralized
