#include "asymtre/centralized/exact.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "asymtre/centralized/bound.hpp"
#include "asymtre/centralized/level2_lp.hpp"
#include "asymtre/centralized/solver_exact.hpp"
#include "asymtre/core/coalition.hpp"

namespace asymtre::centralized {

using core::Problem;
using core::RobotIdx;

namespace {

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
  int position;  // index in the receiver's potential-solution receive list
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

  void run() {
    best_ = core::TeamSolution::all_failed(n_);
    if (opt_.seed_with_greedy) {
      Configuration c = configure(p_, heuristic_order(p_));
      best_ = std::move(c.solution);
      best_solved_ = c.solved;
      best_quality_ = c.quality;
      // Only on teams of mostly distinct robots: with few classes (copies) the proof closes at
      // once and 256 orderings cost more than it (copies, n = 100: 37.6 ms CPU instead of 2.6 ms).
      if (opt_.seed_orderings > 0 && 2 * p_.class_count() > n_) {
        AnytimeSearch::Options a;
        a.max_orderings = opt_.seed_orderings;
        // Capped in utility evaluations too, so that on large teams the seed stays a small part of
        // the budget (about 0.1 s).
        a.termination = opt_.termination || operation_budget(20'000'000);
        const AnytimeSearch::Summary any = AnytimeSearch::solve(p_, a);
        if (any.evaluation.valid && (any.evaluation.solved > best_solved_ ||
                                     (any.evaluation.solved == best_solved_ && any.evaluation.quality > best_quality_))) {
          best_ = any.best;
          best_solved_ = any.evaluation.solved;
          best_quality_ = any.evaluation.quality;
        }
      }
    }
    ++progress_.solutions;
    record_trace();

    // Level-1 order: grouped by class (symmetry), within a class by index.
    for (RobotIdx r = 0; r < n_; ++r) order_.push_back(r);
    std::stable_sort(order_.begin(), order_.end(),
                     [&](RobotIdx a, RobotIdx b) { return p_.robot_class(a) < p_.robot_class(b); });
    // Options per robot: best optimistic value first; failing last.
    options_.resize(static_cast<std::size_t>(n_));
    for (RobotIdx r = 0; r < n_; ++r) {
      const RobotBound& rb = bound_.robots[static_cast<std::size_t>(r)];
      std::vector<std::pair<double, int>> sorted;
      for (std::size_t i = 0; i < rb.options.size(); ++i) sorted.emplace_back(-rb.option_ub[i], rb.options[i]);
      std::sort(sorted.begin(), sorted.end());
      auto& o = options_[static_cast<std::size_t>(r)];
      for (const auto& [neg_ub, k] : sorted) {
        const auto at = std::find(rb.options.begin(), rb.options.end(), k) - rb.options.begin();
        o.push_back({k, -neg_ub, rb.option_raw[static_cast<std::size_t>(at)]});
      }
      o.push_back({-1, 0.0, 0.0});
    }
    suffix_solvable_.assign(static_cast<std::size_t>(n_) + 1, 0);
    suffix_ub_.assign(static_cast<std::size_t>(n_) + 1, 0.0);
    suffix_raw_.assign(static_cast<std::size_t>(n_) + 1, 0.0);
    for (int d = n_ - 1; d >= 0; --d) {
      const RobotBound& rb = bound_.robots[static_cast<std::size_t>(order_[static_cast<std::size_t>(d)])];
      suffix_solvable_[static_cast<std::size_t>(d)] = suffix_solvable_[static_cast<std::size_t>(d) + 1] + (rb.solvable() ? 1 : 0);
      suffix_ub_[static_cast<std::size_t>(d)] = suffix_ub_[static_cast<std::size_t>(d) + 1] + rb.best_ub;
      suffix_raw_[static_cast<std::size_t>(d)] = suffix_raw_[static_cast<std::size_t>(d) + 1] + rb.best_raw;
    }
    // The level-1 penalty bound: floored at the least Q_r before the penalty of any option.
    partial_.assign(static_cast<std::size_t>(n_), kUndecided);
    level1_penalty_ = lambda_ > 0.0 && opt_.use_level1_penalty_bound;
    double least = std::numeric_limits<double>::infinity();
    for (const RobotBound& rb : bound_.robots)
      for (double low : rb.option_low) least = std::min(least, low);
    level1_floor_ = lambda_ > 0.0 ? least / lambda_ : 0.0;
    prepare_pair_floor(least);
    // Each pass is a full traversal whose open notes bound what it did not close; the last
    // completed pass's bound stays valid when a later one is stopped.
    l2_budget_ = opt_.level2_node_budget;
    for (;;) {
      incomplete_ = false;
      open_solved_ = -1;
      open_sum_ = 0.0;
      level1(0, 0, 0.0, 0.0, 0);
      if (aborted_ || !incomplete_) break;
      if (!have_pass_ || open_solved_ < pass_solved_ || (open_solved_ == pass_solved_ && open_sum_ < pass_sum_)) {
        have_pass_ = true;
        pass_solved_ = open_solved_;
        pass_sum_ = open_sum_;
      }
      l2_budget_ = l2_budget_ > std::numeric_limits<std::int64_t>::max() / 8 ? 0 : l2_budget_ * 8;
    }
    if (aborted_ && have_pass_ &&
        (pass_solved_ < open_solved_ || (pass_solved_ == open_solved_ && pass_sum_ < open_sum_))) {
      open_solved_ = pass_solved_;
      open_sum_ = pass_sum_;
    }
  }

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

