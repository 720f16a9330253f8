// Admissible (optimistic) bounds on what a robot, and the team, can reach. Used by the exact
// search to prune and by the anytime search to recognise a proven optimum.
#pragma once

#include <vector>

#include "core/problem.hpp"

namespace asymtre::centralized {

// Per robot: which potential solutions can possibly be completed, and an upper bound on Q_r.
struct RobotBound {
  std::vector<int> options;        // potential-solution indices that are not hopeless
  std::vector<double> option_ub;   // upper bound on Q_r for each of `options`
  double best_ub = 0.0;            // max of option_ub (0 when none)
  bool solvable() const { return !options.empty(); }
};

struct TeamBound {
  std::vector<RobotBound> robots;
  int solved_ub = 0;        // robots that might be solved
  double quality_ub = 0.0;  // team Q upper bound (mean of best_ub)
};

// Ignores capacity, acyclicity and coalition caps; counts the coalition penalty only as the
// lambda every receiver pays (it is in a coalition of at least two). A self-sufficient robot's
// options are its local solutions; an item is providable when some other robot, with any own
// choice (or failed), offers a service for it, and k > 0.
TeamBound optimistic_bound(const core::Problem& problem);

}  // namespace asymtre::centralized
