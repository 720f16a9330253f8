#include "asymtre/centralized/exact_solver.hpp"

namespace asymtre::centralized::exact_detail {

void Solver::level2_start() {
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
  std::stable_sort(slots_.begin(), slots_.end(), [](const Slot& a, const Slot& b) { return a.candidates.size() < b.candidates.size(); });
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
      (failed == lp_failed_.end() || failed->second < l2_budget_) && level2_lp()) {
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

Solver::MemoEntry Solver::memo_key(std::size_t idx) {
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
    std::uint64_t v =
        static_cast<std::uint64_t>(r) | live << 20 | static_cast<std::uint64_t>(receivers_[static_cast<std::size_t>(r)]) << 22;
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

void Solver::memo_store(const MemoEntry& key) {
  memo_slot(key) = key;
  // Grown (and emptied) as it fills, so that small searches stay cheap.
  if (++memo_stored_ > 4 * memo_.size() && memo_.size() < kMemoMaxEntries) {
    memo_.assign(memo_.size() * 4, MemoEntry{});
    memo_stored_ = 0;
  }
}

void Solver::level2(std::size_t idx) {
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
    if (seen.used && seen.h1 == key.h1 && seen.h2 == key.h2 && key.base <= seen.base + kMemoEps) {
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

void Solver::level2_branch(std::size_t idx, const Slot& s, RobotIdx r, double top, const std::vector<int>& order) {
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

bool Solver::level2_lp() {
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
  const double inc = solved_now_ == best_solved_ ? best_quality_ * n_ + kPruneEps * n_ : -std::numeric_limits<double>::infinity();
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

void Solver::leaf(double quality_sum) {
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

}  // namespace asymtre::centralized::exact_detail
