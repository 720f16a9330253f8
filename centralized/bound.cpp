#include "asymtre/centralized/bound.hpp"

#include <algorithm>
#include <limits>
#include <optional>

namespace asymtre::centralized {

using core::RobotIdx;

TeamBound optimistic_bound(const core::Problem& problem) {
  const int n = problem.size();
  const int classes = problem.class_count();
  const int items = static_cast<int>(problem.items().size());
  const double lambda = problem.scenario().parameters.coalition_penalty;
  const bool can_help = problem.scenario().parameters.max_to_help > 0;

  // Per class: a representative, its size, and the best service utility it can offer per item
  // over all of its own choices (failed included). Services are cached per class.
  std::vector<RobotIdx> rep;
  std::vector<int> count;
  for (int c = 0; c < classes; ++c) {
    rep.push_back(problem.class_representative(c));
    count.push_back(problem.class_size(c));
  }
  std::vector<std::vector<std::optional<double>>> best_service(
      static_cast<std::size_t>(classes), std::vector<std::optional<double>>(static_cast<std::size_t>(items)));
  auto worst_service = best_service;
  for (int c = 0; c < classes; ++c) {
    const RobotIdx p = rep[static_cast<std::size_t>(c)];
    const int m = static_cast<int>(problem.potential(p).size());
    for (int own = -1; own < m; ++own) {
      // A self-sufficient provider only ever runs a local solution (or fails).
      if (own >= 0 && problem.self_sufficient(p) && !problem.potential(p)[static_cast<std::size_t>(own)].local())
        continue;
      for (int i = 0; i < items; ++i)
        if (const auto& sv = problem.service(p, own, i)) {
          auto& b = best_service[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
          b = std::max(b.value_or(0.0), sv->utility);
          auto& w = worst_service[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
          w = std::min(w.value_or(sv->utility), sv->utility);
        }
    }
  }

  TeamBound tb;
  tb.robots.resize(static_cast<std::size_t>(n));
  double total = 0.0;
  for (RobotIdx r = 0; r < n; ++r) {
    RobotBound& rb = tb.robots[static_cast<std::size_t>(r)];
    const auto& sols = problem.potential(r);
    const int own_class = problem.robot_class(r);
    for (int k = 0; k < static_cast<int>(sols.size()); ++k) {
      const auto& sol = sols[static_cast<std::size_t>(k)];
      if (problem.self_sufficient(r) && !sol.local()) continue;
      double q = problem.local_utility(r, k), low = q;
      bool ok = true;
      for (int item : sol.receive) {
        std::optional<double> best, worst;
        for (int c = 0; c < classes && can_help; ++c) {
          // r itself cannot provide: its class needs another member.
          if (c == own_class && count[static_cast<std::size_t>(c)] < 2) continue;
          const auto& b = best_service[static_cast<std::size_t>(c)][static_cast<std::size_t>(item)];
          if (b) best = std::max(best.value_or(0.0), *b);
          const auto& w = worst_service[static_cast<std::size_t>(c)][static_cast<std::size_t>(item)];
          if (w) worst = std::min(worst.value_or(*w), *w);
        }
        if (!best) {
          ok = false;
          break;
        }
        q += *best;
        low += worst.value_or(0.0);
      }
      if (!ok) continue;
      rb.option_raw.push_back(q);
      rb.option_low.push_back(low);
      rb.best_raw = std::max(rb.best_raw, q);
      if (!sol.local()) q -= lambda;
      rb.options.push_back(k);
      rb.option_ub.push_back(std::max(0.0, q));
      rb.best_ub = std::max(rb.best_ub, std::max(0.0, q));
    }
    if (rb.solvable()) ++tb.solved_ub;
    total += rb.best_ub;
  }
  tb.quality_ub = n > 0 ? total / n : 0.0;
  return tb;
}

namespace {

// Maximum bipartite matching (Kuhn's augmenting paths): left = sources, right = receivers.
int max_matching(const std::vector<std::vector<int>>& adj, int right) {
  std::vector<int> match(static_cast<std::size_t>(right), -1);
  std::vector<char> seen;
  const auto augment = [&](auto&& self, int u) -> bool {
    for (int v : adj[static_cast<std::size_t>(u)]) {
      if (seen[static_cast<std::size_t>(v)]) continue;
      seen[static_cast<std::size_t>(v)] = 1;
      if (match[static_cast<std::size_t>(v)] < 0 || self(self, match[static_cast<std::size_t>(v)])) {
        match[static_cast<std::size_t>(v)] = u;
        return true;
      }
    }
    return false;
  };
  int size = 0;
  for (int u = 0; u < static_cast<int>(adj.size()); ++u) {
    seen.assign(static_cast<std::size_t>(right), 0);
    if (augment(augment, u)) ++size;
  }
  return size;
}

// split[j][x]: least Σ cost(x_i) over exactly j parts x_i in [1, x_max] summing to x.
std::vector<std::vector<double>> splits(int parts, int total, int x_max, const std::vector<double>& cost) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> a(static_cast<std::size_t>(parts) + 1,
                                     std::vector<double>(static_cast<std::size_t>(total) + 1, kInf));
  a[0][0] = 0.0;
  for (int j = 1; j <= parts; ++j)
    for (int x = j; x <= total; ++x)
      for (int y = 1; y <= std::min(x_max, x); ++y) {
        const double prev = a[static_cast<std::size_t>(j) - 1][static_cast<std::size_t>(x - y)];
        if (prev < kInf)
          a[static_cast<std::size_t>(j)][static_cast<std::size_t>(x)] =
              std::min(a[static_cast<std::size_t>(j)][static_cast<std::size_t>(x)], prev + cost[static_cast<std::size_t>(y)]);
      }
  return a;
}

}  // namespace

double coalition_penalty_lower_bound(const core::Problem& problem, const std::vector<int>& choice,
                                     double floor_at) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int n = problem.size();
  const auto& params = problem.scenario().parameters;
  std::vector<RobotIdx> receivers, solved_sources, failed_sources;
  std::vector<int> receiver_index(static_cast<std::size_t>(n), -1);
  for (RobotIdx r = 0; r < n; ++r) {
    const int c = choice[static_cast<std::size_t>(r)];
    if (c >= 0 && !problem.potential(r)[static_cast<std::size_t>(c)].local()) {
      receiver_index[static_cast<std::size_t>(r)] = static_cast<int>(receivers.size());
      receivers.push_back(r);
    } else {
      (c >= 0 || c == kUndecidedSolved ? solved_sources : failed_sources).push_back(r);
    }
  }
  const int R = static_cast<int>(receivers.size());
  if (R == 0) return 0.0;
  const int x_max = params.max_coalition_size ? std::min(*params.max_coalition_size - 1, R) : R;
  if (params.max_to_help <= 0 || x_max < 1) return kInf;

  // Candidate edges source -> receiver: the source offers some item the receiver needs.
  // An undecided source may take any own choice (a self-sufficient one only local ones).
  const auto serves = [&](RobotIdx q, int item) {
    const int own = choice[static_cast<std::size_t>(q)];
    if (own != kUndecided && own != kUndecidedSolved) return problem.service(q, own, item).has_value();
    if (own == kUndecided && problem.service(q, -1, item)) return true;
    const auto& sols = problem.potential(q);
    for (int c = 0; c < static_cast<int>(sols.size()); ++c)
      if ((!problem.self_sufficient(q) || sols[static_cast<std::size_t>(c)].local()) && problem.service(q, c, item)) return true;
    return false;
  };
  const auto edges = [&](const std::vector<RobotIdx>& sources) {
    std::vector<std::vector<int>> adj(sources.size());
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const RobotIdx q = sources[i];
      for (RobotIdx r : receivers) {
        const auto& recv = problem.potential(r)[static_cast<std::size_t>(choice[static_cast<std::size_t>(r)])].receive;
        for (int item : recv)
          if (serves(q, item)) {
            adj[i].push_back(receiver_index[static_cast<std::size_t>(r)]);
            break;
          }
      }
    }
    return adj;
  };
  const auto adj1 = edges(solved_sources), adj0 = edges(failed_sources);
  std::vector<std::vector<int>> adj = adj1;
  adj.insert(adj.end(), adj0.begin(), adj0.end());
  const int nu1 = max_matching(adj1, R), nu0 = max_matching(adj0, R), nu = max_matching(adj, R);
  if (nu == 0) return kInf;

