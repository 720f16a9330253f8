// Uses the installed package through its public headers only, as a project outside the tree
// would: load a scenario from JSON text, prepare it, score a solution, solve it with the MIP
// (COIN-OR CBC, linked through the package's PkgConfig::CBC). Exits 0 when all works.
#include <cstdio>
#include <string>

#include <asymtre/centralized/solver_exact.hpp>
#include <asymtre/core/builtin_scenarios.hpp>
#include <asymtre/core/problem.hpp>
#include <asymtre/core/random.hpp>
#include <asymtre/core/scenario_io.hpp>
#include <asymtre/core/validator.hpp>

int main() {
  using namespace asymtre::core;
  const Scenario s = parse_scenario(transport_simple_json());
  const Problem problem(s);
  if (problem.size() != 5 || problem.potential(s.find_robot("r2")).size() != 1) return 1;

  const Evaluation none = evaluate(problem, TeamSolution::all_failed(problem.size()));
  if (!none.valid || none.success || none.solved != 0) return 1;

  try {
    (void)parse_scenario("{\"name\": 1}");
    return 1;
  } catch (const InputError&) {  // expected: the error type is part of the package
  }

  // The simple case's optimum solves all five robots (paper Table II).
  const auto mip = asymtre::centralized::MipExact::solve(problem, {});
  if (mip.status != asymtre::centralized::MipExact::Status::kProvenOptimal || mip.evaluation.solved != 5) {
    return 1;
  }

  Rng a(derive_seed(42, {1, 2}));
  Rng b(derive_seed(42, {1, 2}));
  if (a.next() != b.next()) return 1;
  std::printf("asymtre consumer: ok (%s, %d robots)\n", s.name.c_str(), problem.size());
  return 0;
}
