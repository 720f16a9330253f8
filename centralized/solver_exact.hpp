// A second certified optimum of the DESIGN §2 model, independent of the branch and bound in
// exact.hpp: a mixed-integer program solved by COIN-OR CBC (CbcMain's default strategy:
// presolve, cuts, heuristics). Why CBC and not a CP model: paper/centralized.md.
//
// Model (n robots; every binary is 0/1, every other variable continuous):
//   x[r][o]      robot r runs potential solution o (a self-sufficient robot only local ones);
//                Σ_o x[r][o] ≤ 1, solved_r = Σ_o x[r][o].
//   y[slot][q,G] item j of (r, o) is provided by q while q's own choice is in the group G of
//                choices (failed = -1 included) that give one service utility; Σ y = x[r][o],
//                y ≤ Σ_{c∈G} x[q][c] (or 1 − Σ_{c∉G} x[q][c] when -1 ∈ G).
//   e[q][r]      q helps r: e ≥ every y from q to r; Σ_r e[q][r] ≤ k (distinct receivers).
//   u[r]         MTZ order: u[r] ≥ u[q] + 1 − n(1 − e[q][r]) keeps the helps graph acyclic.
//   s[a][b]      a and b in one coalition (λ > 0 or a cap): s ≥ e both ways, transitive
//                (s_ab + s_bc − s_ac ≤ 1 for every triple); Σ_b s[a][b] ≤ cap − 1. s may only
//                over-state a coalition, which costs penalty, so the optimum is exact.
//   t[r][q]      r solved and in q's coalition: t ≥ s[r][q] + solved_r − 1; r pays λ·Σ_q t.
//   Q_r          ≤ U_r − λ·Σ_q t[r][q] (U_r: local utility plus service utilities), and where
//                the floor at 0 can bite, a binary h_r: Q_r ≤ U_r − λΣt + λ(n−1)h_r,
//                Q_r ≤ U_max(1 − h_r), Q_r ≥ 0.
// Options::strong_rows adds valid inequalities for the relaxation (pairs around every robot, one
// way per helps edge, no 2-cycles, a tighter floor; solver_exact.cpp, paper/centralized.md).
// Lexicographic objective (DESIGN §2) in two solves: maximise Σ solved_r; then, with
// Σ solved_r ≥ that, maximise Σ Q_r. The solution read back is judged by core::evaluate.
// CBC starts from the anytime search's incumbent (a MIP start; that search is not the branch and
// bound, so the two certified methods share no bound code).
// Budget: one wall-clock deadline for everything. CBC's own time limit is checked only between
// its steps, so every simplex iteration (root LP, cuts, strong branching, heuristics) and every
// CBC event checks the deadline too. Stopped early, the bound is CBC's best possible objective of
// the phase it stopped in, as CBC reported it before an LP was cut short (its first LP's optimum
// at least); with none, every Q_r at its maximum in the model.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"

namespace asymtre::centralized {

class MipExact {
 public:
  struct Options {
    double max_seconds = 10.0;           // wall-clock budget of everything, > 0; honoured inside CBC's root too
    bool use_start = true;               // CBC starts from the anytime search's incumbent (a MIP start)
    std::int64_t start_orderings = 256;  // orderings of that search, >= 1
    bool strong_rows = true;             // valid inequalities that tighten the relaxation (see the .cpp)
    std::string validate() const;        // empty when valid
  };

  enum class Status { kProvenOptimal, kBudgetExhausted };

  struct Summary {
    Status status = Status::kBudgetExhausted;
    std::string status_name;  // "proven_optimal" | "budget_exhausted"
    std::string message;
    core::TeamSolution best;
    core::Evaluation evaluation;          // core::evaluate(best)
    int bound_solved = 0;                 // no solution solves more robots
    double bound_quality = 0.0;           // no solution with bound_solved robots has higher Q
    std::optional<double> gap;            // (bound_quality − Q) / bound_quality (0 when both are 0);
                                          // none when bound_solved > evaluation.solved
    std::optional<double> start_quality;  // Q of CBC's MIP start (checked against every row), if given
    std::int64_t nodes = 0;               // CBC branch-and-bound nodes, both phases
    double seconds = 0.0;
    int columns = 0, rows = 0;  // size of the phase-2 model
  };

  // Throws std::invalid_argument when options.validate() is not empty.
  static Summary solve(const core::Problem& problem, const Options& options);
};

const char* to_string(MipExact::Status status);

// (bound − quality) / bound, 0 when bound ≤ 0; none when the bound solves more robots.
std::optional<double> certified_gap(int solved, double quality, int bound_solved, double bound_quality);

}  // namespace asymtre::centralized
