#include "asymtre/centralized/anytime_search.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "asymtre/centralized/bound.hpp"
#include "asymtre/core/coalition.hpp"

namespace asymtre::centralized {

using core::Problem;
using core::RobotIdx;

namespace {

constexpr double kTieEps = 1e-12;  // below this, utilities are equal for tie-breaking

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// Number of distinct orderings of a multiset with the given multiplicities (as a double: it
// overflows integers long before it matters).
double multinomial(const std::vector<int>& counts) {
  double result = 1.0;
  int total = 0;
  for (int c : counts)
    for (int i = 1; i <= c; ++i) {
      ++total;
      result = result * total / i;
    }
  return result;
}

}  // namespace

std::vector<int> potential_helpers(const Problem& problem) {
  const int n = problem.size();
  const int classes = problem.class_count();
  std::vector<RobotIdx> rep;
  std::vector<int> count;
  for (int c = 0; c < classes; ++c) {
    rep.push_back(problem.class_representative(c));
    count.push_back(problem.class_size(c));
  }
  // helps[a][b]: a member of class a could provide some item of some solution of class b.
  std::vector<std::vector<char>> helps(static_cast<std::size_t>(classes), std::vector<char>(static_cast<std::size_t>(classes), 0));
  for (int b = 0; b < classes; ++b) {
    const RobotIdx r = rep[static_cast<std::size_t>(b)];
    for (const auto& sol : problem.potential(r))
      for (int item : sol.receive)
        for (int a = 0; a < classes; ++a) {
          auto& h = helps[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
          const RobotIdx p = rep[static_cast<std::size_t>(a)];
          const int m = static_cast<int>(problem.potential(p).size());
          for (int own = -1; own < m && !h; ++own) h = problem.service(p, own, item).has_value();
        }
  }
  std::vector<int> out(static_cast<std::size_t>(n), 0);
  for (RobotIdx r = 0; r < n; ++r) {
    const auto b = static_cast<std::size_t>(problem.robot_class(r));
    int total = 0;
    for (std::size_t a = 0; a < static_cast<std::size_t>(classes); ++a)
      if (helps[a][b]) total += count[a] - (a == b ? 1 : 0);
    out[static_cast<std::size_t>(r)] = total;
  }
  return out;
}

std::vector<RobotIdx> heuristic_order(const Problem& problem) {
  const std::vector<int> pn = potential_helpers(problem);
  std::vector<RobotIdx> order;
  for (RobotIdx r = 0; r < problem.size(); ++r)
    if (!problem.self_sufficient(r)) order.push_back(r);
  std::stable_sort(order.begin(), order.end(),
                   [&](RobotIdx a, RobotIdx b) { return pn[static_cast<std::size_t>(a)] < pn[static_cast<std::size_t>(b)]; });
  return order;
}

Configuration configure(const Problem& problem, const std::vector<RobotIdx>& order, std::int64_t* operations) {
  const int n = problem.size();
  const auto& params = problem.scenario().parameters;
  const int k = params.max_to_help;
  const double lambda = params.coalition_penalty;
  const auto cap = params.max_coalition_size;

  std::vector<int> own(static_cast<std::size_t>(n), -1);
  std::vector<char> configured(static_cast<std::size_t>(n), 0);
  std::vector<int> receivers(static_cast<std::size_t>(n), 0);
  std::vector<double> base(static_cast<std::size_t>(n), 0.0);  // Q_r before the penalty
  std::vector<std::vector<RobotIdx>> providers(static_cast<std::size_t>(n));
  core::CoalitionTracker coalitions(n);
  std::int64_t ops = 0;

  for (RobotIdx r = 0; r < n; ++r)
    if (problem.self_sufficient(r)) {
      own[static_cast<std::size_t>(r)] = problem.best_local(r);
      ops += static_cast<std::int64_t>(problem.potential(r).size());  // comparing its solutions
      base[static_cast<std::size_t>(r)] = problem.local_utility(r, problem.best_local(r));
      configured[static_cast<std::size_t>(r)] = 1;
    }

  std::vector<RobotIdx> chosen, best_chosen;
  std::vector<int> joined;  // coalition roots the tentative solution joins
  for (RobotIdx r : order) {
    assert(!problem.self_sufficient(r) && !configured[static_cast<std::size_t>(r)]);
    const auto& sols = problem.potential(r);
    int best_k = -1;
    double best_q = 0.0, best_base = 0.0;
    for (int kk = 0; kk < static_cast<int>(sols.size()); ++kk) {
      ++ops;
      double q = problem.local_utility(r, kk);
      chosen.clear();
      joined.clear();
      int joined_size = 1;
      bool ok = true;
      for (int item : sols[static_cast<std::size_t>(kk)].receive) {
        RobotIdx best_p = core::kNoRobot;
        double best_score = 0.0, best_u = 0.0;
        int best_root = -1;
        for (RobotIdx p = 0; p < n; ++p) {
          if (!configured[static_cast<std::size_t>(p)]) continue;  // r itself is not configured yet
          ++ops;
          const auto& sv = problem.service(p, own[static_cast<std::size_t>(p)], item);
          if (!sv) continue;
          const bool already = contains(chosen, p);
          if (!already && receivers[static_cast<std::size_t>(p)] >= k) continue;
          const int root = coalitions.root(p);
          const bool in = contains(joined, root);
          if (!in && cap && joined_size + coalitions.root_size(root) > *cap) continue;
          const double score = sv->utility - (in ? 0.0 : lambda * coalitions.root_size(root));
          if (best_p == core::kNoRobot || score > best_score + kTieEps) {
            best_p = p;
            best_score = score;
            best_u = sv->utility;
            best_root = in ? -1 : root;
          }
        }
        if (best_p == core::kNoRobot) {
          ok = false;
          break;
        }
        chosen.push_back(best_p);
        q += best_u;
        if (best_root >= 0) {
          joined.push_back(best_root);
          joined_size += coalitions.root_size(best_root);
        }
      }
      if (!ok) continue;
      const double qr = core::penalized_quality(q, joined_size, lambda);
      if (best_k < 0 || qr > best_q + kTieEps) {
        best_k = kk;
        best_q = qr;
        best_base = q;
        best_chosen = chosen;
      }
    }
    configured[static_cast<std::size_t>(r)] = 1;
    if (best_k < 0) continue;  // failed
    own[static_cast<std::size_t>(r)] = best_k;
    base[static_cast<std::size_t>(r)] = best_base;
    for (std::size_t i = 0; i < best_chosen.size(); ++i) {
      const RobotIdx p = best_chosen[i];
      if (std::find(best_chosen.begin(), best_chosen.begin() + static_cast<std::ptrdiff_t>(i), p) ==
          best_chosen.begin() + static_cast<std::ptrdiff_t>(i))
        ++receivers[static_cast<std::size_t>(p)];
      coalitions.join(p, r);
    }
    providers[static_cast<std::size_t>(r)] = best_chosen;
  }

  Configuration out;
  out.choice = own;
  out.solution = core::TeamSolution::all_failed(n);
  double total = 0.0;
  for (RobotIdx r = 0; r < n; ++r) {
    const int c = own[static_cast<std::size_t>(r)];
    if (c < 0) continue;
    ++out.solved;
    out.solution.robots[static_cast<std::size_t>(r)] = core::make_assignment(problem, r, c, providers[static_cast<std::size_t>(r)]);
    total += core::penalized_quality(base[static_cast<std::size_t>(r)], coalitions.size(r), lambda);
  }
  out.quality = n > 0 ? total / n : 0.0;
  if (operations) *operations += ops;
  return out;
}

std::string AnytimeSearch::Options::validate() const {
  if (max_orderings && *max_orderings < 1) return "max_orderings must be >= 1";
  return {};
}

AnytimeSearch::Summary AnytimeSearch::solve(const Problem& problem, const Options& options) {
  if (const std::string err = options.validate(); !err.empty()) throw std::invalid_argument("AnytimeSearch::Options: " + err);
  Progress progress;
  const TerminationCondition stop =
      options.max_orderings ? options.termination || iteration_budget(*options.max_orderings) : options.termination;
  const TeamBound bound = optimistic_bound(problem);
  const int n = problem.size();

  Summary summary;
  Configuration best;
  bool have_best = false;
  TerminationKind why = TerminationKind::kNone;

  // Runs one ordering; returns true when the search must stop.
  auto run = [&](const std::vector<RobotIdx>& order) {
    Configuration c = configure(problem, order, &progress.operations);
    ++progress.iterations;
    ++progress.solutions;
    if (!have_best || c.solved > best.solved || (c.solved == best.solved && c.quality > best.quality + core::kQualityTolerance)) {
#ifndef NDEBUG
      const core::Evaluation ev = core::evaluate(problem, c.solution);
      assert(ev.valid && ev.solved == c.solved && std::fabs(ev.quality - c.quality) < 1e-9);
#endif
      best = std::move(c);
      have_best = true;
      summary.trace.push_back({progress.operations, progress.elapsed_seconds(), best.quality, best.solved});
      if (best.solved == bound.solved_ub && best.quality >= bound.quality_ub - core::kQualityTolerance) progress.proven_optimal = true;
    }
    if (options.stop_at_proven_optimum && progress.proven_optimal) {
      why = TerminationKind::kProvenOptimal;
      return true;
    }
    why = stop.check(progress);
    return why != TerminationKind::kNone;
  };

  const std::vector<RobotIdx> heuristic = heuristic_order(problem);
  bool stopped = run(heuristic);

  std::vector<RobotIdx> others = heuristic;
  std::sort(others.begin(), others.end());
  if (options.use_symmetry) {
    // Orderings of the multiset of class labels; the i-th occurrence of a class is the i-th
    // robot of that class by index (interchangeable robots).
    const int classes = problem.class_count();
    std::vector<std::vector<RobotIdx>> members(static_cast<std::size_t>(classes));
    for (RobotIdx r : others) members[static_cast<std::size_t>(problem.robot_class(r))].push_back(r);
    std::vector<int> counts;
    for (const auto& m : members)
      if (!m.empty()) counts.push_back(static_cast<int>(m.size()));
    summary.ordering_space = multinomial(counts);
    std::vector<int> labels, heuristic_labels;
    for (RobotIdx r : others) labels.push_back(problem.robot_class(r));
    for (RobotIdx r : heuristic) heuristic_labels.push_back(problem.robot_class(r));
    std::sort(labels.begin(), labels.end());
    std::vector<RobotIdx> order(labels.size());
    std::vector<std::size_t> next(static_cast<std::size_t>(classes));
    while (!stopped) {
      if (labels != heuristic_labels) {
        std::fill(next.begin(), next.end(), 0);
        for (std::size_t i = 0; i < labels.size(); ++i) {
          const auto c = static_cast<std::size_t>(labels[i]);
          order[i] = members[c][next[c]++];
        }
        stopped = run(order);
        if (stopped) break;
      }
      if (!std::next_permutation(labels.begin(), labels.end())) break;
    }
  } else {
    summary.ordering_space = std::tgamma(static_cast<double>(others.size()) + 1.0);
    while (!stopped) {
      if (others != heuristic) {
        stopped = run(others);
        if (stopped) break;
      }
      if (!std::next_permutation(others.begin(), others.end())) break;
    }
  }
  if (!stopped) {
    progress.exhausted = true;
    why = TerminationKind::kExhausted;
  }

  summary.termination = why;
  summary.termination_name = to_string(why);
  summary.best = std::move(best.solution);
  summary.evaluation = core::evaluate(problem, summary.best);
  summary.orderings = progress.iterations;
  summary.operations = progress.operations;
  summary.seconds = progress.elapsed_seconds();
  switch (why) {
    case TerminationKind::kExhausted:
      summary.message = "all orderings tried";
      break;
    case TerminationKind::kProvenOptimal:
      summary.message = "incumbent meets the optimistic upper bound";
      break;
    default:
      summary.message = "stopped by " + stop.description();
      break;
  }
  (void)n;
  return summary;
}

}  // namespace asymtre::centralized
