#include "asymtre/centralized/solver_exact.hpp"

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/termination.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <CbcEventHandler.hpp>
#include <CbcModel.hpp>
#include <CbcSolver.hpp>
#include <ClpEventHandler.hpp>
#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>
#include <CoinPackedVector.hpp>
#include <OsiClpSolverInterface.hpp>

namespace asymtre::centralized {

using core::Problem;
using core::RobotIdx;

namespace {

constexpr double kInf = 1e30;

struct Column {
  double lo = 0.0, hi = 1.0;
  bool integer = false;
  double solved_weight = 0.0;   // phase 1 objective
  double quality_weight = 0.0;  // phase 2 objective
};

struct Row {
  std::vector<int> index;
  std::vector<double> value;
  double lo = -kInf, hi = kInf;
};

// One provider alternative of one received item: provider q while its own choice is in `group`.
struct Offer {
  RobotIdx provider = core::kNoRobot;
  std::vector<int> group;  // own choices (-1: failed) with this service utility
  double utility = 0.0;
  int column = -1;
};

struct Slot {
  RobotIdx receiver = core::kNoRobot;
  int option = -1;  // index in the receiver's allowed options
  int position = 0;
  std::vector<Offer> offers;
};

class Model {
 public:
  Model(const Problem& p, bool strong) : p_(p), n_(p.size()), strong_(strong) { build(); }

  std::vector<Column> cols;
  std::vector<Row> rows;
  int solved_row = -1;  // Σ solved_r ≥ S (phase 2)

  // Allowed options per robot: potential-solution indices.
  std::vector<std::vector<int>> options;
  std::vector<std::vector<int>> x;  // column of x[r][o]
  std::vector<Slot> slots;
  std::vector<std::vector<int>> edge, same, pay;  // e[q][r], s[a][b], t[r][q] (-1: none)
  std::vector<int> order_col, q_col, floor_col;   // u[r], Q_r, h_r (-1: none)

  // The full column vector of a valid team solution (a MIP start): what `read` would turn back
  // into it. Empty when the solution uses something the model left out.
  std::vector<double> columns_of(const core::TeamSolution& sol, const core::Evaluation& ev) const;

  core::TeamSolution read(const double* v) const {
    core::TeamSolution sol = core::TeamSolution::all_failed(n_);
    for (RobotIdx r = 0; r < n_; ++r) {
      const auto& xr = x[static_cast<std::size_t>(r)];
      for (std::size_t o = 0; o < xr.size(); ++o) {
        if (v[xr[o]] < 0.5) continue;
        const int sol_index = options[static_cast<std::size_t>(r)][o];
        std::vector<RobotIdx> providers(p_.potential(r)[static_cast<std::size_t>(sol_index)].receive.size(), core::kNoRobot);
        for (const Slot& s : slots)
          if (s.receiver == r && s.option == static_cast<int>(o))
            for (const Offer& f : s.offers)
              if (f.column >= 0 && v[f.column] > 0.5) providers[static_cast<std::size_t>(s.position)] = f.provider;
        sol.robots[static_cast<std::size_t>(r)] = core::make_assignment(p_, r, sol_index, providers);
        break;
      }
    }
    return sol;
  }

 private:
  int add_col(Column c) {
    cols.push_back(c);
    return static_cast<int>(cols.size()) - 1;
  }
  Row& add_row(double lo, double hi) {
    rows.push_back(Row{{}, {}, lo, hi});
    return rows.back();
  }
  static void term(Row& row, int col, double value) {
    row.index.push_back(col);
    row.value.push_back(value);
  }