  // A coalition with x receivers: x + 1 payers with a solved source, x with only failed ones.
  std::vector<double> cost1(static_cast<std::size_t>(x_max) + 1, 0.0), cost0(cost1);
  for (int x = 1; x <= x_max; ++x) {
    const double each = std::min(static_cast<double>(x), floor_at);
    cost1[static_cast<std::size_t>(x)] = (x + 1) * each;
    cost0[static_cast<std::size_t>(x)] = x * each;
  }
  const auto a1 = splits(nu1, R, x_max, cost1), a0 = splits(nu0, R, x_max, cost0);
  double best = kInf;
  for (int c0 = 0; c0 <= nu0; ++c0)
    for (int c1 = 0; c1 <= std::min(nu1, nu - c0); ++c1)
      for (int x1 = 0; x1 <= R; ++x1)
        best = std::min(best, a1[static_cast<std::size_t>(c1)][static_cast<std::size_t>(x1)] +
                                  a0[static_cast<std::size_t>(c0)][static_cast<std::size_t>(R - x1)]);
  return best;
}

double pair_relaxation_bound(const PairRelaxation& x, std::vector<double>* row_cost) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  const int rows = static_cast<int>(x.rows.size());
  if (rows == 0) return 0.0;
  const int n = static_cast<int>(x.capacity.size());
  // Columns: one per provider unit (a provider takes at most `rows` of them).
  // Scratch reused across calls (the exact search calls this at every node).
  thread_local std::vector<int> col_robot, col_unit, p, way;
  thread_local std::vector<double> weight, u, v, minv;
  thread_local std::vector<char> used;
  col_robot.clear();
  col_unit.clear();
  for (int q = 0; q < n; ++q)
    for (int t = 0; t < std::min(x.capacity[static_cast<std::size_t>(q)], rows); ++t) {
      col_robot.push_back(q);
      col_unit.push_back(t);
    }
  const int cols = static_cast<int>(col_robot.size());
  if (cols < rows) return kNone;
  // Cost = −weight; a forbidden pair costs kBig (a result using one means infeasible).
  constexpr double kBig = 1e5;
  weight.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(n), kNone);
  for (int i = 0; i < rows; ++i) {
    const PairRelaxation::Row& row = x.rows[static_cast<std::size_t>(i)];
    const PairRelaxation::Comp& a = x.comps[static_cast<std::size_t>(row.comp)];
    for (const PairRelaxation::Candidate& c : row.candidates) {
      const int bc = x.comp[static_cast<std::size_t>(c.provider)];
      if (bc == row.comp) continue;  // its own coalition: a cycle
      const PairRelaxation::Comp& b = x.comps[static_cast<std::size_t>(bc)];
      if (x.cap && a.size + b.size > *x.cap) continue;
      double w = c.utility - x.lambda * (a.solved * b.size + b.solved * a.size);
      if (b.open) w -= x.lambda * (a.solved + (b.root_candidates_solved ? a.size : 0));
      double& slot = weight[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c.provider)];
      slot = std::max(slot, w);
    }
  }
  // Hungarian method (rows <= cols), potentials u, v; 1-based as in the classic formulation.
  const auto cost = [&](int i, int j) {
    const double w = weight[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col_robot[static_cast<std::size_t>(j)])];
    if (w == kNone) return kBig;
    return -(w - 2.0 * x.lambda * col_unit[static_cast<std::size_t>(j)]);
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  u.assign(static_cast<std::size_t>(rows) + 1, 0.0);
  v.assign(static_cast<std::size_t>(cols) + 1, 0.0);
  p.assign(static_cast<std::size_t>(cols) + 1, 0);
  way.assign(static_cast<std::size_t>(cols) + 1, 0);
  minv.assign(static_cast<std::size_t>(cols) + 1, 0.0);
  used.assign(static_cast<std::size_t>(cols) + 1, 0);
  for (int i = 1; i <= rows; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= cols; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (cur < minv[static_cast<std::size_t>(j)]) {
          minv[static_cast<std::size_t>(j)] = cur;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (minv[static_cast<std::size_t>(j)] < delta) {
          delta = minv[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(p[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          minv[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  double total = 0.0;
  for (int j = 1; j <= cols; ++j) {
    const int i = p[static_cast<std::size_t>(j)];
    if (i == 0) continue;
    const double c = cost(i - 1, j - 1);
    if (c >= kBig) return kNone;
    total -= c;
  }
  if (row_cost) {
    // Reduced costs c − u − v ≥ 0 (v ≤ 0, unmatched columns at 0): any assignment costs at least
    // the optimum plus the reduced costs of its pairs.
    row_cost->assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(n), kInf);
    for (int i = 0; i < rows; ++i)
      for (int j = 1; j <= cols; ++j) {
        const double c = cost(i, j - 1);
        if (c >= kBig) continue;
        double& out = (*row_cost)[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) +
                                  static_cast<std::size_t>(col_robot[static_cast<std::size_t>(j) - 1])];
        out = std::min(out, std::max(0.0, c - u[static_cast<std::size_t>(i) + 1] - v[static_cast<std::size_t>(j)] - 1e-11));
      }
  }
  return total + 1e-10;  // round-off: stay on the optimistic side
}

}  // namespace asymtre::centralized
