// Spike for issue 13 (h13lp): the set-partitioning LP of ExactSearch's level 2 for one choice
// vector, by column generation on CLP. Columns are coalition trees rooted at a source (a robot
// that receives nothing); one row per robot, "in exactly one coalition". Pricing is an exact
// DFS per source (each tree enumerated once), so that at every iteration
//   UB = Σ_r π_r + Σ_sources max_{T rooted there} (v_T − Σ_{r∈T} π_r)
// is a valid bound on the level-2 optimum for any π (each source is in exactly one coalition).
// Not a product component: a measuring tool, not landed.
//
//   h13lp_probe N SEED [--seconds S] [--nodes B] [--cols M] [--full] [--ip]
// runs ExactSearch on seeded_random_team(N, SEED) (as in exact_benchmark.cpp) for S seconds (or
// B nodes), takes its best solution's choice vector and solves that vector's LP.
// --full: also enumerates every tree (small teams) and solves the complete LP and IP (checks).
// --ip: the IP over the generated columns (CBC), a price-and-branch incumbent.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <optional>
#include <queue>
#include <string>
#include <vector>

#include <CbcModel.hpp>
#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>
#include <OsiClpSolverInterface.hpp>

#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/coalition.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/validator.hpp"
#include "tests/core/fixtures.hpp"

namespace {

using namespace asymtre;
using core::RobotIdx;

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

core::Problem seeded_random_team(int n, std::uint64_t seed) {
  core::RandomTeamOptions r;
  r.n = n;
  r.seed = seed;
  r.cost_jitter = r.probability_jitter = 0.3;
  return core::Problem(core::random_team(core::testing::transport_simple(2), r));
}

// Level 2 of one choice vector, as exact.cpp level2_start builds it (one item per receiver).
struct Level2 {
  int n = 0, k = 0;
  double lambda = 0.0;
  std::optional<int> cap;
  std::vector<int> choice;
  std::vector<double> local;                               // 0 for failed robots
  std::vector<char> receiver;                              // has a slot
  std::vector<std::vector<std::pair<int, double>>> cand;   // per receiver: (provider, u)
  std::vector<std::vector<std::pair<int, double>>> kids;   // per provider: (receiver, u)
  std::vector<double> umax;                                // per receiver: best candidate u
  std::vector<int> sources;
};

// nullopt when some receiver has two items (not a tree) or an item without a provider.
std::optional<Level2> build_level2(const core::Problem& p, const std::vector<int>& choice) {
  Level2 l;
  l.n = p.size();
  l.k = p.scenario().parameters.max_to_help;
  l.lambda = p.scenario().parameters.coalition_penalty;
  l.cap = p.scenario().parameters.max_coalition_size;
  l.choice = choice;
  l.local.assign(l.n, 0.0);
  l.receiver.assign(l.n, 0);
  l.cand.assign(l.n, {});
  l.kids.assign(l.n, {});
  l.umax.assign(l.n, 0.0);
  for (RobotIdx r = 0; r < l.n; ++r) {
    const int c = choice[r];
    if (c < 0) continue;
    l.local[r] = p.local_utility(r, c);
    const auto& recv = p.potential(r)[c].receive;
    if (recv.size() > 1) return std::nullopt;
    if (recv.empty()) continue;
    l.receiver[r] = 1;
    double best = -1.0;
    if (l.k > 0)
      for (RobotIdx q = 0; q < l.n; ++q) {
        if (q == r) continue;
        if (const auto& sv = p.service(q, choice[q], recv[0])) {
          l.cand[r].push_back({q, sv->utility});
          l.kids[q].push_back({r, sv->utility});
          best = std::max(best, sv->utility);
        }
      }
    if (l.cand[r].empty()) return std::nullopt;
    l.umax[r] = best;
  }
  for (RobotIdx r = 0; r < l.n; ++r)
    if (!l.receiver[r]) l.sources.push_back(r);
  return l;
}

struct Column {
  std::vector<int> members;  // members[0] is the root
  std::vector<int> parent;   // parent of members[i] (-1 for the root)
  std::vector<double> util;  // utility of the edge into members[i]
  double value = 0.0;
};

double tree_value(const Level2& l, const Column& c) {
  const int s = static_cast<int>(c.members.size());
  double v = 0.0;
  for (std::size_t i = 0; i < c.members.size(); ++i) {
    const int r = c.members[i];
    if (l.choice[r] < 0) continue;
    v += core::penalized_quality(l.local[r] + c.util[i], s, l.lambda);
  }
  return v;
}

// Exact pricing by DFS from one source: the extension-list enumeration (an edge is taken or
// skipped for good, new edges appended), so each tree is visited once. Prune: for each final
// size S, the members' Q_r at S plus the best S − s non-members at their best provider.
class Pricer {
 public:
  Pricer(const Level2& l, int max_cols) : l_(l), max_cols_(max_cols) {
    smax_ = 1;
    for (int r = 0; r < l.n; ++r) smax_ += l.receiver[r] ? 1 : 0;
    if (l.cap) smax_ = std::min(smax_, *l.cap);
  }