  void build() {
    const auto& params = p_.scenario().parameters;
    const int k = params.max_to_help;
    const double lambda = params.coalition_penalty;
    const std::optional<int> cap = params.max_coalition_size;
    const std::size_t n = static_cast<std::size_t>(n_);

    options.resize(n);
    x.resize(n);
    std::vector<int> solved_terms;
    for (RobotIdx r = 0; r < n_; ++r) {
      const auto& sols = p_.potential(r);
      for (int o = 0; o < static_cast<int>(sols.size()); ++o)
        if (!p_.self_sufficient(r) || sols[static_cast<std::size_t>(o)].local()) options[static_cast<std::size_t>(r)].push_back(o);
      add_row(-kInf, 1.0);
      for (std::size_t o = 0; o < options[static_cast<std::size_t>(r)].size(); ++o) {
        Column c;
        c.integer = true;
        c.solved_weight = 1.0;
        const int col = add_col(c);
        x[static_cast<std::size_t>(r)].push_back(col);
        term(rows.back(), col, 1.0);
      }
    }

    // Received items and their offers.
    edge.assign(n, std::vector<int>(n, -1));
    std::vector<double> base_max(n, 0.0), base_min(n, std::numeric_limits<double>::infinity());
    for (RobotIdx r = 0; r < n_; ++r) {
      const auto& opts = options[static_cast<std::size_t>(r)];
      for (std::size_t o = 0; o < opts.size(); ++o) {
        const auto& recv = p_.potential(r)[static_cast<std::size_t>(opts[o])].receive;
        double hi = p_.local_utility(r, opts[o]), lo = hi;
        for (int pos = 0; pos < static_cast<int>(recv.size()); ++pos) {
          Slot s;
          s.receiver = r;
          s.option = static_cast<int>(o);
          s.position = pos;
          double best = -1.0, worst = std::numeric_limits<double>::infinity();
          for (RobotIdx q = 0; q < n_ && k > 0; ++q) {
            if (q == r) continue;
            std::map<double, std::vector<int>> by_utility;
            const auto consider = [&](int own) {
              if (const auto& sv = p_.service(q, own, recv[static_cast<std::size_t>(pos)])) by_utility[sv->utility].push_back(own);
            };
            consider(-1);
            for (int c : options[static_cast<std::size_t>(q)]) consider(c);
            for (auto& [u, group] : by_utility) {
              s.offers.push_back(Offer{q, group, u, -1});
              best = std::max(best, u);
              worst = std::min(worst, u);
            }
          }
          if (s.offers.empty()) {
            // Nobody can provide this item: the option is impossible.
            cols[static_cast<std::size_t>(x[static_cast<std::size_t>(r)][o])].hi = 0.0;
            hi = -1.0;
            break;
          }
          hi += best;
          lo += worst;
          slots.push_back(std::move(s));
        }
        if (hi >= 0.0) {
          base_max[static_cast<std::size_t>(r)] = std::max(base_max[static_cast<std::size_t>(r)], hi);
          base_min[static_cast<std::size_t>(r)] = std::min(base_min[static_cast<std::size_t>(r)], lo);
        }
      }
    }
    for (Slot& s : slots) {
      const int xro = x[static_cast<std::size_t>(s.receiver)][static_cast<std::size_t>(s.option)];
      if (cols[static_cast<std::size_t>(xro)].hi == 0.0) continue;  // impossible option: no offers needed
      Row& cover = add_row(0.0, 0.0);
      term(cover, xro, -1.0);
      const std::size_t cover_index = rows.size() - 1;
      for (Offer& f : s.offers) {
        Column c;
        c.integer = true;
        f.column = add_col(c);
        term(rows[cover_index], f.column, 1.0);
        // The provider's own choice is in the group.
        const auto& qopts = options[static_cast<std::size_t>(f.provider)];
        const bool with_failed = std::find(f.group.begin(), f.group.end(), -1) != f.group.end();
        if (with_failed) {
          Row& link = add_row(-kInf, 1.0);
          term(link, f.column, 1.0);
          for (std::size_t o = 0; o < qopts.size(); ++o)
            if (std::find(f.group.begin(), f.group.end(), qopts[o]) == f.group.end())
              term(rows.back(), x[static_cast<std::size_t>(f.provider)][o], 1.0);
          if (rows.back().index.size() == 1) rows.pop_back();  // every choice serves
        } else {
          Row& link = add_row(-kInf, 0.0);
          term(link, f.column, 1.0);
          for (std::size_t o = 0; o < qopts.size(); ++o)
            if (std::find(f.group.begin(), f.group.end(), qopts[o]) != f.group.end())
              term(rows.back(), x[static_cast<std::size_t>(f.provider)][o], -1.0);
        }
        // The helps edge.
        int& e = edge[static_cast<std::size_t>(f.provider)][static_cast<std::size_t>(s.receiver)];
        if (e < 0) {
          Column ec;
          e = add_col(ec);
        }
        Row& uses = add_row(-kInf, 0.0);
        term(uses, f.column, 1.0);
        term(rows.back(), e, -1.0);
      }
    }

    // q helps r in at most one way: r runs one option, and one slot of it (the first where q
    // offers) takes one of q's groups. So those y sum to at most e[q][r]; the rows y ≤ e alone
    // let the relaxation spread r over options to use a fraction of q's k.
    if (strong_) {
      std::map<std::pair<RobotIdx, RobotIdx>, std::vector<int>> ways;  // (q, r) -> y columns
      std::map<std::tuple<RobotIdx, RobotIdx, int>, int> first;        // (q, r, option) -> position
      for (const Slot& sl : slots)
        for (const Offer& f : sl.offers) {
          if (f.column < 0) continue;
          const auto key = std::tuple{f.provider, sl.receiver, sl.option};
          const auto [it, fresh] = first.emplace(key, sl.position);
          if (fresh || it->second == sl.position) ways[{f.provider, sl.receiver}].push_back(f.column);
        }
      for (const auto& [qr, ys] : ways) {
        if (ys.size() < 2) continue;
        Row& row = add_row(-kInf, 0.0);
        for (int y : ys) term(row, y, 1.0);
        term(row, edge[static_cast<std::size_t>(qr.first)][static_cast<std::size_t>(qr.second)], -1.0);
      }
    }

    // k distinct receivers per provider.
    for (RobotIdx q = 0; q < n_; ++q) {
      Row& row = add_row(-kInf, static_cast<double>(k));
      for (RobotIdx r = 0; r < n_; ++r)
        if (const int e = edge[static_cast<std::size_t>(q)][static_cast<std::size_t>(r)]; e >= 0) term(row, e, 1.0);
      if (row.index.size() <= static_cast<std::size_t>(k)) rows.pop_back();
    }
    // Acyclicity (MTZ).
    std::vector<int>& u = order_col;
    u.assign(n, -1);
    const auto order = [&](RobotIdx r) {
      if (u[static_cast<std::size_t>(r)] < 0) {
        Column c;
        c.hi = n_ - 1;
        u[static_cast<std::size_t>(r)] = add_col(c);
      }
      return u[static_cast<std::size_t>(r)];
    };
    std::vector<char> provides(n, 0), receives(n, 0);
    for (RobotIdx q = 0; q < n_; ++q)
      for (RobotIdx r = 0; r < n_; ++r)
        if (edge[static_cast<std::size_t>(q)][static_cast<std::size_t>(r)] >= 0)
          provides[static_cast<std::size_t>(q)] = receives[static_cast<std::size_t>(r)] = 1;
    for (RobotIdx q = 0; q < n_; ++q)
      for (RobotIdx r = 0; r < n_; ++r) {
        const int e = edge[static_cast<std::size_t>(q)][static_cast<std::size_t>(r)];
        // An edge lies on a cycle only when its provider receives and its receiver provides.
        if (e < 0 || !receives[static_cast<std::size_t>(q)] || !provides[static_cast<std::size_t>(r)]) continue;
        Row& row = add_row(1.0 - n_, kInf);  // u_r − u_q − n·e ≥ 1 − n
        term(row, order(r), 1.0);
        term(rows.back(), order(q), -1.0);
        term(rows.back(), e, -static_cast<double>(n_));
      }

    // No 2-cycles: MTZ with a fractional e is void (at n = 15 the relaxation had two robots help
    // each other at 0.67 each).
    if (strong_)
      for (RobotIdx q = 0; q < n_; ++q)
        for (RobotIdx r = q + 1; r < n_; ++r) {
          const int qr = edge[static_cast<std::size_t>(q)][static_cast<std::size_t>(r)],
                    rq = edge[static_cast<std::size_t>(r)][static_cast<std::size_t>(q)];
          if (qr < 0 || rq < 0) continue;
          Row& row = add_row(-kInf, 1.0);
          term(row, qr, 1.0);
          term(row, rq, 1.0);
        }

    // Coalitions.
    const bool need_coalitions = lambda > 0.0 || cap.has_value();
    same.assign(n, std::vector<int>(n, -1));
    pay.assign(n, std::vector<int>(n, -1));
    q_col.assign(n, -1);
    floor_col.assign(n, -1);
    if (need_coalitions) {
      for (RobotIdx a = 0; a < n_; ++a)
        for (RobotIdx b = a + 1; b < n_; ++b) {
          Column c;
          same[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] = same[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)] =
              add_col(c);
        }
      for (RobotIdx a = 0; a < n_; ++a)
        for (RobotIdx b = 0; b < n_; ++b)
          if (const int e = edge[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)]; e >= 0) {
            Row& row = add_row(-kInf, 0.0);
            term(row, e, 1.0);
            term(rows.back(), same[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)], -1.0);
          }
      for (RobotIdx a = 0; a < n_; ++a)
        for (RobotIdx b = a + 1; b < n_; ++b)
          for (RobotIdx c = b + 1; c < n_; ++c) {
            const int ab = same[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
            const int bc = same[static_cast<std::size_t>(b)][static_cast<std::size_t>(c)];
            const int ac = same[static_cast<std::size_t>(a)][static_cast<std::size_t>(c)];
            for (const auto& [p1, p2, closing] : {std::tuple{ab, bc, ac}, std::tuple{ab, ac, bc}, std::tuple{ac, bc, ab}}) {
              Row& row = add_row(-kInf, 1.0);
              term(row, p1, 1.0);
              term(rows.back(), p2, 1.0);
              term(rows.back(), closing, -1.0);
            }
          }
      if (cap) {
        for (RobotIdx a = 0; a < n_; ++a) {
          Row& row = add_row(-kInf, static_cast<double>(*cap - 1));
          for (RobotIdx b = 0; b < n_; ++b)
            if (b != a) term(row, same[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)], 1.0);
        }
      }
      // Valid inequalities for the relaxation (exact on integer points anyway): every neighbour of a
      // (a provider or a receiver of a) shares a's coalition, so among d neighbours at least
      // C(d, 2) pairs do, and C(d, 2) ≥ j·d − j(j+1)/2 for every integer j. The LP otherwise charges
      // no pair of siblings or of a provider and a grandchild.
      if (strong_) {
        int most_items = 0;
        for (const Slot& sl : slots) most_items = std::max(most_items, sl.position + 1);
        for (RobotIdx a = 0; a < n_; ++a) {
          std::vector<RobotIdx> near;
          for (RobotIdx b = 0; b < n_; ++b)
            if (edge[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] >= 0 ||
                edge[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)] >= 0)
              near.push_back(b);
          const int most_degree = std::min(static_cast<int>(near.size()), k + most_items);
          for (int j = 1; j < most_degree; ++j) {
            Row& row = add_row(-0.5 * j * (j + 1), kInf);  // Σ s_bc − j·Σ e ≥ −j(j+1)/2
            for (std::size_t i = 0; i < near.size(); ++i) {
              const auto b = static_cast<std::size_t>(near[i]);
              for (std::size_t l = i + 1; l < near.size(); ++l) term(row, same[b][static_cast<std::size_t>(near[l])], 1.0);
              if (const int e = edge[static_cast<std::size_t>(a)][b]; e >= 0) term(row, e, -j);
              if (const int e = edge[b][static_cast<std::size_t>(a)]; e >= 0) term(row, e, -j);
            }
          }
        }
      }
    }

    // Q_r.
    for (RobotIdx r = 0; r < n_; ++r) {
      const auto& xr = x[static_cast<std::size_t>(r)];
      if (xr.empty()) continue;
      Column qc;
      qc.lo = 0.0;
      qc.hi = base_max[static_cast<std::size_t>(r)];
      qc.quality_weight = 1.0;
      const int q = add_col(qc);
      q_col[static_cast<std::size_t>(r)] = q;
      Row& value = add_row(-kInf, 0.0);  // Q_r − U_r + λΣt − λ(n−1)h ≤ 0
      const std::size_t value_row = rows.size() - 1;
      term(value, q, 1.0);
      for (std::size_t o = 0; o < xr.size(); ++o)
        term(rows[value_row], xr[o], -p_.local_utility(r, options[static_cast<std::size_t>(r)][o]));
      for (const Slot& s : slots)
        if (s.receiver == r)
          for (const Offer& f : s.offers)
            if (f.column >= 0 && f.utility != 0.0) term(rows[value_row], f.column, -f.utility);
      if (lambda > 0.0) {
        for (RobotIdx o = 0; o < n_; ++o) {
          if (o == r) continue;
          Column tc;
          const int t = add_col(tc);
          pay[static_cast<std::size_t>(r)][static_cast<std::size_t>(o)] = t;
          term(rows[value_row], t, lambda);
          Row& link = add_row(-1.0, kInf);  // t − s − solved_r ≥ −1
          term(link, t, 1.0);
          term(rows.back(), same[static_cast<std::size_t>(r)][static_cast<std::size_t>(o)], -1.0);
          for (int xc : xr) term(rows.back(), xc, -1.0);
        }
        const int most = cap ? std::min(*cap, n_) : n_;
        if (lambda * (most - 1) > base_min[static_cast<std::size_t>(r)] + 1e-12) {
          Column hc;
          hc.integer = true;
          const int h = add_col(hc);
          floor_col[static_cast<std::size_t>(r)] = h;
          // Where the floor bites, Q_r = 0 ≤ U_r − λ·pairs + M·h needs M ≥ λ·pairs − U_r, at most
          // λ(most − 1) − the least U_r of a solved r (λ(n − 1) before: at n = 30 a fractional h
          // of 0.05 bought 0.07 of Q in the relaxation).
          const double big_m = strong_ ? lambda * (most - 1) - base_min[static_cast<std::size_t>(r)] : lambda * (n_ - 1);
          term(rows[value_row], h, -big_m);
          Row& off = add_row(-kInf, base_max[static_cast<std::size_t>(r)]);  // Q_r + U_max·h ≤ U_max
          term(off, q, 1.0);
          term(rows.back(), h, base_max[static_cast<std::size_t>(r)]);
          // And it bites only with more than U_r/λ ≥ least U_r/λ paid partners (t, not s: with s
          // the first LP at n = 40 did not finish in 10 s; with t it takes about 5 s, same bound
          // at n = 30 and 50).
          const double partners = std::floor(base_min[static_cast<std::size_t>(r)] / lambda);
          if (strong_ && partners >= 1.0) {
            Row& many = add_row(0.0, kInf);  // Σ_b t_rb − T·h ≥ 0
            const std::size_t mi = rows.size() - 1;
            for (RobotIdx b = 0; b < n_; ++b)
              if (const int t = pay[static_cast<std::size_t>(r)][static_cast<std::size_t>(b)]; t >= 0) term(rows[mi], t, 1.0);
            term(rows[mi], h, -partners);
            (void)many;
          }
        }
      }
    }

    Row& total = add_row(-kInf, kInf);
    for (RobotIdx r = 0; r < n_; ++r)
      for (int xc : x[static_cast<std::size_t>(r)]) term(total, xc, 1.0);
    solved_row = static_cast<int>(rows.size()) - 1;
  }

  const Problem& p_;
  const int n_;
  const bool strong_;  // the valid inequalities (Options::strong_rows)
};

