// Plain exhaustive enumeration of every team solution (every choice per robot, every provider
// per received item; infeasible partial assignments are cut, nothing is bounded). The reference
// the exact search is tested against; exponential, for n <= kMaxBruteForceRobots.
#pragma once

#include <cstdint>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"

namespace asymtre::centralized {

inline constexpr int kMaxBruteForceRobots = 7;

struct BruteForceResult {
  core::TeamSolution best;
  core::Evaluation evaluation;  // core::evaluate(best)
  std::int64_t solutions = 0;   // complete feasible team solutions enumerated
};

// Throws std::invalid_argument when the team has more than kMaxBruteForceRobots robots.
BruteForceResult brute_force(const core::Problem& problem);

}  // namespace asymtre::centralized
