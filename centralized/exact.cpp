#include "asymtre/centralized/exact.hpp"

#include <stdexcept>

#include "asymtre/centralized/exact_solver.hpp"

namespace asymtre::centralized {

using core::Problem;
using core::RobotIdx;

using exact_detail::Solver;

const char* to_string(ExactSearch::Status status) {
  switch (status) {
    case ExactSearch::Status::kProvenOptimal:
      return "proven_optimal";
    case ExactSearch::Status::kBudgetExhausted:
      return "budget_exhausted";
  }
  return "?";
}

std::string ExactSearch::Options::validate() const {
  if (seed_orderings < 0) return "seed_orderings: must be >= 0";
  return {};
}

ExactSearch::Summary ExactSearch::solve(const Problem& problem, const Options& options) {
  if (const std::string err = options.validate(); !err.empty()) throw std::invalid_argument("ExactSearch::Options: " + err);
  Summary summary;
  Solver solver(problem, options, summary);
  solver.run();
  summary.best = solver.best();
  summary.evaluation = core::evaluate(problem, summary.best);
  summary.nodes = solver.progress().iterations;
  summary.memo_hits = solver.memo_hits();
  summary.level2_lp_closed = solver.lp_closed();
  summary.seconds = solver.progress().elapsed_seconds();
  if (solver.aborted()) {
    summary.status = Status::kBudgetExhausted;
    summary.termination = solver.why();
    // The best bound over the branches left unexplored, or the incumbent when none could beat it.
    summary.bound_solved = solver.best_solved();
    summary.bound_quality = solver.best_quality();
    if (solver.open_solved() > summary.bound_solved) {
      summary.bound_solved = solver.open_solved();
      summary.bound_quality = solver.open_quality();
    } else if (solver.open_solved() == summary.bound_solved) {
      summary.bound_quality = std::max(summary.bound_quality, solver.open_quality());
    }
    summary.message = std::string("stopped by ") + options.termination.description() + "; bound is the best over the unexplored branches";
  } else {
    summary.status = Status::kProvenOptimal;
    summary.termination = TerminationKind::kExhausted;
    summary.bound_solved = summary.evaluation.solved;
    summary.bound_quality = summary.evaluation.quality;
    summary.message = "search tree closed";
  }
  summary.gap = certified_gap(summary.evaluation.solved, summary.evaluation.quality, summary.bound_solved, summary.bound_quality);
  summary.status_name = to_string(summary.status);
  summary.termination_name = to_string(summary.termination);
  return summary;
}

}  // namespace asymtre::centralized