std::vector<double> Model::columns_of(const core::TeamSolution& sol, const core::Evaluation& ev) const {
  const std::size_t n = static_cast<std::size_t>(n_);
  std::vector<double> v(cols.size(), 0.0);
  std::vector<int> choice(n, -1);  // index in options[r], -1 failed
  for (RobotIdx r = 0; r < n_; ++r) {
    const auto& a = sol.robots[static_cast<std::size_t>(r)];
    if (!a) continue;
    const int ps = core::find_potential(p_, r, *a);
    const auto& opts = options[static_cast<std::size_t>(r)];
    const auto it = std::find(opts.begin(), opts.end(), ps);
    if (ps < 0 || it == opts.end()) return {};
    choice[static_cast<std::size_t>(r)] = static_cast<int>(it - opts.begin());
    v[static_cast<std::size_t>(x[static_cast<std::size_t>(r)][static_cast<std::size_t>(choice[static_cast<std::size_t>(r)])])] = 1.0;
  }
  const auto own = [&](RobotIdx q) {
    const int c = choice[static_cast<std::size_t>(q)];
    return c < 0 ? -1 : options[static_cast<std::size_t>(q)][static_cast<std::size_t>(c)];
  };
  std::vector<std::vector<RobotIdx>> children(n);
  std::vector<double> raw(n, 0.0);  // U_r: local plus service utilities
  for (RobotIdx r = 0; r < n_; ++r)
    if (const int c = choice[static_cast<std::size_t>(r)]; c >= 0)
      raw[static_cast<std::size_t>(r)] = p_.local_utility(r, options[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]);
  for (const Slot& s : slots) {
    if (choice[static_cast<std::size_t>(s.receiver)] != s.option) continue;
    const RobotIdx from = sol.robots[static_cast<std::size_t>(s.receiver)]->receive[static_cast<std::size_t>(s.position)].from;
    bool found = false;
    for (const Offer& f : s.offers)
      if (f.provider == from && f.column >= 0 && std::find(f.group.begin(), f.group.end(), own(from)) != f.group.end()) {
        v[static_cast<std::size_t>(f.column)] = 1.0;
        raw[static_cast<std::size_t>(s.receiver)] += f.utility;
        v[static_cast<std::size_t>(edge[static_cast<std::size_t>(from)][static_cast<std::size_t>(s.receiver)])] = 1.0;
        children[static_cast<std::size_t>(from)].push_back(s.receiver);
        found = true;
      }
    if (!found) return {};
  }
  // MTZ order: depth in the (acyclic) helps graph.
  std::vector<int> depth(n, 0);
  for (std::size_t pass = 0; pass < n; ++pass)
    for (std::size_t q = 0; q < n; ++q)
      for (RobotIdx r : children[q]) depth[static_cast<std::size_t>(r)] = std::max(depth[static_cast<std::size_t>(r)], depth[q] + 1);
  for (std::size_t r = 0; r < n; ++r)
    if (order_col[r] >= 0) v[static_cast<std::size_t>(order_col[r])] = depth[r];
  const double lambda = p_.scenario().parameters.coalition_penalty;
  for (std::size_t a = 0; a < n; ++a) {
    int mates = 0;
    for (std::size_t b = 0; b < n; ++b) {
      if (a == b || ev.coalition[a] != ev.coalition[b]) continue;
      ++mates;
      if (same[a][b] >= 0) v[static_cast<std::size_t>(same[a][b])] = 1.0;
      if (pay[a][b] >= 0 && choice[a] >= 0) v[static_cast<std::size_t>(pay[a][b])] = 1.0;
    }
    if (q_col[a] >= 0) v[static_cast<std::size_t>(q_col[a])] = ev.robot_quality[a];
    // The floor bites when U_r − λ·partners < 0.
    if (floor_col[a] >= 0 && choice[a] >= 0 && raw[a] - lambda * mates < 0.0) v[static_cast<std::size_t>(floor_col[a])] = 1.0;
  }
  return v;
}

