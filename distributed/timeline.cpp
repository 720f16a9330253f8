#include "asymtre/distributed/timeline.hpp"

#include "asymtre/distributed/central_protocol.hpp"

#include <memory>

namespace asymtre::distributed {

std::optional<double> BeliefTimeline::all_solved_from(double from) const {
  for (const TimelineSample& s : samples)
    if (s.at >= from && s.live > 0 && s.solved == s.live) return s.at;
  return std::nullopt;
}

std::optional<double> BeliefTimeline::settled_after(double from) const {
  std::optional<double> last;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].at < from) continue;
    if (!last) last = from;
    if (i > 0 && (samples[i].live != samples[i - 1].live || samples[i].solved != samples[i - 1].solved)) last = samples[i].at;
  }
  return last;
}

nlohmann::json BeliefTimeline::to_json() const {
  nlohmann::json s = nlohmann::json::array();
  for (const TimelineSample& x : samples) s.push_back({x.at, x.live, x.believe_solved, x.solved});
  return {{"period", period}, {"samples", std::move(s)}};
}

namespace {

struct Sampler {
  Host* sim;
  const core::Problem* problem;
  Time period;
  std::function<TeamView()> view;
  std::optional<TeamChange> change;
  BeliefTimeline* out;

  void fire(const std::shared_ptr<Sampler>& self) {
    const Time now = sim->now();
    const TeamView v = view();
    const bool changed = change && now >= seconds(change->at);
    const TeamAssembly a = judge_team(*problem, v.beliefs, changed ? change : std::nullopt, sim->summary().faults);
    TimelineSample s;
    s.at = to_seconds(now);
    for (std::size_t r = 0; r < v.live.size(); ++r) {
      if (!v.live[r]) continue;
      ++s.live;
      if (v.beliefs[r] && v.beliefs[r]->solved()) ++s.believe_solved;
      if (r < a.solution.robots.size() && a.solution.robots[r]) ++s.solved;
    }
    out->samples.push_back(s);
    // Only while the run goes on, and not through idle stretches (nothing changes there).
    const std::optional<Time> next = sim->next_time();
    if (!next || *next == kForever) return;
    Time at = now + period;
    if (*next > at) at = (*next + period - 1) / period * period;
    sim->at(at, [self] { self->fire(self); });
  }
};

}  // namespace

void sample_timeline(Host& sim, const core::Problem& problem, double period, std::function<TeamView()> view,
                     const std::optional<TeamChange>& change, BeliefTimeline& out) {
  if (!(period > 0.0)) return;
  out.period = period;
  out.samples.clear();
  auto s = std::make_shared<Sampler>(Sampler{&sim, &problem, std::max<Time>(1, seconds(period)), std::move(view), change, &out});
  sim.at(sim.now(), [s] { s->fire(s); });
}

}  // namespace asymtre::distributed
