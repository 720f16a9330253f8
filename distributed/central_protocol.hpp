// Table V row 2, "centralized ASyMTRe on one robot (base station)", as agents on the same
// Runtime as ASyMTRe-D:
//   1. every robot sends its capability (capability_wire.hpp) to the base station under the
//      retransmission policy (retransmission.hpp; default 20 resends 50 ms apart until
//      acknowledged);
//   2. the base plans when it knows every robot of the roster or `collect_window` after its
//      start, whichever comes first: it poses the problem of what it knows and runs the anytime
//      search (centralized/anytime_search.hpp) with `search`'s budget. The runtime charges the
//      search (Runtime::compute): operations x `seconds_per_operation` of virtual time on the
//      simulator, the real elapsed time on a real runtime; the real CPU time is recorded too;
//   3. the base broadcasts the solution plan under the same policy (resent while a known robot
//      has not acknowledged it);
//   4. a capability that changes the base's knowledge later (a late robot, a team change, a
//      sensor failure: Agent::on_sensor_failure re-announces) makes it re-plan and broadcast
//      plan number + 1.
// Execution phase (`execution.enabled`, execution.hpp): every node broadcasts a
// Heartbeat every `execution.period` until the mission ends, and watches every node it has
// heard from. A node silent for `execution.detection_timeout` is presumed dead: the base drops
// it from what it plans with and re-plans (plan number + 1); a robot stops relying on it (a robot
// whose plan makes it depend, directly or through a relay, on a silent robot reports an explicit
// failure until a new plan comes). A node heard again is taken back. Base-station silence: with
// `fallback` off, robots keep what does not depend on the base and a robot without a plan fails
// explicitly ("left without a solution"); with `fallback` on ("central-fallback"), the robots
// elect a new base — a robot claims the role after rank x period (rank = live lower ids it
// knows of) by broadcasting a base Heartbeat with term + 1; a higher term, or the same term from
// a lower id, wins — which collects the capabilities again and re-plans.
// Moments (Runtime::mark): kFirstReply when a robot first sends its capability (the base: its
// first acknowledgement), kConfirmed when it first holds a plan, kExecuting right after.
// Every node is an actor (robot_knowledge.hpp): it starts from its own robot, the library and
// the roster size, and learns the rest from messages. A run returns what each robot ends up
// believing (belief.hpp); the method boundary assembles and judges it
// (compare/team_judgement.hpp), so robots that never received a plan are failed there.
//
// Team changes (maintenance, Table V's last column) are injected by the harness at a given
// time; everything sent from then on is counted as maintenance.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/distributed/execution.hpp"
#include "asymtre/distributed/plan_cache.hpp"
#include "asymtre/distributed/planning_result.hpp"
#include "asymtre/distributed/retransmission.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/team_change.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::distributed {

struct CentralOptions {
  // The base station: robot `base`, or, with `station_node`, an extra node (id n) that has no
  // capabilities of its own and is never part of the team.
  core::RobotIdx base = 0;
  bool station_node = false;
  double seconds_per_operation = kDefaultSecondsPerOperation;
  // Search options; default: the anytime search with an operation budget of
  // kDefaultOperationBudget (stops earlier when the incumbent is proven optimal).
  centralized::AnytimeSearch::Options search = default_search();
  double collect_window = 1.0;  // s: plan with what is known by then
  // Capabilities and plans; off: no acknowledgements, 1 + count blind copies.
  RetransmissionPolicy retransmission = RetransmissionPolicy::central_default();
  ExecutionOptions execution;  // heartbeats, detection and the mission end (off by default)
  bool fallback = false;       // elect a new base when the base falls silent
  std::optional<TeamChange> change;

  static centralized::AnytimeSearch::Options default_search();
  std::string validate(int team_size) const;  // empty when valid, else "field: problem"
};

// The protocol's nodes, each built only from what its robot knows (robot_knowledge.hpp) and the
// protocol options (kept by reference: they must outlive the agent). `base`: the base station's
// node id; `roster`: robots the base waits for; `change_at`: only to count maintenance traffic.
std::unique_ptr<PlanningAgent> make_central_robot(const RobotKnowledge& knowledge, const CentralOptions& options, RobotId base,
                                                  Time change_at, NodeStats& stats);
// `is_robot` false: a station node (id knowledge.self) with no capability of its own.
std::unique_ptr<PlanningAgent> make_central_base(const RobotKnowledge& knowledge, bool is_robot, const CentralOptions& options, int roster,
                                                 Time change_at, NodeStats& stats);

// Runs the protocol on the host `sim` asks for (make_host: the simulator, or the real-time
// runtime; robot i = runtime node i). The outages may kill any node, the base included
// ("single point of failure").
// Throws std::invalid_argument for invalid options.
PlanningResult run_central(const core::Problem& problem, const CentralOptions& options, const SimulatorOptions& sim,
                           const TraceHook& trace = nullptr);

}  // namespace asymtre::distributed