struct PhaseResult {
  bool ran = false;
  bool proven = false;
  bool has_solution = false;
  bool stopped_hard = false;  // the deadline stopped an LP: CBC's own end bound is not trusted
  std::vector<double> solution;
  double objective = 0.0;  // maximised
  double bound = kInf;     // maximised; kInf when nothing is known (also when the phase did not run)
  std::int64_t nodes = 0;
};

// The wall-clock deadline of one phase, shared by the LP and the MIP event handlers (their clones
// share it through the pointer). CBC checks its own time limit only between steps; its root
// (the root LP, preprocessing, cut passes, heuristics' sub-MIPs) ran 7 s past a 10 s budget at
// n = 40. So every simplex iteration anywhere in CBC checks this deadline, and every CBC event.
struct Deadline {
  std::chrono::steady_clock::time_point start, at;
  bool fired = false;         // an LP was stopped: bounds from then on are not trusted
  bool disarmed = false;      // branch and bound is over: postprocessing's LP must run to its end
  double safe_bound = -kInf;  // best lower bound (CBC minimises) CBC reported before `fired`
  bool passed() const { return std::chrono::steady_clock::now() >= at; }
  void note(double lower) {
    if (!fired && lower < kInf / 2) safe_bound = std::max(safe_bound, lower);
  }
};