  void record_trace() {
    sum_.trace.push_back({progress_.iterations, progress_.elapsed_seconds(), best_quality_, best_solved_});
  }

  // raw_sum: the prefix's option bounds before the penalty; receivers: non-local prefix choices.
  void level1(int depth, int solved, double ub_sum, double raw_sum, int receivers) {
    const int solved_ub = solved + suffix_solvable_[static_cast<std::size_t>(depth)];
    double quality_ub = ub_sum + suffix_ub_[static_cast<std::size_t>(depth)];
    if (poll()) {
      note_open(solved_ub, quality_ub);
      return;
    }
    if (!improves(solved_ub, quality_ub)) return;
    // Receivers share coalitions with their sources: one matching + split DP (bound.hpp), only
    // when the receivers fixed so far changed (a local or failed choice leaves it as it was).
    if (level1_penalty_ && receivers > 0 && depth < n_) {
      // No solved slack left: every robot below that can be solved must be, so it pays.
      const bool must_solve = solved_ub == best_solved_;
      for (int d = depth; d < n_; ++d) {
        const RobotIdx q = order_[static_cast<std::size_t>(d)];
        partial_[static_cast<std::size_t>(q)] =
            must_solve && bound_.robots[static_cast<std::size_t>(q)].solvable() ? kUndecidedSolved : kUndecided;
      }
      const double lb = coalition_penalty_lower_bound(p_, partial_, level1_floor_);
      if (!(lb < std::numeric_limits<double>::infinity())) return;  // no valid completion
      quality_ub = std::min(quality_ub, raw_sum + suffix_raw_[static_cast<std::size_t>(depth)] - lambda_ * lb);
      if (!improves(solved_ub, quality_ub)) return;
    }
    if (depth == n_) {
      level2_start();
      return;
    }
    if (opt_.use_pair_bound && solved_ub == best_solved_) {
      quality_ub = std::min(quality_ub, level1_pair_bound(depth));
      if (!improves(solved_ub, quality_ub)) return;
    }
    const RobotIdx r = order_[static_cast<std::size_t>(depth)];
    int first = 0;
    if (opt_.use_symmetry && depth > 0) {
      const RobotIdx prev = order_[static_cast<std::size_t>(depth) - 1];
      if (p_.robot_class(prev) == p_.robot_class(r)) first = position_[static_cast<std::size_t>(prev)];
    }
    const auto& opts = options_[static_cast<std::size_t>(r)];
    for (int i = first; i < static_cast<int>(opts.size()) && !aborted_; ++i) {
      const Option& o = opts[static_cast<std::size_t>(i)];
      choice_[static_cast<std::size_t>(r)] = o.solution;
      partial_[static_cast<std::size_t>(r)] = o.solution;
      position_[static_cast<std::size_t>(r)] = i;
      const bool receives = o.solution >= 0 && !p_.potential(r)[static_cast<std::size_t>(o.solution)].local();
      level1(depth + 1, solved + (o.solution >= 0 ? 1 : 0), ub_sum + o.ub, raw_sum + o.raw, receivers + (receives ? 1 : 0));
      if (aborted_)  // the child noted its own open part; the untried siblings are open too
        for (int j = i + 1; j < static_cast<int>(opts.size()); ++j)
          note_open(solved + (opts[static_cast<std::size_t>(j)].solution >= 0 ? 1 : 0) +
                        suffix_solvable_[static_cast<std::size_t>(depth) + 1],
                    std::min(quality_ub, ub_sum + opts[static_cast<std::size_t>(j)].ub + suffix_ub_[static_cast<std::size_t>(depth) + 1]));
    }
    choice_[static_cast<std::size_t>(r)] = -1;
    partial_[static_cast<std::size_t>(r)] = kUndecided;
  }

