// ASyMTRe-D (paper Sec. III.B): every robot negotiates for itself with Contract-Net-style
// broadcasts and timeouts. Each agent is built from its robot's knowledge_of() only and is a
// state machine over the Runtime interface; the team solution is assembled afterwards from the
// agents' final beliefs with assemble_team() (belief.hpp) and judged by core.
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
  core::TeamSolution solution;       // assemble_team() of the robots' beliefs (dead: none)
  core::Evaluation evaluation;       // by core
  std::vector<AgentStats> robots;
  SimulationSummary network;
  double time_to_solution = 0.0;     // virtual seconds until the last robot settled
  std::uint64_t operations = 0;
  std::vector<int> believed_solved;  // robots that ended believing they had a solution
  std::vector<int> waiting;          // robots still negotiating at the end (Belief::waiting)
  std::uint64_t open_holds = 0;      // offers live robots still hold for a requester at the end
  // Robots that believe they are solved but are failed in `solution` (DESIGN §4a), from the
  // same assembly as `solution` (sequential help: the first wave).
  int belief_mismatch = 0;
  std::vector<int> mismatched;
  // Sequential help only: the configuration just before each round of releases (at multiples
  // of execution_time, or just before the earliest release when helps have their own durations,
  // AsymtreDOptions::help_duration; a robot served in one round is still helped at the next
  // snapshot).
  // `solution` is the first; robots first served in a later wave are listed with the time.
  struct Wave {
    double time = 0.0;
    core::TeamSolution solution;
    core::Evaluation evaluation;
  };
  struct Sequential {
    std::vector<Wave> waves;
    std::vector<std::pair<int, double>> solved_later;  // robot, virtual seconds
    bool all_served = false;  // every robot solved in some wave
    bool all_valid = false;   // every wave passes the validator
  };
  std::optional<Sequential> sequential;
  // Execution phase and recovery (zeros when it is off).
  std::uint64_t streams = 0;         // stream messages sent
  std::uint64_t detections = 0;      // providers given up after the detection timeout
  std::uint64_t withdrawals = 0;     // receivers withdrawn from after a sensor failure
  std::uint64_t renegotiations = 0;  // solutions lost and negotiated again
  std::uint64_t stale_streams = 0;   // streams answered with a cancellation
  // First fault that struck (death, sensor failure, team change), virtual seconds; the survivors
  // (alive, not departed at the end) and how many are solved in `solution`; recovery_time: from
  // the fault to the last survivor's (re)solution when every survivor is solved, else nullopt.
  std::optional<double> fault_at;
  int survivors = 0;
  int survivors_solved = 0;
  std::optional<double> recovery_time;
  // Team change (maintenance, from TeamChange::at on): negotiation messages (streams excluded),
  // their bytes and the operations of every robot from then on.
  bool team_changed = false;
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  std::uint64_t seed = 0;
  BeliefTimeline timeline;  // sampled when SimulatorOptions::timeline_period > 0
  nlohmann::json stats() const;      // DESIGN §3 "stats" object
};


// Runs one negotiation of the whole team on the simulator (and, with options.execution on, the
// execution phase until the mission end). Robots dead at the end report no belief and count as
// failed, and so does any robot whose provider does not believe it provides
// the item, ended dead, or can no longer produce it (assemble_team's rules).
// `trace` sees every network event (trace.hpp: typed_trace() decodes them).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options,
                                const SimulatorOptions& sim, const StartOrder& order = {},
                                const TraceHook& trace = nullptr);
// The same, recording the trace as JSONL lines (trace.hpp to_jsonl()).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options,
                                const SimulatorOptions& sim, const StartOrder& order, TraceSink* trace);
// With a team change during the run (maintenance): Join = the robot is absent until change.at,
// then starts; Leave = it announces its departure at change.at and takes no further part;
// SensorLoss = Agent::on_sensor_failure at change.at. The result is judged on the true team at
// the end (the leaver removed, lost sensors gone; the fault schedule's sensor failures too).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options,
                                const SimulatorOptions& sim, const StartOrder& order,
                                const std::optional<TeamChange>& change, const TraceHook& trace);

}  // namespace asymtre::distributed
