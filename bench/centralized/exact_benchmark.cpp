// The exact search: time to a proven optimum on N copies of the paper's simple team, and on
// small random teams of the transport types with per-robot jitter (little symmetry).
#include <benchmark/benchmark.h>

#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/problem.hpp"
#include "tests/core/fixtures.hpp"

namespace asymtre::centralized {
namespace {

void report(benchmark::State& state, const ExactSearch::Summary& s, int n) {
  state.counters["n"] = n;
  state.counters["nodes"] = static_cast<double>(s.nodes);
  state.counters["proven"] = s.status == ExactSearch::Status::kProvenOptimal ? 1 : 0;
  state.counters["solved"] = s.evaluation.solved;
  state.counters["quality"] = s.evaluation.quality;
}

void BM_ExactProof_Copies(benchmark::State& state) {
  const core::Problem p(core::replicate_team(core::testing::transport_simple(2), static_cast<int>(state.range(0)) / 5));
  ExactSearch::Options o;
  o.termination = wall_time(10.0);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}
BENCHMARK(BM_ExactProof_Copies)->DenseRange(5, 30, 5)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_ExactProof_RandomTeam(benchmark::State& state) {
  core::RandomTeamOptions r;
  r.n = static_cast<int>(state.range(0));
  r.seed = 7;
  r.cost_jitter = r.probability_jitter = 0.3;
  const core::Problem p(core::random_team(core::testing::transport_simple(2), r));
  ExactSearch::Options o;
  o.termination = wall_time(10.0);
  ExactSearch::Summary s;
  for (auto _ : state) s = ExactSearch::solve(p, o);
  report(state, s, p.size());
}
BENCHMARK(BM_ExactProof_RandomTeam)->Arg(5)->Arg(8)->Arg(10)->Arg(12)->Arg(15)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace asymtre::centralized
