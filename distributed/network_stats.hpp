// The network figures every protocol result prints in its stats (private to distributed/).
#pragma once

#include <nlohmann/json.hpp>

#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {

// Sets j["network"] {deliveries, losses, dead_drops, collision_drops, events, final_time} and
// j["rejected_messages"]: hostile or inconsistent messages rejected by the robots (runtime.hpp
// Rejection), by reason.
inline void add_network_stats(nlohmann::json& j, const SimulationSummary& network) {
  j["network"] = {{"deliveries", network.deliveries},  {"losses", network.losses},
                  {"dead_drops", network.dead_drops},  {"collision_drops", network.collision_drops},
                  {"events", network.events_executed}, {"final_time", to_seconds(network.final_time)}};
  nlohmann::json rejected = nlohmann::json::object();
  for (int k = 0; k < kRejections; ++k) rejected[to_string(static_cast<Rejection>(k))] = network.rejected[static_cast<std::size_t>(k)];
  j["rejected_messages"] = std::move(rejected);
}

}  // namespace asymtre::distributed
