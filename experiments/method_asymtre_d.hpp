// `solve --method asymtre-d`: one ASyMTRe-D negotiation on the deterministic simulator.
#pragma once

#include "asymtre/experiments/methods.hpp"

namespace asymtre::experiments {

// Parameters (all optional; unknown keys are rejected):
//   order          "r3,r1,..." start order (every robot once); default all start at once
//   start_gap      seconds between starts in `order` (default 0.1)
//   trace          file to write the JSONL message trace to
//   simple_requests, pn_wait, sequential_help, execution_time,
//   reply_timeout, request_window, confirmation_timeout     (AsymtreDOptions)
//   loss           per-receiver message loss probability (default 0)
//   jitter_us      uniform latency jitter bound in microseconds (default 0)
//   bandwidth_bps  medium bandwidth (default 11e6)
MethodResult run_asymtre_d_method(const core::Problem& problem, const MethodOptions& options);

}  // namespace asymtre::experiments
