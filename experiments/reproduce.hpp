// `asymtre reproduce`: the paper's ASyMTRe-D experiments (Sec. IV.B and IV.C text) from one
// command — the simple case over all 120 start orders for k = 1 and k = 2, and Eq. 3's
// message figures — printed beside the paper's numbers.
#pragma once

#include <cstdint>
#include <ostream>

#include <nlohmann/json.hpp>

namespace asymtre::experiments {

struct ReproduceOptions {
  std::int64_t jitter_us = 2000;  // uniform latency jitter of the simulated wireless
  double start_gap = 0.1;         // seconds between robots starting to negotiate
  int eq3_team_copies = 2;        // Eq. 3 on N copies of the simple team (paper: n = 10)
  int eq3_trials = 100;           // random start orders for Eq. 3
  std::uint64_t seed = 1000;      // trial i uses seed + i
};

nlohmann::json reproduce_simple_case(const ReproduceOptions& options);
void print_reproduction(const nlohmann::json& report, std::ostream& out);  // Markdown

}  // namespace asymtre::experiments
