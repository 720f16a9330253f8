// Admissible (optimistic) bounds on what a robot, and the team, can reach. Used by the exact
// search to prune and by the anytime search to recognise a proven optimum.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "asymtre/core/problem.hpp"

namespace asymtre::centralized {

// Per robot: which potential solutions can possibly be completed, and an upper bound on Q_r.
struct RobotBound {
  std::vector<int> options;        // potential-solution indices that are not hopeless
  std::vector<double> option_ub;   // upper bound on Q_r for each of `options`
  std::vector<double> option_raw;  // the same before the coalition penalty
  std::vector<double> option_low;  // lower bound on Q_r before the penalty (worst provider per item)
  double best_ub = 0.0;            // max of option_ub (0 when none)
  double best_raw = 0.0;           // max of option_raw (0 when none)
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

// Lower bound on Σ_r min(|coalition(r)| − 1, floor_at) over the solved robots r of any valid team
// solution in which every robot r runs choice[r] (a potential-solution index, or -1: failed).
// Multiply by λ for a penalty. A robot whose Q_r before the penalty is at least λ·floor_at pays
// λ·min(|coalition| − 1, floor_at) or more (Q_r is floored at 0), so Σ_r Q_r ≤ Σ_r (Q_r before the
// penalty) − λ·this. +infinity when no such team solution exists (an item nobody can provide,
// k = 0, or a cap below 2).
//   Why it sees what the per-robot bound cannot: every coalition with a receiver has a source (a
// robot receiving nothing: acyclic helps graph), and one source per coalition, each matched to one
// of its own receivers, is a matching in the candidate graph (source → receiver it could serve).
// So there are at most ν coalitions, ν the maximum matching; x receivers in a coalition put all
// its x + 1 (x when its sources all failed) paying members at |coalition| − 1 ≥ x. The least
// total over splits of the receivers into at most ν such coalitions is a small DP. Example: 12
// type II and 6 type III receivers in 6 copies of the simple team, 12 sources (I, IV): ≥ 6
// coalitions of 3 and 6 of 2, exactly the optimum's penalty.
//   choice[r] may be kUndecided (the exact search's level 1, robots not yet fixed): such a robot
// is counted as no receiver and as a possible source with any own choice that pays nothing
// (as if failed), so the bound holds for every completion of the decided part: in a completion,
// walking back from a decided receiver along its providers reaches a robot that is no decided
// receiver and serves one directly, so one such robot per coalition is still a matching.
// kUndecidedSolved: the same for a robot that will be solved (with some own potential
// solution) in every completion that matters, e.g. when no robot may fail any more; it pays.
inline constexpr int kUndecided = -2;
inline constexpr int kUndecidedSolved = -3;
double coalition_penalty_lower_bound(const core::Problem& problem, const std::vector<int>& choice, double floor_at);

// Pair relaxation of the provider assignment, for choice vectors in which every
// receiver has exactly one open item. Σ_r λ·(|coalition(r)| − 1) over the solved robots is λ times
// the ordered pairs of solved robots sharing a coalition; the relaxation counts a subset of those
// pairs that only depends on who provides to whom, so that the rest is an assignment problem
// (max-weight, providers with k − used receivers, solved exactly by the Hungarian method):
//   - the current coalitions' own pairs (the caller's fixed part);
//   - open receiver r (root of its coalition A, a robots, sa solved) taking provider q (in B):
//     all a·b pairs A × B, charged λ·(sa·b + sb·a);
//   - when B is still open (its root receives later from some g in C): the pairs A × {g},
//     charged λ·sa, plus λ·a when every candidate of that root is solved;
//   - the t-th new receiver of one provider (t = 0, 1, ...): a pair with each earlier one's root,
//     2λ·t.
// In a valid completion the coalitions of the current ones form a forest, and these are pairs
// of parent/child, grandparent/grandchild and siblings: distinct, and none inside a current
// coalition. So the penalty is at least the charge, provided no robot's Q_r is floored at 0
// (the caller checks that coalitions where it could be cannot beat the incumbent).
struct PairRelaxation {
  struct Comp {
    int size = 1;
    int solved = 0;
    bool open = false;                    // its root still receives
    bool root_candidates_solved = false;  // open: every candidate provider of the root is solved
  };
  struct Candidate {
    core::RobotIdx provider = core::kNoRobot;
    double utility = 0.0;  // what the row's robot gains with this provider (before pairs)
  };
  struct Row {
    int comp = -1;  // the open coalition this row's receiver roots
    std::vector<Candidate> candidates;
  };
  double lambda = 0.0;
  std::optional<int> cap;
  std::vector<int> capacity;  // per robot: receivers it may still take
  std::vector<int> comp;      // per robot: index into comps
  std::vector<char> solved;   // per robot
  std::vector<Comp> comps;
  std::vector<Row> rows;
  // Siblings counted per coalition instead of per provider: the f-th new receiver of any
  // provider of coalition B shares its coalition with the f earlier ones (2λ·f), which makes the
  // relaxation a min-cost flow (rows -> providers -> coalitions) instead of an assignment. It
  // also charges, for an open B, the least size (solved count) of the coalitions its root's
  // candidates are in and, above those, of their own ancestors, instead of the provider alone.
  // Both are pairs between distinct coalitions of the completed forest that no other charge
  // counts (siblings, and ancestors other than the parent), so it stays admissible; it sees the
  // uncle pairs of a 4-tree once the parent edge is fixed. Returns +infinity when it cannot add
  // to the assignment (one provider per coalition, no ancestor floor above 1).
  bool coalition_siblings = true;
};
// max Σ_rows (utility − charges) over assignments of every row to a distinct provider unit;
// −infinity when some row cannot be assigned. `row_cost`, when given, receives for row i and
// robot q (at i·n + q, n robots) how much less the relaxation can reach when row i must take q:
// its least reduced cost from the assignment's dual (+infinity for no candidate), so that
// bound − cost bounds that branch.
// `shared`, when given (the assignment form only), is set when the optimal assignment sends two
// rows to different providers of one coalition: only then can the per-coalition form be lower.
double pair_relaxation_bound(const PairRelaxation& relaxation, std::vector<double>* row_cost = nullptr, bool* shared = nullptr);

}  // namespace asymtre::centralized
