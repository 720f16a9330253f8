#include "asymtre/centralized/level2_lp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>

#include <CbcModel.hpp>
#include <ClpSimplex.hpp>
#include <OsiClpSolverInterface.hpp>

#include "asymtre/core/coalition.hpp"

namespace asymtre::centralized {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kArtificial = -1e4;  // value of a receiver alone (not a coalition): phase 1

struct Tree {
  std::vector<int> members;  // members[0]: the source
  std::vector<int> parent;
  std::vector<double> util;  // utility of the edge into members[i]
  double value = 0.0;
};

double tree_value(const Level2Trees& l, const Tree& t) {
  const int s = static_cast<int>(t.members.size());
  double v = 0.0;
  for (std::size_t i = 0; i < t.members.size(); ++i) {
    const auto r = static_cast<std::size_t>(t.members[i]);
    if (l.solved[r]) v += core::penalized_quality(l.local[r] + t.util[i], s, l.lambda);
  }
  return v;
}

// The extension-list DFS from one source: an edge is taken or skipped for good and a new
// member's edges are appended, so each tree is visited once. Pruned when, for every final size
// S, the members' Q_r at S plus the best S − s non-members (at their best provider) cannot beat
// the threshold.
class Pricer {
 public:
  explicit Pricer(const Level2Trees& l, std::function<bool()> stop = {}) : l_(l), stop_(std::move(stop)) {
    kids_.assign(static_cast<std::size_t>(l.n), {});
    umax_.assign(static_cast<std::size_t>(l.n), 0.0);
    smax_ = 1;
    for (int r = 0; r < l.n; ++r) {
      const auto& c = l.candidates[static_cast<std::size_t>(r)];
      if (c.empty()) {
        sources_.push_back(r);
        continue;
      }
      receivers_.push_back(r);
      ++smax_;
      double best = -kInf;
      for (auto [q, u] : c) {
        kids_[static_cast<std::size_t>(q)].push_back({r, u});
        best = std::max(best, u);
      }
      umax_[static_cast<std::size_t>(r)] = best;
    }
    if (l.cap) smax_ = std::min(smax_, *l.cap);
  }

  const std::vector<int>& sources() const { return sources_; }
  const std::vector<int>& receivers() const { return receivers_; }

  struct Result {
    std::vector<Tree> trees;  // rc > floor
    double max_sum = 0.0;     // Σ_sources max(0, max rc): exact when complete
    std::int64_t nodes = 0;
    bool complete = true;
    bool overflow = false;  // more than `limit` trees
  };

  // Trees with rc > floor, at most per_source per source (the best) and limit in all; budget:
  // DFS nodes per source (0: none).
  // prune_at: subtrees that cannot beat it are not searched; max_sum then counts each source
  // as max(its best, prune_at).
  // total: DFS nodes over all sources of this call (the exact rounds' cap).
  Result price(const std::vector<double>& pi, double floor, int per_source, std::int64_t budget, std::int64_t limit,
               double prune_at = -kInf, std::int64_t total = std::numeric_limits<std::int64_t>::max()) {
    pi_ = &pi;
    total_ = total;
    spent_ = 0;
    prune_at_ = prune_at;
    floor_ = floor;
    per_source_ = per_source;
    budget_ = budget;
    sorted_.assign(static_cast<std::size_t>(smax_) + 1, {});
    for (int S = 2; S <= smax_; ++S) {
      auto& v = sorted_[static_cast<std::size_t>(S)];
      for (int r : receivers_) {
        const auto i = static_cast<std::size_t>(r);
        v.push_back({(l_.solved[i] ? core::penalized_quality(l_.local[i] + umax_[i], S, l_.lambda) : 0.0) - pi[i], r});
      }
      std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    }
    Result res;
    in_.assign(static_cast<std::size_t>(l_.n), 0);
    deg_.assign(static_cast<std::size_t>(l_.n), 0);
    for (int src : sources_) {
      pool_ = {};
      members_.assign(1, src);
      parent_.assign(1, -1);
      util_.assign(1, 0.0);
      in_[static_cast<std::size_t>(src)] = 1;
      ext_.clear();
      for (auto [r, u] : kids_[static_cast<std::size_t>(src)]) ext_.push_back({src, r, u});
      best_ = -kInf;
      nodes_ = 0;
      hit_ = false;
      dfs(0);
      in_[static_cast<std::size_t>(src)] = 0;
      res.nodes += nodes_;
      spent_ += nodes_;
      res.max_sum += std::max({best_, prune_at_, 0.0});
      if (hit_) res.complete = false;
      while (!pool_.empty()) {
        res.trees.push_back(pool_.top().second);
        pool_.pop();
      }
      if (static_cast<std::int64_t>(res.trees.size()) > limit) {
        res.overflow = true;
        return res;
      }
    }
    return res;
  }

