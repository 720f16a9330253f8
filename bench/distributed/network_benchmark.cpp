// Whole-simulator throughput on the shared medium: every robot broadcasts an 11-byte message
// every millisecond of virtual time. items_per_second = simulator events per second.
#include "asymtre/distributed/simulator.hpp"

#include <benchmark/benchmark.h>

namespace asymtre::distributed {
namespace {

class Beacon : public Agent {
 public:
  void start(Runtime& rt) override {
    rt_ = &rt;
    tick();
  }
  void on_message(RobotId, std::span<const std::uint8_t> bytes) override { received_ += bytes.size(); }

 private:
  void tick() {
    rt_->broadcast(Bytes(11, static_cast<std::uint8_t>(rt_->self())));
    rt_->schedule(milliseconds(1), [this] { tick(); });
  }
  Runtime* rt_ = nullptr;
  std::size_t received_ = 0;
};

void run_beacons(benchmark::State& state, NetworkOptions net) {
  const int n = static_cast<int>(state.range(0));
  std::uint64_t events = 0, deliveries = 0;
  for (auto _ : state) {
    SimulatorOptions o;
    o.seed = 42;
    o.network = net;
    Simulator sim(o);
    for (int i = 0; i < n; ++i) sim.emplace_agent<Beacon>();
    const SimulationSummary s = sim.run({.until = seconds(0.2)});
    events += s.events_executed;
    deliveries += s.deliveries;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(events));
  state.counters["deliveries/s"] = benchmark::Counter(static_cast<double>(deliveries), benchmark::Counter::kIsRate);
}

void BM_Beacons(benchmark::State& state) { run_beacons(state, {}); }
BENCHMARK(BM_Beacons)->Arg(5)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_BeaconsLossyJittery(benchmark::State& state) {
  NetworkOptions net;
  net.loss_probability = 0.1;
  net.jitter = Jitter::exponential(50);
  run_beacons(state, net);
}
BENCHMARK(BM_BeaconsLossyJittery)->Arg(5)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace asymtre::distributed
