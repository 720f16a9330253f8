#include "asymtre/centralized/exact_solver.hpp"

namespace asymtre::centralized::exact_detail {

void Solver::run() {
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
      if (any.evaluation.valid &&
          (any.evaluation.solved > best_solved_ || (any.evaluation.solved == best_solved_ && any.evaluation.quality > best_quality_))) {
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
  std::stable_sort(order_.begin(), order_.end(), [&](RobotIdx a, RobotIdx b) { return p_.robot_class(a) < p_.robot_class(b); });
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
  if (aborted_ && have_pass_ && (pass_solved_ < open_solved_ || (pass_solved_ == open_solved_ && pass_sum_ < open_sum_))) {
    open_solved_ = pass_solved_;
    open_sum_ = pass_sum_;
  }
}

void Solver::level1(int depth, int solved, double ub_sum, double raw_sum, int receivers) {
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
        note_open(
            solved + (opts[static_cast<std::size_t>(j)].solution >= 0 ? 1 : 0) + suffix_solvable_[static_cast<std::size_t>(depth) + 1],
            std::min(quality_ub, ub_sum + opts[static_cast<std::size_t>(j)].ub + suffix_ub_[static_cast<std::size_t>(depth) + 1]));
  }
  choice_[static_cast<std::size_t>(r)] = -1;
  partial_[static_cast<std::size_t>(r)] = kUndecided;
}

}  // namespace asymtre::centralized::exact_detail
