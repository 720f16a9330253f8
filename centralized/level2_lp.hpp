// Level 2 of ExactSearch (one choice vector) closed by its set-partitioning LP. Applies when every receiver has one item: each coalition is
// then a tree rooted at its source (the one member that receives nothing). Columns are such trees, one row per robot
// ("in exactly one coalition"), column value the coalition's Σ Q_r (floored, exact).
//   1. Column generation on CLP, priced by an exact DFS per source. For any duals π,
//      UB = Σ π_r + Σ_sources max_T (v_T − Σ_{r∈T} π_r) bounds the level-2 optimum (every
//      source is in exactly one coalition), so the bound needs no LP accuracy.
//   2. The IP over the generated columns (CBC): an incumbent.
//   3. Every tree in a solution better than `best` has reduced cost > best − UB: those are
//      enumerated and the IP over them gives the level-2 optimum (or proves none beats best).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "asymtre/core/model.hpp"

namespace asymtre::centralized {

struct Level2Trees {
  int n = 0;
  int k = 0;  // max_to_help
  double lambda = 0.0;
  std::optional<int> cap;
  std::vector<char> solved;                                                // per robot (failed: Q_r = 0)
  std::vector<double> local;                                               // per robot, U of its own activations
  std::vector<std::vector<std::pair<core::RobotIdx, double>>> candidates;  // per robot: empty = no item
};

struct Level2LpOptions {
  int initial_tree_size = 3;             // every tree up to this size starts the master
  std::int64_t pricing_budget = 20'000;  // DFS nodes per source in heuristic rounds (0: exact only)
  int columns_per_source = 20;
  std::int64_t max_enumerated = 200'000;       // step 3 gives up above this many trees
  std::int64_t max_pricing_nodes = 2'000'000;  // DFS nodes in all; above: not closed
  double ip_seconds = 1.0;                     // each IP (CBC); one that is not proven closes nothing
  std::function<bool()> stop;                  // polled between steps and every 1024 pricing nodes: true = give up
};

struct Level2LpResult {
  double lp = 0.0;                       // LP optimum (team sum)
  double upper = 0.0;                    // proven bound on the level-2 optimum (team sum)
  bool closed = false;                   // nothing beats max(incumbent, best) (best is then the optimum if set)
  bool has_best = false;                 // a solution better than the incumbent
  double best = 0.0;                     // its team sum
  std::vector<core::RobotIdx> provider;  // per robot: the provider of its item (kNoRobot: none)
  int columns = 0;
  int iterations = 0;
  std::int64_t enumerated = 0;
  std::int64_t pricing_nodes = 0;
};

// incumbent_sum: what a solution must beat (team sum; -infinity: anything).
Level2LpResult solve_level2_lp(const Level2Trees& problem, double incumbent_sum, const Level2LpOptions& options);

}  // namespace asymtre::centralized