  void level2_start() {
    slots_.clear();
    solved_now_ = 0;
    local_.assign(static_cast<std::size_t>(n_), 0.0);
    cur_.assign(static_cast<std::size_t>(n_), 0.0);
    receives_.assign(static_cast<std::size_t>(n_), 0);
    for (RobotIdx r = 0; r < n_; ++r) {
      const int c = choice_[static_cast<std::size_t>(r)];
      if (c < 0) continue;
      ++solved_now_;
      local_[static_cast<std::size_t>(r)] = p_.local_utility(r, c);
      cur_[static_cast<std::size_t>(r)] = local_[static_cast<std::size_t>(r)];
      const auto& recv = p_.potential(r)[static_cast<std::size_t>(c)].receive;
      receives_[static_cast<std::size_t>(r)] = recv.empty() ? 0 : 1;
      for (int pos = 0; pos < static_cast<int>(recv.size()); ++pos) {
        Slot s{r, pos, {}};
        if (k_ > 0)
          for (RobotIdx q = 0; q < n_; ++q) {
            if (q == r) continue;
            if (const auto& sv = p_.service(q, choice_[static_cast<std::size_t>(q)], recv[static_cast<std::size_t>(pos)]))
              s.candidates.push_back({q, sv->utility});
          }
        if (s.candidates.empty()) return;  // this choice vector cannot be completed
        std::stable_sort(s.candidates.begin(), s.candidates.end(),
                         [](const Candidate& a, const Candidate& b) { return a.utility > b.utility; });
        cur_[static_cast<std::size_t>(r)] += s.candidates.front().utility;
        slots_.push_back(std::move(s));
      }
    }
    // Most constrained items first (static order: the symmetry argument needs nothing more).
    std::stable_sort(slots_.begin(), slots_.end(), [](const Slot& a, const Slot& b) {
      return a.candidates.size() < b.candidates.size();
    });
    edges_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), 0);
    out_.assign(static_cast<std::size_t>(n_), {});
    receivers_.assign(static_cast<std::size_t>(n_), 0);
    touched_.assign(static_cast<std::size_t>(n_), 0);
    assigned_.assign(slots_.size(), core::kNoRobot);
    coalitions_.reset(n_);
    penalty_lb_ = 0.0;
    if (lambda_ > 0.0 && opt_.use_penalty_bound) {
      penalty_lb_ = lambda_ * coalition_penalty_lower_bound(p_, choice_, least_before_penalty() / lambda_);
      if (!(penalty_lb_ < std::numeric_limits<double>::infinity())) return;  // no valid completion
    }
    rc_stack_.resize(slots_.size() + 1);  // sized once: a deeper node must not move a shallower one's
    rc2_stack_.resize(slots_.size() + 1);
    order_stack_.resize(slots_.size() + 1);
    note_bound_stack_.resize(slots_.size() + 1);
    pair_ok_ = opt_.use_pair_bound && k_ > 0;
    slot_of_.assign(static_cast<std::size_t>(n_), -1);
    slot_candidates_solved_.assign(slots_.size(), 1);
    for (std::size_t j = 0; j < slots_.size() && pair_ok_; ++j) {
      const RobotIdx r = slots_[j].receiver;
      if (slot_of_[static_cast<std::size_t>(r)] >= 0) pair_ok_ = false;  // two items: not a tree
      slot_of_[static_cast<std::size_t>(r)] = static_cast<int>(j);
      for (const Candidate& c : slots_[j].candidates)
        if (choice_[static_cast<std::size_t>(c.provider)] < 0) slot_candidates_solved_[j] = 0;
    }
    level2_floor_ok_ = pair_ok_ && level2_floor_ok();
    memo_on_ = opt_.use_level2_memo && pair_ok_ && level2_floor_ok_;
    if (memo_on_) {
      if (memo_.empty()) memo_.resize(kMemoMinEntries);
      // Entries of other choice vectors stay: a later widening pass over this one skips what an
      // earlier pass searched to the end.
      memo_choice_ = 0x452821e638d01377ULL;
      for (RobotIdx r = 0; r < n_; ++r)
        memo_choice_ = mix(memo_choice_, static_cast<std::uint64_t>(choice_[static_cast<std::size_t>(r)] + 4));
    }
    l2_start_ = progress_.iterations;
    in_level2_ = true;
    const int saved_open_solved = open_solved_;
    const double saved_open_sum = open_sum_;
    level2(0);
    in_level2_ = false;
    // A choice vector whose LP did not close (pricing budget) is tried again only by a later pass.
    const auto failed = lp_failed_.find(choice_);
    if (soft_ && opt_.use_level2_lp && l2_budget_ >= opt_.level2_lp_after && pair_ok_ &&
        (failed == lp_failed_.end() || failed->second < l2_budget_) &&
        level2_lp()) {
      // Closed: the notes of the DFS's open subtrees are void.
      soft_ = false;
      aborted_ = false;
      open_solved_ = saved_open_solved;
      open_sum_ = saved_open_sum;
      ++lp_closed_;
    }
    if (soft_) {  // this choice vector is left open for the next pass
      soft_ = false;
      aborted_ = false;
      incomplete_ = true;
    }
  }

  // Q_r is floored at 0, so the pair charges hold only where no Q_r is floored: below T + 1 other
  // members, T the least Q_r before the penalty over λ. A coalition of s0 = ⌊T⌋ + 2 or more
  // makes each of its solved members lose at least best_ub − max(0, best_raw − λ(s0 − 1)); the
  // smallest such losses, summed, bound what any solution with such a coalition can reach.
  void prepare_pair_floor(double least) {
    pair_floor_always_ = true;
    if (!(lambda_ > 0.0)) return;
    const double t = least / lambda_;
    const int most = cap_ ? std::min(*cap_, n_) : n_;
    if (most - 1 <= t) return;
    pair_floor_always_ = false;
    pair_s0_ = static_cast<int>(std::floor(t)) + 2;
    std::vector<double> losses;
    pair_best_sum_ = 0.0;
    for (const RobotBound& rb : bound_.robots) {
      pair_best_sum_ += rb.best_ub;
      if (rb.solvable()) losses.push_back(rb.best_ub - std::max(0.0, rb.best_raw - lambda_ * (pair_s0_ - 1)));
    }
    std::sort(losses.begin(), losses.end());
    pair_loss_prefix_.assign(1, 0.0);
    for (double l : losses) pair_loss_prefix_.push_back(pair_loss_prefix_.back() + l);
  }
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
  bool level2_floor_ok() {
    if (!(lambda_ > 0.0) || pair_floor_ok(n_ - solved_now_)) return true;
    const std::size_t n = static_cast<std::size_t>(n_);
    const double least = least_before_penalty();
    double sum = 0.0;
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0) sum += local_[static_cast<std::size_t>(r)];
    const double t = least / lambda_;
    const int s0 = static_cast<int>(std::floor(t)) + 2;
    if (s0 > (cap_ ? std::min(*cap_, n_) : n_)) return true;  // no coalition that large
    const double each = std::min(least, lambda_ * (s0 - 1)) - lambda_;
    if (!(each > 0.0)) return false;
    PairRelaxation& x = relax_;
    x.lambda = 0.0;  // utilities and capacities only
    x.cap.reset();
    x.coalition_siblings = false;
    x.capacity.assign(n, k_);
    x.comp.resize(n);
    x.solved.resize(n);
    x.comps.assign(n, {});
    for (RobotIdx r = 0; r < n_; ++r) {
      x.comp[static_cast<std::size_t>(r)] = r;
      x.solved[static_cast<std::size_t>(r)] = choice_[static_cast<std::size_t>(r)] >= 0 ? 1 : 0;
    }
    set_rows(x, 0);
    const double assigned = pair_relaxation_bound(x);
    if (!std::isfinite(assigned)) return true;  // no completion at all
    const int members = std::max(0, s0 - (n_ - solved_now_));
    return !improves(solved_now_, sum + assigned - lambda_ * static_cast<double>(slots_.size()) - members * each);
  }

  // Level 1, no solved slack (every robot that can be solved is): the pair relaxation with the
  // robots below `depth` at their best option; +infinity when it does not apply.
  double level1_pair_bound(int depth) {
    constexpr double kSkip = std::numeric_limits<double>::infinity();
    const std::size_t n = static_cast<std::size_t>(n_);
    decided_.assign(n, 0);
    for (int d = 0; d < depth; ++d) decided_[static_cast<std::size_t>(order_[static_cast<std::size_t>(d)])] = 1;
    PairRelaxation& x = relax_;
    x.lambda = lambda_;
    x.cap = cap_;
    x.coalition_siblings = false;  // singletons: the same charge, and the assignment is faster
    x.capacity.assign(n, k_);
    x.comp.resize(n);
    x.solved.assign(n, 0);
    x.comps.assign(n, {});
    x.rows.clear();
    int failed = 0;
    double fixed = 0.0;
    recv_opts_.assign(n, {});
    for (RobotIdx r = 0; r < n_; ++r) {
      const std::size_t i = static_cast<std::size_t>(r);
      const RobotBound& rb = bound_.robots[i];
      x.comp[i] = r;
      if (decided_[i]) {
        const int c = choice_[i];
        x.solved[i] = c >= 0 ? 1 : 0;
        if (c < 0) {
          ++failed;
        } else if (p_.potential(r)[static_cast<std::size_t>(c)].local()) {
          fixed += p_.local_utility(r, c);
        } else {
          recv_opts_[i].push_back(c);
        }
      } else if (!rb.solvable()) {
        ++failed;
      } else {
        x.solved[i] = 1;
        if (p_.self_sufficient(r)) fixed += rb.best_raw;  // local options only
        else recv_opts_[i] = rb.options;
      }
      x.comps[i].solved = x.solved[i];
      for (int o : recv_opts_[i])
        if (p_.potential(r)[static_cast<std::size_t>(o)].receive.size() != 1) return kSkip;
    }
    if (!pair_floor_ok(failed)) return kSkip;
    // A provider's best service per item over what it may run.
    const auto service = [&](RobotIdx q, int item) {
      const std::size_t i = static_cast<std::size_t>(q);
      double best = -1.0;
      const auto consider = [&](int own) {
        if (const auto& sv = p_.service(q, own, item)) best = std::max(best, sv->utility);
      };
      if (decided_[i]) consider(choice_[i]);
      else if (!x.solved[i]) consider(-1);
      else for (int o : bound_.robots[i].options) consider(o);
      return best;
    };
    for (RobotIdx r = 0; r < n_; ++r) {
      const std::size_t i = static_cast<std::size_t>(r);
      if (recv_opts_[i].empty()) continue;
      PairRelaxation::Row row;
      row.comp = r;
      bool all_solved = true;
      for (RobotIdx q = 0; q < n_; ++q) {
        if (q == r) continue;
        double best = -1.0;
        for (int o : recv_opts_[i]) {
          const double sv = service(q, p_.potential(r)[static_cast<std::size_t>(o)].receive.front());
          if (sv >= 0.0) best = std::max(best, p_.local_utility(r, o) + sv);
        }
        if (best < 0.0) continue;
        row.candidates.push_back({q, best});
        if (!x.solved[static_cast<std::size_t>(q)]) all_solved = false;
      }
      if (row.candidates.empty()) return -std::numeric_limits<double>::infinity();
      x.comps[i].open = true;
      x.comps[i].root_candidates_solved = all_solved;
      x.rows.push_back(std::move(row));
    }
    return fixed + pair_relaxation_bound(x);
  }

  // Level 2: the pair relaxation of the open items idx.. (+infinity when it does not apply).
  double level2_pair_bound(std::size_t idx) {
    constexpr double kSkip = std::numeric_limits<double>::infinity();
    rc_valid_ = false;
    if (!pair_ok_ || idx >= slots_.size() || !level2_floor_ok_) return kSkip;
    const std::size_t n = static_cast<std::size_t>(n_);
    PairRelaxation& x = relax_;
    x.lambda = lambda_;
    x.cap = cap_;
    x.capacity.resize(n);
    x.comp.resize(n);
    x.solved.resize(n);
    x.comps.clear();
    comp_of_root_.assign(n, -1);
    double fixed = 0.0;
    for (RobotIdx r = 0; r < n_; ++r) {
      const std::size_t i = static_cast<std::size_t>(r);
      x.capacity[i] = std::max(0, k_ - receivers_[i]);
      x.solved[i] = choice_[i] >= 0 ? 1 : 0;
      const RobotIdx root = coalitions_.root(r);
      int& c = comp_of_root_[static_cast<std::size_t>(root)];
      if (c < 0) {
        c = static_cast<int>(x.comps.size());
        x.comps.push_back({coalitions_.root_size(root), 0, false, false});
      }
      x.comp[i] = c;
      if (x.solved[i]) {
        ++x.comps[static_cast<std::size_t>(c)].solved;
        fixed += cur_[i] - lambda_ * (coalitions_.root_size(root) - 1);
      }
    }
    for (std::size_t j = idx; j < slots_.size(); ++j) {
      const Slot& s = slots_[j];
      fixed -= s.candidates.front().utility;  // cur_ counts the top candidate of an open item
      PairRelaxation::Comp& c = x.comps[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(s.receiver)])];
      c.open = true;
      c.root_candidates_solved = slot_candidates_solved_[j] != 0;
    }
    set_rows(x, idx);
    // The assignment (siblings per provider) first: its reduced costs order and fix the branches.
    // Where it does not prune, the flow (siblings per coalition) is tighter; its own reduced
    // costs only remove branches, so the search visits a subset of the same tree.
    // The flow is skipped where the assignment's own optimum has no two rows under different
    // providers of one coalition: that optimum then costs the same in the flow, which can only be
    // lower through the ancestor floors (measured to matter little).
    x.coalition_siblings = false;
    bool shared = false;
    double value = fixed + pair_relaxation_bound(x, &rc_stack_[idx], &shared);
    rc_valid_ = std::isfinite(value);
    rc_value_ = value;
    rc2_valid_ = false;
    if (rc_valid_ && opt_.use_coalition_siblings && shared && improves(solved_now_, value)) {
      x.coalition_siblings = true;
      const double flow = fixed + pair_relaxation_bound(x, &rc2_stack_[idx]);
      rc2_valid_ = std::isfinite(flow);
      rc2_value_ = flow;
      value = std::min(value, flow);
    }
    return value;
  }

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
  Level2Bound level2_bound(std::size_t idx) {
    rc_valid_ = false;
    rc2_valid_ = false;
    const bool capacity = opt_.use_level2_capacity_bound && idx < slots_.size();
    if (capacity) {
      drop_.assign(static_cast<std::size_t>(n_), 0.0);
      need_.assign(static_cast<std::size_t>(n_), 0);
      for (std::size_t j = idx; j < slots_.size(); ++j) {
        const Slot& s = slots_[j];
        const RobotIdx r = s.receiver, rr = coalitions_.root(r);
        const int sr = coalitions_.root_size(rr);
        double best = -1.0;
        int least = std::numeric_limits<int>::max();
        for (const Candidate& c : s.candidates) {
          const RobotIdx q = c.provider;
          int merged = sr;
          if (edge(q, r) == 0) {
            if (receivers_[static_cast<std::size_t>(q)] >= k_) continue;
            const RobotIdx rq = coalitions_.root(q);
            if (rq != rr) {
              merged = sr + coalitions_.root_size(rq);
              if (cap_ && merged > *cap_) continue;
            }
          }
          if (best < 0.0) best = c.utility;  // candidates are sorted, best first
          least = std::min(least, merged);
          if (least == sr) break;
        }
        if (best < 0.0) {
          constexpr double kNone = -std::numeric_limits<double>::infinity();
          return {kNone, kNone};
        }
        drop_[static_cast<std::size_t>(r)] += s.candidates.front().utility - best;
        need_[static_cast<std::size_t>(r)] = std::max(need_[static_cast<std::size_t>(r)], least);
      }
    }
    double total = 0.0, unpenalized = 0.0;
    for (RobotIdx r = 0; r < n_; ++r) {
      if (choice_[static_cast<std::size_t>(r)] < 0) continue;
      int members = std::max(coalitions_.size(r), 1 + receives_[static_cast<std::size_t>(r)]);
      double base = cur_[static_cast<std::size_t>(r)];
      if (capacity) {
        members = std::max(members, need_[static_cast<std::size_t>(r)]);
        base -= drop_[static_cast<std::size_t>(r)];
      }
      total += core::penalized_quality(base, members, lambda_);
      unpenalized += base;
    }
    return {total, std::min({total, unpenalized - penalty_lb_, level2_pair_bound(idx)})};
  }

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
  MemoEntry memo_key(std::size_t idx) {
    const std::size_t n = static_cast<std::size_t>(n_);
    memo_live_.assign(n, 0);  // 2: has an open slot; 1: a usable provider of one
    for (std::size_t j = idx; j < slots_.size(); ++j) {
      memo_live_[static_cast<std::size_t>(slots_[j].receiver)] = 2;
      const double* row = rc_stack_[idx].data() + (j - idx) * n;
      const double* row2 = rc2_valid_ ? rc2_stack_[idx].data() + (j - idx) * n : nullptr;
      for (const Candidate& c : slots_[j].candidates) {
        const std::size_t q = static_cast<std::size_t>(c.provider);
        if (memo_live_[q] == 0 && receivers_[q] < k_ && improves(solved_now_, rc_value_ - row[q]) &&
            (!row2 || improves(solved_now_, rc2_value_ - row2[q])))
          memo_live_[q] = 1;
      }
    }
    MemoEntry key{mix(0x243f6a8885a308d3ULL, memo_choice_), mix(0x13198a2e03707344ULL, ~memo_choice_), 0.0, 1};
    memo_solved_.assign(n, 0);
    for (RobotIdx r = 0; r < n_; ++r)
      if (choice_[static_cast<std::size_t>(r)] >= 0) {
        ++memo_solved_[static_cast<std::size_t>(coalitions_.root(r))];
        key.base += cur_[static_cast<std::size_t>(r)] - lambda_ * (coalitions_.size(r) - 1);
      }
    memo_label_.assign(n, -1);
    std::uint64_t labels = 0;
    for (RobotIdx r = 0; r < n_; ++r) {
      const std::uint64_t live = static_cast<std::uint64_t>(memo_live_[static_cast<std::size_t>(r)]);
      if (live == 0) continue;
      const RobotIdx root = coalitions_.root(r);
      int& label = memo_label_[static_cast<std::size_t>(root)];
      std::uint64_t v = static_cast<std::uint64_t>(r) | live << 20 |
                        static_cast<std::uint64_t>(receivers_[static_cast<std::size_t>(r)]) << 22;
      if (label < 0) {  // a coalition's sizes go with its first robot that matters
        label = static_cast<int>(labels++);
        key.h1 = mix(key.h1, static_cast<std::uint64_t>(coalitions_.root_size(root)) |
                                 static_cast<std::uint64_t>(memo_solved_[static_cast<std::size_t>(root)]) << 32);
      }
      v |= static_cast<std::uint64_t>(label) << 40;
      key.h1 = mix(key.h1, v);
      key.h2 = mix(key.h2 ^ 0x5bd1e995ULL, v * 0x2545f4914f6cdd1dULL + key.h1);
    }
    return key;
  }

  MemoEntry& memo_slot(const MemoEntry& key) { return memo_[key.h1 & (memo_.size() - 1)]; }

  void memo_store(const MemoEntry& key) {
    memo_slot(key) = key;
    // Grown (and emptied) as it fills, so that small searches stay cheap.
    if (++memo_stored_ > 4 * memo_.size() && memo_.size() < kMemoMaxEntries) {
      memo_.assign(memo_.size() * 4, MemoEntry{});
      memo_stored_ = 0;
    }
  }

  void level2(std::size_t idx) {
    const bool stop = poll();
    const Level2Bound ub = level2_bound(idx);
    if (stop) {
      note_open(solved_now_, idx == slots_.size() ? ub.per_robot : ub.team);
      return;
    }
    if (idx == slots_.size()) {
      // Every open item is assigned: the per-robot figure is the exact quality sum.
      if (improves(solved_now_, ub.per_robot)) leaf(ub.per_robot);
      return;
    }
    // −infinity: some open item has no provider left (a relaxation found no completion).
    if (ub.team == -std::numeric_limits<double>::infinity() || !improves(solved_now_, ub.team)) return;
    note_bound_stack_[idx] = ub.team;
    MemoEntry key;
    const bool memo = memo_on_ && rc_valid_;
    if (memo) {
      key = memo_key(idx);
      const MemoEntry& seen = memo_slot(key);
      if (seen.used && seen.h1 == key.h1 && seen.h2 == key.h2 &&
          key.base <= seen.base + kMemoEps) {
        ++memo_hits_;
        return;
      }
    }
    // With the pair relaxation: the open item with the fewest providers whose reduced cost does
    // not close the gap is branched on (it is swapped to position idx, and back afterwards);
    // the others are skipped, the rest tried in the order of the relaxation (its choice first).
    const bool rc = rc_valid_;
    const double rc_value = rc_value_;
    const bool rc2 = rc && rc2_valid_;
    const double rc2_value = rc2_value_;
    std::size_t pick = idx;
    if (rc) {
      std::size_t fewest = std::numeric_limits<std::size_t>::max();
      for (std::size_t j = idx; j < slots_.size(); ++j) {
        std::size_t alive = 0;
        const double* row = rc_stack_[idx].data() + (j - idx) * static_cast<std::size_t>(n_);
        for (const Candidate& c : slots_[j].candidates)
          if (improves(solved_now_, rc_value - row[static_cast<std::size_t>(c.provider)])) ++alive;
        if (alive < fewest) {
          fewest = alive;
          pick = j;
        }
      }
      if (pick != idx) {
        std::swap(slots_[idx], slots_[pick]);
        std::swap(slot_candidates_solved_[idx], slot_candidates_solved_[pick]);
      }
    }
    const double* cost_row = rc ? rc_stack_[idx].data() + (pick - idx) * static_cast<std::size_t>(n_) : nullptr;
    const double* cost2_row = rc2 ? rc2_stack_[idx].data() + (pick - idx) * static_cast<std::size_t>(n_) : nullptr;
    const Slot& s = slots_[idx];
    const RobotIdx r = s.receiver;
    const double top = s.candidates.front().utility;
    std::vector<int>& order = order_stack_[idx];
    order.clear();
    for (int i = 0; i < static_cast<int>(s.candidates.size()); ++i) {
      const std::size_t q = static_cast<std::size_t>(s.candidates[static_cast<std::size_t>(i)].provider);
      if (rc && !improves(solved_now_, rc_value - cost_row[q])) continue;
      if (rc2 && !improves(solved_now_, rc2_value - cost2_row[q])) continue;
      order.push_back(i);
    }
    if (rc)
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return cost_row[static_cast<std::size_t>(s.candidates[static_cast<std::size_t>(a)].provider)] <
               cost_row[static_cast<std::size_t>(s.candidates[static_cast<std::size_t>(b)].provider)];
      });
    level2_branch(idx, s, r, top, order);
    if (pick != idx) {
      std::swap(slots_[idx], slots_[pick]);
      std::swap(slot_candidates_solved_[idx], slot_candidates_solved_[pick]);
    }
    if (memo && !aborted_) memo_store(key);  // an aborted subtree was not searched to the end
  }

  void level2_branch(std::size_t idx, const Slot& s, RobotIdx r, double top, const std::vector<int>& order) {
    const Level2Bound ub{0.0, note_bound_stack_[idx]};
    std::vector<std::pair<int, int>> tried;  // (class, choice) of untouched providers tried
    for (const int ci : order) {
      const Candidate& c = s.candidates[static_cast<std::size_t>(ci)];
      const RobotIdx q = c.provider;
      if (opt_.use_symmetry && touched_[static_cast<std::size_t>(q)] == 0) {
        const std::pair<int, int> key{p_.robot_class(q), choice_[static_cast<std::size_t>(q)]};
        if (std::find(tried.begin(), tried.end(), key) != tried.end()) continue;
        tried.push_back(key);
      }
      const bool fresh = edge(q, r) == 0;
      int absorbed = -1;
      if (fresh) {
        if (receivers_[static_cast<std::size_t>(q)] >= k_) continue;
        const RobotIdx rq = coalitions_.root(q), rr = coalitions_.root(r);
        if (rq == rr) {
          if (reaches(r, q)) continue;  // q -> r would close a cycle
        } else if (cap_ && coalitions_.root_size(rq) + coalitions_.root_size(rr) > *cap_) {
          continue;
        }
        ++receivers_[static_cast<std::size_t>(q)];
        out_[static_cast<std::size_t>(q)].push_back(r);
        absorbed = coalitions_.join(q, r);
      }
      ++edge(q, r);
      ++touched_[static_cast<std::size_t>(q)];
      ++touched_[static_cast<std::size_t>(r)];
      cur_[static_cast<std::size_t>(r)] -= top - c.utility;
      assigned_[idx] = q;

      level2(idx + 1);

      assigned_[idx] = core::kNoRobot;
      cur_[static_cast<std::size_t>(r)] += top - c.utility;
      --touched_[static_cast<std::size_t>(r)];
      --touched_[static_cast<std::size_t>(q)];
      --edge(q, r);
      if (fresh) {
        coalitions_.undo(absorbed);
        out_[static_cast<std::size_t>(q)].pop_back();
        --receivers_[static_cast<std::size_t>(q)];
      }
      if (aborted_) {
        note_open(solved_now_, ub.team);  // covers this node's untried providers
        return;
      }
    }
  }

  // The level-2 LP of this choice vector (one item per receiver): true when it is closed; a
  // better solution it finds becomes the incumbent.
  bool level2_lp() {
    Level2Trees t;
    t.n = n_;
    t.k = k_;
    t.lambda = lambda_;
    t.cap = cap_;
    t.solved.assign(static_cast<std::size_t>(n_), 0);
    t.local = local_;
    t.candidates.assign(static_cast<std::size_t>(n_), {});
    for (RobotIdx r = 0; r < n_; ++r) t.solved[static_cast<std::size_t>(r)] = choice_[static_cast<std::size_t>(r)] >= 0;
    for (const Slot& s : slots_)
      for (const Candidate& c : s.candidates) t.candidates[static_cast<std::size_t>(s.receiver)].push_back({c.provider, c.utility});
    const double inc = solved_now_ == best_solved_ ? best_quality_ * n_ + kPruneEps * n_
                                                   : -std::numeric_limits<double>::infinity();
    Level2LpOptions lo;
    lo.max_pricing_nodes *= std::max<std::int64_t>(1, l2_budget_ / std::max<std::int64_t>(1, opt_.level2_lp_after));
    lo.stop = [this] { return opt_.termination.check(progress_) != TerminationKind::kNone; };
    Level2LpResult res = solve_level2_lp(t, inc, lo);
    if (!res.closed && !res.has_best && !lo.stop()) {
      // Column generation stalled (its pricing cap): once more from every tree of up to 4
      // members, which held the LP's optimum where this was measured (paper/centralized.md).
      lo.initial_tree_size = 4;
      res = solve_level2_lp(t, inc, lo);
    }
    if (res.has_best && improves(solved_now_, res.best)) {
      for (std::size_t j = 0; j < slots_.size(); ++j) assigned_[j] = res.provider[static_cast<std::size_t>(slots_[j].receiver)];
      leaf(res.best);
    }
    if (!res.closed) lp_failed_[choice_] = l2_budget_;
    return res.closed;
  }

  void leaf(double quality_sum) {
    core::TeamSolution sol = core::TeamSolution::all_failed(n_);
    std::vector<std::vector<RobotIdx>> providers(static_cast<std::size_t>(n_));
    for (RobotIdx r = 0; r < n_; ++r) {
      const int c = choice_[static_cast<std::size_t>(r)];
      if (c >= 0) providers[static_cast<std::size_t>(r)].assign(p_.potential(r)[static_cast<std::size_t>(c)].receive.size(), core::kNoRobot);
    }
    for (std::size_t i = 0; i < slots_.size(); ++i)
      providers[static_cast<std::size_t>(slots_[i].receiver)][static_cast<std::size_t>(slots_[i].position)] = assigned_[i];
    for (RobotIdx r = 0; r < n_; ++r) {
      const int c = choice_[static_cast<std::size_t>(r)];
      if (c >= 0) sol.robots[static_cast<std::size_t>(r)] = core::make_assignment(p_, r, c, providers[static_cast<std::size_t>(r)]);
    }
    best_ = std::move(sol);
    best_solved_ = solved_now_;
    best_quality_ = n_ > 0 ? quality_sum / n_ : 0.0;
    ++progress_.solutions;
#ifndef NDEBUG
    const core::Evaluation ev = core::evaluate(p_, best_);
    assert(ev.valid && ev.solved == best_solved_ && std::fabs(ev.quality - best_quality_) < 1e-9);
#endif
    record_trace();
  }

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

}  // namespace

