// The comparison harness (DESIGN §4 compare/): methods x scenarios x seeds x fault schedules
// -> one TrialRow per trial, every solution judged by core; aggregates with mean and 95 %
// Student-t confidence intervals; a versioned JSON report with provenance.
//
// Determinism: trial i's master seed is the spec's seed list entry; every stream (simulator,
// fault choice) is derived from it. Trials may run on several threads; rows are stored by
// trial index, so the report is identical whatever the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/stats.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/distributed/central_protocol.hpp"

namespace asymtre::compare {

inline constexpr int kReportVersion = 1;
inline constexpr std::uint64_t kFaultStream = 0x6661756c74;  // "fault"

// One method of a comparison: a registered method id (method.hpp), the parameters it runs
// with, and the label rows carry (several labels may run one method with different parameters).
struct MethodRun {
  std::string label;
  std::string method;
  nlohmann::json params = nlohmann::json::object();
};

// The robot protocols of Table V: asymtre-d, central, replicated, and "replicated+consistency"
// (replicated with a consistency round of 2 digest rounds).
std::vector<MethodRun> protocol_methods();

enum class Kill { None, RandomRobot, BaseStation };

struct FaultSchedule {
  std::string name = "none";
  double loss = 0.0;               // message loss probability per receiver
  Kill kill = Kill::None;          // who dies (for good) at kill_at
  double kill_at = 0.001;          // s: during the negotiation / capability collection
  // When set, the death strikes at this protocol moment of the victim (+ kill_at seconds)
  // instead of at the time kill_at (distributed/faults.hpp). Base-station deaths go through
  // the schedule's base_death: the method names its base (none: not applicable).
  std::optional<distributed::Moment> kill_moment;
  std::optional<distributed::TeamChangeKind> change;  // a team change at change_at
  double change_at = 12.0;         // s: inside the 20 s mission (maintenance_faults: 12 s and 2 s)
  std::string validate() const;
};
// The standard fault set of Table V's robustness column, plus the maintenance changes.
std::vector<FaultSchedule> standard_faults();
std::vector<FaultSchedule> maintenance_faults();

struct ScenarioCase {
  std::string name;
  core::Scenario scenario;
};

struct HarnessSpec {
  std::vector<MethodRun> methods = protocol_methods();
  std::vector<ScenarioCase> scenarios;
  std::vector<std::uint64_t> seeds{1};
  std::vector<FaultSchedule> faults{FaultSchedule{}};
  // Branch-and-bound node budget of the per-scenario reference optimum (gap reported only when
  // the optimum is proven within it).
  std::int64_t exact_node_budget = 2'000'000;
  int threads = 1;
  // The execution check (compare/execution.hpp) of every solution: always for a scenario with a
  // "world"; with this set also for the others (in the default map, poses from the trial seed).
  bool execute = false;
  // The one retransmission policy every method of every trial gets (compare::Trial); nullopt:
  // each method's own default.
  std::optional<distributed::RetransmissionPolicy> retransmission;
  // Called after each finished trial with (trials done, trials in all), one thread at a time.
  std::function<void(std::size_t, std::size_t)> progress;
  std::string validate() const;  // empty when valid (method ids and their parameters included)
};

struct Reference {
  bool proven = false;
  double quality = 0.0;
  int solved = 0;
  // The certified interval when unproven: no solution solves more than bound_solved robots, none
  // with that many has Q above bound_quality (both equal the optimum's when proven).
  int bound_solved = 0;
  double bound_quality = 0.0;
  std::int64_t nodes = 0;
  double seconds = 0.0;
};

struct TrialRow {
  std::size_t index = 0;
  std::string method, scenario, fault;
  int n = 0;
  std::uint64_t seed = 0;
  std::string status;               // compare::Status of the result (method.hpp)
  bool valid = false;               // core's validator accepted the solution
  int violations = 0;
  bool success = false;             // every robot solved
  int solved = 0;
  int alive = 0;                    // robots alive (and in the team) at the end
  double solved_fraction = 0.0;     // solved / n
  double survivor_solved_fraction = 0.0;  // solved / alive
  double quality = 0.0;             // core's team quality Q
  int belief_mismatch = 0;          // robots believing they are solved that are not
  std::vector<std::string> invariant_violations;  // compare/invariants.hpp; must stay empty
  std::optional<double> gap;        // (Q* - Q) / Q* when the optimum is proven (0 when Q* = 0)
  // Unproven reference with bound_solved = solved: the gap's certified interval, from Q* in
  // [incumbent, bound] (each end (Q* - Q) / Q*, floored at 0).
  std::optional<double> gap_low, gap_high;
  double time_to_solution = 0.0;    // virtual seconds
  std::uint64_t messages = 0, bytes = 0;
  nlohmann::json by_type = nlohmann::json::object();  // kind -> {messages, bytes}
  std::uint64_t operations = 0;
  double cpu_seconds = 0.0;
  bool team_changed = false;
  bool maintenance_emulated = false;  // maintenance figures from an emulation (said in reports)
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  std::optional<bool> agreement;    // methods that report whether the robots' views agree
  std::uint64_t consistency_messages = 0;  // replicated: digests, requests, forwarded capabilities
  // The execution check, when it ran (nullopt / "" otherwise).
  std::optional<bool> executable;
  std::optional<double> makespan;   // s, when executable
  std::string execution_reason;     // why not executable
  double planning_seconds = 0.0;    // wall clock of the path planning
  // Sequential help (asymtre-d's sequential_help): "world" when a helper was freed when its
  // guidance ended (compare::GuidanceTimes), "fixed" after execution_time; "" without it.
  std::string help_durations;
  std::optional<double> help_seconds;  // mean seconds per help (world) or execution_time (fixed)
  nlohmann::json to_json() const;
};

struct Aggregate {
  std::string method, scenario, fault;
  int n = 0;
  std::size_t trials = 0;
  double valid_rate = 0.0;
  SampleSummary belief_mismatch, success, solved_fraction, survivor_solved_fraction, quality, gap, time_to_solution, messages, bytes,
      operations, cpu_seconds, maintenance_messages, maintenance_operations;
  std::size_t executed = 0;         // trials with an execution check
  double executable_rate = 0.0;     // of those
  SampleSummary makespan;           // over the executable ones
  nlohmann::json to_json() const;
};

struct HarnessResult {
  std::vector<Reference> references;  // per scenario
  std::vector<TrialRow> rows;         // by trial index
  std::vector<Aggregate> aggregates;  // by (scenario, fault, method) in spec order
};

// Throws std::invalid_argument when spec.validate() is not empty.
HarnessResult run_harness(const HarnessSpec& spec);
// One trial (exposed for tests).
TrialRow run_trial(const ScenarioCase& scenario, const Reference& reference, const MethodRun& method,
                   const FaultSchedule& fault, std::uint64_t seed, bool execute = false,
                   const std::optional<distributed::RetransmissionPolicy>& retransmission = std::nullopt);
Reference compute_reference(const core::Problem& problem, std::int64_t node_budget);

// Groups rows by (method, scenario, n, fault), in first-appearance order.
std::vector<Aggregate> aggregate(const std::vector<TrialRow>& rows);

struct Provenance {
  std::string git_commit = "unknown";
  std::string version = "unknown";
  std::string command;
};
// The git commit: `git rev-parse HEAD` in `source_dir` at run time, else ASYMTRE_GIT_COMMIT
// recorded at configure time, else "unknown".
std::string git_commit(const std::string& source_dir = "");

nlohmann::json report_json(const HarnessSpec& spec, const HarnessResult& result, const Provenance& provenance);

}  // namespace asymtre::compare