  struct Result {
    std::vector<Column> cols;   // rc > eps, best first
    std::vector<double> best;   // per source: the max reduced cost (exact unless !complete)
    std::int64_t nodes = 0;
    bool complete = true;       // no source's DFS hit the node budget
  };

  // budget: DFS nodes per source (0: none; then the result is exact).
  Result price(const std::vector<double>& pi, double eps, std::int64_t budget = 0, int max_cols = 0) {
    const int keep = max_cols_;
    if (max_cols > 0) max_cols_ = max_cols;
    budget_ = budget;
    hit_ = false;
    pi_ = &pi;
    eps_ = eps;
    // Per final size S, receivers by their best possible reduced contribution, best first.
    sorted_.assign(smax_ + 1, {});
    for (int S = 2; S <= smax_; ++S) {
      auto& v = sorted_[S];
      for (int r = 0; r < l_.n; ++r)
        if (l_.receiver[r]) v.push_back({core::penalized_quality(l_.local[r] + l_.umax[r], S, l_.lambda) - pi[r], r});
      std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.first > b.first; });
    }
    Result res;
    in_.assign(l_.n, 0);
    deg_.assign(l_.n, 0);
    for (int src : l_.sources) {
      pool_ = {};
      members_.assign(1, src);
      parent_.assign(1, -1);
      util_.assign(1, 0.0);
      in_[src] = 1;
      ext_.clear();
      for (auto [r, u] : l_.kids[src]) ext_.push_back({src, r, u});
      best_ = -std::numeric_limits<double>::infinity();
      nodes_ = 0;
      dfs(0);
      in_[src] = 0;
      res.nodes += nodes_;
      res.best.push_back(best_);
      if (hit_) res.complete = false;
      hit_ = false;
      while (!pool_.empty()) {
        res.cols.push_back(pool_.top().second);
        pool_.pop();
      }
    }
    std::sort(res.cols.begin(), res.cols.end(), [&](const Column& a, const Column& b) { return rc(a) > rc(b); });
    max_cols_ = keep;
    return res;
  }

  double rc(const Column& c) const {
    double v = c.value;
    for (int r : c.members) v -= (*pi_)[r];
    return v;
  }

  // Every tree of every source (no pruning): for the checks on small teams.
  std::vector<Column> enumerate_all(int max_size = 0) {
    size_limit_ = max_size;
    budget_ = 0;
    std::vector<double> zero(l_.n, 0.0);
    all_ = true;
    std::vector<Column> out;
    collect_ = &out;
    in_.assign(l_.n, 0);
    deg_.assign(l_.n, 0);
    pi_ = &zero;
    for (int src : l_.sources) {
      members_.assign(1, src);
      parent_.assign(1, -1);
      util_.assign(1, 0.0);
      in_[src] = 1;
      ext_.clear();
      for (auto [r, u] : l_.kids[src]) ext_.push_back({src, r, u});
      dfs(0);
      in_[src] = 0;
    }
    all_ = false;
    collect_ = nullptr;
    size_limit_ = 0;
    return out;
  }

 private:
  struct Ext {
    int p, r;
    double u;
  };
  using Entry = std::pair<double, Column>;
  struct Cmp {
    bool operator()(const Entry& a, const Entry& b) const { return a.first > b.first; }  // min-heap
  };

  double threshold() const {
    double t = std::min(eps_, best_);
    if (static_cast<int>(pool_.size()) >= max_cols_) t = std::max(t, pool_.top().first);
    return t;
  }

  // Upper bound on the reduced cost of any strict extension of the current tree.
  double extension_bound() const {
    const int s = static_cast<int>(members_.size());
    double ub = -std::numeric_limits<double>::infinity();
    for (int S = s + 1; S <= smax_; ++S) {
      double v = 0.0;
      for (int i = 0; i < s; ++i) {
        const int r = members_[i];
        if (l_.choice[r] >= 0) v += core::penalized_quality(l_.local[r] + util_[i], S, l_.lambda);
        v -= (*pi_)[r];
      }
      int need = S - s;
      for (const auto& [w, r] : sorted_[S]) {
        if (need == 0) break;
        if (in_[r]) continue;
        v += w;
        --need;
      }
      if (need > 0) break;  // too few receivers left for this size or larger
      ub = std::max(ub, v);
    }
    return ub;
  }

  void visit() {
    ++nodes_;
    Column c{members_, parent_, util_, 0.0};
    c.value = tree_value(l_, c);
    if (all_) {
      collect_->push_back(std::move(c));
      return;
    }
    const double r = rc(c);
    best_ = std::max(best_, r);
    if (r > eps_) {
      if (static_cast<int>(pool_.size()) < max_cols_) pool_.push({r, std::move(c)});
      else if (r > pool_.top().first) {
        pool_.pop();
        pool_.push({r, std::move(c)});
      }
    }
  }

  void dfs(std::size_t pos) {
    visit();
    if (size_limit_ > 0 && static_cast<int>(members_.size()) >= size_limit_) return;
    if (budget_ > 0 && nodes_ >= budget_) {
      hit_ = true;
      return;
    }
    if (!all_ && !(extension_bound() > threshold())) return;
    if (l_.cap && static_cast<int>(members_.size()) >= *l_.cap) return;
    for (std::size_t i = pos; i < ext_.size(); ++i) {
      const Ext e = ext_[i];
      if (in_[e.r] || deg_[e.p] >= l_.k) continue;
      in_[e.r] = 1;
      ++deg_[e.p];
      members_.push_back(e.r);
      parent_.push_back(e.p);
      util_.push_back(e.u);
      const std::size_t old = ext_.size();
      for (auto [c, u] : l_.kids[e.r])
        if (!in_[c]) ext_.push_back({e.r, c, u});
      dfs(i + 1);
      ext_.resize(old);
      util_.pop_back();
      parent_.pop_back();
      members_.pop_back();
      --deg_[e.p];
      in_[e.r] = 0;
    }
  }

  const Level2& l_;
  int max_cols_;
  int smax_ = 1;
  const std::vector<double>* pi_ = nullptr;
  double eps_ = 0.0;
  std::vector<std::vector<std::pair<double, int>>> sorted_;
  std::vector<char> in_;
  std::vector<int> deg_;
  std::vector<int> members_, parent_;
  std::vector<double> util_;
  std::vector<Ext> ext_;
  std::priority_queue<Entry, std::vector<Entry>, Cmp> pool_;
  double best_ = 0.0;
  std::int64_t nodes_ = 0;
  bool all_ = false;
  std::vector<Column>* collect_ = nullptr;
  int size_limit_ = 0;
  std::int64_t budget_ = 0;
  bool hit_ = false;
};

