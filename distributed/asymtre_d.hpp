// ASyMTRe-D (paper Sec. III.B): every robot negotiates for itself with Contract-Net-style
// broadcasts and timeouts. The agent is a state machine over the Runtime interface only; the
// team solution is assembled afterwards from the agents' final states and judged by core.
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
#include "asymtre/distributed/runtime.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {

// Start order: robot ids in the order they begin negotiating, `start_gap` seconds apart (the
// paper's 120 orderings of the simple case). Empty = all start at once, in id order.
struct StartOrder {
  std::vector<core::RobotIdx> order;
  double start_gap = 0.1;
};

struct NegotiationResult {
  core::TeamSolution solution;       // assembled from final agent states (see assemble())
  core::Evaluation evaluation;       // by core
  std::vector<AgentStats> robots;
  SimulationSummary network;
  double time_to_solution = 0.0;     // virtual seconds until the last robot settled
  std::uint64_t operations = 0;
  std::vector<int> believed_solved;  // robots that ended believing they had a solution
  // Sequential help only: the configuration just before each round of releases (at multiples
  // of execution_time; a robot served in one round is still helped at the next snapshot).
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
  std::uint64_t seed = 0;
  nlohmann::json stats() const;      // DESIGN §3 "stats" object
};

// Records every network event as one JSON line per message (virtual timestamps, decoded).
struct TraceSink {
  std::vector<std::string> lines;
};

// Runs one negotiation of the whole team on the simulator. Robots dead at the end count as
// failed, and so does any robot whose provider ended dead or failed and can no longer provide.
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options,
                                const SimulatorOptions& sim, const StartOrder& order = {},
                                TraceSink* trace = nullptr);

}  // namespace asymtre::distributed
