#include "asymtre/distributed/timeline.hpp"

#include <memory>

#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {

namespace {

struct Sampler {
  Host* sim;
  Time period;
  std::function<TeamView()> view;
  BeliefObserver observer;

  void fire(const std::shared_ptr<Sampler>& self) {
    const Time now = sim->now();
    const TeamView v = view();
    const SimulationSummary summary = sim->summary();
    observer(BeliefSnapshot{now, v, summary.faults});
    // Only while the run goes on, and not through idle stretches (nothing changes there).
    const std::optional<Time> next = sim->next_time();
    if (!next || *next == kForever) return;
    Time at = now + period;
    if (*next > at) at = (*next + period - 1) / period * period;
    sim->at(at, [self] { self->fire(self); });
  }
};

}  // namespace

void sample_beliefs(Host& sim, double period, std::function<TeamView()> view, BeliefObserver observer) {
  if (!(period > 0.0) || !observer) return;
  auto s = std::make_shared<Sampler>(Sampler{&sim, std::max<Time>(1, seconds(period)), std::move(view), std::move(observer)});
  sim.at(sim.now(), [s] { s->fire(s); });
}

}  // namespace asymtre::distributed
