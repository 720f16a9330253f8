#include "asymtre/centralized/exact_solver.hpp"

namespace asymtre::centralized::exact_detail {

void Solver::prepare_pair_floor(double least) {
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

bool Solver::level2_floor_ok() {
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

double Solver::level1_pair_bound(int depth) {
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
    else
      for (int o : bound_.robots[i].options) consider(o);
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

double Solver::level2_pair_bound(std::size_t idx) {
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

Solver::Level2Bound Solver::level2_bound(std::size_t idx) {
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

}  // namespace asymtre::centralized::exact_detail
