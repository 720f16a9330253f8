#include "asymtre/distributed/hosting.hpp"

namespace asymtre::distributed {

Time start_time(const SimulatorOptions& options, std::size_t robot) {
  Time at = options.start_times.empty() ? 0 : options.start_times[robot];
  if (options.network.start_offset_max > 0) {
    core::Rng offset(core::derive_seed(options.seed, {kStartStream, robot}));
    at += static_cast<Time>(offset.below(static_cast<std::uint64_t>(options.network.start_offset_max) + 1));
  }
  return at;
}

void tally_rejection(RobotStats& receiver, SimulationSummary& totals, Rejection reason) {
  ++receiver.rejected[static_cast<std::size_t>(reason)];
  ++totals.rejected[static_cast<std::size_t>(reason)];
}

}  // namespace asymtre::distributed
