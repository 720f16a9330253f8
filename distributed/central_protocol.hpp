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
// Execution phase (`execution.enabled`, execution.hpp; issue 10): every node broadcasts a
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

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/execution.hpp"
#include "asymtre/distributed/knowledge_base.hpp"
#include "asymtre/distributed/retransmission.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/timeline.hpp"

namespace asymtre::distributed {

// Documented default: 1 us of robot CPU per major operation (one utility evaluation and
// comparison, the paper's unit), i.e. a 2007-era embedded CPU doing Eq. 2 in ~1000 cycles.
inline constexpr double kDefaultSecondsPerOperation = 1e-6;
// Default search budget of the protocols: 200 000 operations (0.2 s of virtual time).
inline constexpr std::int64_t kDefaultOperationBudget = 200'000;

enum class TeamChangeKind { Join, Leave, SensorLoss };
const char* to_string(TeamChangeKind kind);

// One change of the team at virtual time `at` (seconds):
//  Join: `robot` is absent (dead) until `at`, then starts and announces itself;
//  Leave: `robot` announces its departure at `at` (and stops taking part);
//  SensorLoss: `robot` loses sensor `sensor` (scenario sensor id) at `at` and re-announces.
struct TeamChange {
  TeamChangeKind kind = TeamChangeKind::SensorLoss;
  core::RobotIdx robot = 0;
  core::SensorId sensor = -1;
  double at = 1.0;
  std::string validate(const core::Scenario& scenario) const;  // empty when valid
};

// The true team before and after a change, as knowledge bases (what an omniscient observer
// knows), and the problems core judges the two phases on.
struct TeamTruth {
  KnowledgeBase before, after;
};
TeamTruth team_truth(const core::Scenario& scenario, const std::optional<TeamChange>& change);

// Per-node figures.
struct NodeStats {
  std::array<std::uint64_t, capwire::kKinds> sent{};   // by capwire::kind_index
  std::array<std::uint64_t, capwire::kKinds> bytes{};
  std::uint64_t received = 0;
  std::uint64_t malformed = 0;          // messages rejected by the decoder
  std::uint64_t retransmissions = 0;
  std::uint64_t plans = 0;              // searches run on this node
  std::uint64_t operations = 0;         // search operations on this node
  double cpu_seconds = 0.0;             // real CPU time of those searches
  std::optional<double> plan_at;        // seconds after its mission start when it got (or computed) its final plan
  // Everything sent at or after the team change (maintenance).
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  std::uint64_t maintenance_plans = 0;  // searches started at or after the change
  std::uint64_t consistency_messages = 0, consistency_bytes = 0;  // replicated: digests, requests, forwarded
  std::uint64_t detections = 0;         // nodes it presumed dead (silent for the detection timeout)
  std::uint64_t elections = 0;          // times it claimed the base-station role (central-fallback)
  std::uint64_t replans_on_detection = 0;  // searches started because a node fell silent or came back
  std::uint64_t restarts = 0;           // new incarnations heard (a node that died and revived)
};

// Counts a received message and decodes it when it is a capability-protocol message: nullopt
// for other kinds and for malformed bytes (counted in `malformed`, never trusted); both are
// reported to `rt` as Rejection::kMalformed (no message this protocol speaks).
std::optional<capwire::Message> receive_capability(std::span<const std::uint8_t> bytes, NodeStats& stats, Runtime& rt);

struct PlanningResult {
  std::string method;                   // "central" | "replicated"
  // Each robot's final report (nullopt: dead, departed, or holds no plan and believes nothing).
  std::vector<std::optional<Belief>> beliefs;
  std::optional<TeamChange> change;     // the team change applied during the run
  int cascaded_failures = 0;
  std::vector<NodeStats> nodes;         // robots, then the station node when there is one
  SimulationSummary network;
  double time_to_solution = 0.0;        // virtual seconds until the last robot held its final plan
  std::uint64_t operations = 0;         // summed over every node
  double cpu_seconds = 0.0;
  std::vector<int> without_plan;        // robots (alive at the end) that hold no plan
  // Robots alive at the end that report an explicit failure (their plan leaves them unsolved,
  // they rely on a silent robot, or no plan can come), with the reason. (With the execution
  // phase on, no robot reports waiting: the mission end turns every wait into a failure.)
  std::vector<int> failed_explicitly;
  std::vector<std::string> failure_reasons;  // parallel to failed_explicitly
  RetransmissionPolicy retransmission;  // the policy the run used
  ExecutionOptions execution;
  std::uint64_t detections = 0, elections = 0, replans_on_detection = 0, restarts = 0;
  // Replicated: whether every alive robot computed the same team solution.
  bool agreement = true;
  int distinct_solutions = 1;
  int disagreeing_robots = 0;           // alive robots whose solution differs from the most common one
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

struct CentralOptions {
  // The base station: robot `base`, or, with `station_node`, an extra node (id n) that has no
  // capabilities of its own and is never part of the team.
  core::RobotIdx base = 0;
  bool station_node = false;
  double seconds_per_operation = kDefaultSecondsPerOperation;
  // Search options; default: the anytime search with an operation budget of
  // kDefaultOperationBudget (stops earlier when the incumbent is proven optimal).
  centralized::AnytimeSearch::Options search = default_search();
  double collect_window = 1.0;      // s: plan with what is known by then
  // Capabilities and plans; off: no acknowledgements, 1 + count blind copies.
  RetransmissionPolicy retransmission = RetransmissionPolicy::central_default();
  ExecutionOptions execution;       // heartbeats, detection and the mission end (off by default)
  bool fallback = false;            // elect a new base when the base falls silent
  std::optional<TeamChange> change;