// CbcMain1's step callback is a plain function: the deadline of the phase running in this thread.
thread_local Deadline* tl_deadline = nullptr;

// After CbcMain1's first LP solve (1), preprocessing (2) and before branch and bound (3): the LP
// bound is noted, and past the deadline CBC stops there. Preprocessing checks no clock and its
// work is not all simplex iterations: it took more than 3x the first LP at n = 50 (2 s past a
// 10 s deadline). So with less than 4x the time the first LP took left, CBC stops after it.
int on_step(CbcModel* model, int where) {
  Deadline* d = tl_deadline;
  if (d == nullptr) return 0;
  if (where == 1 && model != nullptr && model->solver()->isProvenOptimal()) d->note(model->solver()->getObjValue());
  // Postprocessing maps CBC's solution back to our columns with one LP (integers fixed); stopped,
  // it loses the solution.
  if (where >= 4) d->disarmed = true;
  const auto now = std::chrono::steady_clock::now();
  // (CbcMain1 ignores this callback's answer after its first LP, so the deadline moves instead.)
  if (where == 1 && d->at - now < 4 * (now - d->start)) d->at = now;
  return where <= 3 && d->passed() ? 1 : 0;
}

class LpDeadline final : public ClpEventHandler {
 public:
  explicit LpDeadline(Deadline* d) : d_(d) {}
  int event(Event which) override {
    if (which != endOfIteration || d_->disarmed || !d_->passed()) return -1;
    d_->fired = true;
    return 0;  // ClpModel status 5: stopped by event
  }
  ClpEventHandler* clone() const override { return new LpDeadline(*this); }

