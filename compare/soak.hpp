// The soak (issue 10): random fault schedules over random scenarios, every simulated method,
// the "nothing lost" invariants (invariants.hpp) checked on each run. A trial is drawn only from
// its index and the master seed, so one failing trial is reproduced alone from what the report
// prints (its seed, scenario parameters and fault schedule); results do not depend on threads.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {

struct SoakOptions {
  int count = 100;                 // random (scenario, schedule) trials; each runs every method
  int first = 0;                   // index of the first trial (reproduce trial i alone: first = i, count = 1)
  std::uint64_t seed = 1;
  int threads = 1;                 // capped at count and the hardware
  std::vector<std::string> methods{"asymtre-d", "central", "replicated"};
  distributed::TraceEventHook trace;  // every message event of every run (one trial, one method: a readable trace)
  // Called after each finished trial with (trials done, count), from one thread at a time.
  std::function<void(int, int)> progress;
  std::string validate() const;    // empty when valid, else "--flag: problem"
};

struct SoakFailure {
  int trial = 0;
  std::string method;
  std::uint64_t seed = 0;
  nlohmann::json scenario;         // team size, k, cap, loss
  nlohmann::json faults;           // the schedule, named
  std::vector<std::string> violations;
  std::string error;               // an exception instead of a result
};

// Failures a summary keeps (those of the lowest trial indices, whatever the thread count); the
// rest are counted. Memory does not grow with the trial count: each run is folded into the
// counters as it ends.
inline constexpr std::size_t kSoakFailuresKept = 100;

struct SoakSummary {
  int trials = 0, runs = 0;
  int solved = 0, partial = 0, failed = 0, budget_exhausted = 0, invalid = 0;
  std::uint64_t faults_applied = 0, faults_not_applied = 0;
  std::uint64_t violations = 0;       // runs with a violation or an error, all of them
  std::vector<SoakFailure> failures;  // the first kSoakFailuresKept of those runs, by trial and method order
  nlohmann::json to_json() const;
};

SoakSummary run_soak(const SoakOptions& options);

}  // namespace asymtre::compare
