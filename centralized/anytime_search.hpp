// The anytime centralized ASyMTRe search (paper Sec. II.E, Table V row 2; refs [13], [14]).
//
// One *ordering* of the robots gives one team solution by greedy configuration:
//   1. Every self-sufficient robot takes its best local solution up front (DESIGN §2: it uses
//      its best local solution and asks for nothing). Its choice does not depend on the order,
//      so orderings only permute the other robots, and its services are available to all.
//   2. The other robots, in order, each take the potential solution with the highest Q_r it
//      would have now (local utility + service utilities − λ·(coalition size − 1)) among those
//      whose items can all be provided by robots already configured (a provider's service
//      depends on its own chosen solution, so it must have chosen; failed robots provide what
//      they derive locally). Per item the provider with the highest service utility minus the
//      penalty growth λ·|its coalition| (0 when already joined) is taken, within k distinct
//      receivers and the coalition cap; ties: lower robot index. Ties between solutions: the
//      earlier one in Problem's canonical order (fewer received items first). A robot with no
//      completable solution fails. Providers are configured earlier, so the helps graph is
//      acyclic by construction.
//   One ordering costs O(m·n²) utility evaluations.
// The anytime loop runs the heuristic ordering first (fewer potential helpers first, ties by
// robot index), then every distinct ordering of the multiset of robot classes (robots of one
// class are interchangeable), keeping the best by core::compare, until the termination
// condition fires, the orderings are exhausted, or the incumbent meets the optimistic bound.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "asymtre/centralized/termination.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"

namespace asymtre::centralized {

// For every robot: how many other robots could provide some item of one of its potential
// solutions (with any own choice of theirs). The paper's pn.
std::vector<int> potential_helpers(const core::Problem& problem);

// The non-self-sufficient robots, fewer potential helpers first, ties by robot index.
std::vector<core::RobotIdx> heuristic_order(const core::Problem& problem);

// Greedy configuration for one ordering of the non-self-sufficient robots (see above).
struct Configuration {
  core::TeamSolution solution;
  std::vector<int> choice;  // potential-solution index per robot, -1 = failed
  int solved = 0;
  double quality = 0.0;  // the search's own fast score; equals core::evaluate (asserted in debug)
};
Configuration configure(const core::Problem& problem, const std::vector<core::RobotIdx>& order, std::int64_t* operations = nullptr);

class AnytimeSearch {
 public:
  struct Options {
    TerminationCondition termination;           // default: never (run until exhausted)
    std::optional<std::int64_t> max_orderings;  // >= 1 when set
    bool use_symmetry = true;                   // false: every permutation of robots (naive, O(m·n!))
    bool stop_at_proven_optimum = true;         // stop when the incumbent meets the bound
    // Empty when valid, else what is wrong.
    std::string validate() const;
  };

  struct TracePoint {
    std::int64_t operations = 0;
    double seconds = 0.0;
    double quality = 0.0;
    int solved = 0;
  };

  struct Summary {
    TerminationKind termination = TerminationKind::kNone;
    std::string termination_name;  // to_string(termination)
    std::string message;
    core::TeamSolution best;
    core::Evaluation evaluation;  // core::evaluate(best)
    std::int64_t orderings = 0;   // orderings tried
    double ordering_space = 0.0;  // distinct orderings there are (multinomial; n! when naive)
    std::int64_t operations = 0;  // utility evaluations
    double seconds = 0.0;
    std::vector<TracePoint> trace;  // one point per improvement of the incumbent
  };

  // Throws std::invalid_argument when options.validate() is not empty.
  static Summary solve(const core::Problem& problem, const Options& options);
};

}  // namespace asymtre::centralized
