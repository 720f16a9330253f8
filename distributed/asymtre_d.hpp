// ASyMTRe-D (paper Sec. III.B): every robot negotiates for itself with Contract-Net-style
// broadcasts and timeouts. Each agent is built from its robot's knowledge_of() only and is a
// state machine over the Runtime interface. A run returns every robot's final belief; the method
// boundary assembles the team solution from them and core judges it (compare/team_judgement.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/asymtre_d_agent.hpp"
#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/runtime.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/trace.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {

// Start order: robot ids in the order they begin negotiating, `start_gap` seconds apart (the
// paper's 120 orderings of the simple case). Empty = all start at once, in id order.
struct StartOrder {
  std::vector<core::RobotIdx> order;
  double start_gap = 0.1;
};

struct NegotiationResult {
  // Each robot's final report (belief.hpp; nullopt: dead or departed at the end).
  std::vector<std::optional<Belief>> beliefs;
  std::optional<TeamChange> change;  // the team change applied during the run
  std::vector<char> in_team;         // alive and not departed at the end
  std::vector<AgentStats> robots;
  SimulationSummary network;
  double time_to_solution = 0.0;  // virtual seconds until the last robot settled
  std::uint64_t operations = 0;
  std::uint64_t open_holds = 0;  // offers live robots still hold for a requester at the end
  // Sequential help only: the beliefs just before each round of releases (at multiples of
  // execution_time, or just before the earliest release when helps have their own durations,
  // AsymtreDOptions::help_duration; a robot served in one round is still helped at the next
  // snapshot). The first is the configuration the team solution is judged on.
  struct Wave {
    double time = 0.0;
    std::vector<std::optional<Belief>> beliefs;
  };
  struct Sequential {
    std::vector<Wave> waves;
  };
  std::optional<Sequential> sequential;
  // Execution phase and recovery (zeros when it is off).
  std::uint64_t streams = 0;         // stream messages sent
  std::uint64_t detections = 0;      // providers given up after the detection timeout
  std::uint64_t withdrawals = 0;     // receivers withdrawn from after a sensor failure
  std::uint64_t renegotiations = 0;  // solutions lost and negotiated again
  std::uint64_t stale_streams = 0;   // streams answered with a cancellation
  // First fault that struck (death, sensor failure, team change), virtual seconds.
  std::optional<double> fault_at;
  // Team change (maintenance, from TeamChange::at on): negotiation messages (streams excluded),
  // their bytes and the operations of every robot from then on.
  bool team_changed = false;
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  std::uint64_t seed = 0;
  std::uint64_t messages() const;  // sent, summed over the robots
  std::uint64_t bytes() const;
  nlohmann::json by_type() const;  // paper tag -> {messages, bytes}
  // The protocol's own figures: rank_messages_per_round, size_distribution, network,
  // rejected_messages, execution, maintenance (with a team change).
  nlohmann::json protocol_stats() const;
  // DESIGN §3 "stats" object: seed, time_to_solution, operations, messages, bytes,
  // mean_message_size, by_type, robots and protocol_stats() (the judgement is the boundary's).
  nlohmann::json stats() const;
};

// Runs one negotiation of the whole team on the simulator (and, with options.execution on, the
// execution phase until the mission end). Robots dead or departed at the end report no belief.
// `trace` sees every network event (trace.hpp: typed_trace() decodes them).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options, const SimulatorOptions& sim,
                                const StartOrder& order = {}, const TraceHook& trace = nullptr);
// The same, recording the trace as JSONL lines (trace.hpp to_jsonl()).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options, const SimulatorOptions& sim,
                                const StartOrder& order, TraceSink* trace);
// With a team change during the run (maintenance): Join = the robot is absent until change.at,
// then starts; Leave = it announces its departure at change.at and takes no further part;
// SensorLoss = Agent::on_sensor_failure at change.at (the boundary judges on the true team at
// the end: the leaver removed, lost sensors gone).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options, const SimulatorOptions& sim,
                                const StartOrder& order, const std::optional<TeamChange>& change, const TraceHook& trace);

}  // namespace asymtre::distributed
