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
  // Robots that believe they are solved but are failed in `solution` (DESIGN §4a), from the
  // same assembly as `solution` (sequential help: the first wave).
  int belief_mismatch = 0;
  std::vector<int> mismatched;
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


// Runs one negotiation of the whole team on the simulator. Robots dead at the end report no
// belief and count as failed, and so does any robot whose provider does not believe it provides
// the item, ended dead, or can no longer produce it (assemble_team's rules).
// `trace` sees every network event (trace.hpp: typed_trace() decodes them).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options,
                                const SimulatorOptions& sim, const StartOrder& order = {},
                                const TraceHook& trace = nullptr);
// The same, recording the trace as JSONL lines (trace.hpp to_jsonl()).
NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options,
                                const SimulatorOptions& sim, const StartOrder& order, TraceSink* trace);

}  // namespace asymtre::distributed
