#include "asymtre/centralized/solver_exact.hpp"

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/bound.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <CbcModel.hpp>
#include <CbcSolver.hpp>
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
  explicit Model(const Problem& p) : p_(p), n_(p.size()) { build(); }

  std::vector<Column> cols;
  std::vector<Row> rows;
  int solved_row = -1;  // Σ solved_r ≥ S (phase 2)

  // Allowed options per robot: potential-solution indices.
  std::vector<std::vector<int>> options;
  std::vector<std::vector<int>> x;  // column of x[r][o]
  std::vector<Slot> slots;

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
    std::vector<std::vector<int>> edge(n, std::vector<int>(n, -1));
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

    // k distinct receivers per provider.
    for (RobotIdx q = 0; q < n_; ++q) {
      Row& row = add_row(-kInf, static_cast<double>(k));
      for (RobotIdx r = 0; r < n_; ++r)
        if (const int e = edge[static_cast<std::size_t>(q)][static_cast<std::size_t>(r)]; e >= 0) term(row, e, 1.0);
      if (row.index.size() <= static_cast<std::size_t>(k)) rows.pop_back();
    }
    // Acyclicity (MTZ).
    std::vector<int> u(n, -1);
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
        if (edge[static_cast<std::size_t>(q)][static_cast<std::size_t>(r)] >= 0) provides[static_cast<std::size_t>(q)] = receives[static_cast<std::size_t>(r)] = 1;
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

    // Coalitions.
    const bool need_coalitions = lambda > 0.0 || cap.has_value();
    std::vector<std::vector<int>> same(n, std::vector<int>(n, -1));
    if (need_coalitions) {
      for (RobotIdx a = 0; a < n_; ++a)
        for (RobotIdx b = a + 1; b < n_; ++b) {
          Column c;
          same[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] = same[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)] = add_col(c);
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
          term(rows[value_row], h, -lambda * (n_ - 1));
          Row& off = add_row(-kInf, base_max[static_cast<std::size_t>(r)]);  // Q_r + U_max·h ≤ U_max
          term(off, q, 1.0);
          term(rows.back(), h, base_max[static_cast<std::size_t>(r)]);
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
};

struct PhaseResult {
  bool ran = false;
  bool proven = false;
  bool has_solution = false;
  std::vector<double> solution;
  double objective = 0.0;  // maximised
  double bound = 0.0;      // maximised
  std::int64_t nodes = 0;
};

// Solves max Σ weight·x; CBC minimises, so the objective is negated.
PhaseResult run_phase(OsiClpSolverInterface& base, const std::vector<double>& weight, double seconds) {
  OsiClpSolverInterface solver(base);
  std::vector<double> obj(weight.size());
  for (std::size_t i = 0; i < weight.size(); ++i) obj[i] = -weight[i];
  solver.setObjective(obj.data());
  solver.messageHandler()->setLogLevel(0);
  CbcModel model(solver);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  CbcSolverUsefulData data;
  CbcMain0(model, data);
  data.noPrinting_ = true;
  // CBC checks its time limit between steps, not inside its root (preprocessing, the root LP and
  // cut passes): 15 % of the phase's time is kept for those, and the feasibility pump, whose LP
  // solves ran 7 s past a 10 s budget at n = 40, is off.
  const std::string sec = std::to_string(std::max(0.85 * seconds, 0.01));
  const char* argv[] = {"asymtre", "-logLevel", "0", "-slogLevel", "0", "-timeMode", "elapsed", "-seconds", sec.c_str(), "-ratioGap", "0", "-allowableGap", "1e-10",
                        "-integerTolerance", "1e-9", "-feas", "off",
                        "-solve", "-quit"};
  CbcMain1(static_cast<int>(sizeof(argv) / sizeof(argv[0])), argv, model, [](CbcModel*, int) { return 0; }, data);
  PhaseResult out;
  out.ran = true;
  out.nodes = model.getNodeCount();
  out.proven = model.isProvenOptimal() && !model.isProvenInfeasible();
  if (model.bestSolution() != nullptr) {
    out.has_solution = true;
    out.solution.assign(model.bestSolution(), model.bestSolution() + model.getNumCols());
    out.objective = -model.getObjValue();
  }
  out.bound = -model.getBestPossibleObjValue();
  if (out.proven && out.has_solution) out.bound = out.objective;
  return out;
}

}  // namespace

const char* to_string(MipExact::Status status) {
  switch (status) {
    case MipExact::Status::kProvenOptimal: return "proven_optimal";
    case MipExact::Status::kBudgetExhausted: return "budget_exhausted";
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
  return {};
}

MipExact::Summary MipExact::solve(const Problem& problem, const Options& options) {
  if (const std::string err = options.validate(); !err.empty()) throw std::invalid_argument("MipExact::Options: " + err);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int n = problem.size();
  Summary out;
  out.best = core::TeamSolution::all_failed(n);
  Model m(problem);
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
  // reallocates, and at n = 40 (34 k rows) that alone took 12.6 s of the budget.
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
                                static_cast<CoinBigIndex>(element.size()), element.data(), index.data(), begin.data(),
                                length.data());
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

  // The greedy configuration first: when it solves as many robots as the optimistic bound allows,
  // phase 1 is proven without CBC (at n = 50 CBC's root alone took 15 s of a 10 s budget there).
  core::TeamSolution greedy = configure(problem, heuristic_order(problem)).solution;
  core::Evaluation ge = core::evaluate(problem, greedy);
  const int solved_ub = optimistic_bound(problem).solved_ub;

  // Phase 1: most robots solved.
  PhaseResult p1;
  int solved_target = 0;
  bool proven = false;
  if (ge.valid && ge.solved >= solved_ub) {
    solved_target = ge.solved;
    out.bound_solved = ge.solved;
    proven = true;
  } else {
    p1 = run_phase(base, w1, options.max_seconds - elapsed());
    out.nodes += p1.nodes;
    if (p1.has_solution) solved_target = static_cast<int>(std::lround(p1.objective));
    if (ge.valid) solved_target = std::max(solved_target, ge.solved);
    out.bound_solved = std::max(solved_target, static_cast<int>(std::floor(p1.bound + 1e-6)));
    out.bound_solved = std::min({out.bound_solved, n, solved_ub});
    proven = p1.proven || out.bound_solved == solved_target;
  }

  PhaseResult p2;
  if (p1.has_solution || proven || ge.valid) {
    base.setRowLower(m.solved_row, solved_target);
    const double left = options.max_seconds - elapsed();
    if (left > 0.0) {
      p2 = run_phase(base, w2, left);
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
    if (p2.ran && std::isfinite(p2.bound)) ub = std::min(ub, q_bound);
    out.bound_quality = std::max(ub, out.evaluation.quality);
    out.message = "stopped by the time budget (" + std::to_string(options.max_seconds) + " s); bound is CBC's best possible";
  }
  out.gap = certified_gap(out.evaluation.solved, out.evaluation.quality, out.bound_solved, out.bound_quality);
  out.status_name = to_string(out.status);
  out.seconds = elapsed();
  return out;
}

}  // namespace asymtre::centralized
