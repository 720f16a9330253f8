// Certified optimum of the DESIGN §2 model, independent of robot orderings: depth-first branch
// and bound in two levels.
//   Level 1 fixes every robot's choice (failed, or a potential solution; a self-sufficient
//   robot only local ones), robots grouped by class; interchangeable robots (one class) take
//   non-decreasing option positions, so each multiset of choices is visited once. Bound: solved
//   so far + robots that might still be solved, and the sum of optimistic per-robot Q_r
//   (centralized/bound.hpp).
//   Level 2, for a complete choice vector, assigns a provider to every received item (the
//   provider's service given its fixed choice) within k, acyclicity and the coalition cap.
//   Bound: per robot the assigned service utilities plus the best candidate for each open item,
//   minus λ·(current coalition size − 1) (coalitions only grow; a receiver is in one of at least
//   two), floored at 0; and for the team, the sum of those figures before the penalty minus
//   λ·coalition_penalty_lower_bound (bound.hpp: sources, matching, capacity of coalitions), which
//   sees that receivers must share coalitions. Symmetry: among providers that are still untouched (no edge in or out),
//   only one per (class, choice) is tried for an item: swapping two of them maps the rest of
//   the problem onto itself.
// Seeded with the greedy solution of the heuristic ordering. When stopped early, the reported bound
// is the best over the branches left open (each open branch's own bound), not the root bound.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/termination.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"

namespace asymtre::centralized {

class ExactSearch {
 public:
  struct Options {
    TerminationCondition termination;  // default: never (run to proof)
    bool use_symmetry = true;
    bool seed_with_greedy = true;
    bool use_penalty_bound = true;  // level 2: coalition_penalty_lower_bound (bound.hpp)
    // Level 1 too: the penalty bound with the robots not yet fixed as free sources (kUndecided).
    // Off by default: measured, it does not pay (copies n = 100: 435 nodes instead of more, but
    // 17.7 ms CPU instead of 2.6 ms; jittered teams: no node saved, paper/centralized.md).
    bool use_level1_penalty_bound = false;
    // Level 2: open items only count providers that can still take them (k, cap), and coalition
    // sizes those providers force (see exact.cpp level2_bound).
    bool use_level2_capacity_bound = true;
    // Levels 1 and 2: the pair relaxation (bound.hpp pair_relaxation_bound), when every receiver
    // has one item and no robot's Q_r can be floored at 0 in a solution that beats the incumbent.
    bool use_pair_bound = true;
    // Level 2: the pair relaxation counts siblings per coalition (a min-cost flow) rather than per
    // provider (an assignment): receivers of different providers of one coalition share theirs.
    bool use_coalition_siblings = true;
    // Level 2: a node whose remaining problem (exact.cpp memo_key) equals that of a node already
    // searched to the end, from no better a start, is not searched again (a table of at most
    // 2^20 entries, 32 MiB). Receivers of one item that no open item can use any more are
    // interchangeable there, so permutations of them are searched once. Needs the pair
    // relaxation (its reduced costs tell which providers are still usable).
    bool use_level2_memo = true;
    // Orderings of the anytime search (anytime_search.hpp) tried for the incumbent before
    // branching, after the greedy heuristic ordering, on teams with more classes than n / 2 (at
    // most 2e7 utility evaluations); 0: the greedy solution only.
    std::int64_t seed_orderings = 256;
    // Iterative widening: a level-2 search (one level-1 choice vector) that exceeds this many
    // nodes is left open (its bound noted) and the level-1 tree is walked again with the budget
    // x8, so that the other choice vectors are closed and the reported bound is over all of them;
    // 0: one depth-first pass. Measured at n = 30 (paper/centralized.md): 7 of 8 seeds proven in
    // 10 s with 10 000 instead of 4 of 8 with 0; with the memo and the LP below, 1 000 (and the
    // LP from 64 000) proves 30 instead of 28 of 32 teams of 50 and keeps all 64 of 30.
    std::int64_t level2_node_budget = 1'000;
    // A level-2 search that exceeds its node budget is closed by its set-partitioning LP instead
    // (level2_lp.hpp: column generation, then IPs over the columns), when every receiver has one
    // item; the LP stops with the search's termination condition.
    bool use_level2_lp = true;
    // ... only once the search's level-2 budget is at least this (the widening passes multiply
    // it by 8: 64 000 = from the third pass), so that vectors the DFS closes soon keep the DFS.
    std::int64_t level2_lp_after = 64'000;
    std::string validate() const;  // empty when valid
    // The configuration before the pair relaxation and the LP level (greedy seed, level-2 penalty bound only), kept so that
    // the benchmark can still measure it.
    static Options legacy() {
      Options o;
      o.use_level1_penalty_bound = false;
      o.use_level2_capacity_bound = false;
      o.seed_orderings = 0;
      o.use_pair_bound = false;
      o.use_coalition_siblings = false;
      o.use_level2_memo = false;
      o.level2_node_budget = 0;
      o.use_level2_lp = false;
      return o;
    }
  };

  enum class Status { kProvenOptimal, kBudgetExhausted };

  struct Summary {
    Status status = Status::kBudgetExhausted;
    std::string status_name;  // "proven_optimal" | "budget_exhausted"
    TerminationKind termination = TerminationKind::kNone;
    std::string termination_name;
    std::string message;
    core::TeamSolution best;
    core::Evaluation evaluation;        // core::evaluate(best)
    int bound_solved = 0;               // no solution solves more robots
    double bound_quality = 0.0;         // no solution with bound_solved robots has higher Q
                                        // (budget_exhausted: best over the unexplored branches)
    std::optional<double> gap;          // certified: (bound_quality − Q) / bound_quality, 0 when
                                        // proven; none when bound_solved > evaluation.solved
    std::int64_t nodes = 0;             // level-1 plus level-2 nodes (also the operation count)
    std::int64_t memo_hits = 0;         // level-2 nodes closed by Options::use_level2_memo
    std::int64_t level2_lp_closed = 0;  // choice vectors closed by Options::use_level2_lp
    double seconds = 0.0;
    std::vector<AnytimeSearch::TracePoint> trace;  // incumbent improvements (operations = nodes)
  };

  // Throws std::invalid_argument when options.validate() is not empty.
  static Summary solve(const core::Problem& problem, const Options& options);
};

const char* to_string(ExactSearch::Status status);

}  // namespace asymtre::centralized
