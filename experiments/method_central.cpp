#include "asymtre/experiments/method_central.hpp"

#include <cmath>
#include <set>
#include <string>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/method_params.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;
using params::bad;
using params::non_negative;
using params::positive_integer;
using params::reject_unknown;

json trace_json(const std::vector<centralized::AnytimeSearch::TracePoint>& trace) {
  json out = json::array();
  for (const auto& t : trace)
    out.push_back({{"operations", t.operations}, {"seconds", t.seconds}, {"quality", t.quality}, {"solved", t.solved}});
  return out;
}

centralized::TerminationCondition with(const centralized::TerminationCondition& a, const centralized::TerminationCondition& b,
                                       bool& have) {
  if (!have) {
    have = true;
    return b;
  }
  return a || b;
}

}  // namespace

MethodResult run_central_method(const core::Problem& problem, const MethodOptions& options) {
  const json& p = options.params;
  reject_unknown(p, {"budget_ms", "max_orderings", "operations", "symmetry"}, "central");
  centralized::AnytimeSearch::Options o;
  bool have = false;
  if (p.contains("budget_ms")) o.termination = with(o.termination, centralized::wall_time(non_negative(p, "budget_ms") / 1000.0), have);
  if (p.contains("operations")) o.termination = with(o.termination, centralized::operation_budget(positive_integer(p, "operations")), have);
  if (p.contains("max_orderings")) o.max_orderings = positive_integer(p, "max_orderings");
  if (p.contains("symmetry")) {
    o.use_symmetry = params::boolean(p, "symmetry");
  }
  const auto s = centralized::AnytimeSearch::solve(problem, o);
  MethodResult out;
  out.solution = s.best;
  out.stats = {{"termination", s.termination_name},
               {"message", s.message},
               {"orderings", s.orderings},
               {"ordering_space", s.ordering_space},
               {"operations", s.operations},
               {"wall_time_s", s.seconds},
               {"trace", trace_json(s.trace)}};
  return out;
}

MethodResult run_exact_method(const core::Problem& problem, const MethodOptions& options) {
  const json& p = options.params;
  reject_unknown(p, {"budget_ms", "nodes"}, "exact");
  centralized::ExactSearch::Options o;
  bool have = false;
  if (p.contains("budget_ms")) o.termination = with(o.termination, centralized::wall_time(non_negative(p, "budget_ms") / 1000.0), have);
  if (p.contains("nodes")) o.termination = with(o.termination, centralized::iteration_budget(positive_integer(p, "nodes")), have);
  const auto s = centralized::ExactSearch::solve(problem, o);
  MethodResult out;
  out.solution = s.best;
  out.stats = {{"status", s.status_name},
               {"termination", s.termination_name},
               {"message", s.message},
               {"nodes", s.nodes},
               {"operations", s.nodes},
               {"wall_time_s", s.seconds},
               {"bound", {{"solved", s.bound_solved}, {"quality", s.bound_quality}}},
               {"trace", trace_json(s.trace)}};
  return out;
}

}  // namespace asymtre::experiments
