// One full ASyMTRe-D negotiation of N copies of the simple team (the paper's Fig. 4/5
// enlargement) simulated end to end: wall time per negotiation, with the virtual time it
// represents, the message count and the robots solved as counters. Each iteration includes the
// boundary's judgement of the beliefs (compare/team_judgement.hpp), as a method run does.
//  BM_AsymtreDNegotiation:        the paper's protocol (AsymtreDOptions::paper()), 2 ms jitter.
//  BM_AsymtreDNegotiationAtScale: AsymtreDOptions::at_scale() (addressed replies, reply
//                                 back-off, serving while negotiating), no jitter as in the
//                                 CLI's default; Arg(200) is the 1000-robot target (< 2 s, < 500 MB).
#include <benchmark/benchmark.h>

#include "asymtre/compare/team_judgement.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"

namespace {

using namespace asymtre;

void run(benchmark::State& state, const distributed::AsymtreDOptions& options, distributed::Jitter jitter) {
  const int copies = static_cast<int>(state.range(0));
  const core::Problem p(core::replicate_team(core::parse_scenario(core::transport_simple_json()), copies));
  distributed::SimulatorOptions so;
  so.seed = 7;
  so.network.jitter = jitter;
  distributed::NegotiationResult last;
  int solved = 0;
  for (auto _ : state) {
    last = distributed::run_asymtre_d(p, options, so);
    const compare::TeamJudgement j = compare::judge(p, compare::team_report(last));
    benchmark::DoNotOptimize(j.team.evaluation.quality);
    solved = j.team.evaluation.solved;
  }
  state.counters["n"] = p.size();
  state.counters["virtual_s"] = last.time_to_solution;
  state.counters["messages"] = static_cast<double>(last.network.messages_sent);
  state.counters["deliveries"] = static_cast<double>(last.network.deliveries);
  state.counters["events"] = static_cast<double>(last.network.events_executed);
  state.counters["solved"] = solved;
  state.counters["ops"] = static_cast<double>(last.operations);
}

void BM_AsymtreDNegotiation(benchmark::State& state) {
  run(state, distributed::AsymtreDOptions::paper(), distributed::Jitter::uniform(2000));
}
BENCHMARK(BM_AsymtreDNegotiation)->Arg(2)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

void BM_AsymtreDNegotiationAtScale(benchmark::State& state) {
  run(state, distributed::AsymtreDOptions::at_scale(), distributed::Jitter::none());
}
BENCHMARK(BM_AsymtreDNegotiationAtScale)->Arg(2)->Arg(10)->Arg(20)->Arg(40)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
