#include "asymtre/distributed/planning_result.hpp"

#include <numeric>

#include "asymtre/distributed/network_stats.hpp"

namespace asymtre::distributed {

std::optional<capwire::Message> receive_capability(std::span<const std::uint8_t> bytes, NodeStats& stats, Runtime& rt) {
  ++stats.received;
  if (!capwire::is_capability_kind(bytes)) {
    rt.reject(Rejection::kMalformed);
    return std::nullopt;
  }
  capwire::DecodeResult r = capwire::decode(bytes);
  if (auto* m = std::get_if<capwire::Message>(&r)) return std::move(*m);
  ++stats.malformed;
  rt.reject(Rejection::kMalformed);
  return std::nullopt;
}

const char* to_string(NodeOutcome outcome) {
  switch (outcome) {
    case NodeOutcome::kSolved:
      return "solved";
    case NodeOutcome::kFailed:
      return "failed";
    case NodeOutcome::kWaiting:
      return "waiting";
  }
  return "unknown";
}

std::uint64_t PlanningResult::messages() const {
  std::uint64_t m = 0;
  for (const auto& n : nodes) m += std::accumulate(n.sent.begin(), n.sent.end(), std::uint64_t{0});
  return m;
}
std::uint64_t PlanningResult::bytes() const {
  std::uint64_t b = 0;
  for (const auto& n : nodes) b += std::accumulate(n.bytes.begin(), n.bytes.end(), std::uint64_t{0});
  return b;
}

nlohmann::json PlanningResult::by_type() const {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t k = 0; k < capwire::kKinds; ++k) {
    std::uint64_t m = 0, b = 0;
    for (const auto& n : nodes) {
      m += n.sent[k];
      b += n.bytes[k];
    }
    out[std::string(capwire::kind_name(static_cast<capwire::Kind>(k + 0x10)))] = {{"messages", m}, {"bytes", b}};
  }
  return out;
}

nlohmann::json PlanningResult::protocol_stats() const {
  nlohmann::json j;
  std::uint64_t retrans = 0, malformed = 0;
  for (const auto& n : nodes) {
    retrans += n.retransmissions;
    malformed += n.malformed;
  }
  j["retransmissions"] = retrans;
  j["malformed"] = malformed;
  j["without_plan"] = without_plan;
  j["failed_explicitly"] = failed_explicitly;
  j["failure_reasons"] = failure_reasons;
  j["retransmission"] = retransmission.to_json();
  j["execution"] = {{"enabled", execution.enabled},
                    {"period", execution.period},
                    {"detection_timeout", execution.detection_timeout},
                    {"duration", execution.duration}};
  j["detections"] = detections;
  j["elections"] = elections;
  j["replans_on_detection"] = replans_on_detection;
  j["restarts"] = restarts;  // new incarnations heard, summed over the nodes
  j["agreement"] = agreement;
  j["distinct_solutions"] = distinct_solutions;
  j["disagreeing_robots"] = disagreeing_robots;
  j["consistency"] = {{"messages", consistency_messages}, {"bytes", consistency_bytes}};
  add_network_stats(j, network);
  return j;
}

nlohmann::json PlanningResult::stats() const {
  nlohmann::json j = protocol_stats();
  j["method"] = method;
  j["seed"] = seed;
  j["time_to_solution"] = time_to_solution;
  j["operations"] = operations;
  j["cpu_seconds"] = cpu_seconds;
  const auto total = messages(), total_bytes = bytes();
  j["messages"] = total;
  j["bytes"] = total_bytes;
  j["mean_message_size"] = total ? static_cast<double>(total_bytes) / static_cast<double>(total) : 0.0;
  j["by_type"] = by_type();
  j["cascaded_failures"] = cascaded_failures;
  j["maintenance"] = {{"team_changed", team_changed},
                      {"messages", maintenance_messages},
                      {"bytes", maintenance_bytes},
                      {"operations", maintenance_operations},
                      {"replans", maintenance_replans}};
  return j;
}

}  // namespace asymtre::distributed
