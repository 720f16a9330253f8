// Belief timeline (issue 10, resilience experiments): a per-run time series of how many live
// robots believe they are solved and how many actually are, so that recovery after a fault is
// read from the run itself (fault -> all survivors solved again), not estimated from the last
// plan or the last "solved" mark.
//
// Every `period` seconds of virtual time a sampler reads each robot's current belief (the same
// report the end of a run assembles, belief.hpp) and judges it with judge_team() on the true team
// at that moment (robots dead by then report nothing; sensors failed by then are gone; a team
// change counts from its time on). The sampler only reads state, and it never prolongs a run: it
// fires only while other events are pending and skips idle stretches, so the run's events,
// traces and final time are those of a run without it. Resolution: one period.
#pragma once

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/distributed/belief.hpp"

namespace asymtre::distributed {

struct TimelineSample {
  double at = 0.0;         // virtual seconds
  int live = 0;            // robots alive and still in the team
  int believe_solved = 0;  // of those, robots that believe they are solved
  int solved = 0;          // of those, robots solved in the assembled team solution
  friend bool operator==(const TimelineSample&, const TimelineSample&) = default;
};

struct BeliefTimeline {
  double period = 0.0;  // 0: not sampled
  std::vector<TimelineSample> samples;

  bool empty() const { return samples.empty(); }
  // The first sample at or after `from` at which every live robot is solved (live > 0).
  std::optional<double> all_solved_from(double from) const;
  // The time of the last sample at or after `from` whose (live, solved) differs from the
  // sample before it: after it nothing changes any more (`from` when nothing changes).
  std::optional<double> settled_after(double from) const;
  // {"period", "samples": [[at, live, believe_solved, solved], ...]}
  nlohmann::json to_json() const;
};

// What the robots report now: beliefs[r] (nullopt: dead, departed or holding nothing) and
// whether robot r is alive and in the team.
struct TeamView {
  std::vector<std::optional<Belief>> beliefs;
  std::vector<char> live;
};

// The sampler itself, sample_timeline(), is declared in central_protocol.hpp beside judge_team().

}  // namespace asymtre::distributed