  double rc(const Tree& t) const {
    double v = t.value;
    for (int r : t.members) v -= (*pi_)[static_cast<std::size_t>(r)];
    return v;
  }

  void set_size_limit(int s) { size_limit_ = s; }

 private:
  struct Ext {
    int p, r;
    double u;
  };
  using Entry = std::pair<double, Tree>;
  struct Cmp {
    bool operator()(const Entry& a, const Entry& b) const { return a.first > b.first; }
  };

  // Pruning threshold: the best rc of this source stays exact (max sum), and the pool keeps the
  // per_source best above floor.
  double threshold() const {
    double t = std::max(prune_at_, std::min(floor_, best_));
    if (static_cast<int>(pool_.size()) >= per_source_) t = std::max(t, pool_.top().first);
    return t;
  }

  double extension_bound() const {
    const int s = static_cast<int>(members_.size());
    double ub = -kInf;
    for (int S = s + 1; S <= smax_; ++S) {
      double v = 0.0;
      for (int i = 0; i < s; ++i) {
        const auto r = static_cast<std::size_t>(members_[static_cast<std::size_t>(i)]);
        if (l_.solved[r]) v += core::penalized_quality(l_.local[r] + util_[static_cast<std::size_t>(i)], S, l_.lambda);
        v -= (*pi_)[r];
      }
      int need = S - s;
      for (const auto& [w, r] : sorted_[static_cast<std::size_t>(S)]) {
        if (need == 0) break;
        if (in_[static_cast<std::size_t>(r)]) continue;
        v += w;
        --need;
      }
      if (need > 0) break;
      ub = std::max(ub, v);
    }
    return ub;
  }

  void visit() {
    ++nodes_;
    Tree t{members_, parent_, util_, 0.0};
    t.value = tree_value(l_, t);
    const double r = rc(t);
    best_ = std::max(best_, r);
    if (r > floor_) {
      if (static_cast<int>(pool_.size()) < per_source_) pool_.push({r, std::move(t)});
      else if (r > pool_.top().first) {
        pool_.pop();
        pool_.push({r, std::move(t)});
      }
    }
  }

  void dfs(std::size_t pos) {
    visit();
    if (size_limit_ > 0 && static_cast<int>(members_.size()) >= size_limit_) return;
    if (l_.cap && static_cast<int>(members_.size()) >= *l_.cap) return;
    if ((budget_ > 0 && nodes_ >= budget_) || spent_ + nodes_ >= total_ || (stop_ && (++polls_ & 1023) == 0 && stop_())) {
      hit_ = true;  // incomplete: the caller does not close anything on it
      return;
    }
    if (size_limit_ == 0 && !(extension_bound() > threshold())) return;
    for (std::size_t i = pos; i < ext_.size(); ++i) {
      const Ext e = ext_[i];
      if (in_[static_cast<std::size_t>(e.r)] || deg_[static_cast<std::size_t>(e.p)] >= l_.k) continue;
      in_[static_cast<std::size_t>(e.r)] = 1;
      ++deg_[static_cast<std::size_t>(e.p)];
      members_.push_back(e.r);
      parent_.push_back(e.p);
      util_.push_back(e.u);
      const std::size_t old = ext_.size();
      for (auto [c, u] : kids_[static_cast<std::size_t>(e.r)])
        if (!in_[static_cast<std::size_t>(c)]) ext_.push_back({e.r, c, u});
      dfs(i + 1);
      ext_.resize(old);
      util_.pop_back();
      parent_.pop_back();
      members_.pop_back();
      --deg_[static_cast<std::size_t>(e.p)];
      in_[static_cast<std::size_t>(e.r)] = 0;
    }
  }

