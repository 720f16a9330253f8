// The one method interface (DESIGN §1, §4a). Every way of forming coalitions — the ASyMTRe-D
// negotiation, the central and replicated protocols on the simulated network, the anytime
// search alone, the certified optimum — is a Method: it declares its parameters (params.hpp),
// takes the prepared problem, validated parameters and the trial (seed, network and faults,
// termination condition, trace hook), and returns one Summary. The registry is the only place
// that knows which methods exist; the CLI and the harness both dispatch through it, so a new
// method is one registration (builtin_methods.cpp).
//
// A method never judges its own result. It returns what it produced — a team solution
// (search, exact) or every robot's final belief with what the world did to the team (simulated
// methods, TeamReport) — how it terminated, and its figures; run_method() alone assembles the
// team solution (team_judgement.hpp), has core's validator and quality function judge it, and
// sets the one Status. Solver-internal outcomes (a search's TerminationKind, a proof status, the
// simulator's StopReason) are mapped onto Termination by the method's registration.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/centralized/termination.hpp"
#include "asymtre/compare/params.hpp"
#include "asymtre/compare/team_judgement.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/distributed/network.hpp"
#include "asymtre/distributed/retransmission.hpp"
#include "asymtre/distributed/timeline.hpp"
#include "asymtre/distributed/trace.hpp"

namespace asymtre::compare {

// What the trial gives every method alike (DESIGN §4a: same seed, network, faults).
struct Trial {
  std::uint64_t seed = 1;                         // master seed; every stream derives from it
  distributed::NetworkOptions network;            // medium, loss, jitter, robot outages
  std::optional<distributed::TeamChange> change;  // a team change during the run (maintenance)
  distributed::FaultSchedule faults;              // faults beyond the network's uniform loss
  // The caller's budget (default: never), honoured by every method besides its own declared
  // budgets: the searches poll it; exact-mip takes its wall time as CBC's deadline; simulated
  // methods take its wall time as their wall budget and its iteration budget as their event
  // budget (TerminationCondition::limit), whichever is tighter.
  centralized::TerminationCondition termination;
  distributed::TraceEventHook trace;  // every message event, typed (simulated methods)
  distributed::TraceHook records;     // the same events undecoded (cheap; run_method's death watch)
  // The reliability budget every protocol gets alike (capabilities, plans, requests); nullopt:
  // each method's historical default (central 20 x 50 ms acknowledged, replicated one
  // unacknowledged broadcast). A method's retransmit_* / acknowledged params override it; the
  // policy used is printed in stats.retransmission.
  std::optional<distributed::RetransmissionPolicy> retransmission;
  // Seconds between two samples of the robots' beliefs (distributed/timeline.hpp; judged into
  // Result::timeline); 0: not sampled.
  double timeline_period = 0.0;
  // Set by run_method: where a simulated method sends its belief snapshots
  // (SimulatorOptions::on_beliefs with timeline_period); the boundary judges them.
  distributed::BeliefObserver beliefs;
};

// The simulator hook a simulated method passes on: `records` then, decoded, `trace` (nullptr
// when neither is set).
distributed::TraceHook trace_hook(const Trial& trial);

enum class Status {
  kSolved,           // valid, every robot solved
  kPartial,          // valid, some robots solved
  kFailed,           // valid, no robot solved
  kBudgetExhausted,  // stopped by its budget before it finished (the result is its incumbent)
  kInvalid,          // core's validator rejected the assembled solution
};
const char* to_string(Status status);

struct RobotFigures {
  std::uint64_t messages = 0, bytes = 0, received = 0, operations = 0;
  std::optional<double> solved_at;  // virtual seconds when it held its final solution
  bool believes_solved = false;
};

// Figures every method reports in the same units (zeros where a method has none).
struct Figures {
  double time_to_solution = 0.0;  // virtual seconds (simulated); wall seconds for search/exact
  double wall_seconds = 0.0;      // real time of the whole solve() call
  double cpu_seconds = 0.0;       // measured CPU time of the searches inside it
  std::uint64_t messages = 0, bytes = 0, operations = 0;
  nlohmann::json by_type = nlohmann::json::object();  // message kind -> {messages, bytes}
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  bool maintenance_emulated = false;  // maintenance figures come from an emulation, not a run
  std::vector<RobotFigures> robots;   // per robot (empty for search/exact)
  // Figures only some methods have (nullopt / 0 / "" for the others), set by the method itself
  // so no code outside it needs to know which method produced a row.
  std::optional<std::uint64_t> collisions;         // simulated: broadcast copies lost in 802.11b collisions
  std::optional<double> final_time;                // simulated: virtual seconds of the last event
  std::optional<bool> agreement;                   // planners: every live robot holds the same team solution
  std::optional<std::int64_t> distinct_solutions;  // planners: different team solutions held by live robots
  std::optional<std::int64_t> detections;          // planners: nodes presumed silent (execution phase)
  std::uint64_t consistency_messages = 0;          // replicated: digests, requests, forwarded capabilities
  std::optional<double> rank_messages;             // asymtre-d: rank-step messages per request round
  // asymtre-d: mean over complex request rounds of request sent -> last reply to it received by
  // the requester, seconds (the observed delay spread v of Eq. 3), and how many rounds it averages.
  std::optional<double> reply_spread;
  std::uint64_t reply_rounds = 0;
  // asymtre-d's sequential help: "world" (a helper freed when its guidance ends) or "fixed"
  // (after execution_time), and the mean seconds per help; "" without sequential help.
  std::string help_durations;
  std::optional<double> help_seconds;
  std::optional<distributed::RetransmissionPolicy> retransmission;  // the policy the run used
  // search: the orderings it tried, and how many there are (its ordering space).
  std::optional<std::int64_t> orderings;
  std::optional<double> ordering_space;
};

// How a method's run ended, as the method reports it; run_method turns it into the Status.
struct Termination {
  enum class Kind {
    kCompleted,  // ran to its end: the search closed or proved, the network fell quiet, the mission ended
    kBudget,     // a budget stopped it (wall time, operations, nodes, events, memory): the result is its incumbent
  };
  Kind kind = Kind::kCompleted;
  std::string message;  // why it stopped / what happened, one line
};
const char* to_string(Termination::Kind kind);

struct Summary {
  // What the method produced: a team solution (search, exact), or what every robot reported
  // (simulated methods; run_method assembles the team solution from it and judges it).
  core::TeamSolution solution;
  std::optional<TeamReport> team;
  Termination termination;
  // Robots alive at the end (simulated methods; empty = all).
  std::vector<char> alive;
  std::uint64_t open_holds = 0;  // capacity held for a requester at the end (ASyMTRe-D)
  // Simulated methods: the first fault that struck (a death, a sensor failure, the team
  // change), virtual seconds.
  std::optional<double> fault_at, last_fault_at;  // the first and the last to strike
  Figures figures;
  // The method's own extra output for `solve`'s JSON (traces, per-kind counters); never read back
  // by the harness: every figure a row or a report uses is a typed field above.
  nlohmann::json details = nlohmann::json::object();
};

// One robot of a protocol built for a runtime other than the simulator, one per OS process
// (asymtre-robot over DDS): its agent, what it reports at the end, and its counters. It owns what
// the agent refers to (options, stats).
struct RobotNode {
  struct Counters {
    std::uint64_t messages = 0, bytes = 0, received = 0, operations = 0;
    std::optional<double> solved_at;  // agent seconds: confirmed (asymtre-d) or holding a plan
  };
  std::unique_ptr<distributed::Agent> agent;
  std::function<std::optional<distributed::Belief>()> belief;  // nullopt: it left the team
  std::function<Counters()> counters;
  std::shared_ptr<void> state;
};

class Method {
 public:
  virtual ~Method() = default;
  virtual std::string id() const = 0;
  virtual std::string description() const = 0;
  virtual const ParamSet& params() const = 0;
  // Runs on the simulated network (uses Trial::network and Trial::trace).
  virtual bool simulated() const = 0;
  // Returns a certified optimum within its budget (a reference for the others, not a protocol).
  virtual bool certified() const { return false; }
  // `params` has been validated against params(). Throws core::InputError for values that
  // only the problem can reject (e.g. an unknown robot in a start order).
  virtual Summary solve(const core::Problem& problem, const Params& params, const Trial& trial) const = 0;
  // Robot `robot` of this protocol with the validated `params` (defaults as solve() runs them),
  // for a runtime of one process per robot; nullopt for a method that has no robot agents.
  virtual std::optional<RobotNode> robot_node(const core::Problem& /*problem*/, const Params& /*params*/, int /*robot*/) const {
    return std::nullopt;
  }
};

class MethodRegistry {
 public:
  // Throws std::logic_error for an empty or duplicate id.
  void add(std::unique_ptr<Method> method);
  const Method* find(const std::string& id) const;  // nullptr when unknown
  std::vector<std::string> ids() const;             // in registration order
  // "id: description\n  param (type ...): doc\n..." for --help and unknown-method errors.
  std::string describe() const;

