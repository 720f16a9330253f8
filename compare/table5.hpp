// `asymtre table5`: the paper's Table V measured. Teams of N copies of the simple case
// (n = 5 N robots) for n from n_min to n_max; for every method the four cells:
//  complexity   operations against n with the least-squares log-log growth exponent
//               (paper: O(mn) ASyMTRe-D per robot, O(mn^2) first solution, O(mn!) optimum);
//  quality      mean Q and gap to the proven optimum (exact branch and bound);
//  robustness   success under the standard faults (10 % loss, a random robot dying, the base
//               station dying), as the fraction of surviving robots solved;
//  maintenance  messages (and re-planning operations) per team change (sensor loss, join, leave).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <functional>

#include <nlohmann/json.hpp>

#include "asymtre/compare/harness.hpp"

namespace asymtre::compare {

struct Table5Options {
  int n_min = 5, n_max = 50, n_step = 5;  // team sizes (multiples of the simple case's 5 robots)
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int threads = 2;
  std::int64_t exact_node_budget = 2'000'000;
  // Random teams of the paper's types (core::random_team, seed team_seed, cost and probability
  // jitter 0.3) instead of copies of the simple case; gaps as certified intervals where the
  // optimum is not proven.
  bool heterogeneous = false;
  std::uint64_t team_seed = 7;
  std::function<void(std::size_t, std::size_t)> progress;  // the harness's (trials done, in all)
  std::string validate() const;  // empty when valid; names the flag
};

struct ComplexityPoint {
  int n = 0;
  double asymtre_d_ops_per_robot = 0.0;   // lossless, mean over seeds
  double asymtre_d_ops_total = 0.0;
  double central_first_ops = 0.0;         // anytime search to its first team solution
  double exact_nodes = 0.0;               // branch and bound to proof (0 when not proven in budget)
  bool exact_proven = false;
  double naive_optimum_log10_ops = 0.0;   // log10(ops per ordering x n!) of the exhaustive ordering search
  double replicated_first_ops_total = 0.0;  // every robot's first solution
};

struct Table5Result {
  std::vector<ComplexityPoint> complexity;
  std::optional<PowerFit> fit_asymtre_d_per_robot, fit_asymtre_d_total, fit_central_first, fit_exact, fit_replicated;
  HarnessSpec spec;
  HarnessResult harness;
  std::string markdown;
  nlohmann::json report;
};

Table5Result run_table5(const Table5Options& options, const Provenance& provenance);

}  // namespace asymtre::compare
