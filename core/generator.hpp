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

// A random schema library and team with the model's full generality, for property tests, the
// soak and benchmarks: 2-5 information types (some relational) besides the MS output, PS with
// sensors and input alternatives (chains: a PS may need what another produces), 1-2 CS with
// transfers, one MS with one or two input alternatives, 1-4 robot types, per-robot overrides, and
// parameters w, k in {0..3}, a coalition cap of none, 2 or 3 and lambda in {0, 0.05, 0.2}. Satisfies
// Table I (only the MS produces "done", which feeds nothing). Everything is drawn from
// core::Rng(seed), so a seed names an instance (tests/centralized pin instances by seed).
struct RandomLibraryOptions {
  int min_robots = 2, max_robots = 7;
  int min_info = 2, max_info = 5;        // information types besides the MS output
  double relational_probability = 0.35;  // each information type
  int max_sensors = 3;                   // besides "comm"
  int min_ps = 2, max_ps = 6;
  int max_cs = 2;
  int min_types = 1, max_types = 4;
  double override_probability = 0.15;  // per robot: override one schema (a class of its own)
};
Scenario random_library(std::uint64_t seed, const RandomLibraryOptions& options = {});

}  // namespace asymtre::core
