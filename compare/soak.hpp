// The soak: random fault schedules over random scenarios, every simulated method,
// the "nothing lost" invariants (invariants.hpp) checked on each run. A trial is drawn only from
// its index and the master seed, so one failing trial is reproduced alone from what the report
// prints: the `asymtre soak --first I --count 1` command, and the same run as an `asymtre solve`
// command (seed, method, parameters with the loss, fault schedule) on the drawn scenario, which
// the report carries; results do not depend on threads.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {

struct SoakOptions {
  int count = 100;  // random (scenario, schedule) trials; each runs every method
  int first = 0;    // index of the first trial (reproduce trial i alone: first = i, count = 1)
  std::uint64_t seed = 1;
  int threads = 1;  // capped at count and the hardware
  std::vector<std::string> methods{"asymtre-d", "central", "central-fallback", "replicated"};
  // Scenario families a trial is drawn from (each trial one, uniformly): "transport" (random
  // teams of the paper's transport types), "library" (core::random_library: random schema
  // libraries with alternatives, chains, caps), "tracking" (random teams of core::tracking_json's
  // types: two motor schemas, chains, caps).
  std::vector<std::string> families{"transport", "library", "tracking"};
  // Issue 10's draw instead (transport teams only, loss 0, 0.1 or 0.3, revivals after 0.5-4 s):
  // the trials the regressions of that issue name.
  bool issue10_draw = false;
  distributed::TraceEventHook trace;  // every message event of every run (one trial, one method: a readable trace)
  // Called after each finished trial with (trials done, count), from one thread at a time.
  std::function<void(int, int)> progress;
  std::string validate() const;  // empty when valid, else "--flag: problem"
};

struct SoakFailure {
  int trial = 0;
  std::string method;
  std::uint64_t seed = 0;
  nlohmann::json scenario;  // family, generator seed, team size, k, cap, λ, loss
  nlohmann::json faults;    // the schedule, named
  std::vector<std::string> violations;
  std::string error;             // an exception instead of a result
  nlohmann::json params;         // the method parameters of the run (loss, jitter)
  std::string command;           // `asymtre soak ...` that runs this trial and method alone
  std::string solve;             // the same run as `asymtre solve` on scenario_json saved as SCENARIO.json
  nlohmann::json scenario_json;  // the drawn scenario (failures only)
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

// Trial `trial` of `options` for `method` as a failure would report it (no violations): the drawn
// scenario (scenario_json), seed, parameters, schedule and the commands that reproduce the run.
SoakFailure describe_trial(const SoakOptions& options, int trial, const std::string& method);

// `s` as one POSIX shell word (single-quoted unless plain), for the commands that reproduce a run.
std::string shell_word(const std::string& s);

}  // namespace asymtre::compare
