// Issue 9's performance targets on hostile but legal input (release, one core):
//   reading and checking a 100 000-robot relay-chain solution < 2 s;
//   the depth-34 chain of schemas X_i <- [X_{i+1}, X_{i+2}] prepared < 10 ms.
#include <benchmark/benchmark.h>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"
#include "tests/core/large_scenarios.hpp"

namespace {

using namespace asymtre::core;

void BM_ReadAndCheckRelayChain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const testing::Chain c = testing::relay_chain(n);
  const Problem problem(c.scenario);
  const std::string text = testing::relay_chain_solution_text(n);
  for (auto _ : state) {
    const TeamSolution t = parse_solution(c.scenario, text);
    const Evaluation e = evaluate(problem, t);
    if (!e.valid) state.SkipWithError("the chain must be valid");
    benchmark::DoNotOptimize(e.quality);
  }
  state.counters["robots"] = n;
  state.counters["bytes"] = static_cast<double>(text.size());
}
BENCHMARK(BM_ReadAndCheckRelayChain)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond);

void BM_PrepareSchemaChain(benchmark::State& state) {
  const Scenario s = testing::schema_chain(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Problem p(s);
    benchmark::DoNotOptimize(p.potential(0).size());
  }
}
BENCHMARK(BM_PrepareSchemaChain)->Arg(20)->Arg(34)->Arg(60)->Unit(benchmark::kMillisecond);

}  // namespace
