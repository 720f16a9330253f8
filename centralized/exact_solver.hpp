// The branch and bound behind ExactSearch (exact.hpp), private to centralized/: the solver's
// state and its parts, defined by level — exact_level1.cpp (the choice vector: run, level 1),
// exact_level2.cpp (providers for every received item, the memo, the LP fallback, the leaf) and
// exact_bounds.cpp (the pair relaxation and the level-2 bounds). Small hot helpers stay inline.
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "asymtre/centralized/bound.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/centralized/level2_lp.hpp"
#include "asymtre/centralized/solver_exact.hpp"
#include "asymtre/core/coalition.hpp"

namespace asymtre::centralized::exact_detail {

using core::Problem;
using core::RobotIdx;

// A branch must beat the incumbent's mean Q by more than this (below core::kQualityTolerance, so
// nothing core would call better is cut). Larger than the pair relaxation's round-off slack
// (1e-10 on the sum), so that the many ties (receivers of one item swapping providers) are cut.
constexpr double kPruneEps = 1e-10;
constexpr std::int64_t kPollEvery = 64;
// Sums of the same terms in another order differ by round-off only; far below kPruneEps · n.
constexpr double kMemoEps = 1e-11;

struct Candidate {
  RobotIdx provider;
  double utility;
};

struct Slot {
  RobotIdx receiver;
  int position;                       // index in the receiver's potential-solution receive list
  std::vector<Candidate> candidates;  // best utility first, then lower index
};

class Solver {
 public:
  Solver(const Problem& problem, const ExactSearch::Options& options, ExactSearch::Summary& summary)
      : p_(problem),
        opt_(options),
        sum_(summary),
        n_(problem.size()),
        k_(problem.scenario().parameters.max_to_help),
        lambda_(problem.scenario().parameters.coalition_penalty),
        cap_(problem.scenario().parameters.max_coalition_size),
        bound_(optimistic_bound(problem)),
        choice_(static_cast<std::size_t>(n_), -1),
        position_(static_cast<std::size_t>(n_), 0),
        coalitions_(n_) {}

  void run();

  bool aborted() const { return aborted_; }
  // The best (solved, Q) bound over the subtrees an abort left open, or none (solved = -1).
  int open_solved() const { return open_solved_; }
  double open_quality() const { return n_ > 0 ? open_sum_ / n_ : 0.0; }
  int best_solved() const { return best_solved_; }
  double best_quality() const { return best_quality_; }
  TerminationKind why() const { return why_; }
  const core::TeamSolution& best() const { return best_; }
  const Progress& progress() const { return progress_; }
  const TeamBound& bound() const { return bound_; }
  std::int64_t memo_hits() const { return memo_hits_; }
  std::int64_t lp_closed() const { return lp_closed_; }

 private:
  struct Option {
    int solution;  // -1: failed
    double ub;
    double raw = 0.0;  // ub before the coalition penalty
  };

  bool improves(int solved, double quality_sum) const {
    if (solved != best_solved_) return solved > best_solved_;
    return quality_sum / n_ > best_quality_ + kPruneEps;
  }

  bool poll() {
    ++progress_.iterations;
    progress_.operations = progress_.iterations;
    if (progress_.iterations % kPollEvery == 0) {
      why_ = opt_.termination.check(progress_);
      if (why_ != TerminationKind::kNone) aborted_ = true;
    }
    if (!aborted_ && l2_budget_ > 0 && in_level2_ && progress_.iterations - l2_start_ > l2_budget_) {
      aborted_ = true;
      soft_ = true;
    }
    return aborted_;
  }

  // A subtree left unexplored by an abort, with its bound; only those that could still improve
  // on the incumbent matter (the others were, or would have been, pruned).
  void note_open(int solved_ub, double quality_sum_ub) {
    if (!improves(solved_ub, quality_sum_ub)) return;
    if (solved_ub > open_solved_ || (solved_ub == open_solved_ && quality_sum_ub > open_sum_)) {
      open_solved_ = solved_ub;
      open_sum_ = quality_sum_ub;
    }
  }

  void record_trace() { sum_.trace.push_back({progress_.iterations, progress_.elapsed_seconds(), best_quality_, best_solved_}); }

  // raw_sum: the prefix's option bounds before the penalty; receivers: non-local prefix choices.
  void level1(int depth, int solved, double ub_sum, double raw_sum, int receivers);

  void level2_start();

  // Q_r is floored at 0, so the pair charges hold only where no Q_r is floored: below T + 1 other
  // members, T the least Q_r before the penalty over λ. A coalition of s0 = ⌊T⌋ + 2 or more
  // makes each of its solved members lose at least best_ub − max(0, best_raw − λ(s0 − 1)); the
  // smallest such losses, summed, bound what any solution with such a coalition can reach.
  void prepare_pair_floor(double least);
  // Whether no solution with a floored robot (and `failed` failed robots) can beat the incumbent.
  bool pair_floor_ok(int failed) const {
    if (pair_floor_always_) return true;
    const int m = std::max(0, pair_s0_ - failed);
    if (m >= static_cast<int>(pair_loss_prefix_.size())) return true;  // no coalition that large
    return !improves(best_solved_, pair_best_sum_ - pair_loss_prefix_[static_cast<std::size_t>(m)]);
  }

