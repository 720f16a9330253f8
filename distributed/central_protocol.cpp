#include "asymtre/distributed/central_protocol.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "asymtre/distributed/planning_node.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"

namespace asymtre::distributed {

namespace {

std::string check_seconds(const char* field, double v, bool allow_zero) {
  if (!std::isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0))
    return std::string(field) + ": " + std::to_string(v) + (allow_zero ? " must be finite and >= 0" : " must be finite and > 0");
  return "";
}

}  // namespace

centralized::AnytimeSearch::Options CentralOptions::default_search() {
  centralized::AnytimeSearch::Options o;
  o.termination = centralized::operation_budget(kDefaultOperationBudget);
  return o;
}

std::string CentralOptions::validate(int team_size) const {
  if (!station_node && (base < 0 || base >= team_size))
    return "base: " + std::to_string(base) + " is not a robot of the team (0.." + std::to_string(team_size - 1) + ")";
  for (auto e :
       {check_seconds("seconds_per_operation", seconds_per_operation, true), check_seconds("collect_window", collect_window, true)})
    if (!e.empty()) return e;
  if (auto e = retransmission.validate("retransmission"); !e.empty()) return e;
  if (auto e = execution.validate(); !e.empty()) return e;
  if (fallback && !execution.enabled) return "fallback: needs the execution phase (execution.enabled) to detect a silent base";
  if (auto e = search.validate(); !e.empty()) return "search: " + e;
  return "";
}

PlanningResult run_central(const core::Problem& problem, const CentralOptions& options, const SimulatorOptions& sim_options,
                           const TraceHook& trace) {
  const int n = problem.size();
  if (auto e = options.validate(n); !e.empty()) throw std::invalid_argument("central options: " + e);
  if (options.change) {
    if (auto e = options.change->validate(problem.scenario()); !e.empty()) throw std::invalid_argument("central options: " + e);
  }
  const RobotId base_id = options.station_node ? n : options.base;
  const Time change_at = planning::change_time(options.change);
  const int roster = planning::roster_size(n, options.change);
  const planning::Protocol protocol{options.fallback ? "central-fallback" : "central",
                                    n + (options.station_node ? 1 : 0),
                                    base_id,
                                    options.change,
                                    options.retransmission,
                                    options.execution};
  // Each node is built from what its robot knows (deployment), nothing else.
  return planning::run_planning_protocol(problem, protocol, sim_options, trace, [&](int r, NodeStats& st, const Host&) {
    const RobotKnowledge k = r < n ? knowledge_of(problem, r) : station_knowledge(problem, r);
    return r == base_id ? make_central_base(k, !options.station_node, options, roster, change_at, st)
                        : make_central_robot(k, options, base_id, change_at, st);
  });
}

}  // namespace asymtre::distributed
