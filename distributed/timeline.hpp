// Belief snapshots during a run (the belief timeline of the resilience experiments): every
// `period` seconds of virtual time a sampler reads each robot's current belief — the same report
// the end of a run delivers (belief.hpp) — and hands it, with the faults applied so far, to an
// observer. The distributed layer only delivers beliefs; the caller judges them (compare's
// timeline_judge() assembles each snapshot on the true team at that moment).
//
// The sampler only reads state, and it never prolongs a run: it fires only while other events
// are pending and skips idle stretches, so the run's events, traces and final time are those of
// a run without it. Resolution: one period.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/faults.hpp"

namespace asymtre::distributed {

class Host;

// What the robots report now: beliefs[r] (nullopt: dead, departed or holding nothing) and
// whether robot r is alive and in the team.
struct TeamView {
  std::vector<std::optional<Belief>> beliefs;
  std::vector<char> live;
};

// One sample: the virtual time, the robots' reports and every fault applied by then.
struct BeliefSnapshot {
  Time at = 0;
  const TeamView& view;
  const std::vector<AppliedFault>& faults;
};
using BeliefObserver = std::function<void(const BeliefSnapshot&)>;

// Hands `view()` on `sim` to `observer` every `period` seconds from now on. Call before the
// first run(); period <= 0 or no observer does nothing.
void sample_beliefs(Host& sim, double period, std::function<TeamView()> view, BeliefObserver observer);

}  // namespace asymtre::distributed
