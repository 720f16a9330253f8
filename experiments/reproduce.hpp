// `asymtre reproduce`: the paper's ASyMTRe-D experiments (Sec. IV.B and IV.C text) from one
// command — the simple case over all 120 start orders for k = 1 and k = 2, and Eq. 3's
// message figures — printed beside the paper's numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <ostream>

#include <nlohmann/json.hpp>

namespace asymtre::experiments {

struct ReproduceOptions {
  std::int64_t jitter_us = 2000;  // uniform latency jitter of the simulated wireless
  double start_gap = 0.1;         // seconds between robots starting to negotiate
  int eq3_team_copies = 2;        // Eq. 3 on N copies of the simple team (paper: n = 10)
  int eq3_trials = 100;           // random start orders for Eq. 3
  std::uint64_t seed = 1000;      // trial i uses seed + i
  // Wall-clock budget of the Eq. 3 trials (the one part that grows with the flags: a trial of
  // 200 copies takes 30–60 s): past it no further trial starts, and the report says how many ran.
  double eq3_budget_seconds = 600;
  // Called after each simulated run with (runs done, runs in all): 4 × 120 orders + eq3_trials.
  std::function<void(std::size_t, std::size_t)> progress;
};

nlohmann::json reproduce_simple_case(const ReproduceOptions& options);
void print_reproduction(const nlohmann::json& report, std::ostream& out);  // Markdown

}  // namespace asymtre::experiments