  // The least Q_r before the penalty any solved robot can end up with in this choice vector
  // (local utility and the worst candidate of each of its items).
  double least_before_penalty() const {
    std::vector<double> worst = local_;
    for (const Slot& s : slots_) worst[static_cast<std::size_t>(s.receiver)] += s.candidates.back().utility;
    double least = std::numeric_limits<double>::infinity();
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0) least = std::min(least, worst[static_cast<std::size_t>(r)]);
    return least;
  }

  // The relaxation's rows: the open slots from `from` on, each in its receiver's x.comp.
  void set_rows(PairRelaxation& x, std::size_t from) const {
    x.rows.resize(slots_.size() - from);  // reused: keeps the candidates' storage
    for (std::size_t j = from; j < slots_.size(); ++j) {
      PairRelaxation::Row& row = x.rows[j - from];
      row.comp = x.comp[static_cast<std::size_t>(slots_[j].receiver)];
      row.candidates.clear();
      for (const Candidate& c : slots_[j].candidates) row.candidates.push_back({c.provider, c.utility});
    }
  }

  // The same for this level-2 search (every receiver has one item), where the team-wide test
  // fails: T is now the least Q_r before the penalty of this choice vector (local utility and
  // the worst candidate), so only a coalition of s = ⌊T⌋ + 2 or more floors anyone, and each of
  // its solved members then pays at least min(T, s − 1)·λ. Every robot is bounded by its local
  // utility and its provider's service under the best assignment of providers to items (k per
  // provider; no pair charges), less λ per receiver; a coalition of s members takes a further
  // min(T, s − 1)·λ − λ from each of its solved members.
  bool level2_floor_ok();

  // Level 1, no solved slack (every robot that can be solved is): the pair relaxation with the
  // robots below `depth` at their best option; +infinity when it does not apply.
  double level1_pair_bound(int depth);

  // Level 2: the pair relaxation of the open items idx.. (+infinity when it does not apply).
  double level2_pair_bound(std::size_t idx);

  // Optimistic team quality sum for the current partial provider assignment: per robot, and for
  // the team with the coalition-penalty lower bound. Once every item is assigned, the per-robot
  // figure is the exact quality sum.
  struct Level2Bound {
    double per_robot = 0.0;
    double team = 0.0;  // ≤ per_robot
  };
  // With the capacity-aware part (Options::use_level2_capacity_bound), each open item counts
  // only the providers that can still take it (k receivers, the coalition cap) and the receiver's
  // coalition is at least as large as the smallest one such a provider would make with it;
  // -infinity when some open item has no such provider.
  Level2Bound level2_bound(std::size_t idx);

  bool reaches(RobotIdx from, RobotIdx to) {
    stack_.clear();
    seen_.assign(static_cast<std::size_t>(n_), 0);
    stack_.push_back(from);
    seen_[static_cast<std::size_t>(from)] = 1;
    while (!stack_.empty()) {
      const RobotIdx v = stack_.back();
      stack_.pop_back();
      if (v == to) return true;
      for (RobotIdx w : out_[static_cast<std::size_t>(v)])
        if (!seen_[static_cast<std::size_t>(w)]) {
          seen_[static_cast<std::size_t>(w)] = 1;
          stack_.push_back(w);
        }
    }
    return false;
  }

  int& edge(RobotIdx a, RobotIdx b) {
    return edges_[static_cast<std::size_t>(a) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(b)];
  }

  // The memo (Options::use_level2_memo). After the first `idx` slots are assigned, what the rest
  // of the search can add to the quality sum depends only on: which slots are open; for each
  // robot that still matters (it has an open slot, or is a provider of one that the relaxation's
  // reduced costs still allow and has capacity left) its receivers so far and which of those
  // robots share a coalition; and the size and solved count of each such coalition. Every other
  // robot only counts in those sizes: nothing can change it any more. Two nodes with the same
  // key admit the same completions, and each completion changes both quality sums by the same
  // amount (where no Q_r is floored, which pair_floor_ok guarantees for anything that beats the
  // incumbent). So when a node searched to the end had a sum `base` at least this node's, this
  // node holds nothing better than what that search found or cut. The key is two 64-bit hashes
  // (a false match of both: about 2^-128 per lookup pair).
  struct MemoEntry {
    std::uint64_t h1 = 0, h2 = 0;
    double base = 0.0;
    std::uint32_t used = 0;
  };
  static constexpr std::size_t kMemoMinEntries = std::size_t{1} << 12;
  static constexpr std::size_t kMemoMaxEntries = std::size_t{1} << 20;