 private:
  Deadline* d_;
};

class MipDeadline final : public CbcEventHandler {
 public:
  explicit MipDeadline(Deadline* d) : d_(d) {}
  CbcAction event(CbcEvent) override {
    // Before the deadline stopped an LP, every LP ran to its end, so CBC's best possible value
    // (from the root LP on) is a bound.
    if (model_ != nullptr) d_->note(model_->getBestPossibleObjValue());
    return d_->passed() ? stop : noAction;
  }
  CbcEventHandler* clone() const override { return new MipDeadline(*this); }

 private:
  Deadline* d_;
};

// Solves max Σ weight·x; CBC minimises, so the objective is negated. `start`: a full column
// vector of a feasible solution (CBC's MIP start), or empty.
PhaseResult run_phase(OsiClpSolverInterface& base, const std::vector<double>& weight, double seconds, const std::vector<double>& start) {
  if (seconds < 0.005) return {};  // not even CBC's set-up fits
  const auto now = std::chrono::steady_clock::now();
  Deadline deadline{now, now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds))};
  OsiClpSolverInterface solver(base);
  std::vector<double> obj(weight.size());
  for (std::size_t i = 0; i < weight.size(); ++i) obj[i] = -weight[i];
  solver.setObjective(obj.data());
  solver.messageHandler()->setLogLevel(0);
  const LpDeadline lp_stop(&deadline);
  solver.getModelPtr()->passInEventHandler(&lp_stop);
  CbcModel model(solver);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  const MipDeadline mip_stop(&deadline);
  model.passInEventHandler(&mip_stop);
  std::vector<std::pair<std::string, double>> mip_start;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (solver.isInteger(static_cast<int>(i))) mip_start.emplace_back(solver.getColName(static_cast<int>(i)), start[i]);
  // CBC matches a MIP start by column name; the generated names (no names set: setting them
  // made CglPreProcess::postProcess crash in CBC 2.10.8) are what getColName returns.
  if (!mip_start.empty()) model.setMIPStart(mip_start);
  CbcSolverUsefulData data;
  CbcMain0(model, data);
  data.noPrinting_ = true;
  const std::string sec = std::to_string(std::max(seconds, 0.01));
  // The feasibility pump is off (its LP solves could overrun the budget by most of it). At most
  // 20 root cut passes: small models took 100, which doubled the CPU and changed no gap
  // (paper/MEASUREMENTS.md "Figures behind code decisions").
  const char* argv[] = {"asymtre",   "-logLevel", "0",  "-slogLevel",    "0",     "-timeMode",         "elapsed", "-seconds",
                        sec.c_str(), "-ratioGap", "0",  "-allowableGap", "1e-10", "-integerTolerance", "1e-9",    "-feas",
                        "off",       "-passCuts", "20", "-solve",        "-quit"};
  tl_deadline = &deadline;
  CbcMain1(static_cast<int>(sizeof(argv) / sizeof(argv[0])), argv, model, on_step, data);
  tl_deadline = nullptr;
  PhaseResult out;
  out.ran = true;
  out.nodes = model.getNodeCount();
  out.stopped_hard = deadline.fired;
  out.proven = !deadline.fired && model.isProvenOptimal() && !model.isProvenInfeasible();
  if (model.bestSolution() != nullptr) {
    out.has_solution = true;
    out.solution.assign(model.bestSolution(), model.bestSolution() + model.getNumCols());
    out.objective = -model.getObjValue();
  }
  // Stopped inside an LP: only a bound CBC reported before that counts (none: nothing known).
  if (!deadline.fired) deadline.note(model.getBestPossibleObjValue());
  out.bound = deadline.safe_bound > -kInf / 2 ? -deadline.safe_bound : kInf;
  if (out.proven && out.has_solution) out.bound = out.objective;
  return out;
}

}  // namespace

