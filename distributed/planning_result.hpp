// What a run of the central or replicated protocol returns (per-node figures, the robots' final
// beliefs, the protocol's totals) and the node interface both protocols implement.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/solution.hpp"
#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/execution.hpp"
#include "asymtre/distributed/retransmission.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/team_change.hpp"

namespace asymtre::distributed {

// Per-node figures.
struct NodeStats {
  std::array<std::uint64_t, capwire::kKinds> sent{};  // by capwire::kind_index
  std::array<std::uint64_t, capwire::kKinds> bytes{};
  std::uint64_t received = 0;
  std::uint64_t malformed = 0;  // messages rejected by the decoder
  std::uint64_t retransmissions = 0;
  std::uint64_t plans = 0;        // searches run on this node
  std::uint64_t operations = 0;   // search operations on this node
  double cpu_seconds = 0.0;       // real CPU time of those searches
  std::optional<double> plan_at;  // seconds after its mission start when it got (or computed) its final plan
  // Everything sent at or after the team change (maintenance).
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  std::uint64_t maintenance_plans = 0;                            // searches started at or after the change
  std::uint64_t consistency_messages = 0, consistency_bytes = 0;  // replicated: digests, requests, forwarded
  std::uint64_t detections = 0;                                   // nodes it presumed dead (silent for the detection timeout)
  std::uint64_t elections = 0;                                    // times it claimed the base-station role (central-fallback)
  std::uint64_t replans_on_detection = 0;                         // searches started because a node fell silent or came back
  std::uint64_t restarts = 0;                                     // new incarnations heard (a node that died and revived)
};

// Counts a received message and decodes it when it is a capability-protocol message: nullopt
// for other kinds and for malformed bytes (counted in `malformed`, never trusted); both are
// reported to `rt` as Rejection::kMalformed (no message this protocol speaks).
std::optional<capwire::Message> receive_capability(std::span<const std::uint8_t> bytes, NodeStats& stats, Runtime& rt);

struct PlanningResult {
  std::string method;  // "central" | "replicated"
  // Each robot's final report (nullopt: dead, departed, or holds no plan and believes nothing).
  std::vector<std::optional<Belief>> beliefs;
  std::optional<TeamChange> change;  // the team change applied during the run
  int cascaded_failures = 0;
  std::vector<NodeStats> nodes;  // robots, then the station node when there is one
  SimulationSummary network;
  double time_to_solution = 0.0;  // virtual seconds until the last robot held its final plan
  std::uint64_t operations = 0;   // summed over every node
  double cpu_seconds = 0.0;
  std::vector<int> without_plan;  // robots (alive at the end) that hold no plan
  // Robots alive at the end that report an explicit failure (their plan leaves them unsolved,
  // they rely on a silent robot, or no plan can come), with the reason. (With the execution
  // phase on, no robot reports waiting: the mission end turns every wait into a failure.)
  std::vector<int> failed_explicitly;
  std::vector<std::string> failure_reasons;  // parallel to failed_explicitly
  RetransmissionPolicy retransmission;       // the policy the run used
  ExecutionOptions execution;
  std::uint64_t detections = 0, elections = 0, replans_on_detection = 0, restarts = 0;
  // Replicated: whether every alive robot computed the same team solution.
  bool agreement = true;
  int distinct_solutions = 1;
  int disagreeing_robots = 0;                                     // alive robots whose solution differs from the most common one
  std::uint64_t consistency_messages = 0, consistency_bytes = 0;  // digests, requests, forwarded capabilities
  // Maintenance phase (after TeamChange::at); zeros without a change.
  bool team_changed = false;
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  std::uint64_t maintenance_replans = 0;
  std::uint64_t seed = 0;

  std::uint64_t messages() const;
  std::uint64_t bytes() const;
  nlohmann::json by_type() const;  // capability-protocol kind -> {messages, bytes}
  // The protocol's own figures: retransmissions, malformed, without_plan, failed_explicitly,
  // failure_reasons, retransmission, execution, detections, elections, replans_on_detection,
  // restarts, agreement, distinct_solutions, disagreeing_robots, consistency, network,
  // rejected_messages.
  nlohmann::json protocol_stats() const;
  // DESIGN §3 "stats" object: protocol_stats() and method, seed, time_to_solution, operations,
  // cpu_seconds, messages, bytes, mean_message_size, by_type, cascaded_failures, maintenance.
  nlohmann::json stats() const;
};

// What a robot reports about itself at the end (none left waiting).
enum class NodeOutcome { kSolved, kFailed, kWaiting };
const char* to_string(NodeOutcome outcome);

// A node of the central or replicated protocol as the runner sees it after a run.
class PlanningAgent : public Agent {
 public:
  // Solved: its belief gives it a solution; failed: it says so (failure_reason()); waiting:
  // it still expects a plan.
  virtual NodeOutcome outcome() const = 0;
  virtual std::string failure_reason() const = 0;
  // The robot's final report (nullopt: holds no plan, departed, or is a station node).
  virtual std::optional<Belief> belief() const = 0;
  // The team plan it holds (team indices), if any.
  virtual const std::optional<core::TeamSolution>& held() const = 0;
  // The world changes this robot (its sensor fails, it leaves): it re-announces itself.
  virtual void change(const TeamChange& change) = 0;
};

}  // namespace asymtre::distributed
