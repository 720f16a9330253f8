// "Nothing lost" (paper/MODEL.md "Invariants"): what must hold after every simulated
// run of every method, whatever the faults. A violation is a defect of a method or of the
// runtime, never an expected outcome: run_method lists it in Result::invariant_violations, the
// CLI exits 1 naming the seed and fault schedule, the harness counts it, the soak fails on it.
//
//  1. every live robot ends solved or having reported failure: none left waiting;
//  2. belief_mismatch = 0: no robot believes it is solved while the team solution fails it;
//  3. no live robot relies on a dead one (a receipt from a robot dead at the end);
//  4. no capacity hold outlives the run (ASyMTRe-D's offers held for a requester);
//  5. no message from a dead robot is delivered after its death (checked on the trace);
//  6. the final team solution validates in core (which also bounds every helper by k).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "asymtre/compare/method.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {

// Watches the trace of one run for deliveries from dead robots (invariant 5).
class DeathWatch {
 public:
  explicit DeathWatch(int team_size) : dead_(static_cast<std::size_t>(team_size), 0) {}
  // Raw records: only the kind, the ends and the time are read (no payload decode, so watching
  // every run costs a compare per event).
  void observe(const distributed::TraceRecord& e);
  const std::vector<std::string>& violations() const { return violations_; }

 private:
  std::vector<char> dead_;
  std::vector<std::string> violations_;
};

// Invariants 1–4 and 6 on a judged result; robot ids from `problem`. `mission_end`: the end of
// the run's execution phase (seconds), when it has one. Nothing detects a death or a sensor
// failure after it (monitors stop there, paper/MODEL.md "Plans confirmed at the end"), so a
// belief mismatch in a run whose last fault struck at or after it is counted in belief_mismatch
// but is no violation.
std::vector<std::string> check_invariants(const core::Problem& problem, const Result& result,
                                          std::optional<double> mission_end = std::nullopt);

}  // namespace asymtre::compare
