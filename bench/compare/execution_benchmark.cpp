// Issue 12's target: checking a 20-robot solution in the default map in under 2 s (release).
#include <benchmark/benchmark.h>

#include "asymtre/compare/execution.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace {

using namespace asymtre;

// n / 5 copies of the simple team with no given points: every start and goal is drawn in the
// default map from the seed; the solution is the anytime search's.
struct Fixture {
  core::Problem problem;
  core::TeamSolution solution;
  compare::World world;
};

Fixture make(int n, std::uint64_t seed) {
  core::Scenario s = core::replicate_team(core::parse_scenario(core::transport_simple_json()), n / 5);
  for (core::Robot& r : s.team) r.start = r.goal = std::nullopt;
  core::Problem p(s);
  const compare::Method* search = compare::builtin_methods().find("search");
  core::TeamSolution sol = compare::run_method(*search, p, nlohmann::json::object(), compare::Trial{}).solution;
  compare::World w = compare::read_world(p.scenario(), seed);
  return {std::move(p), std::move(sol), std::move(w)};
}

void BM_CheckExecution(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Fixture f = make(n, 1);
  compare::Execution ex;
  for (auto _ : state) {
    ex = compare::check_execution(f.problem, f.solution, f.world, 1);
    benchmark::DoNotOptimize(ex.executable);
  }
  state.counters["executable"] = ex.executable ? 1 : 0;
  state.counters["makespan_s"] = ex.makespan.value_or(-1.0);
  state.counters["queries"] = ex.queries;
  state.counters["guided"] = static_cast<double>(ex.guidance.size());
}
BENCHMARK(BM_CheckExecution)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