  const Level2Trees& l_;
  std::vector<std::vector<std::pair<int, double>>> kids_;
  std::vector<double> umax_;
  std::vector<int> sources_, receivers_;
  int smax_ = 1;
  const std::vector<double>* pi_ = nullptr;
  double floor_ = 0.0;
  double prune_at_ = -kInf;
  int per_source_ = 1;
  std::int64_t budget_ = 0;
  std::function<bool()> stop_;
  std::int64_t total_ = 0, spent_ = 0;
  std::uint64_t polls_ = 0;
  int size_limit_ = 0;
  std::vector<std::vector<std::pair<double, int>>> sorted_;
  std::vector<char> in_;
  std::vector<int> deg_;
  std::vector<int> members_, parent_;
  std::vector<double> util_;
  std::vector<Ext> ext_;
  std::priority_queue<Entry, std::vector<Entry>, Cmp> pool_;
  double best_ = 0.0;
  std::int64_t nodes_ = 0;
  bool hit_ = false;
};

// max Σ v_T x_T, Σ_{T∋r} x_T = 1, x ≥ 0 (no upper bound on x: it would take part of the duals).
class Master {
 public:
  explicit Master(int n) : n_(n) {
    lp_.setLogLevel(0);
    lp_.resize(n, 0);
    for (int r = 0; r < n; ++r) lp_.setRowBounds(r, 1.0, 1.0);
    lp_.setOptimizationDirection(-1);
  }
  void add(const std::vector<Tree>& trees) {
    std::vector<CoinBigIndex> start{0};
    std::vector<int> rows;
    std::vector<double> el, lo, hi, obj;
    for (const Tree& t : trees) {
      for (int r : t.members) {
        rows.push_back(r);
        el.push_back(1.0);
      }
      start.push_back(static_cast<CoinBigIndex>(rows.size()));
      lo.push_back(0.0);
      hi.push_back(COIN_DBL_MAX);
      obj.push_back(t.value);
      trees_.push_back(t);
    }
    lp_.addColumns(static_cast<int>(trees.size()), lo.data(), hi.data(), obj.data(), start.data(), rows.data(), el.data());
  }
  bool solve() {
    lp_.primal();
    return lp_.status() == 0;
  }
  double value() const { return lp_.objectiveValue(); }
  std::vector<double> duals() const {
    const double* d = lp_.dualRowSolution();
    return {d, d + n_};
  }
  // The IP over the columns: (proven, value or -inf, chosen columns).
  struct Ip {
    bool proven = false;
    double value = -kInf;
    std::vector<int> chosen;
  };
  Ip ip(double seconds) {
    OsiClpSolverInterface osi(&lp_, false);
    for (int j = 0; j < lp_.numberColumns(); ++j) osi.setInteger(j);
    CbcModel m(osi);
    m.setLogLevel(0);
    m.setMaximumSeconds(seconds);
    m.branchAndBound();
    Ip out;
    out.proven = m.isProvenOptimal() || m.isProvenInfeasible();
    if (m.bestSolution() != nullptr) {
      double v = 0.0;
      for (int j = 0; j < lp_.numberColumns(); ++j)
        if (m.bestSolution()[j] > 0.5) {
          out.chosen.push_back(j);
          v += trees_[static_cast<std::size_t>(j)].value;
        }
      out.value = v;
    }
    return out;
  }
  const Tree& tree(int j) const { return trees_[static_cast<std::size_t>(j)]; }
  int size() const { return static_cast<int>(trees_.size()); }

 private:
  int n_;
  ClpSimplex lp_;
  std::vector<Tree> trees_;
};

// Every tree of at most `size` members, by the same DFS without pruning.
std::vector<Tree> small_trees(const Level2Trees& l, Pricer& pricer, int size) {
  std::vector<double> zero(static_cast<std::size_t>(l.n), 0.0);
  pricer.set_size_limit(size);
  Pricer::Result r = pricer.price(zero, -kInf, std::numeric_limits<int>::max(), 0, std::numeric_limits<std::int64_t>::max());
  pricer.set_size_limit(0);
  return std::move(r.trees);
}

}  // namespace

