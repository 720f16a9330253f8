// Event-queue throughput. items_per_second = events executed per second.
#include "asymtre/distributed/event_queue.hpp"

#include <benchmark/benchmark.h>

#include <array>

#include "asymtre/core/random.hpp"

namespace asymtre::distributed {
namespace {

// Classic "hold" model: a steady population of pending events; each executed event schedules
// one more at a random future time. Small callables (two pointers) stay inside std::function.
struct Hold {
  EventQueue* q;
  core::Rng* rng;
  void operator()() const { q->schedule_in(static_cast<Time>(rng->below(1000)), *this); }
};

void BM_HoldModel(benchmark::State& state) {
  EventQueue q;
  core::Rng rng(1);
  for (std::int64_t i = 0; i < state.range(0); ++i) q.schedule_in(static_cast<Time>(rng.below(1000)), Hold{&q, &rng});
  constexpr std::int64_t kBatch = 10000;
  for (auto _ : state) q.run({.max_events = static_cast<std::uint64_t>(kBatch)});
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_HoldModel)->Arg(16)->Arg(1024)->Arg(65536);

// Bulk: schedule N events at random times, then run them all.
void BM_ScheduleThenRun(benchmark::State& state) {
  core::Rng rng(2);
  std::uint64_t sink = 0;
  for (auto _ : state) {
    EventQueue q;
    for (std::int64_t i = 0; i < state.range(0); ++i) q.schedule_at(static_cast<Time>(rng.below(1'000'000)), [&sink] { ++sink; });
    q.run();
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ScheduleThenRun)->Arg(1000)->Arg(100000);

// Protocol timeouts: every executed event arms a timeout and cancels the previous one.
void BM_TimeoutChurn(benchmark::State& state) {
  EventQueue q;
  EventId timeout;
  struct Tick {
    EventQueue* q;
    EventId* timeout;
    void operator()() const {
      q->cancel(*timeout);
      *timeout = q->schedule_in(750'000, [] {});
      q->schedule_in(10, *this);
    }
  };
  q.schedule_in(0, Tick{&q, &timeout});
  constexpr std::int64_t kBatch = 10000;
  for (auto _ : state) q.run({.max_events = static_cast<std::uint64_t>(kBatch)});
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_TimeoutChurn);

// A capture too large for std::function's inline buffer (heap allocation per event).
void BM_HoldModelLargeCapture(benchmark::State& state) {
  EventQueue q;
  core::Rng rng(3);
  struct Big {
    EventQueue* q;
    core::Rng* rng;
    std::array<std::uint64_t, 4> payload;
    void operator()() const { q->schedule_in(static_cast<Time>(rng->below(1000)), *this); }
  };
  for (int i = 0; i < 1024; ++i) q.schedule_in(static_cast<Time>(rng.below(1000)), Big{&q, &rng, {}});
  constexpr std::int64_t kBatch = 10000;
  for (auto _ : state) q.run({.max_events = static_cast<std::uint64_t>(kBatch)});
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_HoldModelLargeCapture);

}  // namespace
}  // namespace asymtre::distributed
