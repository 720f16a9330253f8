// The `asymtre` command line (DESIGN §3 "CLI contract"). Exit codes: 0 success; 1 a solution
// (checked or returned by a method) is invalid; 2 bad input (flags, files, scenarios);
// 3 internal error (a bug: an exception from our own code).
#pragma once

#include <ostream>

namespace asymtre::experiments {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInvalid = 1;
inline constexpr int kExitInput = 2;
inline constexpr int kExitInternal = 3;

// Runs the CLI; command output goes to `out`, diagnostics to `err`.
int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace asymtre::experiments
