// One trial's row: every figure a study or Table V reports, defined once, here (DESIGN §4 "One
// harness"). make_row() turns a judged Result into a row; to_json() is the JSONL line every
// report reads. The formulas:
//   team                      n − (1 if a robot left the team during the run)
//   solved_fraction           solved / team
//   survivors                 robots alive at the end and still in the team (a leaver is not)
//   survivors_solved_fraction min(1, solved / survivors), 0 without survivors (solved counts the
//                             robots core judges solved on the true team at the end; a robot that
//                             died after its task was done may still count, hence the clamp)
//   survivors_success         1 when survivors > 0 and solved >= survivors
//   mean_message_size         bytes / messages (null without messages)
//   gap                       (Q* − Q) / Q* against the spec's reference optimum when it is proven
//                             and the trial has no death or team change (0 when Q* = 0); unproven
//                             with bound_solved = solved: gap_low / gap_high from Q* in
//                             [max(incumbent, Q), max(bound, Q)]
//   quality_retained          Q / Q of the fault-free twin (same seed, no schedule, no loss)
//   recovery_time             last fault -> first timeline sample with every live robot solved
//   settle_time               last fault -> last change of the live/solved counts
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/problem.hpp"

namespace asymtre::compare {

// The certified optimum of one scenario, the reference a row's gap is measured against.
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
Reference compute_reference(const core::Problem& problem, std::int64_t node_budget);

struct TrialRow {
  std::size_t index = 0;
  nlohmann::json point = nlohmann::json::object();  // axis -> value ("faults": the schedule's name)
  std::string method;                               // the spec's label
  std::uint64_t seed = 0;
  int n = 0;
  double potential_solutions = 0.0;  // m: potential solutions per robot, mean over the team
  std::string status;                // compare::Status
  bool valid = false;
  int violations = 0;  // core's validator
  bool success = false;
  int solved = 0, team = 0;
  double solved_fraction = 0.0;
  int survivors = 0;
  double survivors_solved_fraction = 0.0;
  bool survivors_success = false;
  double quality = 0.0;
  int belief_mismatch = 0;
  std::vector<std::string> invariant_violations;  // compare/invariants.hpp; must stay empty
  std::optional<double> gap, gap_low, gap_high;
  double time_to_solution = 0.0;
  std::uint64_t messages = 0, bytes = 0, operations = 0;
  nlohmann::json by_type = nlohmann::json::object();
  double wall_seconds = 0.0, cpu_seconds = 0.0;
  bool team_changed = false, maintenance_emulated = false;
  std::uint64_t maintenance_messages = 0, maintenance_bytes = 0, maintenance_operations = 0;
  Figures method_figures;  // the method-specific part (collisions ... retransmission) as the method set it
  std::string order;       // the start order the trial ran (methods that take one)
  std::optional<double> quality_fault_free, quality_retained;
  std::optional<double> fault_at, last_fault_at, all_solved_at, recovery_time, settle_time;
  std::optional<bool> recovered;
  // The execution check (compare/execution.hpp), when it ran.
  std::optional<bool> executable;
  std::optional<double> makespan;
  std::string execution_reason;
  double planning_seconds = 0.0;
  std::string spec_hash;

  // Every key of required_row_fields(); wall-clock figures under "timing".
  nlohmann::json to_json() const;
};

// The row of one judged run. `team_change` is the trial's; `reference` (may be null) gives gaps.
TrialRow make_row(const core::Problem& problem, const Trial& trial, const Result& result, const Reference* reference);

// The keys every row has (to_json writes them all); a row lacking one is set aside on resume.
const std::vector<std::string>& required_row_fields();
// The per-trial figures a report aggregates and a figure may draw.
const std::vector<std::string>& metric_names();
// Wall-clock metrics (wall_seconds, cpu_seconds, planning_seconds): they sit under "timing" in a
// row and in an aggregate, apart from the figures two runs of one trial agree on.
bool is_timing_metric(const std::string& name);
// A metric of a row's JSON (wall-clock metrics under "timing"); nullptr when absent.
const nlohmann::json* metric_value(const nlohmann::json& row, const std::string& name);

}  // namespace asymtre::compare