// The set-partitioning LP/IP over a column list (maximise).
struct Master {
  explicit Master(int n) : n_(n) {
    lp_.setLogLevel(0);
    std::vector<double> lo(n, 1.0), hi(n, 1.0);
    lp_.resize(n, 0);
    for (int r = 0; r < n; ++r) lp_.setRowBounds(r, 1.0, 1.0);
    lp_.setOptimizationDirection(-1);
  }
  void add(const std::vector<Column>& cols) {
    std::vector<CoinBigIndex> start{0};
    std::vector<int> rows;
    std::vector<double> el, lo, hi, obj;
    for (const Column& c : cols) {
      for (int r : c.members) {
        rows.push_back(r);
        el.push_back(1.0);
      }
      start.push_back(static_cast<CoinBigIndex>(rows.size()));
      lo.push_back(0.0);
      hi.push_back(COIN_DBL_MAX);  // x ≤ 1 follows from the rows; a bound would take part of the duals
      obj.push_back(c.value);
      cols_.push_back(c);
    }
    lp_.addColumns(static_cast<int>(cols.size()), lo.data(), hi.data(), obj.data(), start.data(), rows.data(), el.data());
  }
  bool solve() {
    lp_.primal();
    return lp_.status() == 0;
  }
  double value() const { return lp_.objectiveValue(); }
  std::vector<double> duals() const {
    // CLP reports the duals of a maximisation with the sign of the minimisation of −obj.
    const double* d = lp_.dualRowSolution();
    std::vector<double> pi(d, d + n_);
    return pi;
  }
  // IP over the columns (CBC): value, or -inf.
  double ip(double seconds, std::vector<int>* chosen) {
    OsiClpSolverInterface osi(&lp_, false);
    for (int j = 0; j < lp_.numberColumns(); ++j) osi.setInteger(j);
    CbcModel m(osi);
    m.setLogLevel(0);
    m.setMaximumSeconds(seconds);
    m.branchAndBound();
    if (m.bestSolution() == nullptr) return -std::numeric_limits<double>::infinity();
    if (chosen) {
      chosen->clear();
      for (int j = 0; j < lp_.numberColumns(); ++j)
        if (m.bestSolution()[j] > 0.5) chosen->push_back(j);
    }
    return m.getObjValue() * 1.0;  // CbcModel reports in the model's sense (maximise)
  }
  int n_;
  ClpSimplex lp_;
  std::vector<Column> cols_;
};