 private:
  std::vector<std::unique_ptr<Method>> methods_;
};

const MethodRegistry& builtin_methods();

// A method's summary judged at the boundary: the team solution, core's evaluation, the status.
struct Result {
  std::string method;
  std::uint64_t seed = 0;
  Status status = Status::kFailed;
  Summary summary;
  core::TeamSolution solution;  // the method's, or assembled from its robots' beliefs
  core::Evaluation evaluation;  // by core (simulated: on the true team at the end of the run)
  // From the robots' beliefs (simulated methods): believed solved; believed solved but failed in
  // `solution`; still waiting at the end — alive, neither solved nor having reported failure
  // (the "nothing lost" invariant).
  std::vector<core::RobotIdx> believed_solved, mismatched, waiting;
  BeliefTimeline timeline;  // judged belief snapshots when Trial::timeline_period > 0
  nlohmann::json params;    // the validated parameters, defaults filled in
  // "Nothing lost" (paper/MODEL.md "Invariants"), checked after every simulated run; each entry
  // says what broke. A trial with any is reported loudly with its seed and fault schedule.
  std::vector<std::string> invariant_violations;
  int belief_mismatch() const { return static_cast<int>(mismatched.size()); }
  // {method, seed, status, reason, valid, success, solved, quality, belief_mismatch, mismatched,
  //  stats: {figures..., details...}, params}
  nlohmann::json to_json(const core::Problem& problem) const;
};

// Validates `params` (throws core::InputError naming the key), solves, assembles and judges with
// core, sets the status (kInvalid, else kBudgetExhausted for a Termination::Kind::kBudget, else
// by how many robots are solved) and checks the invariants of a simulated run
// (Result::invariant_violations).
Result run_method(const Method& method, const core::Problem& problem, const nlohmann::json& params, const Trial& trial);

}  // namespace asymtre::compare
