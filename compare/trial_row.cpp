#include "asymtre/compare/trial_row.hpp"

#include <algorithm>

#include "asymtre/centralized/exact.hpp"

namespace asymtre::compare {

namespace {

using nlohmann::json;

template <class T>
json optional_json(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

Reference compute_reference(const core::Problem& problem, std::int64_t node_budget) {
  centralized::ExactSearch::Options o;
  o.termination = centralized::iteration_budget(node_budget);
  const auto s = centralized::ExactSearch::solve(problem, o);
  Reference r;
  r.proven = s.status == centralized::ExactSearch::Status::kProvenOptimal;
  r.quality = s.evaluation.quality;
  r.solved = s.evaluation.solved;
  r.bound_solved = s.bound_solved;
  r.bound_quality = s.bound_quality;
  r.nodes = s.nodes;
  r.seconds = s.seconds;
  return r;
}

TrialRow make_row(const core::Problem& problem, const Trial& trial, const Result& r, const Reference* ref) {
  const int n = problem.size();
  const core::Evaluation& eval = r.evaluation;
  const Figures& f = r.summary.figures;
  TrialRow row;
  row.method = r.method;
  row.seed = r.seed;
  row.n = n;
  double m = 0;
  for (core::RobotIdx i = 0; i < n; ++i) m += static_cast<double>(problem.potential(i).size());
  row.potential_solutions = n > 0 ? m / n : 0.0;
  row.status = to_string(r.status);
  row.valid = eval.valid;
  row.violations = static_cast<int>(eval.violations.size());
  row.success = eval.success;
  row.solved = eval.solved;

  // Who is gone is what happened in the run (a death at a moment that never came did not).
  std::vector<bool> gone(static_cast<std::size_t>(n), false);
  for (std::size_t i = 0; i < r.summary.alive.size() && i < gone.size(); ++i) gone[i] = !r.summary.alive[i];
  const bool leave = trial.change && trial.change->kind == distributed::TeamChangeKind::kLeave;
  if (leave && trial.change->robot >= 0 && trial.change->robot < n) gone[static_cast<std::size_t>(trial.change->robot)] = true;
  row.team = n - (leave ? 1 : 0);
  row.solved_fraction = static_cast<double>(eval.solved) / static_cast<double>(std::max(row.team, 1));
  row.survivors = static_cast<int>(std::count(gone.begin(), gone.end(), false));
  row.survivors_solved_fraction = row.survivors > 0 ? std::min(1.0, static_cast<double>(eval.solved) / row.survivors) : 0.0;
  row.survivors_success = row.survivors > 0 && eval.solved >= row.survivors;
  row.quality = eval.quality;
  row.belief_mismatch = r.belief_mismatch();
  row.invariant_violations = r.invariant_violations;

  const bool struck = trial.change.has_value() || !trial.faults.deaths.empty() || trial.faults.base_death.has_value() ||
                      !trial.faults.sensor_failures.empty();
  if (ref && !struck) {
    if (ref->proven) {
      row.gap = ref->quality > 0.0 ? (ref->quality - eval.quality) / ref->quality : 0.0;
    } else if (ref->bound_solved == ref->solved && eval.solved == ref->solved) {
      // (Q* - Q) / Q* grows with Q*, and Q* >= max(incumbent, Q).
      const auto gap_at = [&](double q_star) { return q_star > 0.0 ? std::max(0.0, (q_star - eval.quality) / q_star) : 0.0; };
      row.gap_low = gap_at(std::max(ref->quality, eval.quality));
      row.gap_high = gap_at(std::max(ref->bound_quality, eval.quality));
    }
  }
  row.time_to_solution = f.time_to_solution;
  row.messages = f.messages;
  row.bytes = f.bytes;
  row.operations = f.operations;
  row.by_type = f.by_type;
  row.wall_seconds = f.wall_seconds;
  row.cpu_seconds = f.cpu_seconds;
  row.team_changed = trial.change.has_value();
  row.maintenance_emulated = f.maintenance_emulated;
  row.maintenance_messages = f.maintenance_messages;
  row.maintenance_bytes = f.maintenance_bytes;
  row.maintenance_operations = f.maintenance_operations;
  row.method_figures = f;
  row.method_figures.robots.clear();
  row.method_figures.by_type = json::object();

  const BeliefTimeline& t = r.timeline;
  row.fault_at = r.summary.fault_at;
  row.last_fault_at = r.summary.last_fault_at;
  if (!t.empty()) row.all_solved_at = t.all_solved_from(0.0);
  // Recovery counts from the last fault of the schedule (several deaths or sensor failures
  // strike at their own moments; in between the team may be whole for a while).
  if (row.last_fault_at && !t.empty()) {
    const auto back = t.all_solved_from(*row.last_fault_at);
    row.recovered = back.has_value();
    if (back) row.recovery_time = *back - *row.last_fault_at;
    if (const auto st = t.settled_after(*row.last_fault_at)) row.settle_time = *st - *row.last_fault_at;
  }
  return row;
}

json TrialRow::to_json() const {
  const Figures& f = method_figures;
  json j;
  j["index"] = index;
  j["point"] = point;
  j["method"] = method;
  j["seed"] = seed;
  j["n"] = n;
  j["potential_solutions"] = potential_solutions;
  j["status"] = status;
  j["valid"] = valid ? 1 : 0;
  j["violations"] = violations;
  j["success"] = success ? 1 : 0;
  j["solved"] = solved;
  j["team"] = team;
  j["solved_fraction"] = solved_fraction;
  j["survivors"] = survivors;
  j["survivors_solved_fraction"] = survivors_solved_fraction;
  j["survivors_success"] = survivors_success ? 1 : 0;
  j["quality"] = quality;
  j["belief_mismatch"] = belief_mismatch;
  j["invariant_violations"] = invariant_violations.size();
  j["invariants_broken"] = invariant_violations;
  j["gap"] = optional_json(gap);
  j["gap_low"] = optional_json(gap_low);
  j["gap_high"] = optional_json(gap_high);
  j["time_to_solution"] = time_to_solution;
  j["messages"] = messages;
  j["bytes"] = bytes;
  j["operations"] = operations;
  j["by_type"] = by_type;
  j["mean_message_size"] = messages > 0 ? json(static_cast<double>(bytes) / static_cast<double>(messages)) : json(nullptr);
  j["team_changed"] = team_changed ? 1 : 0;
  j["maintenance_emulated"] = maintenance_emulated ? 1 : 0;
  j["maintenance_messages"] = maintenance_messages;
  j["maintenance_bytes"] = maintenance_bytes;
  j["maintenance_operations"] = maintenance_operations;
  j["collisions"] = optional_json(f.collisions);
  j["final_time"] = optional_json(f.final_time);
  j["agreement"] = f.agreement ? json(*f.agreement ? 1 : 0) : json(nullptr);
  j["distinct_solutions"] = optional_json(f.distinct_solutions);
  j["detections"] = optional_json(f.detections);
  j["consistency_messages"] = f.consistency_messages;
  j["rank_messages"] = optional_json(f.rank_messages);
  j["reply_spread"] = optional_json(f.reply_spread);
  j["reply_rounds"] = f.reply_rounds;
  j["help_durations"] = f.help_durations;
  j["help_seconds"] = optional_json(f.help_seconds);
  j["retransmission"] = f.retransmission ? f.retransmission->to_json() : json(nullptr);
  j["orderings"] = optional_json(f.orderings);
  j["ordering_space"] = optional_json(f.ordering_space);
  if (!order.empty()) j["order"] = order;
  j["quality_fault_free"] = optional_json(quality_fault_free);
  j["quality_retained"] = optional_json(quality_retained);
  j["fault_at"] = optional_json(fault_at);
  j["last_fault_at"] = optional_json(last_fault_at);
  j["all_solved_at"] = optional_json(all_solved_at);
  j["recovery_time"] = optional_json(recovery_time);
  j["recovered"] = recovered ? json(*recovered ? 1 : 0) : json(nullptr);
  j["settle_time"] = optional_json(settle_time);
  j["executable"] = executable ? json(*executable ? 1 : 0) : json(nullptr);
  j["makespan"] = optional_json(makespan);
  if (!execution_reason.empty()) j["execution_reason"] = execution_reason;
  j["spec_hash"] = spec_hash;
  j["timing"] = {{"wall_seconds", wall_seconds}, {"cpu_seconds", cpu_seconds}, {"planning_seconds", planning_seconds}};
  return j;
}

const std::vector<std::string>& required_row_fields() {
  static const std::vector<std::string> fields{"index",
                                               "point",
                                               "method",
                                               "seed",
                                               "n",
                                               "potential_solutions",
                                               "status",
                                               "valid",
                                               "success",
                                               "solved",
                                               "team",
                                               "solved_fraction",
                                               "quality",
                                               "belief_mismatch",
                                               "invariant_violations",
                                               "gap",
                                               "time_to_solution",
                                               "messages",
                                               "bytes",
                                               "operations",
                                               "mean_message_size",
                                               "maintenance_messages",
                                               "maintenance_operations",
                                               "rank_messages",
                                               "reply_spread",
                                               "reply_rounds",
                                               "collisions",
                                               "final_time",
                                               "agreement",
                                               "distinct_solutions",
                                               "detections",
                                               "consistency_messages",
                                               "spec_hash",
                                               "survivors",
                                               "survivors_solved_fraction",
                                               "survivors_success",
                                               "quality_retained",
                                               "fault_at",
                                               "last_fault_at",
                                               "all_solved_at",
                                               "recovery_time",
                                               "recovered",
                                               "settle_time",
                                               "retransmission",
                                               "executable",
                                               "timing"};
  return fields;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> m{"success",
                                          "solved_fraction",
                                          "quality",
                                          "gap",
                                          "gap_low",
                                          "gap_high",
                                          "time_to_solution",
                                          "messages",
                                          "bytes",
                                          "operations",
                                          "belief_mismatch",
                                          "valid",
                                          "mean_message_size",
                                          "rank_messages",
                                          "reply_spread",
                                          "collisions",
                                          "final_time",
                                          "agreement",
                                          "distinct_solutions",
                                          "detections",
                                          "consistency_messages",
                                          "survivors",
                                          "survivors_solved_fraction",
                                          "survivors_success",
                                          "quality_retained",
                                          "recovery_time",
                                          "recovered",
                                          "settle_time",
                                          "all_solved_at",
                                          "invariant_violations",
                                          "maintenance_messages",
                                          "maintenance_operations",
                                          "potential_solutions",
                                          "executable",
                                          "makespan",
                                          "wall_seconds",
                                          "cpu_seconds"};
  return m;
}

bool is_timing_metric(const std::string& name) { return name == "wall_seconds" || name == "cpu_seconds" || name == "planning_seconds"; }

const json* metric_value(const json& row, const std::string& name) {
  if (row.contains(name)) return &row[name];
  if (row.contains("timing") && row["timing"].is_object() && row["timing"].contains(name)) return &row["timing"][name];
  return nullptr;
}

}  // namespace asymtre::compare
