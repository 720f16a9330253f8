// `solve --method central` (anytime ASyMTRe search on one node) and `solve --method exact`
// (certified optimum by branch and bound), run directly on the Problem (no network).
#pragma once

#include "asymtre/experiments/methods.hpp"

namespace asymtre::experiments {

// central parameters (optional; unknown keys are rejected):
//   budget_ms      wall-clock budget in milliseconds (default: none, run until exhausted)
//   max_orderings  orderings to try at most, >= 1 (default: all)
//   operations     utility-evaluation budget (default: none)
//   symmetry       false: every permutation of robots instead of class orderings (default true)
// stats: termination, message, orderings, ordering_space, operations, wall_time_s, trace.
MethodResult run_central_method(const core::Problem& problem, const MethodOptions& options);

// exact parameters: budget_ms, nodes (node budget). stats: status, termination, message, nodes,
// wall_time_s, bound {solved, quality}, trace.
MethodResult run_exact_method(const core::Problem& problem, const MethodOptions& options);

}  // namespace asymtre::experiments