  static centralized::AnytimeSearch::Options default_search();
  std::string validate(int team_size) const;  // empty when valid, else "field: problem"
};

// What a robot reports about itself at the end (issue 10: none left waiting).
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

// The protocol's nodes, each built only from what its robot knows (robot_knowledge.hpp) and the
// protocol options (kept by reference: they must outlive the agent). `base`: the base station's
// node id; `roster`: robots the base waits for; `change_at`: only to count maintenance traffic.
std::unique_ptr<PlanningAgent> make_central_robot(const RobotKnowledge& knowledge, const CentralOptions& options, RobotId base,
                                                  Time change_at, NodeStats& stats);
// `is_robot` false: a station node (id knowledge.self) with no capability of its own.
std::unique_ptr<PlanningAgent> make_central_base(const RobotKnowledge& knowledge, bool is_robot, const CentralOptions& options,
                                                 int roster, Time change_at, NodeStats& stats);

// Runs the protocol on the host `sim` asks for (make_host: the simulator, or the real-time
// runtime; robot i = runtime node i). The outages may kill any node, the base included
// ("single point of failure").
// Throws std::invalid_argument for invalid options.
PlanningResult run_central(const core::Problem& problem, const CentralOptions& options, const SimulatorOptions& sim,
                           const TraceHook& trace = nullptr);

// The planning step both methods share: pose the problem of `kb` (with the team's C_max the
// node is programmed with), search, lift to team indices. Deterministic in `kb`; `cache`
// (optional, private to one node) reuses the result for an identical knowledge base.
struct PlanOutcome {
  core::TeamSolution solution;   // team indices
  std::int64_t operations = 0;
  double cpu_seconds = 0.0;
  int known = 0;
};
class PlanCache {
 public:
  const PlanOutcome* find(const Bytes& key) const;
  void put(Bytes key, PlanOutcome outcome);
  std::size_t size() const { return entries_.size(); }

 private:
  std::map<Bytes, PlanOutcome> entries_;
};
PlanOutcome plan_from_knowledge(const core::Scenario& catalogue, const KnowledgeBase& kb, int team_size, double c_max,
                                const centralized::AnytimeSearch::Options& search, PlanCache* cache = nullptr);


}  // namespace asymtre::distributed
