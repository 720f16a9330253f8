// The anytime ASyMTRe search: time to the first solution (one greedy ordering, O(m·n²)) on N
// copies of the paper's simple team and on random teams, and the naive all-orderings search
// (every permutation of robots, no class symmetry: O(m·n!)) against the exact search.
#include <benchmark/benchmark.h>

#include <chrono>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/problem.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

core::Problem copies(int n) { return core::Problem(core::replicate_team(core::testing::transport_simple(2), n / 5)); }

core::Problem random_team(int n) {
  core::RandomTeamOptions o;
  o.n = n;
  o.seed = 42;
  o.cost_jitter = o.probability_jitter = 0.3;  // per-robot overrides: (almost) every robot its own class
  return core::Problem(core::random_team(core::testing::transport_simple(2), o));
}

void first_solution_on(benchmark::State& state, const core::Problem& p) {
  AnytimeSearch::Options o;
  o.termination = first_solution();
  AnytimeSearch::Summary s;
  for (auto _ : state) {
    s = AnytimeSearch::solve(p, o);
    benchmark::DoNotOptimize(s.operations);  // not a double: "+r,m" on a double miscompiles with this GCC
  }
  state.counters["n"] = p.size();
  state.counters["operations"] = static_cast<double>(s.operations);
  state.counters["solved"] = s.evaluation.solved;
  state.counters["quality"] = s.evaluation.quality;
}

void BM_FirstSolution_Copies(benchmark::State& state) {
  const core::Problem p = copies(static_cast<int>(state.range(0)));
  first_solution_on(state, p);
}
BENCHMARK(BM_FirstSolution_Copies)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_FirstSolution_RandomTeam(benchmark::State& state) {
  const core::Problem p = random_team(static_cast<int>(state.range(0)));
  first_solution_on(state, p);
}
BENCHMARK(BM_FirstSolution_RandomTeam)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// Every permutation of the non-self-sufficient robots (3 per copy: (3c)! orderings).
void BM_NaiveAllOrderings_Copies(benchmark::State& state) {
  const core::Problem p = copies(static_cast<int>(state.range(0)));
  AnytimeSearch::Options o;
  o.use_symmetry = false;
  o.stop_at_proven_optimum = false;
  AnytimeSearch::Summary s;
  for (auto _ : state) s = AnytimeSearch::solve(p, o);
  state.counters["orderings"] = static_cast<double>(s.orderings);
  state.counters["quality"] = s.evaluation.quality;
}
BENCHMARK(BM_NaiveAllOrderings_Copies)->Arg(5)->Arg(10)->Arg(15)->Unit(benchmark::kMillisecond)->Iterations(1);

// All class orderings with symmetry (what `central` runs), for comparison.
void BM_AllClassOrderings_Copies(benchmark::State& state) {
  const core::Problem p = copies(static_cast<int>(state.range(0)));
  AnytimeSearch::Options o;
  o.stop_at_proven_optimum = false;
  AnytimeSearch::Summary s;
  for (auto _ : state) s = AnytimeSearch::solve(p, o);
  state.counters["orderings"] = static_cast<double>(s.orderings);
  state.counters["quality"] = s.evaluation.quality;
}
BENCHMARK(BM_AllClassOrderings_Copies)->Arg(5)->Arg(10)->Arg(15)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond);

// Exact proof against the naive all-orderings search on the same problem, timed in one run.
void BM_ExactVsNaive_Copies(benchmark::State& state) {
  const core::Problem p = copies(static_cast<int>(state.range(0)));
  AnytimeSearch::Options naive;
  naive.use_symmetry = false;
  naive.stop_at_proven_optimum = false;
  double naive_s = 0.0, exact_s = 0.0;
  bool same = false;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const auto a = AnytimeSearch::solve(p, naive);
    auto t1 = std::chrono::steady_clock::now();
    const auto e = ExactSearch::solve(p, {});
    auto t2 = std::chrono::steady_clock::now();
    naive_s = std::chrono::duration<double>(t1 - t0).count();
    exact_s = std::chrono::duration<double>(t2 - t1).count();
    same = core::compare(a.evaluation, e.evaluation) == 0;
  }
  state.counters["naive_s"] = naive_s;
  state.counters["exact_s"] = exact_s;
  state.counters["naive_over_exact"] = exact_s > 0 ? naive_s / exact_s : 0.0;
  state.counters["same_optimum"] = same ? 1 : 0;
}
BENCHMARK(BM_ExactVsNaive_Copies)->Arg(10)->Arg(15)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace asymtre::centralized
