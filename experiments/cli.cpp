#include "asymtre/experiments/cli.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/compare/method.hpp"
#include "asymtre/compare/params.hpp"
#include "asymtre/compare/soak.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/trace.hpp"
#include "asymtre/experiments/demo.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/experiment_command.hpp"
#include "asymtre/experiments/fault_args.hpp"
#include "asymtre/experiments/flag_values.hpp"
#include "asymtre/experiments/generate.hpp"
#include "asymtre/experiments/progress.hpp"
#include "asymtre/experiments/render_command.hpp"
#include "asymtre/experiments/report.hpp"
#include "asymtre/experiments/reproduce.hpp"
#include "asymtre/experiments/scenario_arg.hpp"
#include "asymtre/experiments/table5_command.hpp"
#include "asymtre/experiments/team_command.hpp"

#ifndef ASYMTRE_VERSION
#define ASYMTRE_VERSION "unknown"
#endif

namespace asymtre::experiments {

namespace {

using nlohmann::json;
using Json = nlohmann::ordered_json;  // output keeps the documented key order

// A bad flag value found after parsing; what() names the flag.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string join(const std::vector<std::string>& names, const char* none = "none") {
  if (names.empty()) return none;
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

const std::vector<std::string>& command_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n{"check", "demo",  "generate", "potential", "render",  "reproduce",
                               "soak",  "solve", "table5",   "team",      "validate"};
    for (const auto& e : experiment_command_names()) n.push_back(e);
    return n;
  }();
  return names;
}

std::string scenario_help() { return "Scenario JSON file, - for stdin, or builtin:NAME (" + join(builtin_scenario_names()) + ")"; }

// The scenario prepared for solving; errors name the scenario source.
core::Problem make_problem(const std::string& source, core::Scenario scenario) {
  try {
    return core::Problem(std::move(scenario));
  } catch (const std::invalid_argument& e) {  // limits of the model, e.g. too many information types
    throw core::InputError(name_source(source, e.what()));
  }
}

core::Problem load_problem(const std::string& source) { return make_problem(source, load_scenario_arg(source)); }

// A solution file, or a `solve` result (its "solution" member); "-" reads stdin.
core::TeamSolution load_solution_arg(const core::Scenario& scenario, const std::string& path) {
  try {
    json j = core::parse_json_text(read_input_arg(path, "solution"));
    if (j.is_object() && j.contains("solution") && !j.contains("robots")) {
      const json inner = std::move(j["solution"]);  // moved, not copied
      return core::solution_from_json(scenario, inner);
    }
    return core::solution_from_json(scenario, j);
  } catch (const core::InputError& e) {
    throw core::InputError(name_source(path == "-" ? "<stdin>" : path, e.what()));
  }
}

void write_json(std::ostream& out, const Json& j) { out << j.dump(2, ' ', false, Json::error_handler_t::replace) << "\n"; }

// Flag values are checked as text before CLI11 converts them, so nothing wraps ("-1" as an
// unsigned seed), truncates or turns NaN into a number.
CLI::Validator seed_text() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        static const std::string kMax = "18446744073709551615";
        const bool digits = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos;
        std::string t = v.substr(std::min(v.find_first_not_of('0'), v.size() - (v.empty() ? 0 : 1)));
        if (!digits || t.size() > kMax.size() || (t.size() == kMax.size() && t > kMax))
          return "a seed is an integer in [0, 18446744073709551615], got \"" + v.substr(0, 40) + "\"";
        return "";
      },
      "SEED");
}

CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        std::size_t used = 0;
        long long x = 0;
        try {
          x = std::stoll(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (v.empty() || used != v.size() || x < lo || x > hi)
          return "must be an integer in " + range + ", got \"" + v.substr(0, 40) + "\"";
        return "";
      },
      "INT");
}

CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator([lo, hi](std::string& v) -> std::string { return number_problem(v, lo, hi); }, "NUMBER");
}

// A repeatable flag naming one thing twice (one value per thing): exit 2 naming it.
template <class T>
void once_each(const std::vector<T>& values, const char* flag) {
  for (std::size_t i = 0; i < values.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (values[i] == values[j]) throw UsageError(std::string(flag) + ": " + json(values[i]).dump() + " given twice");
}

// --- commands ---------------------------------------------------------------------------------

int cmd_validate(const std::string& source, std::ostream& err) {
  const core::Problem problem = load_problem(source);
  const core::Scenario& s = problem.scenario();
  // Every section (world and faults included) was read and checked by the load.
  err << source << ": valid (" << s.team.size() << " robots, " << s.robot_types.size() << " robot types, " << s.schemas.size() << " schemas"
      << (s.world ? ", a world" : "") << ")\n";
  return kExitOk;
}

int cmd_potential(const std::string& source, const std::vector<std::string>& robot_ids, std::ostream& out) {
  const core::Problem problem = load_problem(source);
  std::vector<core::RobotIdx> robots;
  for (const auto& id : robot_ids) {
    const core::RobotIdx r = problem.scenario().find_robot(id);
    if (r < 0) throw UsageError("--robot: unknown robot \"" + id + "\" in " + source);
    robots.push_back(r);
  }
  write_json(out, potential_report(problem, robots));
  return kExitOk;
}

int cmd_check(const std::string& source, const std::string& solution_path, std::ostream& out) {
  if (source == "-" && solution_path == "-")
    throw UsageError("the scenario and the solution cannot both be - (stdin can be read only once)");
  const core::Problem problem = load_problem(source);
  const core::TeamSolution solution = load_solution_arg(problem.scenario(), solution_path);
  const core::Evaluation e = core::evaluate(problem, solution);
  write_json(out, evaluation_json(problem, e));
  return e.valid ? kExitOk : kExitInvalid;
}

std::string unknown_method(const std::string& name) {
  return "--method: unknown method \"" + name + "\"; the methods and their parameters (--param KEY=VALUE):\n" +
         compare::builtin_methods().describe();
}

// `flags`: parameter key -> the flag that set it (--order sets "order"), so an error about the
// value names what the user typed.
int cmd_solve_impl(const std::string& source, const std::string& method_name, std::uint64_t seed, std::vector<std::string> param_items,
                   const std::string& trace_path, bool execute, const FaultArgs& faults, std::ostream& out);

int cmd_solve(const std::string& source, const std::string& method_name, std::uint64_t seed, const std::vector<std::string>& param_items,
              const std::string& trace_path, const std::map<std::string, std::string>& flags, bool execute, const FaultArgs& faults,
              std::ostream& out) {
  try {
    return cmd_solve_impl(source, method_name, seed, param_items, trace_path, execute, faults, out);
  } catch (const compare::ParamError& e) {
    if (const auto f = flags.find(e.key()); f != flags.end()) throw core::InputError(f->second + ": " + e.detail());
    throw;
  }
}

int cmd_solve_impl(const std::string& source, const std::string& method_name, std::uint64_t seed, std::vector<std::string> param_items,
                   const std::string& trace_path, bool execute, const FaultArgs& faults, std::ostream& out) {
  const compare::Method* method = compare::builtin_methods().find(method_name);
  if (!method) throw UsageError(unknown_method(method_name));
  const core::Problem problem = load_problem(source);
  compare::Trial trial;
  faults.apply(problem.scenario(), trial, param_items);
  const json params = [&] {
    try {
      return parse_params(param_items);
    } catch (const core::InputError& e) {
      throw UsageError(e.what());  // named after the command, as every flag error
    }
  }();
  (void)method->params().validate(params, method->id(), problem.scenario());  // bad flags before any work
  // The execution check runs when asked or when the scenario has a world; its positions are drawn
  // for the seed before the method runs (a draw that finds no free point is exit 2).
  std::optional<compare::World> world;
  if (execute || problem.scenario().world) world = load_world_arg(source, problem.scenario(), seed);

  trial.seed = seed;
  std::optional<DurableFile> trace_file;
  if (!trace_path.empty()) {
    if (!method->simulated()) throw UsageError("--trace: method " + method->id() + " sends no messages (it runs on no network)");
    trace_file.emplace(trace_path, "--trace");
    trial.trace = [&trace_file](const distributed::TraceEvent& e) { trace_file->write(distributed::to_jsonl(e) + "\n"); };
  }
  const compare::Result result = compare::run_method(*method, problem, params, trial);
  if (trace_file) trace_file->commit();
  // The method never scores itself: run_method had core's validator and quality function do it.
  const core::Evaluation& e = result.evaluation;
  const Json report = evaluation_json(problem, e);
  const json r = result.to_json(problem);
  Json report_out = Json{{"method", method->id()},
                         {"scenario", problem.scenario().name},
                         {"seed", seed},
                         {"status", r["status"]},
                         {"reason", r["reason"]},
                         {"valid", e.valid},
                         {"violations", report["violations"]},
                         {"success", e.success},
                         {"solved", e.solved},
                         {"quality", e.quality},
                         {"belief_mismatch", r["belief_mismatch"]},
                         {"mismatched", r["mismatched"]},
                         {"robot_quality", report["robot_quality"]},
                         {"coalitions", report["coalitions"]},
                         {"solution", core::to_json(problem.scenario(), result.solution)},
                         {"params", r["params"]},
                         {"stats", r["stats"]}};
  if (!result.invariant_violations.empty()) {
    // Loud: what broke, with what reproduces it.
    report_out["invariant_violations"] = result.invariant_violations;
    // The whole run as a command (the loss was missing): scenario, method, seed, every
    // parameter given (the loss of --loss among them) and the fault schedule with the flags' faults.
    const std::string schedule = trial.faults.to_json(problem.scenario()).dump();
    std::string command = "asymtre solve " + compare::shell_word(source) + " --method " + compare::shell_word(method->id()) + " --seed " +
                          std::to_string(seed);
    for (const std::string& item : param_items) command += " --param " + compare::shell_word(item);
    command += " --faults <(echo " + compare::shell_word(schedule) + ")";
    std::cerr << "asymtre solve: INVARIANT VIOLATED (seed " << seed << ", params " << r["params"].dump() << ", faults " << schedule
              << "):\n";
    for (const auto& v : result.invariant_violations) std::cerr << "  " << v << "\n";
    std::cerr << "  reproduce: " << command << "\n";
  }
  if (world) report_out["execution"] = compare::check_execution(problem, result.solution, *world, seed).to_json(problem.scenario(), *world);
  write_json(out, report_out);
  return e.valid && result.invariant_violations.empty() ? kExitOk : kExitInvalid;
}

int cmd_generate(const GenerateOptions& options, const std::string& output, std::ostream& out) {
  const core::Scenario scenario = generate_scenario(options);
  // What we write must load back: check it before it reaches a file.
  const std::string text = core::to_json(scenario).dump(2) + "\n";
  (void)make_problem("generated scenario", core::parse_scenario(text));
  if (output.empty() || output == "-") out << text;
  else write_file_durably(output, text, "-o");
  return kExitOk;
}

// --- parsing ----------------------------------------------------------------------------------

int print_parse_error(const CLI::ParseError& e, const std::string& command, std::ostream& err) {
  err << "asymtre" << (command.empty() ? "" : " " + command) << ": " << e.what() << "\n"
      << "Run 'asymtre" << (command.empty() ? "" : " " + command) << " --help' for usage.\n";
  return kExitInput;
}

}  // namespace

int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "ASyMTRe / ASyMTRe-D multi-robot coalition formation (Tang & Parker).\n"
      "Exit codes: 0 ok, 1 invalid solution, 2 bad input or flags, 3 internal error.",
      "asymtre"};
  app.set_version_flag("--version", std::string("asymtre ") + ASYMTRE_VERSION);
  app.require_subcommand(1);
  std::string max_input_mib;
  // The top is what this machine's memory parses: a JSON document takes up to ~26 times its size
  // in memory (1.65 GB for 64 MiB of nested empty arrays), so 256 MiB stays under ~7 GB.
  app.add_option("--max-input-mib", max_input_mib,
                 "Largest input file or stdin read, in MiB, in [1, 256] (default 64; parsing takes up to ~26x the input in memory)")
      ->check(integer_in(1, 256));

  std::string scenario, solution_path, method_name, output;
  std::vector<std::string> robot_ids, params;
  std::uint64_t seed = 1;
  bool demo_json = false;
  GenerateOptions gen;

  auto* validate = app.add_subcommand("validate", "Check a scenario; exit 0 when valid, 2 with the error on stderr");
  validate->add_option("scenario", scenario, scenario_help())->required();

  auto* potential = app.add_subcommand("potential", "Potential solutions (Eq. 1) and utilities (Eq. 2) as JSON");
  potential->add_option("scenario", scenario, scenario_help())->required();
  potential->add_option("--robot", robot_ids, "Only this robot (repeatable); default: every robot");

  auto* check = app.add_subcommand("check", "Validate and score a team solution (exit 0 valid, 1 invalid)");
  check->add_option("scenario", scenario, scenario_help())->required();
  check->add_option("solution", solution_path, "Solution JSON {\"robots\": {...}} or a `solve` result; - reads stdin")->required();

  auto* generate = app.add_subcommand("generate", "Write a scenario: a base team replicated or randomized");
  auto* base_opt = generate->add_option("--base", gen.base, "Base scenario JSON file (or builtin:NAME)");
  auto* builtin_opt = generate->add_option("--builtin", gen.builtin, "Base builtin scenario (" + join(builtin_scenario_names()) + ")");
  base_opt->excludes(builtin_opt);
  auto* copies_opt =
      generate->add_option("--copies", gen.copies, "Replicate the base team N times, N in [1, 20000]")->check(integer_in(1, 20'000));
  auto* random_opt = generate->add_option("--random", gen.random, "A random team of N robots of the base types, N in [1, 100000]")
                         ->check(integer_in(1, 100'000));
  copies_opt->excludes(random_opt);
  auto* seed_opt = generate->add_option("--seed", gen.seed, "Seed of the random team, in [0, 2^64-1] (default 1)")->check(seed_text());
  auto* mix_opt = generate->add_option("--mix", gen.mix, "Type weights of the random team, e.g. I=1,II=2 (default: equal)");
  auto* cost_opt =
      generate->add_option("--cost-jitter", gen.cost_jitter, "Relative jitter of schema costs per robot (random team), in [0, 1]")
          ->check(finite_in(0, 1));
  auto* prob_opt =
      generate
          ->add_option("--probability-jitter", gen.probability_jitter, "Jitter of schema probabilities per robot (random team), in [0, 1]")
          ->check(finite_in(0, 1));
  for (auto* opt : {seed_opt, mix_opt, cost_opt, prob_opt}) opt->needs(random_opt);
  generate->add_option("-o,--output", output, "Output file (default: stdout)");

  auto* solve = app.add_subcommand(
      "solve", "Form coalitions with a method; prints {method, status, success, quality, belief_mismatch, solution, stats}");
  solve->footer("Methods (--method ID) and their parameters (--param KEY=VALUE):\n" + compare::builtin_methods().describe() +
                "search and exact stop after budget_ms (default 10 s), simulated methods after budget_ms (default 60 s),\n"
                "max_events (default 1e8) or max_in_flight (default 3e7), and report status budget_exhausted then.");
  solve->add_option("scenario", scenario, scenario_help())->required();
  solve->add_option("--method", method_name, "Method id (known: " + join(compare::builtin_methods().ids()) + "; see below)")->required();
  solve->add_option("--seed", seed, "Master seed of the trial, in [0, 2^64-1] (default 1)")->check(seed_text());
  solve->add_option("--param", params, "Method parameter KEY=VALUE (repeatable; VALUE as JSON when it parses)");
  std::string order, trace;
  solve->add_option("--order", order, "asymtre-d: start order of the robots, e.g. r3,r1,r2,r5,r4 (= --param order=...)");
  FaultArgs fault_args;
  fault_args.add_to(*solve);
  solve->add_option("--trace", trace, "Simulated methods: write the JSONL message trace to FILE");
  std::string budget_ms, max_orderings;
  solve->add_option("--budget-ms", budget_ms, "Wall-clock budget in ms, every method (= --param budget_ms=...)");
  solve->add_option("--max-orderings", max_orderings, "search: orderings to try at most (= --param max_orderings=...)");
  bool execute = false;
  solve->add_flag("--execute", execute,
                  "Check that the solution can be executed (OMPL paths, camera constraints; default when the scenario has a "
                  "\"world\"; else the default map): adds \"execution\" to the result. Each planning query stops after "
                  "world.planning_seconds (default 1 s)");

  RenderOptions render_opts;
  auto* render = app.add_subcommand("render", "Draw a solution's execution (map, paths, who guides whom, camera breaks) as SVG or PNG");
  render->add_option("scenario", render_opts.scenario, scenario_help())->required();
  render->add_option("solution", render_opts.solution, "Solution JSON or a `solve` result (its seed is used); - reads stdin")->required();
  render->add_option("--out", render_opts.out, "Output FILE.svg (written directly) or FILE.png (through gnuplot)")->required();
  auto* render_seed = render
                          ->add_option("--seed", render_opts.seed,
                                       "Trial seed for generated poses and planning, in [0, 2^64-1] (default: the solve result's, else 1)")
                          ->check(seed_text());
  render->add_option("--width", render_opts.width, "Width of the map in pixels, in [200, 4000] (default 900)")
      ->check(integer_in(200, 4000));
  double render_at_value = 0.0;
  auto* render_at = render->add_option("--at", render_at_value,
                                       "Draw the team at this moment, seconds in [0, 1e6] (the execution starts at 0; the trace's clock)");
  render->add_option("--trace", render_opts.trace, "A `solve --trace` JSONL file: robots dead at --at are drawn dead (needs --at)");

  auto* reproduce =
      app.add_subcommand("reproduce", "ASyMTRe-D, Sec. IV.B/IV.C: the simple case over all 120 start orders (k = 1, 2) and Eq. 3");
  ReproduceOptions repro;
  bool repro_json = false;
  reproduce->add_option("--jitter-us", repro.jitter_us, "Uniform latency jitter bound, microseconds, in [0, 1e9] (default 2000)")
      ->check(integer_in(0, 1'000'000'000));
  reproduce->add_option("--start-gap", repro.start_gap, "Seconds between robots starting, in [0, 1e6] (default 0.1)")
      ->check(finite_in(0, 1e6));
  reproduce->add_option("--eq3-copies", repro.eq3_team_copies, "Eq. 3 team: copies of the simple team, in [1, 200] (default 2, n = 10)")
      ->check(integer_in(1, 200));
  reproduce->add_option("--eq3-trials", repro.eq3_trials, "Eq. 3: random start orders, in [1, 100000] (default 100)")
      ->check(integer_in(1, 100'000));
  reproduce->add_option("--seed", repro.seed, "Trial i uses seed + i, in [0, 2^64-1] (default 1000)")->check(seed_text());
  reproduce
      ->add_option("--eq3-budget-s", repro.eq3_budget_seconds,
                   "Wall-clock seconds for the Eq. 3 trials, in [1, 86400] (default 600: no trial starts after it, the report says how "
                   "many ran; a trial of 200 copies takes 30-60 s)")
      ->check(finite_in(1, 86400));
  reproduce->add_flag("--json", repro_json, "Print the JSON report instead of Markdown");

  auto* demo = app.add_subcommand("demo", "The paper's simple case: potential solutions and the two coalitions of Fig. 3");
  demo->add_flag("--json", demo_json, "Print the results as one JSON object instead of text");

  Table5CommandOptions t5;
  auto* table5 = app.add_subcommand(
      "table5",
      "Measure the paper's Table V (the suite experiments/table5.json, compiled in) through the one trial runner; Markdown on stdout");
  table5->add_option("--n-min", t5.n_min, "Smallest team (multiple of 5, in [5, 1000]; default: the spec's 5)")->check(integer_in(5, 1000));
  table5->add_option("--n-max", t5.n_max, "Largest team (multiple of 5, in [5, 1000]; default: the spec's 50)")->check(integer_in(5, 1000));
  table5->add_option("--n-step", t5.n_step, "Team-size step (multiple of 5, in [5, 1000]; default: the spec's 5)")
      ->check(integer_in(5, 1000));
  table5->add_option("--report-n", t5.report_n, "The n the Markdown table states, one of the swept n (default 20)")
      ->check(integer_in(5, 1000));
  table5
      ->add_option("--seeds", t5.seeds, "Master seeds of the protocol and variant trials, each in [0, 2^64-1] (default: the specs' 1..10)")
      ->check(seed_text());
  table5->add_option("--threads", t5.threads, "Trials run in parallel, in [1, 256] (results do not depend on it; default 2)")
      ->check(integer_in(1, 256));
  table5->add_flag("--heterogeneous", t5.heterogeneous,
                   "Random teams of the paper's types (a new team per seed, cost and probability jitter 0.3) instead of copies; unproven "
                   "optima give gap intervals");
  table5->add_option("--exact-budget", t5.exact_budget, "Node budget of the exact optimum per team, in [1, 1e10] (default 2000000)")
      ->check(integer_in(1, 10'000'000'000));
  table5->add_option("--out", t5.out_dir,
                     "Result directory of the trials, one sub-directory per member spec (default results/table5; a rerun resumes)");
  table5->add_option("-o,--output", t5.output, "JSON report file (default results/table5.json; - for none)");
  table5->add_flag("--json", t5.json, "Print the JSON report instead of the Markdown table");
  table5->footer(
      "Bounded: 5884 trials, each within its method's budgets (budget_ms 60 s, max_events 1e8); the exhaustive\n"
      "orderings search stops at 6e7 operations. Default run: about 30 s and 170 MB on 2 idle cores (under 2 minutes loaded).");

  compare::SoakOptions soak_opts;
  std::string soak_output, soak_trace;
  auto* soak = app.add_subcommand("soak",
                                  "Random fault schedules over random scenarios, every simulated method; the invariants of "
                                  "every run checked (exit 1 naming the trials that break one, with commands that reproduce them). "
                                  "Bounded: --count trials x the methods");
  soak->add_option("--count", soak_opts.count, "Trials, in [1, 1000000] (default 100; the full soak is 1000)")
      ->check(integer_in(1, 1'000'000));
  soak->add_option("--first", soak_opts.first, "Index of the first trial, in [0, 1e9] (a failure's trial alone: --first I --count 1)")
      ->check(integer_in(0, 1'000'000'000));
  soak->add_option("--seed", soak_opts.seed, "Master seed, in [0, 2^64-1] (default 1)")->check(seed_text());
  soak->add_option("--threads", soak_opts.threads, "Trials in parallel, in [1, 1024] (results do not depend on it; default 1)")
      ->check(integer_in(1, 1024));
  soak->add_option("--method", soak_opts.methods,
                   "Simulated methods to run (repeatable; default asymtre-d central central-fallback replicated)");
  soak->add_option("--family", soak_opts.families,
                   "Scenario families, repeatable: transport, library (random schema libraries), tracking (default all three)");
  soak->add_flag("--issue10-draw", soak_opts.issue10_draw,
                 "Issue 10's draw (transport teams only, its loss levels), as earlier reports name trials");
  soak->add_option("-o,--output", soak_output, "JSON report file (default: stdout)");
  soak->add_option("--trace", soak_trace, "Write the JSONL message trace to FILE (needs --count 1 and one --method)");
  const auto experiment_commands = add_experiment_commands(app);
  const auto team_command = add_team_command(app);

  // The command named on the line, for error messages; unknown commands get a clear message.
  std::string command;
  if (argc > 1) {
    const std::string first = argv[1];
    if (!first.empty() && first[0] != '-') {
      bool known = false;
      for (const auto& n : command_names()) known = known || n == first;
      if (!known) {
        err << "asymtre: unknown command \"" << first << "\" (known: " << join(command_names()) << ")\n"
            << "Run 'asymtre --help' for usage.\n";
        return kExitInput;
      }
      command = first;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e, out, err) == 0 ? kExitOk : kExitInput;  // --help, --version
    return print_parse_error(e, command, err);
  }

  set_input_limit(max_input_mib.empty() ? core::kMaxInputBytes : std::stoull(max_input_mib) << 20);
  try {
    if (validate->parsed()) return cmd_validate(scenario, err);
    if (potential->parsed()) {
      once_each(robot_ids, "--robot");
      return cmd_potential(scenario, robot_ids, out);
    }
    if (check->parsed()) return cmd_check(scenario, solution_path, out);
    if (generate->parsed()) {
      if (gen.base.empty() && gen.builtin.empty()) throw UsageError("one of --base or --builtin is required");
      if (gen.copies == 0 && gen.random == 0) throw UsageError("one of --copies or --random is required");
      return cmd_generate(gen, output, out);
    }
    if (solve->parsed()) {
      // One value per parameter: a key given by --param twice, or by its flag and by
      // --param, is refused naming both rather than one silently winning.
      auto shown = [](const std::string& s) { return s.size() > 60 ? s.substr(0, 60) + "…" : s; };
      std::map<std::string, std::string> given;  // key -> how it was given
      for (const auto& item : params) {
        const auto eq = item.find('=');
        if (eq == std::string::npos || eq == 0) continue;  // parse_params names the malformed item
        const std::string key = item.substr(0, eq), how = "--param " + shown(item);
        if (const auto it = given.find(key); it != given.end())
          throw UsageError(it->second + " and " + how + " both set " + key + "; give it once");
        given[key] = how;
      }
      std::map<std::string, std::string> flags;
      auto flag = [&](const std::string& value, const char* key, const char* name, bool add = true) {
        if (value.empty()) return;
        if (const auto it = given.find(key); it != given.end())
          throw UsageError(std::string(name) + " " + shown(value) + " and " + it->second + " both set " + key + "; give it once");
        if (add) params.push_back(std::string(key) + "=" + value);
        flags[key] = name;
      };
      flag(order, "order", "--order");
      flag(budget_ms, "budget_ms", "--budget-ms");
      flag(max_orderings, "max_orderings", "--max-orderings");
      flag(fault_args.loss, "loss", "--loss", /*add=*/false);  // FaultArgs::apply adds it
      return cmd_solve(scenario, method_name, seed, params, trace, flags, execute, fault_args, out);
    }
    if (soak->parsed()) {
      once_each(soak_opts.methods, "--method");
      std::optional<DurableFile> trace_file;
      if (!soak_trace.empty()) {
        if (soak_opts.count != 1 || soak_opts.methods.size() != 1) throw UsageError("--trace: needs --count 1 and one --method");
        trace_file.emplace(soak_trace, "--trace");
        soak_opts.trace = [&trace_file](const distributed::TraceEvent& e) { trace_file->write(distributed::to_jsonl(e) + "\n"); };
      }
      Progress progress(err, "asymtre soak", static_cast<std::size_t>(soak_opts.count));
      soak_opts.progress = [&progress](int done, int) { progress.set(static_cast<std::size_t>(done)); };
      const compare::SoakSummary s = compare::run_soak(soak_opts);
      if (trace_file) trace_file->commit();
      const std::string text = s.to_json().dump(2) + "\n";
      if (soak_output.empty() || soak_output == "-") out << text;
      else write_file_durably(soak_output, text, "-o");
      for (const auto& f : s.failures)
        err << "asymtre soak: trial " << f.trial << " (" << f.method << ", seed " << f.seed << ", " << f.scenario.dump() << ", params "
            << f.params.dump() << ", faults " << f.faults.dump() << ") "
            << (f.error.empty() ? "broke: " + f.violations.front() : "threw: " + f.error) << "\n  reproduce: " << f.command
            << "\n  or: " << f.solve << " (SCENARIO.json: the failure's scenario_json in the report)\n";
      if (s.violations > s.failures.size())
        err << "asymtre soak: " << s.violations - s.failures.size() << " more runs broke an invariant (the report keeps the first "
            << s.failures.size() << ")\n";
      return s.violations == 0 ? kExitOk : kExitInvalid;
    }
    if (render->parsed()) {
      render_opts.seed_given = render_seed->count() > 0;
      if (render_at->count() > 0) render_opts.at = render_at_value;
      return run_render_command(render_opts, out, err);
    }
    if (demo->parsed()) return run_demo(out, demo_json);
    if (reproduce->parsed()) {
      std::optional<Progress> progress;
      repro.progress = [&](std::size_t done, std::size_t total) {
        if (!progress) progress.emplace(err, "asymtre reproduce", total, 0, "runs");
        progress->set(done, total);
      };
      const json report = reproduce_simple_case(repro);
      if (repro_json) write_json(out, report);
      else print_reproduction(report, out);
      return kExitOk;
    }
    if (table5->parsed()) {
      once_each(t5.seeds, "--seeds");
      for (int i = 0; i < argc; ++i) t5.command_line += (i ? " " : "") + std::string(argv[i]);
      return run_table5_command(t5, out, err);
    }
    if (const int rc = run_team_command(*team_command, out, err); rc >= 0) return rc;
    {
      std::string line;
      for (int i = 0; i < argc; ++i) line += (i ? " " : "") + std::string(argv[i]);
      if (const int rc = run_experiment_commands(*experiment_commands, line, out, err); rc >= 0) return rc;
    }
  } catch (const core::InputError& e) {
    err << e.what() << "\n";
    return kExitInput;
  } catch (const UsageError& e) {
    err << "asymtre " << command << ": " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    err << "asymtre " << command << ": internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  err << "asymtre: no command given\n";
  return kExitInput;
}

}  // namespace asymtre::experiments
