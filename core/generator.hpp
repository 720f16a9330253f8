// Larger teams from a base scenario: the paper's "duplicate the robots" growth (Sec. IV.C) and
// seeded random teams with per-robot cost/probability jitter.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "asymtre/core/model.hpp"

namespace asymtre::core {

// `copies` copies of base's team (copies >= 1), renamed r1..r(copies*|team|) in order. Copy c
// (0-based) is shifted by c * (x extent of the base's start/goal points + 1) along x, so every
// point stays distinct. Everything else (schemas, types, task, parameters) is base's.
// Throws std::invalid_argument for copies < 1.
Scenario replicate_team(const Scenario& base, int copies);

struct RandomTeamOptions {
  int n = 5;                                   // team size, >= 1
  std::map<std::string, double> type_weights;  // robot type name -> weight; empty = uniform
  std::uint64_t seed = 0;
  double cost_jitter = 0.0;         // relative, in [0, 1]: cost * (1 + U(-j, j)), kept >= 0
  double probability_jitter = 0.0;  // relative, in [0, 1]: p * (1 + U(-j, j)), clamped to [0, 1]
  double world_size = 10.0;         // start and goal drawn uniformly in [0, world_size]^2

  // Throws std::invalid_argument naming the offending option.
  void validate(const Scenario& base) const;
};

// n robots r1..rn with types drawn by type_weights, random start/goal, and (when a jitter is
// non-zero) per-robot overrides of every schema of the robot's type. Each robot draws from its
// own stream derive_seed(seed, {kGeneratorStream, robot}), so robot i is the same for every n.
inline constexpr std::uint64_t kGeneratorStream = 0x67656e;  // "gen"
Scenario random_team(const Scenario& base, const RandomTeamOptions& options);

}  // namespace asymtre::core