Level2LpResult solve_level2_lp(const Level2Trees& l, double incumbent_sum, const Level2LpOptions& o) {
  Level2LpResult out;
  out.provider.assign(static_cast<std::size_t>(l.n), core::kNoRobot);
  Pricer pricer(l, o.stop);
  Master m(l.n);
  const auto stopped = [&] { return o.stop && o.stop(); };
  std::vector<Tree> start = small_trees(l, pricer, std::max(1, o.initial_tree_size));
  for (int r : pricer.receivers()) start.push_back({{r}, {-1}, {0.0}, kArtificial});  // not a coalition
  m.add(start);
  // Column generation; the bound is the Lagrangian one of the last complete (exact) pricing.
  std::vector<double> pi;
  double upper = kInf, last_upper = kInf;
  bool exact = o.pricing_budget == 0;
  for (;; ++out.iterations) {
    if (stopped() || !m.solve()) return out;  // not closed
    out.lp = m.value();
    pi = m.duals();
    double sum_pi = 0.0;
    for (double v : pi) sum_pi += v;
    // An exact round need only show that no source's trees beat its share of the gap to the
    // incumbent: then UB ≤ incumbent, and the pruning is much stronger than at 0.
    const double share =
        incumbent_sum > -kInf ? std::max(1e-9, (incumbent_sum - sum_pi) / static_cast<double>(pricer.sources().size())) : 1e-9;
    const std::int64_t left = o.max_pricing_nodes - out.pricing_nodes;
    if (left <= 0) return out;  // not closed: the DFS goes on as before
    Pricer::Result res = pricer.price(pi, 1e-9, o.columns_per_source, exact ? left : std::min(left, o.pricing_budget),
                                      std::numeric_limits<std::int64_t>::max(), exact ? share : -kInf, left);
    out.pricing_nodes += res.nodes;
    if (exact && !res.complete) return out;
    if (res.complete) upper = std::min(upper, sum_pi + res.max_sum), last_upper = sum_pi + res.max_sum;
    if (res.trees.empty()) {
      if (res.complete) break;
      exact = true;
      continue;
    }
    exact = o.pricing_budget == 0;
    m.add(res.trees);
  }
  out.upper = upper;
  out.columns = m.size();
  const auto take = [&](const Master& master, const Master::Ip& ip) {
    for (int j : ip.chosen) {
      const Tree& t = master.tree(j);
      for (std::size_t i = 0; i < t.members.size(); ++i) out.provider[static_cast<std::size_t>(t.members[i])] = t.parent[i];
    }
    out.has_best = true;
    out.best = ip.value;
  };
  const auto beats = [&](double v) { return v > std::max(incumbent_sum, out.has_best ? out.best : -kInf) + 1e-9; };
  if (!beats(upper)) {
    out.closed = true;
    return out;
  }
  // 2. Price and branch: the IP over the columns so far (artificial ones are never chosen
  // by an IP with a feasible alternative; a solution using one is not a solution).
  if (stopped()) return out;
  {
    const Master::Ip ip = m.ip(o.ip_seconds);
    if (ip.value > kArtificial / 2 && beats(ip.value)) take(m, ip);
  }
  if (!beats(upper)) {
    out.closed = true;
    return out;
  }
  // 3. The trees that can be in a better solution, and the IP over them.
  const double target = std::max(incumbent_sum, out.has_best ? out.best : -kInf);
  if (!(target > -kInf)) return out;
  // (upper is that of the last duals: the loop ended on an exact round with share = 1e-9 < gap.)
  // (its own node budget: near the optimum these trees are few)
  Pricer::Result res = pricer.price(pi, target - last_upper - 1e-9, std::numeric_limits<int>::max(), o.max_pricing_nodes, o.max_enumerated,
                                    -kInf, o.max_pricing_nodes);
  out.pricing_nodes += res.nodes;
  out.enumerated = static_cast<std::int64_t>(res.trees.size());
  if (res.overflow || !res.complete) return out;
  if (stopped()) return out;
  Master e(l.n);
  e.add(res.trees);
  for (int r = 0; r < l.n; ++r) e.add({{{r}, {-1}, {0.0}, kArtificial - 1.0}});  // keeps the IP feasible
  const Master::Ip ip = e.ip(o.ip_seconds);
  if (!ip.proven) return out;
  if (ip.value > kArtificial / 2 && beats(ip.value)) take(e, ip);
  out.closed = true;
  return out;
}

}  // namespace asymtre::centralized