  static std::uint64_t mix(std::uint64_t h, std::uint64_t v) {  // splitmix64 finaliser
    std::uint64_t z = h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2));
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  // Needs the relaxation of this node (rc_stack_[idx], and rc2_stack_[idx] when rc2_valid_).
  MemoEntry memo_key(std::size_t idx);

  MemoEntry& memo_slot(const MemoEntry& key) { return memo_[key.h1 & (memo_.size() - 1)]; }

  void memo_store(const MemoEntry& key);

  void level2(std::size_t idx);

  void level2_branch(std::size_t idx, const Slot& s, RobotIdx r, double top, const std::vector<int>& order);

  // The level-2 LP of this choice vector (one item per receiver): true when it is closed; a
  // better solution it finds becomes the incumbent.
  bool level2_lp();

  void leaf(double quality_sum);

  const Problem& p_;
  const ExactSearch::Options& opt_;
  ExactSearch::Summary& sum_;
  const int n_;
  const int k_;
  const double lambda_;
  const std::optional<int> cap_;
  const TeamBound bound_;
  Progress progress_;
  bool aborted_ = false;
  // Iterative widening (Options::level2_node_budget): soft_ is an abort of one level-2 search.
  std::int64_t l2_budget_ = 0;
  std::int64_t l2_start_ = 0;
  bool in_level2_ = false;
  bool soft_ = false;
  bool incomplete_ = false;
  bool have_pass_ = false;
  int pass_solved_ = -1;
  double pass_sum_ = 0.0;
  int open_solved_ = -1;
  double open_sum_ = 0.0;
  TerminationKind why_ = TerminationKind::kNone;

  core::TeamSolution best_;
  int best_solved_ = 0;
  double best_quality_ = 0.0;

  std::vector<RobotIdx> order_;
  std::vector<std::vector<Option>> options_;
  std::vector<int> suffix_solvable_;
  std::vector<double> suffix_ub_;
  std::vector<double> suffix_raw_;
  std::vector<int> partial_;  // choice_ with kUndecided for the robots below the current depth
  bool level1_penalty_ = false;
  double level1_floor_ = 0.0;
  std::vector<double> drop_;  // level2_bound scratch
  std::vector<int> need_;
  std::vector<int> choice_;
  std::vector<int> position_;

  // Level 2 state.
  std::vector<Slot> slots_;
  int solved_now_ = 0;
  std::vector<double> local_, cur_;
  std::vector<int> receives_;
  std::vector<int> edges_;
  std::vector<std::vector<RobotIdx>> out_;
  std::vector<int> receivers_;
  std::vector<int> touched_;
  std::vector<RobotIdx> assigned_;
  core::CoalitionTracker coalitions_;
  double penalty_lb_ = 0.0;  // λ · coalition_penalty_lower_bound for the current choice vector
  // The pair relaxation (bound.hpp): scratch, and when it is admissible.
  PairRelaxation relax_;
  bool pair_ok_ = false;
  std::vector<int> slot_of_;
  std::vector<char> slot_candidates_solved_;
  std::vector<int> comp_of_root_;
  std::vector<char> decided_;
  std::vector<std::vector<int>> recv_opts_;
  bool pair_floor_always_ = true;
  bool level2_floor_ok_ = false;  // level2_floor_ok() for the current level-2 search
  int pair_s0_ = 0;
  double pair_best_sum_ = 0.0;
  std::vector<double> pair_loss_prefix_;
  std::vector<std::vector<double>> rc_stack_;  // per level-2 depth: first_row_cost of its relaxation
  std::vector<std::vector<int>> order_stack_;  // per level-2 depth: candidates in the order tried
  std::vector<double> note_bound_stack_;       // per level-2 depth: its bound, for note_open
  bool rc_valid_ = false;
  double rc_value_ = 0.0;
  std::vector<std::vector<double>> rc2_stack_;  // the same for the flow (siblings per coalition)
  bool rc2_valid_ = false;
  double rc2_value_ = 0.0;
  std::vector<RobotIdx> stack_;
  std::vector<char> seen_;
  bool memo_on_ = false;
  std::vector<MemoEntry> memo_;
  std::uint64_t memo_choice_ = 0;  // hash of the choice vector of the current level-2 search
  std::size_t memo_stored_ = 0;
  std::int64_t memo_hits_ = 0;
  std::vector<int> memo_live_, memo_solved_, memo_label_;
  std::int64_t lp_closed_ = 0;
  // Choice vectors whose LP did not close, with the level-2 budget of that pass: a later pass
  // (8 times the budget) tries again with a pricing budget grown as much.
  std::map<std::vector<int>, std::int64_t> lp_failed_;
};

}  // namespace asymtre::centralized::exact_detail
