#include "asymtre/centralized/bound.hpp"

#include <algorithm>
#include <cassert>
#include <functional>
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
  std::vector<std::vector<std::optional<double>>> best_service(static_cast<std::size_t>(classes),
                                                               std::vector<std::optional<double>>(static_cast<std::size_t>(items)));
  auto worst_service = best_service;
  for (int c = 0; c < classes; ++c) {
    const RobotIdx p = rep[static_cast<std::size_t>(c)];
    const int m = static_cast<int>(problem.potential(p).size());
    for (int own = -1; own < m; ++own) {
      // A self-sufficient provider only ever runs a local solution (or fails).
      if (own >= 0 && problem.self_sufficient(p) && !problem.potential(p)[static_cast<std::size_t>(own)].local()) continue;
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
  std::vector<std::vector<double>> a(static_cast<std::size_t>(parts) + 1, std::vector<double>(static_cast<std::size_t>(total) + 1, kInf));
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

double coalition_penalty_lower_bound(const core::Problem& problem, const std::vector<int>& choice, double floor_at) {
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

namespace {

// Ancestors of an open coalition B: its root takes a provider g outside B, so the final coalition
// holds comp(g), and above it (comp(g) open) the ancestors of comp(g). size / solved: the least
// total size / solved count over those chains (shortest paths over the coalitions, iterated from
// the trivial floor; a walk through a cycle only lowers it, so it stays a lower bound).
void ancestor_floors(const PairRelaxation& x, std::vector<int>& size, std::vector<int>& solved) {
  const std::size_t ncomps = x.comps.size();
  thread_local std::vector<int> row_of;
  row_of.assign(ncomps, -1);
  for (std::size_t i = 0; i < x.rows.size(); ++i) {
    int& r = row_of[static_cast<std::size_t>(x.rows[i].comp)];
    r = r == -1 ? static_cast<int>(i) : -2;  // -2: two open items in one coalition: no chain
  }
  size.assign(ncomps, 0);
  solved.assign(ncomps, 0);
  for (std::size_t b = 0; b < ncomps; ++b)
    if (x.comps[b].open) {
      size[b] = 1;  // the provider itself
      solved[b] = x.comps[b].root_candidates_solved ? 1 : 0;
    }
  for (std::size_t pass = 0; pass < ncomps; ++pass) {
    bool changed = false;
    for (std::size_t b = 0; b < ncomps; ++b) {
      if (!x.comps[b].open || row_of[b] < 0) continue;
      const PairRelaxation::Comp& cb = x.comps[b];
      int least_size = std::numeric_limits<int>::max(), least_solved = std::numeric_limits<int>::max();
      for (const PairRelaxation::Candidate& c : x.rows[static_cast<std::size_t>(row_of[b])].candidates) {
        const std::size_t g = static_cast<std::size_t>(x.comp[static_cast<std::size_t>(c.provider)]);
        if (g == b || x.capacity[static_cast<std::size_t>(c.provider)] <= 0) continue;
        const PairRelaxation::Comp& cg = x.comps[g];
        if (x.cap && cb.size + cg.size > *x.cap) continue;
        const bool up = cg.open && row_of[g] >= 0;
        least_size = std::min(least_size, cg.size + (up ? size[g] : 0));
        least_solved = std::min(least_solved, cg.solved + (up ? solved[g] : 0));
      }
      if (least_size == std::numeric_limits<int>::max()) continue;  // no provider: infeasible anyway
      if (least_size > size[b]) size[b] = least_size, changed = true;
      if (least_solved > solved[b]) solved[b] = least_solved, changed = true;
    }
    if (!changed) break;
  }
}

// The pair relaxation with siblings per coalition: rows -> providers (k − used each) ->
// coalitions -> sink, the f-th unit into a coalition costing 2λ·f; max-weight flow of one unit
// per row by successive shortest paths (Dijkstra on reduced costs, dense: the graph is small).
double pair_relaxation_flow(const PairRelaxation& x, std::vector<double>* row_cost) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int rows = static_cast<int>(x.rows.size());
  const int n = static_cast<int>(x.capacity.size());
  const int ncomps = static_cast<int>(x.comps.size());
  thread_local std::vector<double> weight;
  thread_local std::vector<int> prov_node, prov_robot, comp_node, node_comp, row_flow, prov_flow, comp_flow, comp_cap;
  thread_local std::vector<std::vector<int>> row_cands;  // per row: candidate providers (robots)
  thread_local std::vector<double> pot, dist;
  thread_local std::vector<int> prev;
  thread_local std::vector<char> done;
  thread_local std::vector<std::vector<int>> comp_provs;  // per coalition node: its provider nodes
  thread_local std::vector<std::pair<double, int>> heap;
  thread_local std::vector<int> prov_rows, touched;
  thread_local std::vector<int> anc_size, anc_solved;
  ancestor_floors(x, anc_size, anc_solved);
  bool any_ancestor = false;
  for (std::size_t b = 0; b < x.comps.size(); ++b)
    if (x.comps[b].open && (anc_size[b] > 1 || anc_solved[b] > (x.comps[b].root_candidates_solved ? 1 : 0))) any_ancestor = true;
  weight.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(n), kNone);
  if (static_cast<int>(row_cands.size()) < rows) row_cands.resize(static_cast<std::size_t>(rows));
  prov_node.assign(static_cast<std::size_t>(n), -1);
  comp_node.assign(static_cast<std::size_t>(ncomps), -1);
  prov_robot.clear();
  node_comp.clear();
  for (int i = 0; i < rows; ++i) {
    const PairRelaxation::Row& row = x.rows[static_cast<std::size_t>(i)];
    const PairRelaxation::Comp& a = x.comps[static_cast<std::size_t>(row.comp)];
    std::vector<int>& cands = row_cands[static_cast<std::size_t>(i)];
    cands.clear();
    for (const PairRelaxation::Candidate& c : row.candidates) {
      const int q = c.provider;
      if (x.capacity[static_cast<std::size_t>(q)] <= 0) continue;
      const int bc = x.comp[static_cast<std::size_t>(q)];
      if (bc == row.comp) continue;  // its own coalition: a cycle
      const PairRelaxation::Comp& b = x.comps[static_cast<std::size_t>(bc)];
      if (x.cap && a.size + b.size > *x.cap) continue;
      double w = c.utility - x.lambda * (a.solved * b.size + b.solved * a.size);
      if (b.open) w -= x.lambda * (a.solved * anc_size[static_cast<std::size_t>(bc)] + a.size * anc_solved[static_cast<std::size_t>(bc)]);
      double& slot = weight[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(q)];
      if (slot == kNone) cands.push_back(q);
      slot = std::max(slot, w);
      if (prov_node[static_cast<std::size_t>(q)] < 0) {
        prov_node[static_cast<std::size_t>(q)] = static_cast<int>(prov_robot.size());
        prov_robot.push_back(q);
        if (comp_node[static_cast<std::size_t>(bc)] < 0) {
          comp_node[static_cast<std::size_t>(bc)] = static_cast<int>(node_comp.size());
          node_comp.push_back(bc);
        }
      }
    }
    if (cands.empty()) return kNone;
  }
  const int P = static_cast<int>(prov_robot.size()), C = static_cast<int>(node_comp.size());
  if (P == C && !any_ancestor) return kInf;  // one provider per coalition: the assignment's bound
  // Nodes: 0 source, 1..rows, then providers, then coalitions, then the sink.
  const int p0 = 1 + rows, c0 = p0 + P, sink = c0 + C, V = sink + 1;
  prov_flow.assign(static_cast<std::size_t>(P), 0);
  comp_flow.assign(static_cast<std::size_t>(C), 0);
  comp_cap.assign(static_cast<std::size_t>(C), 0);
  for (int j = 0; j < P; ++j) {
    const int q = prov_robot[static_cast<std::size_t>(j)];
    comp_cap[static_cast<std::size_t>(comp_node[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(q)])])] +=
        std::min(x.capacity[static_cast<std::size_t>(q)], rows);
  }
  if (static_cast<int>(comp_provs.size()) < C) comp_provs.resize(static_cast<std::size_t>(C));
  for (int c = 0; c < C; ++c) comp_provs[static_cast<std::size_t>(c)].clear();
  for (int j = 0; j < P; ++j)
    comp_provs[static_cast<std::size_t>(
                   comp_node[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(prov_robot[static_cast<std::size_t>(j)])])])]
        .push_back(j);
  row_flow.assign(static_cast<std::size_t>(rows), -1);                             // provider node index
  prov_rows.resize(static_cast<std::size_t>(P) * static_cast<std::size_t>(rows));  // rows of each provider
  touched.clear();
  const auto w_of = [&](int i, int j) {
    return weight[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) +
                  static_cast<std::size_t>(prov_robot[static_cast<std::size_t>(j)])];
  };
  const auto cap_of = [&](int j) { return std::min(x.capacity[static_cast<std::size_t>(prov_robot[static_cast<std::size_t>(j)])], rows); };
  const auto comp_of = [&](int j) {
    return comp_node[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(prov_robot[static_cast<std::size_t>(j)])])];
  };
  const double two_lambda = 2.0 * x.lambda;
  // Initial potentials: shortest distances in the acyclic network without flow.
  pot.assign(static_cast<std::size_t>(V), 0.0);
  for (int j = 0; j < P; ++j) pot[static_cast<std::size_t>(p0 + j)] = kInf;
  for (int i = 0; i < rows; ++i)
    for (int q : row_cands[static_cast<std::size_t>(i)]) {
      const int j = prov_node[static_cast<std::size_t>(q)];
      pot[static_cast<std::size_t>(p0 + j)] = std::min(pot[static_cast<std::size_t>(p0 + j)], -w_of(i, j));
    }
  for (int c = 0; c < C; ++c) pot[static_cast<std::size_t>(c0 + c)] = kInf;
  for (int j = 0; j < P; ++j) {
    double& pc = pot[static_cast<std::size_t>(c0 + comp_of(j))];
    pc = std::min(pc, pot[static_cast<std::size_t>(p0 + j)]);
  }
  pot[static_cast<std::size_t>(sink)] = kInf;
  for (int c = 0; c < C; ++c)
    pot[static_cast<std::size_t>(sink)] = std::min(pot[static_cast<std::size_t>(sink)], pot[static_cast<std::size_t>(c0 + c)]);
  dist.resize(static_cast<std::size_t>(V));
  prev.resize(static_cast<std::size_t>(V));
  done.resize(static_cast<std::size_t>(V));
  double cost = 0.0;
  // Rows join one at a time (as in the Hungarian method): a shortest path from the new row.
  for (int unit = 0; unit < rows; ++unit) {
    std::fill(dist.begin(), dist.end(), kInf);
    std::fill(done.begin(), done.end(), 0);
    dist[static_cast<std::size_t>(1 + unit)] = 0.0;
    prev[static_cast<std::size_t>(1 + unit)] = 0;
    const auto relax = [&](int u, int v, double c) {
      if (done[static_cast<std::size_t>(v)]) return;
      const double d = dist[static_cast<std::size_t>(u)] + c + pot[static_cast<std::size_t>(u)] - pot[static_cast<std::size_t>(v)];
      if (d < dist[static_cast<std::size_t>(v)]) {
        dist[static_cast<std::size_t>(v)] = d;
        prev[static_cast<std::size_t>(v)] = u;
        heap.push_back({d, v});
        std::push_heap(heap.begin(), heap.end(), std::greater<>());
      }
    };
    heap.clear();
    heap.push_back({0.0, 1 + unit});
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const auto [du, u] = heap.back();
      heap.pop_back();
      if (done[static_cast<std::size_t>(u)] || du > dist[static_cast<std::size_t>(u)]) continue;
      if (u == sink) break;
      done[static_cast<std::size_t>(u)] = 1;
      if (u < p0) {
        const int i = u - 1;
        for (int q : row_cands[static_cast<std::size_t>(i)]) {
          const int j = prov_node[static_cast<std::size_t>(q)];
          if (j != row_flow[static_cast<std::size_t>(i)]) relax(u, p0 + j, -w_of(i, j));
        }
      } else if (u < c0) {
        const int j = u - p0;
        for (int t = 0; t < prov_flow[static_cast<std::size_t>(j)]; ++t) {
          const int i = prov_rows[static_cast<std::size_t>(j) * static_cast<std::size_t>(rows) + static_cast<std::size_t>(t)];
          relax(u, 1 + i, w_of(i, j));
        }
        if (prov_flow[static_cast<std::size_t>(j)] < cap_of(j)) relax(u, c0 + comp_of(j), 0.0);
      } else {
        const int c = u - c0;
        for (int j : comp_provs[static_cast<std::size_t>(c)])
          if (prov_flow[static_cast<std::size_t>(j)] > 0) relax(u, p0 + j, 0.0);
        if (comp_flow[static_cast<std::size_t>(c)] < comp_cap[static_cast<std::size_t>(c)])
          relax(u, sink, two_lambda * comp_flow[static_cast<std::size_t>(c)]);
      }
      // The sink's reverse arcs (sink -> coalition) are never used: a shortest path ends there.
    }
    const double d_sink = dist[static_cast<std::size_t>(sink)];
    if (!(d_sink < kInf)) return kNone;
    for (int v = 0; v < V; ++v) pot[static_cast<std::size_t>(v)] += std::min(dist[static_cast<std::size_t>(v)], d_sink);
    // Augment one unit along the path.
    // Along the path only arc flows change; then the per-provider row lists are rebuilt from
    // row_flow for the providers touched.
    for (int v = sink; v != 1 + unit;) {
      const int u = prev[static_cast<std::size_t>(v)];
      if (u < p0 && v >= p0 && v < c0) {  // row -> provider
        row_flow[static_cast<std::size_t>(u - 1)] = v - p0;
        cost -= w_of(u - 1, v - p0);
      } else if (u >= p0 && u < c0 && v < p0) {  // provider -> row: undone
        cost += w_of(v - 1, u - p0);
      } else if (u >= p0 && u < c0 && v >= c0) {  // provider -> coalition
        ++prov_flow[static_cast<std::size_t>(u - p0)];
      } else if (u >= c0 && u < sink && v >= p0 && v < c0) {  // coalition -> provider: undone
        --prov_flow[static_cast<std::size_t>(v - p0)];
      } else if (v == sink) {
        cost += two_lambda * comp_flow[static_cast<std::size_t>(u - c0)];
        ++comp_flow[static_cast<std::size_t>(u - c0)];
      }
      if (u >= p0 && u < c0) touched.push_back(u - p0);
      if (v >= p0 && v < c0) touched.push_back(v - p0);
      v = u;
    }
    for (int j : touched) {
      int t = 0;
      for (int i = 0; i <= unit; ++i)
        if (row_flow[static_cast<std::size_t>(i)] == j)
          prov_rows[static_cast<std::size_t>(j) * static_cast<std::size_t>(rows) + static_cast<std::size_t>(t++)] = i;
      assert(t == prov_flow[static_cast<std::size_t>(j)]);
    }
    touched.clear();
  }
  if (row_cost) {
    // Reduced costs c + π(row) − π(provider) ≥ 0 on every residual arc (optimal duals): a flow
    // through row i -> q costs at least the optimum plus that arc's reduced cost.
    row_cost->assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(n), kInf);
    for (int i = 0; i < rows; ++i)
      for (int q : row_cands[static_cast<std::size_t>(i)]) {
        const int j = prov_node[static_cast<std::size_t>(q)];
        double rc = 0.0;
        if (j != row_flow[static_cast<std::size_t>(i)])
          rc = std::max(0.0, -w_of(i, j) + pot[static_cast<std::size_t>(1 + i)] - pot[static_cast<std::size_t>(p0 + j)] - 1e-11);
        (*row_cost)[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(q)] = rc;
      }
  }
  return -cost + 1e-10;  // round-off: stay on the optimistic side
}

}  // namespace

double pair_relaxation_bound(const PairRelaxation& x, std::vector<double>* row_cost, bool* shared) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  const int rows = static_cast<int>(x.rows.size());
  if (rows == 0) return 0.0;
  if (x.coalition_siblings) return pair_relaxation_flow(x, row_cost);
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
    const double w = weight[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) +
                            static_cast<std::size_t>(col_robot[static_cast<std::size_t>(j)])];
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
  if (shared) {
    *shared = false;
    thread_local std::vector<int> comp_provider;
    comp_provider.assign(x.comps.size(), -1);
    for (int j = 1; j <= cols && !*shared; ++j) {
      if (p[static_cast<std::size_t>(j)] == 0) continue;
      const int q = col_robot[static_cast<std::size_t>(j) - 1];
      int& seen = comp_provider[static_cast<std::size_t>(x.comp[static_cast<std::size_t>(q)])];
      if (seen >= 0 && seen != q) *shared = true;
      seen = q;
    }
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