// The incumbent's coalitions as columns (a feasible start), rooted at their sources.
std::vector<Column> incumbent_columns(const core::Problem& p, const Level2& l, const core::TeamSolution& best) {
  std::vector<int> parent(l.n, -1);
  std::vector<double> u(l.n, 0.0);
  for (int r = 0; r < l.n; ++r) {
    const auto& a = best.robots[r];
    if (!a || a->receive.empty()) continue;
    parent[r] = a->receive[0].from;
    for (auto [q, w] : l.cand[r])
      if (q == parent[r]) u[r] = w;
  }
  std::vector<std::vector<int>> kids(l.n);
  for (int r = 0; r < l.n; ++r)
    if (parent[r] >= 0) kids[parent[r]].push_back(r);
  std::vector<Column> out;
  for (int src : l.sources) {
    Column c;
    std::vector<int> stack{src};
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      c.members.push_back(v);
      c.parent.push_back(parent[v]);
      c.util.push_back(u[v]);
      for (int w : kids[v]) stack.push_back(w);
    }
    c.value = tree_value(l, c);
    out.push_back(std::move(c));
  }
  (void)p;
  return out;
}

// The team solution of a set of columns (one per coalition), checked by core::evaluate.
core::Evaluation evaluate_columns(const core::Problem& p, const Level2& l, const std::vector<const Column*>& cols) {
  std::vector<int> parent(l.n, core::kNoRobot);
  for (const Column* c : cols)
    for (std::size_t i = 0; i < c->members.size(); ++i) parent[c->members[i]] = c->parent[i];
  core::TeamSolution sol = core::TeamSolution::all_failed(l.n);
  for (int r = 0; r < l.n; ++r) {
    if (l.choice[r] < 0) continue;
    std::vector<RobotIdx> prov;
    if (l.receiver[r]) prov.push_back(parent[r]);
    sol.robots[r] = core::make_assignment(p, r, l.choice[r], prov);
  }
  return core::evaluate(p, sol);
}

int arg_int(int argc, char** argv, const char* name, int def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == name) return std::atoi(argv[i + 1]);
  return def;
}
double arg_double(int argc, char** argv, const char* name, double def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == name) return std::atof(argv[i + 1]);
  return def;
}
bool arg_flag(int argc, char** argv, const char* name) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == name) return true;
  return false;
}

}  // namespace

