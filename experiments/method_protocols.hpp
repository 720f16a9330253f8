// `solve --method central-protocol | replicated`: Table V rows 2 and 3 as protocols on the
// deterministic simulator (capability messages, the anytime search on the base station or on
// every robot, the solution broadcast), as the Table V harness runs them.
#pragma once

#include "asymtre/experiments/methods.hpp"

namespace asymtre::experiments {

// Parameters (all optional; unknown keys are rejected):
//   loss                   per-receiver message loss probability (default 0)
//   jitter_us              uniform latency jitter bound in microseconds (default 0)
//   seconds_per_operation  virtual compute time charged per search operation
//   station_node           central-protocol: an extra base-station node instead of robot 0
//   consistency_rounds     replicated: digest rounds that repair differing views (default 0)
MethodResult run_central_protocol_method(const core::Problem& problem, const MethodOptions& options);
MethodResult run_replicated_method(const core::Problem& problem, const MethodOptions& options);

}  // namespace asymtre::experiments
