#include "asymtre/distributed/host.hpp"

#include <cmath>

#include "asymtre/distributed/realtime_runtime.hpp"
#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {

std::string RealtimeOptions::validate() const {
  if (!std::isfinite(clock_rate) || clock_rate <= 0.0 || clock_rate > 1e6)
    return "realtime.clock_rate: " + std::to_string(clock_rate) + " must be in (0, 1000000]";
  if (!std::isfinite(clock_offset_max) || clock_offset_max < 0.0 || clock_offset_max > 1e9)
    return "realtime.clock_offset_max: " + std::to_string(clock_offset_max) + " must be in [0, 1e9] seconds";
  return "";
}

std::unique_ptr<Host> make_host(const SimulatorOptions& options) {
  if (options.realtime) return std::make_unique<RealtimeTeam>(options);
  return std::make_unique<Simulator>(options);
}

}  // namespace asymtre::distributed
