// One full ASyMTRe-D negotiation of N copies of the simple team (the paper's Fig. 4/5
// enlargement) simulated end to end: wall time per negotiation, with the virtual time it
// represents and the message count as counters.
#include <benchmark/benchmark.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"

namespace {

using namespace asymtre;

void BM_AsymtreDNegotiation(benchmark::State& state) {
  const int copies = static_cast<int>(state.range(0));
  const core::Problem p(core::replicate_team(core::parse_scenario(core::transport_simple_json()), copies));
  distributed::SimulatorOptions so;
  so.seed = 7;
  so.network.jitter = distributed::Jitter::uniform(2000);
  distributed::NegotiationResult last;
  for (auto _ : state) {
    last = distributed::run_asymtre_d(p, {}, so);
    benchmark::DoNotOptimize(last.evaluation.quality);
  }
  state.counters["n"] = p.size();
  state.counters["virtual_s"] = last.time_to_solution;
  state.counters["messages"] = static_cast<double>(last.network.messages_sent);
  state.counters["events"] = static_cast<double>(last.network.events_executed);
  state.counters["solved"] = last.evaluation.solved;
  state.counters["ops"] = static_cast<double>(last.operations);
}
BENCHMARK(BM_AsymtreDNegotiation)->Arg(2)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace
