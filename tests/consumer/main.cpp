// Uses the installed package through its public headers only, as a project outside the tree
// would: load a scenario from JSON text, prepare it, score a solution, solve it with the MIP
// (COIN-OR CBC, linked through the package's PkgConfig::CBC), and run a method of its own
// through the framework's trial runner beside a built-in one. Exits 0 when all works.
#include <cstdio>
#include <memory>
#include <string>

#include <asymtre/centralized/solver_exact.hpp>
#include <asymtre/compare/trial_runner.hpp>
#include <asymtre/core/builtin_scenarios.hpp>
#include <asymtre/core/problem.hpp>
#include <asymtre/core/random.hpp>
#include <asymtre/core/scenario_io.hpp>
#include <asymtre/core/validator.hpp>

namespace {

// A method the framework does not ship: every robot fails. Judged by core like any other.
class GiveUp final : public asymtre::compare::Method {
 public:
  std::string id() const override { return "give-up"; }
  std::string description() const override { return "every robot fails (a consumer's own method)"; }
  const asymtre::compare::ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  asymtre::compare::Summary solve(const asymtre::core::Problem& p, const asymtre::compare::Params&,
                                  const asymtre::compare::Trial&) const override {
    asymtre::compare::Summary s;
    s.solution = asymtre::core::TeamSolution::all_failed(p.size());
    return s;
  }

 private:
  asymtre::compare::ParamSet params_;
};

}  // namespace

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

  // Its own method and a built-in one through one spec and the one trial runner.
  asymtre::compare::MethodRegistry registry;
  registry.add(std::make_unique<GiveUp>());
  asymtre::compare::ExperimentSpec spec;
  spec.base = s;
  spec.methods = {{"mine", "give-up", nlohmann::json::object()}};
  spec.seeds = {1, 2};
  for (std::size_t i = 0; i < spec.trials(); ++i) {
    const asymtre::compare::TrialRow row = asymtre::compare::run_trial(spec, i, registry);
    if (row.method != "mine" || row.solved != 0 || !row.valid || row.status != "failed") return 1;
  }
  spec.methods = {{"search", "search", nlohmann::json::object()}};
  if (asymtre::compare::run_trial(spec, 0).solved != 5) return 1;

  Rng a(derive_seed(42, {1, 2}));
  Rng b(derive_seed(42, {1, 2}));
  if (a.next() != b.next()) return 1;
  std::printf("asymtre consumer: ok (%s, %d robots)\n", s.name.c_str(), problem.size());
  return 0;
}