const char* to_string(MipExact::Status status) {
  switch (status) {
    case MipExact::Status::kProvenOptimal:
      return "proven_optimal";
    case MipExact::Status::kBudgetExhausted:
      return "budget_exhausted";
  }
  return "?";
}

std::optional<double> certified_gap(int solved, double quality, int bound_solved, double bound_quality) {
  if (bound_solved > solved) return std::nullopt;
  if (bound_quality <= 0.0) return 0.0;
  return std::max(0.0, (bound_quality - quality) / bound_quality);
}

std::string MipExact::Options::validate() const {
  if (!(max_seconds > 0.0) || !std::isfinite(max_seconds)) return "max_seconds: must be > 0 and finite";
  if (start_orderings < 1) return "start_orderings: must be >= 1";
  return {};
}

MipExact::Summary MipExact::solve(const Problem& problem, const Options& options) {
  if (const std::string err = options.validate(); !err.empty()) throw std::invalid_argument("MipExact::Options: " + err);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int n = problem.size();
  Summary out;
  out.best = core::TeamSolution::all_failed(n);
  Model m(problem, options.strong_rows);
  if (m.cols.empty()) {  // no robot has a potential solution: all failed is the only team solution
    out.evaluation = core::evaluate(problem, out.best);
    out.status = Status::kProvenOptimal;
    out.status_name = to_string(out.status);
    out.message = "no robot has a potential solution";
    out.gap = 0.0;
    out.seconds = elapsed();
    return out;
  }

  // Columns and rows into Osi (row-ordered matrix), built in one go: appending row by row
  // reallocates, which at n = 40 alone took more than the budget.
  std::vector<double> row_lo, row_hi, element;
  std::vector<int> index, length;
  std::vector<CoinBigIndex> begin;
  for (const Row& r : m.rows) {
    begin.push_back(static_cast<CoinBigIndex>(element.size()));
    length.push_back(static_cast<int>(r.index.size()));
    index.insert(index.end(), r.index.begin(), r.index.end());
    element.insert(element.end(), r.value.begin(), r.value.end());
    row_lo.push_back(r.lo);
    row_hi.push_back(r.hi);
  }
  const CoinPackedMatrix matrix(false, static_cast<int>(m.cols.size()), static_cast<int>(m.rows.size()),
                                static_cast<CoinBigIndex>(element.size()), element.data(), index.data(), begin.data(), length.data());
  std::vector<double> col_lo, col_hi, zero(m.cols.size(), 0.0), w1, w2;
  for (const Column& c : m.cols) {
    col_lo.push_back(c.lo);
    col_hi.push_back(c.hi);
    w1.push_back(c.solved_weight);
    w2.push_back(c.quality_weight);
  }
  OsiClpSolverInterface base;
  base.messageHandler()->setLogLevel(0);
  base.loadProblem(matrix, col_lo.data(), col_hi.data(), zero.data(), row_lo.data(), row_hi.data());
  for (std::size_t i = 0; i < m.cols.size(); ++i)
    if (m.cols[i].integer) base.setInteger(static_cast<int>(i));
  out.columns = base.getNumCols();
  out.rows = base.getNumRows();

  // An incumbent before CBC, from the anytime search (the greedy of the heuristic ordering, then
  // up to 256 class orderings, capped at 5 % of the budget): CBC's MIP start, and the answer when
  // CBC finds nothing better in time. When it solves every robot the model allows, phase 1 is
  // proven without CBC.
  AnytimeSearch::Options ao;
  ao.max_orderings = options.start_orderings;
  ao.termination = wall_time(0.05 * options.max_seconds) || operation_budget(20'000'000);
  const AnytimeSearch::Summary any = AnytimeSearch::solve(problem, ao);
  core::TeamSolution greedy = any.best;
  core::Evaluation ge = any.evaluation;
  int solved_ub = 0;  // robots with an option the model allows
  for (RobotIdx r = 0; r < n; ++r)
    for (int c : m.x[static_cast<std::size_t>(r)])
      if (m.cols[static_cast<std::size_t>(c)].hi > 0.0) {
        ++solved_ub;
        break;
      }
  std::vector<double> mip_start = ge.valid && options.use_start ? m.columns_of(greedy, ge) : std::vector<double>{};
  // CBC drops an infeasible start without a word: check it here, so a model/start mismatch shows.
  if (!mip_start.empty()) {
    bool fits = true;
    for (std::size_t c = 0; c < m.cols.size() && fits; ++c)
      fits = mip_start[c] >= m.cols[c].lo - 1e-9 && mip_start[c] <= m.cols[c].hi + 1e-9;
    for (const Row& r : m.rows) {
      if (!fits) break;
      double a = 0.0;
      for (std::size_t i = 0; i < r.index.size(); ++i) a += r.value[i] * mip_start[static_cast<std::size_t>(r.index[i])];
      fits = a >= r.lo - 1e-7 && a <= r.hi + 1e-7;
    }
    if (fits) out.start_quality = ge.quality;
    else mip_start.clear();
  }

  // What CBC may use of the time left: after its deadline it still unwinds (stopped LPs, copies of
  // the model, postprocessing) for a time that grows with the model, so that is kept back in
  // proportion to the model's rows.
  const double unwind = 0.01 + 2e-6 * static_cast<double>(m.rows.size());
  const auto cbc_seconds = [&] {
    const double left = options.max_seconds - elapsed();
    return left - std::min(unwind, 0.25 * left);
  };

  // Phase 1: most robots solved.
  PhaseResult p1;
  int solved_target = 0;
  bool proven = false;
  if (ge.valid && ge.solved >= solved_ub) {
    solved_target = ge.solved;
    out.bound_solved = ge.solved;
    proven = true;
  } else {
    p1 = run_phase(base, w1, cbc_seconds(), mip_start);
    out.nodes += p1.nodes;
    if (p1.has_solution) solved_target = static_cast<int>(std::lround(p1.objective));
    if (ge.valid) solved_target = std::max(solved_target, ge.solved);
    out.bound_solved = p1.bound >= n ? n : std::max(solved_target, static_cast<int>(std::floor(p1.bound + 1e-6)));
    out.bound_solved = std::min({out.bound_solved, n, solved_ub});
    proven = p1.proven || out.bound_solved == solved_target;
  }

  PhaseResult p2;
  if (p1.has_solution || proven || ge.valid) {
    base.setRowLower(m.solved_row, solved_target);
    const double left = cbc_seconds();
    // The start is a phase-2 start only when it solves the target.
    const bool start_fits = ge.valid && ge.solved >= solved_target;
    if (left > 0.0) {
      p2 = run_phase(base, w2, left, start_fits ? mip_start : std::vector<double>{});
      out.nodes += p2.nodes;
    }
  }
  if (p2.has_solution) {
    out.best = m.read(p2.solution.data());
  } else if (p1.has_solution) {
    out.best = m.read(p1.solution.data());
  }
  out.evaluation = core::evaluate(problem, out.best);
  // CBC found nothing better in time: the greedy configuration is the incumbent (the bound stays CBC's).
  if (ge.valid && (!out.evaluation.valid || core::better(ge, out.evaluation))) {
    out.best = std::move(greedy);
    out.evaluation = std::move(ge);
  }
  if (!out.evaluation.valid) {
    // A model error, never expected: report it rather than a wrong optimum.
    throw std::logic_error("MipExact: CBC's solution is not a valid team solution (" +
                           (out.evaluation.violations.empty() ? std::string("?") : out.evaluation.violations.front().message) + ")");
  }
  proven = proven && p2.proven;
  const double q_bound = p2.bound / std::max(n, 1);
  if (proven) {
    out.status = Status::kProvenOptimal;
    out.bound_solved = out.evaluation.solved;
    out.bound_quality = out.evaluation.quality;
    out.message = "CBC proved both phases optimal";
  } else {
    out.status = Status::kBudgetExhausted;
    // Phase 2 unfinished (or not reached): its bound holds for solutions with ≥ solved_target robots.
    // Without a phase-2 bound: every Q_r at its upper bound in the model.
    double ub = 0.0;
    for (const Column& c : m.cols) ub += c.quality_weight * c.hi;
    ub /= std::max(n, 1);
    const bool cbc_bound = p2.ran && p2.bound < kInf / 2;
    if (cbc_bound) ub = std::min(ub, q_bound);
    out.bound_quality = std::max(ub, out.evaluation.quality);
    char figures[160];
    std::snprintf(figures, sizeof figures, "incumbent %d solved, Q %.6g; bound %d solved, Q %.6g", out.evaluation.solved,
                  out.evaluation.quality, out.bound_solved, out.bound_quality);
    out.message = "stopped by the time budget (" + std::to_string(options.max_seconds) + " s): " + figures + "; bound " +
                  (!cbc_bound        ? "without CBC (every Q_r at its maximum in the model: CBC's root LP did not finish)"
                   : p2.stopped_hard ? "is CBC's best possible before the deadline stopped an LP"
                                     : "is CBC's best possible");
  }
  out.gap = certified_gap(out.evaluation.solved, out.evaluation.quality, out.bound_solved, out.bound_quality);
  out.status_name = to_string(out.status);
  out.seconds = elapsed();
  return out;
}

}  // namespace asymtre::centralized