double lp_int_ = -std::numeric_limits<double>::infinity();  // the --ip value, for --close

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: h13lp_probe N SEED [--seconds S] [--nodes B] [--cols M] [--full] [--ip]\n");
    return 2;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const int n = std::atoi(argv[1]);
  const int seed = std::atoi(argv[2]);
  const double seconds = arg_double(argc, argv, "--seconds", 10.0);
  const int nodes = arg_int(argc, argv, "--nodes", 0);
  const int max_cols = arg_int(argc, argv, "--cols", 20);
  const double eps = 1e-9;
  const core::Problem p = seeded_random_team(n, static_cast<std::uint64_t>(seed));

  centralized::ExactSearch::Options eo;
  eo.use_level2_lp = !arg_flag(argc, argv, "--no-lp");
  eo.level2_lp_after = arg_int(argc, argv, "--lp-after", static_cast<int>(eo.level2_lp_after));
  eo.level2_node_budget = arg_int(argc, argv, "--l2budget", static_cast<int>(eo.level2_node_budget));
  eo.termination = nodes > 0 ? centralized::operation_budget(nodes) : centralized::wall_time(seconds);
  const double t_exact = cpu_seconds();
  const auto ex = centralized::ExactSearch::solve(p, eo);
  std::printf("n=%d seed=%d exact%s: %s incumbent %.6f (solved %d) bound %.6f nodes %lld cpu %.2f s wall %.2f s, %lld closed by the LP\n",
              n, seed, eo.use_level2_lp ? "+lp" : "", ex.status_name.c_str(), ex.evaluation.quality, ex.evaluation.solved,
              ex.bound_quality, static_cast<long long>(ex.nodes), cpu_seconds() - t_exact, ex.seconds,
              static_cast<long long>(ex.level2_lp_closed));
  if (arg_flag(argc, argv, "--exact-only")) return 0;

  std::vector<int> choice(n, -1);
  for (int r = 0; r < n; ++r)
    if (ex.best.robots[r]) choice[r] = core::find_potential(p, r, *ex.best.robots[r]);
  const auto l2 = build_level2(p, choice);
  if (!l2) {
    std::printf("choice vector not supported (a receiver with two items)\n");
    return 0;
  }
  const Level2& l = *l2;
  int receivers = 0;
  for (int r = 0; r < n; ++r) receivers += l.receiver[r];
  const double inc_sum = ex.evaluation.quality * n;
  std::printf("level 2: %d receivers, %zu sources, k=%d, lambda=%.3f, cap=%s\n", receivers, l.sources.size(), l.k,
              l.lambda, l.cap ? std::to_string(*l.cap).c_str() : "none");

  const double t0 = cpu_seconds();
  Master m(n);
  const std::vector<Column> start = incumbent_columns(p, l, ex.best);
  double start_sum = 0.0;
  for (const Column& c : start) start_sum += c.value;
  std::printf("incumbent columns: %zu, value sum %.9f (exact's %.9f)\n", start.size(), start_sum, inc_sum);
  m.add(start);
  Pricer pricer(l, max_cols);
  const int init_size = arg_int(argc, argv, "--init", 3);
  if (init_size > 1) {
    const std::vector<Column> small = pricer.enumerate_all(init_size);
    m.add(small);
    std::printf("initial columns: every tree of size <= %d: %zu\n", init_size, small.size());
  }
  const std::int64_t budget = arg_int(argc, argv, "--budget", 20000);
  bool exact_round = budget == 0;
  int it = 0;
  std::int64_t pricing_nodes = 0;
  double lp = 0.0, ub = std::numeric_limits<double>::infinity(), first_close = -1.0, last_lag = 0.0;
  for (;; ++it) {
    if (!m.solve()) {
      std::printf("LP status %d\n", m.lp_.status());
      return 1;
    }
    lp = m.value();
    const std::vector<double> pi = m.duals();
    // Sign check once: Σπ should equal the LP value.
    double sum_pi = 0.0;
    for (double v : pi) sum_pi += v;
    if (arg_flag(argc, argv, "--trace")) std::printf("  check: LP %.9f, sum of duals %.9f\n", lp, sum_pi);
    const auto res = pricer.price(pi, eps, exact_round ? 0 : budget);
    pricing_nodes += res.nodes;
    double lag = sum_pi;
    for (double b : res.best) lag += std::max(b, 0.0);  // the singleton keeps max ≥ its rc ≈ 0
    if (res.complete) ub = std::min(ub, lag), last_lag = lag;
    else lag = std::numeric_limits<double>::infinity();
    if (first_close < 0 && ub <= inc_sum + 1e-9 * n) first_close = cpu_seconds() - t0;
    if (arg_flag(argc, argv, "--trace"))
      std::printf("  it %d: LP %.6f UB %.6f cols %d new %zu pricing nodes %lld\n", it, lp / n, lag / n,
                  m.lp_.numberColumns(), res.cols.size(), static_cast<long long>(res.nodes));
    if (res.cols.empty()) {
      if (res.complete) break;
      exact_round = true;  // the budgeted DFS found nothing: prove it without a budget
      continue;
    }
    exact_round = budget == 0;
    m.add(res.cols);
  }
  const double t_cg = cpu_seconds() - t0;
  std::printf("LP %.9f mean (sum %.6f); incumbent %.9f; LP - incumbent = %.4f lambda (team sum); closed: %s\n",
              lp / n, lp, ex.evaluation.quality, (lp - inc_sum) / l.lambda, lp <= inc_sum + 1e-9 * n ? "yes" : "no");
  std::printf("column generation: %d iterations, %d columns, %lld pricing nodes, %.3f s CPU; UB<=incumbent first at %s\n",
              it + 1, m.lp_.numberColumns(), static_cast<long long>(pricing_nodes), t_cg,
              first_close >= 0 ? (std::to_string(first_close) + " s").c_str() : "never");
  if (arg_flag(argc, argv, "--ip")) {
    const double t1 = cpu_seconds();
    std::vector<int> chosen;
    const double ip = m.ip(60.0, &chosen);
    lp_int_ = ip;
    std::vector<const Column*> sel;
    for (int j : chosen) sel.push_back(&m.cols_[j]);
    const core::Evaluation ev = evaluate_columns(p, l, sel);
    std::printf("IP over the %d generated columns: %.9f mean (%.4f lambda below the LP), %.3f s CPU; vs incumbent %+.2e; "
                "core::evaluate: valid %d solved %d Q %.9f\n",
                m.lp_.numberColumns(), ip / n, (lp - ip) / l.lambda, cpu_seconds() - t1, ip / n - ex.evaluation.quality,
                ev.valid ? 1 : 0, ev.solved, ev.quality);
  }
  if (arg_flag(argc, argv, "--close")) {
    // Every tree that can be in a solution better than the incumbent has rc > inc − UB (the
    // others' rc are ≤ 0 up to the Lagrangian slack): enumerate those, and the IP over them is
    // the exact optimum of this choice vector (when it beats the incumbent).
    const double t1 = cpu_seconds();
    const double best_known = std::max(inc_sum, lp_int_);
    const double slack = best_known - last_lag - 1e-9;  // the UB of the duals priced below
    m.solve();
    const auto res = pricer.price(m.duals(), slack, 0, 1 << 30);
    Master e(n);
    e.add(start);
    e.add(res.cols);
    e.solve();
    std::vector<int> chosen;
    const double ip = e.ip(600.0, &chosen);
    std::vector<const Column*> sel;
    for (int j : chosen) sel.push_back(&e.cols_[j]);
    const core::Evaluation ev = evaluate_columns(p, l, sel);
    std::printf("close: trees with rc > %.6f: %zu (%lld DFS nodes); IP over them %.9f mean, %.3f s CPU; core::evaluate: valid %d Q %.9f;"
                " choice-vector optimum %s %.9f\n",
                slack, res.cols.size(), static_cast<long long>(res.nodes), ip / n, cpu_seconds() - t1, ev.valid ? 1 : 0,
                ev.quality, ip > inc_sum + 1e-9 ? "=" : "<=", std::max(ip, inc_sum) / n);
  }
  if (arg_flag(argc, argv, "--check-pricing")) {
    // The pricing's max per source against every tree, for random duals (tests the pruning).
    const std::vector<Column> all = pricer.enumerate_all();
    std::uint64_t x = 88172645463325252ull + static_cast<std::uint64_t>(seed);
    auto uni = [&] {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      return static_cast<double>(x >> 11) / 9007199254740992.0;
    };
    int bad = 0;
    double worst = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> pi(n);
      const double scale = 0.5 + 1.5 * uni();
      for (int r = 0; r < n; ++r) pi[r] = scale * uni() - 0.2;
      const auto res = pricer.price(pi, eps, 0, 1 + trial % 7);
      std::vector<double> truth(n, -std::numeric_limits<double>::infinity());
      for (const Column& c : all) truth[c.members[0]] = std::max(truth[c.members[0]], pricer.rc(c));
      for (std::size_t i = 0; i < l.sources.size(); ++i) {
        const double d = std::fabs(res.best[i] - truth[l.sources[i]]);
        worst = std::max(worst, d);
        if (d > 1e-9) ++bad;
      }
    }
    std::printf("check-pricing: %zu trees, 200 random duals x %zu sources: %d mismatches, max |diff| %.2e\n", all.size(),
                l.sources.size(), bad, worst);
  }
  if (arg_flag(argc, argv, "--full")) {
    const double t1 = cpu_seconds();
    const std::vector<Column> all = pricer.enumerate_all();
    Master f(n);
    f.add(all);
    f.solve();
    std::vector<int> chosen;
    const double ip = f.ip(60.0, &chosen);
    std::printf("full enumeration: %zu trees, LP %.9f, IP %.9f (incumbent %.9f), %.3f s CPU; CG LP - full LP = %.2e\n",
                all.size(), f.value() / n, ip / n, ex.evaluation.quality, cpu_seconds() - t1, (lp - f.value()) / n);
  }
  return 0;
}
