#include "centralized/bound.hpp"

#include <algorithm>
#include <optional>

namespace asymtre::centralized {

using core::RobotIdx;

TeamBound optimistic_bound(const core::Problem& problem) {
  const int n = problem.size();
  const int classes = problem.class_count();
  const int items = static_cast<int>(problem.items().size());
  const double lambda = problem.scenario().parameters.coalition_penalty;
  const bool can_help = problem.scenario().parameters.max_to_help > 0;

  // Per class: a representative, its size, and the best service utility it can offer per item
  // over all of its own choices (failed included). Services are cached per class.
  std::vector<RobotIdx> rep(static_cast<std::size_t>(classes), core::kNoRobot);
  std::vector<int> count(static_cast<std::size_t>(classes), 0);
  for (RobotIdx r = 0; r < n; ++r) {
    const auto c = static_cast<std::size_t>(problem.robot_class(r));
    if (rep[c] == core::kNoRobot) rep[c] = r;
    ++count[c];
  }
  std::vector<std::vector<std::optional<double>>> best_service(
      static_cast<std::size_t>(classes), std::vector<std::optional<double>>(static_cast<std::size_t>(items)));
  for (int c = 0; c < classes; ++c) {
    const RobotIdx p = rep[static_cast<std::size_t>(c)];
    const int m = static_cast<int>(problem.potential(p).size());
    for (int own = -1; own < m; ++own) {
      // A self-sufficient provider only ever runs a local solution (or fails).
      if (own >= 0 && problem.self_sufficient(p) && !problem.potential(p)[static_cast<std::size_t>(own)].local())
        continue;
      for (int i = 0; i < items; ++i)
        if (const auto& sv = problem.service(p, own, i)) {
          auto& b = best_service[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
          b = std::max(b.value_or(0.0), sv->utility);
        }
    }
  }

  TeamBound tb;
  tb.robots.resize(static_cast<std::size_t>(n));
  double total = 0.0;
  for (RobotIdx r = 0; r < n; ++r) {
    RobotBound& rb = tb.robots[static_cast<std::size_t>(r)];
    const auto& sols = problem.potential(r);
    const int own_class = problem.robot_class(r);
    for (int k = 0; k < static_cast<int>(sols.size()); ++k) {
      const auto& sol = sols[static_cast<std::size_t>(k)];
      if (problem.self_sufficient(r) && !sol.local()) continue;
      double q = problem.local_utility(r, k);
      bool ok = true;
      for (int item : sol.receive) {
        std::optional<double> best;
        for (int c = 0; c < classes && can_help; ++c) {
          // r itself cannot provide: its class needs another member.
          if (c == own_class && count[static_cast<std::size_t>(c)] < 2) continue;
          const auto& b = best_service[static_cast<std::size_t>(c)][static_cast<std::size_t>(item)];
          if (b) best = std::max(best.value_or(0.0), *b);
        }
        if (!best) {
          ok = false;
          break;
        }
        q += *best;
      }
      if (!ok) continue;
      if (!sol.local()) q -= lambda;
      rb.options.push_back(k);
      rb.option_ub.push_back(std::max(0.0, q));
      rb.best_ub = std::max(rb.best_ub, std::max(0.0, q));
    }
    if (rb.solvable()) ++tb.solved_ub;
    total += rb.best_ub;
  }
  tb.quality_ub = n > 0 ? total / n : 0.0;
  return tb;
}

}  // namespace asymtre::centralized