const char* to_string(ExactSearch::Status status) {
  switch (status) {
    case ExactSearch::Status::kProvenOptimal: return "proven_optimal";
    case ExactSearch::Status::kBudgetExhausted: return "budget_exhausted";
  }
  return "?";
}

std::string ExactSearch::Options::validate() const {
  if (seed_orderings < 0) return "seed_orderings: must be >= 0";
  return {};
}

ExactSearch::Summary ExactSearch::solve(const Problem& problem, const Options& options) {
  if (const std::string err = options.validate(); !err.empty())
    throw std::invalid_argument("ExactSearch::Options: " + err);
  Summary summary;
  Solver solver(problem, options, summary);
  solver.run();
  summary.best = solver.best();
  summary.evaluation = core::evaluate(problem, summary.best);
  summary.nodes = solver.progress().iterations;
  summary.memo_hits = solver.memo_hits();
  summary.level2_lp_closed = solver.lp_closed();
  summary.seconds = solver.progress().elapsed_seconds();
  if (solver.aborted()) {
    summary.status = Status::kBudgetExhausted;
    summary.termination = solver.why();
    // The best bound over the branches left unexplored, or the incumbent when none could beat it.
    summary.bound_solved = solver.best_solved();
    summary.bound_quality = solver.best_quality();
    if (solver.open_solved() > summary.bound_solved) {
      summary.bound_solved = solver.open_solved();
      summary.bound_quality = solver.open_quality();
    } else if (solver.open_solved() == summary.bound_solved) {
      summary.bound_quality = std::max(summary.bound_quality, solver.open_quality());
    }
    summary.message = std::string("stopped by ") + options.termination.description() +
                      "; bound is the best over the unexplored branches";
  } else {
    summary.status = Status::kProvenOptimal;
    summary.termination = TerminationKind::kExhausted;
    summary.bound_solved = summary.evaluation.solved;
    summary.bound_quality = summary.evaluation.quality;
    summary.message = "search tree closed";
  }
  summary.gap = certified_gap(summary.evaluation.solved, summary.evaluation.quality, summary.bound_solved,
                              summary.bound_quality);
  summary.status_name = to_string(summary.status);
  summary.termination_name = to_string(summary.termination);
  return summary;
}

}  // namespace asymtre::centralized
