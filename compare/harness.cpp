#include "asymtre/compare/harness.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <system_error>
#include <exception>
#include <mutex>
#include <thread>

#include "asymtre/centralized/exact.hpp"
#include "asymtre/compare/execution.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/validator.hpp"

#ifndef ASYMTRE_GIT_COMMIT
#define ASYMTRE_GIT_COMMIT ""
#endif

namespace asymtre::compare {

namespace {

using distributed::TeamChange;
using distributed::TeamChangeKind;

const char* kill_name(Kill k) {
  switch (k) {
    case Kill::None: return "none";
    case Kill::RandomRobot: return "random_robot";
    case Kill::BaseStation: return "base_station";
  }
  return "?";
}

// The team change a fault schedule makes on a scenario, drawn from the trial's fault stream.
std::optional<TeamChange> draw_change(const FaultSchedule& f, const core::Scenario& s, std::uint64_t seed) {
  if (!f.change) return std::nullopt;
  core::Rng rng(core::derive_seed(seed, {kFaultStream, 2}));
  const int n = static_cast<int>(s.team.size());
  TeamChange c;
  c.kind = *f.change;
  c.at = f.change_at;
  // Robot 0 is the base station of `central`: a change there is the base-death fault's business.
  c.robot = n > 1 ? 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(n - 1))) : 0;
  if (c.kind == TeamChangeKind::SensorLoss) {
    // A robot with a sensor to lose (every robot type in the transport task has one).
    for (int tries = 0; tries < n; ++tries) {
      const auto& type = s.robot_types[static_cast<std::size_t>(s.team[static_cast<std::size_t>(c.robot)].type)];
      if (!type.sensors.empty()) {
        c.sensor = type.sensors[static_cast<std::size_t>(rng.below(type.sensors.size()))];
        return c;
      }
      c.robot = n > 1 ? 1 + c.robot % (n - 1) : 0;
    }
    return std::nullopt;
  }
  return c;
}

int draw_victim(const FaultSchedule& f, int n, std::uint64_t seed) {
  if (f.kill == Kill::BaseStation) return 0;
  if (f.kill == Kill::RandomRobot) {
    core::Rng rng(core::derive_seed(seed, {kFaultStream, 1}));
    return static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
  }
  return -1;
}

}  // namespace

std::string FaultSchedule::validate() const {
  if (name.empty()) return "fault.name: empty";
  if (!(loss >= 0.0 && loss <= 1.0)) return "fault " + name + ": loss " + std::to_string(loss) + " is not in [0, 1]";
  if (!std::isfinite(kill_at) || kill_at < 0.0) return "fault " + name + ": kill_at must be finite and >= 0";
  if (!std::isfinite(change_at) || change_at <= 0.0) return "fault " + name + ": change_at must be finite and > 0";
  return "";
}

std::vector<FaultSchedule> standard_faults() {
  FaultSchedule none, loss, robot, robot_mid, robot_exec, base, base_exec;
  loss.name = "loss10";
  loss.loss = 0.10;
  // Deaths at the protocol moments that matter (DESIGN §4a), of a robot drawn per seed: right
  // after its help is settled (the column Table V reports), mid-negotiation, and 2 s into its
  // execution.
  robot.name = "robot_death";
  robot.kill = Kill::RandomRobot;
  robot.kill_moment = distributed::Moment::kConfirmed;
  robot.kill_at = 0.0;
  robot_mid = robot;
  robot_mid.name = "robot_death_mid_negotiation";
  robot_mid.kill_moment = distributed::Moment::kFirstReply;
  robot_exec = robot;
  robot_exec.name = "robot_death_during_execution";
  robot_exec.kill_moment = distributed::Moment::kExecuting;
  robot_exec.kill_at = 2.0;
  // The base station (central's) dies while it collects capabilities, before any plan: as it
  // acknowledges its first capability (a time would miss it: with every robot known it plans
  // within a millisecond), or 2 s into execution; methods without one have nothing to lose
  // (recorded as not applicable).
  base.name = "base_death";
  base.kill = Kill::BaseStation;
  base.kill_moment = distributed::Moment::kFirstReply;
  base.kill_at = 0.0;
  base_exec = base;
  base_exec.name = "base_death_during_execution";
  base_exec.kill_moment = distributed::Moment::kExecuting;
  base_exec.kill_at = 2.0;
  return {none, loss, robot, robot_mid, robot_exec, base, base_exec};
}

std::vector<FaultSchedule> maintenance_faults() {
  // Mid-run, at two moments of the 20 s mission: 2 s (ASyMTRe-D still negotiating beyond the
  // smallest teams; central and replicated have planned) and 12 s (every method executing).
  std::vector<FaultSchedule> out;
  for (const double at : {12.0, 2.0})
    for (auto k : {TeamChangeKind::SensorLoss, TeamChangeKind::Join, TeamChangeKind::Leave}) {
      FaultSchedule f;
      f.name = std::string("change_") + distributed::to_string(k) + (at == 12.0 ? "" : "_at2");
      f.change = k;
      f.change_at = at;
      out.push_back(f);
    }
  return out;
}

std::vector<MethodRun> protocol_methods() {
  return {{"asymtre-d", "asymtre-d", nlohmann::json::object()},
          {"central", "central", nlohmann::json::object()},
          {"replicated", "replicated", nlohmann::json::object()},
          {"replicated+consistency", "replicated", {{"consistency_rounds", 2}}}};
}

std::string HarnessSpec::validate() const {
  if (methods.empty()) return "methods: empty";
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const MethodRun& m = methods[i];
    const std::string at = "methods[" + std::to_string(i) + "]";
    if (m.label.empty()) return at + ".label: empty";
    const Method* method = builtin_methods().find(m.method);
    if (!method) {
      std::string known;
      for (const auto& id : builtin_methods().ids()) known += (known.empty() ? "" : ", ") + id;
      return at + ".method: unknown method \"" + m.method + "\" (known: " + known + ")";
    }
    try {
      (void)method->params().validate(m.params, m.method);
    } catch (const std::exception& e) {
      return at + ".params: " + e.what();
    }
    for (std::size_t j = 0; j < i; ++j)
      if (methods[j].label == m.label) return at + ".label: \"" + m.label + "\" used twice";
  }
  if (scenarios.empty()) return "scenarios: empty";
  if (seeds.empty()) return "seeds: empty";
  if (faults.empty()) return "faults: empty";
  for (const auto& f : faults)
    if (auto e = f.validate(); !e.empty()) return e;
  if (threads < 1) return "threads: " + std::to_string(threads) + " must be >= 1";
  if (exact_node_budget < 1) return "exact_node_budget: must be >= 1";
  return "";
}

Reference compute_reference(const core::Problem& problem, std::int64_t node_budget) {
  centralized::ExactSearch::Options o;
  o.termination = centralized::iteration_budget(node_budget);
  const auto s = centralized::ExactSearch::solve(problem, o);
  Reference r;
  r.proven = s.status == centralized::ExactSearch::Status::kProvenOptimal;
  r.quality = s.evaluation.quality;
  r.solved = s.evaluation.solved;
  r.bound_solved = s.bound_solved;
  r.bound_quality = s.bound_quality;
  r.nodes = s.nodes;
  r.seconds = s.seconds;
  return r;
}

TrialRow run_trial(const ScenarioCase& sc, const Reference& ref, const MethodRun& run, const FaultSchedule& fault,
                   std::uint64_t seed, bool execute, const std::optional<distributed::RetransmissionPolicy>& retransmission) {
  const core::Problem problem(sc.scenario);
  const int n = problem.size();
  TrialRow row;
  row.method = run.label;
  row.scenario = sc.name;
  row.fault = fault.name;
  row.n = n;
  row.seed = seed;

  // The same trial for every method (DESIGN §4a): seed, network, faults.
  Trial trial;
  trial.seed = seed;
  trial.network.loss_probability = fault.loss;
  trial.retransmission = retransmission;
  const int victim = draw_victim(fault, n, seed);
  const distributed::When when{fault.kill_moment, fault.kill_at};
  if (fault.kill == Kill::BaseStation) trial.faults.base_death = when;
  else if (victim >= 0) trial.faults.deaths.push_back({victim, when, std::nullopt});
  trial.change = draw_change(fault, sc.scenario, seed);

  const Method* method = builtin_methods().find(run.method);
  if (!method) throw std::invalid_argument("unknown method \"" + run.method + "\"");
  const Result r = run_method(*method, problem, run.params, trial);
  const core::Evaluation& eval = r.evaluation;
  const Figures& f = r.summary.figures;

  // Who is gone is what happened in the run (a death at a moment that never came did not).
  std::vector<bool> gone(static_cast<std::size_t>(n), false);
  for (std::size_t i = 0; i < r.summary.alive.size() && i < gone.size(); ++i) gone[i] = !r.summary.alive[i];
  const bool leave = trial.change && trial.change->kind == TeamChangeKind::Leave;
  if (leave) gone[static_cast<std::size_t>(trial.change->robot)] = true;

  row.status = to_string(r.status);
  row.valid = eval.valid;
  row.violations = static_cast<int>(eval.violations.size());
  row.success = eval.success;
  row.solved = eval.solved;
  row.alive = static_cast<int>(std::count(gone.begin(), gone.end(), false));
  // The team the result is judged on (a leaver is not part of it).
  const int team = n - (leave ? 1 : 0);
  row.solved_fraction = static_cast<double>(eval.solved) / static_cast<double>(std::max(team, 1));
  row.survivor_solved_fraction = row.alive > 0 ? std::min(1.0, static_cast<double>(eval.solved) / row.alive) : 0.0;
  row.quality = eval.quality;
  row.belief_mismatch = r.belief_mismatch();
  row.invariant_violations = r.invariant_violations;
  if (ref.proven && !trial.change && fault.kill == Kill::None)
    row.gap = ref.quality > 0.0 ? (ref.quality - eval.quality) / ref.quality : 0.0;
  if (!ref.proven && ref.bound_solved == ref.solved && !trial.change && fault.kill == Kill::None && eval.solved == ref.solved) {
    // (Q* - Q) / Q* grows with Q*, and Q* >= max(incumbent, Q).
    const auto gap_at = [&](double q_star) { return q_star > 0.0 ? std::max(0.0, (q_star - eval.quality) / q_star) : 0.0; };
    row.gap_low = gap_at(std::max(ref.quality, eval.quality));
    row.gap_high = gap_at(std::max(ref.bound_quality, eval.quality));
  }
  row.time_to_solution = f.time_to_solution;
  row.messages = f.messages;
  row.bytes = f.bytes;
  row.by_type = f.by_type;
  row.operations = f.operations;
  row.cpu_seconds = f.cpu_seconds;
  row.team_changed = trial.change.has_value();
  row.maintenance_messages = f.maintenance_messages;
  row.maintenance_bytes = f.maintenance_bytes;
  row.maintenance_operations = f.maintenance_operations;
  row.maintenance_emulated = f.maintenance_emulated;
  const nlohmann::json& d = r.summary.details;
  if (d.contains("agreement")) row.agreement = d["agreement"].get<bool>();
  if (d.contains("consistency")) row.consistency_messages = d["consistency"]["messages"].get<std::uint64_t>();
  if (d.contains("sequential") && d["sequential"].contains("help_durations")) {
    const nlohmann::json& h = d["sequential"]["help_durations"];
    row.help_durations = h["source"].get<std::string>();
    const nlohmann::json& v = row.help_durations == "world" ? h["mean_seconds"] : h["seconds"];
    if (v.is_number()) row.help_seconds = v.get<double>();
  }
  if (execute || sc.scenario.world) {
    const World world = read_world(sc.scenario, seed);
    const Execution ex = check_execution(problem, r.summary.solution, world, seed);
    row.executable = ex.executable;
    row.makespan = ex.makespan;
    row.execution_reason = ex.reason();
    row.planning_seconds = ex.planning_seconds;
  }
  return row;
}

HarnessResult run_harness(const HarnessSpec& spec) {
  if (auto e = spec.validate(); !e.empty()) throw std::invalid_argument("harness: " + e);
  HarnessResult out;
  for (const auto& sc : spec.scenarios) out.references.push_back(compute_reference(core::Problem(sc.scenario), spec.exact_node_budget));
  struct Job {
    std::size_t scenario;
    std::size_t method;
    std::size_t fault;
    std::uint64_t seed;
  };
  std::vector<Job> jobs;
  for (std::size_t s = 0; s < spec.scenarios.size(); ++s)
    for (std::size_t f = 0; f < spec.faults.size(); ++f)
      for (std::size_t m = 0; m < spec.methods.size(); ++m)
        for (auto seed : spec.seeds) jobs.push_back({s, m, f, seed});
  out.rows.resize(jobs.size());
  std::mutex progress_mutex;
  std::size_t done = 0;
  auto work = [&](std::size_t i) {
    const Job& j = jobs[i];
    out.rows[i] = run_trial(spec.scenarios[j.scenario], out.references[j.scenario], spec.methods[j.method], spec.faults[j.fault], j.seed,
                            spec.execute, spec.retransmission);
    out.rows[i].index = i;
    if (spec.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      spec.progress(++done, jobs.size());
    }
  };
  // Never more threads than trials; a thread that cannot be created leaves its share to the
  // others (rows do not depend on which thread ran them).
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(spec.threads), jobs.size());
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    try {
      for (std::size_t i = next++; i < jobs.size(); i = next++) work(i);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = jobs.size();  // the others stop too
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error&) {
      break;
    }
  }
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  out.aggregates = aggregate(out.rows);
  return out;
}

std::vector<Aggregate> aggregate(const std::vector<TrialRow>& rows) {
  std::vector<Aggregate> out;
  std::vector<std::vector<const TrialRow*>> groups;
  for (const auto& r : rows) {
    std::size_t g = 0;
    while (g < out.size() && !(out[g].method == r.method && out[g].scenario == r.scenario && out[g].n == r.n && out[g].fault == r.fault)) ++g;
    if (g == out.size()) {
      Aggregate a;
      a.method = r.method;
      a.scenario = r.scenario;
      a.fault = r.fault;
      a.n = r.n;
      out.push_back(a);
      groups.emplace_back();
    }
    groups[g].push_back(&r);
  }
  for (std::size_t g = 0; g < out.size(); ++g) {
    auto col = [&](auto get) {
      std::vector<double> v;
      for (const TrialRow* r : groups[g])
        if (auto x = get(*r)) v.push_back(*x);
      return summarize(v);
    };
    Aggregate& a = out[g];
    a.trials = groups[g].size();
    std::size_t valid = 0;
    for (const TrialRow* r : groups[g]) valid += r->valid ? 1 : 0;
    a.valid_rate = static_cast<double>(valid) / static_cast<double>(a.trials);
    using O = std::optional<double>;
    a.belief_mismatch = col([](const TrialRow& r) { return O(static_cast<double>(r.belief_mismatch)); });
    a.success = col([](const TrialRow& r) { return O(r.success ? 1.0 : 0.0); });
    a.solved_fraction = col([](const TrialRow& r) { return O(r.solved_fraction); });
    a.survivor_solved_fraction = col([](const TrialRow& r) { return O(r.survivor_solved_fraction); });
    a.quality = col([](const TrialRow& r) { return O(r.quality); });
    a.gap = col([](const TrialRow& r) { return r.gap; });
    a.time_to_solution = col([](const TrialRow& r) { return O(r.time_to_solution); });
    a.messages = col([](const TrialRow& r) { return O(static_cast<double>(r.messages)); });
    a.bytes = col([](const TrialRow& r) { return O(static_cast<double>(r.bytes)); });
    a.operations = col([](const TrialRow& r) { return O(static_cast<double>(r.operations)); });
    a.cpu_seconds = col([](const TrialRow& r) { return O(r.cpu_seconds); });
    a.maintenance_messages = col([](const TrialRow& r) { return O(static_cast<double>(r.maintenance_messages)); });
    a.maintenance_operations = col([](const TrialRow& r) { return O(static_cast<double>(r.maintenance_operations)); });
    std::size_t executable = 0;
    for (const TrialRow* r : groups[g])
      if (r->executable) {
        ++a.executed;
        executable += *r->executable ? 1 : 0;
      }
    a.executable_rate = a.executed > 0 ? static_cast<double>(executable) / static_cast<double>(a.executed) : 0.0;
    a.makespan = col([](const TrialRow& r) { return r.makespan; });
  }
  return out;
}

nlohmann::json TrialRow::to_json() const {
  nlohmann::json j{{"index", index},
                   {"method", method},
                   {"scenario", scenario},
                   {"n", n},
                   {"seed", seed},
                   {"fault", fault},
                   {"status", status},
                   {"valid", valid},
                   {"violations", violations},
                   {"success", success},
                   {"solved", solved},
                   {"alive", alive},
                   {"solved_fraction", solved_fraction},
                   {"survivor_solved_fraction", survivor_solved_fraction},
                   {"quality", quality},
                   {"belief_mismatch", belief_mismatch},
                   {"invariant_violations", invariant_violations},
                   {"gap", gap ? nlohmann::json(*gap) : nlohmann::json(nullptr)},
                   {"gap_interval", gap_low ? nlohmann::json::array({*gap_low, *gap_high}) : nlohmann::json(nullptr)},
                   {"time_to_solution", time_to_solution},
                   {"messages", messages},
                   {"bytes", bytes},
                   {"by_type", by_type},
                   {"operations", operations},
                   {"cpu_seconds", cpu_seconds},
                   {"team_changed", team_changed},
                   {"maintenance_emulated", maintenance_emulated},
                   {"maintenance_messages", maintenance_messages},
                   {"maintenance_bytes", maintenance_bytes},
                   {"maintenance_operations", maintenance_operations},
                   {"consistency_messages", consistency_messages}};
  j["agreement"] = agreement ? nlohmann::json(*agreement) : nlohmann::json(nullptr);
  j["executable"] = executable ? nlohmann::json(*executable) : nlohmann::json(nullptr);
  j["makespan"] = makespan ? nlohmann::json(*makespan) : nlohmann::json(nullptr);
  j["execution_reason"] = execution_reason;
  j["planning_seconds"] = planning_seconds;
  j["help_durations"] = help_durations.empty() ? nlohmann::json(nullptr) : nlohmann::json(help_durations);
  j["help_seconds"] = help_seconds ? nlohmann::json(*help_seconds) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json Aggregate::to_json() const {
  using compare::to_json;
  return {{"method", method},
          {"scenario", scenario},
          {"n", n},
          {"fault", fault},
          {"trials", trials},
          {"valid_rate", valid_rate},
          {"belief_mismatch", to_json(belief_mismatch)},
          {"success", to_json(success)},
          {"solved_fraction", to_json(solved_fraction)},
          {"survivor_solved_fraction", to_json(survivor_solved_fraction)},
          {"quality", to_json(quality)},
          {"gap", to_json(gap)},
          {"time_to_solution", to_json(time_to_solution)},
          {"messages", to_json(messages)},
          {"bytes", to_json(bytes)},
          {"operations", to_json(operations)},
          {"cpu_seconds", to_json(cpu_seconds)},
          {"maintenance_messages", to_json(maintenance_messages)},
          {"maintenance_operations", to_json(maintenance_operations)},
          {"executed", executed},
          {"executable_rate", executed > 0 ? nlohmann::json(executable_rate) : nlohmann::json(nullptr)},
          {"makespan", to_json(makespan)}};
}

std::string git_commit(const std::string& source_dir) {
  // The commit at run time first (a configure-time value goes stale as the tree moves on).
  const std::string cmd = "git " + (source_dir.empty() ? std::string() : "-C '" + source_dir + "' ") + "rev-parse HEAD 2>/dev/null";
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[64] = {};
    const bool got = std::fgets(buf, sizeof buf, p) != nullptr;
    pclose(p);
    std::string s = got ? buf : "";
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    if (s.size() == 40) return s;
  }
  const std::string configured = ASYMTRE_GIT_COMMIT;
  return configured.empty() ? "unknown" : configured;
}

nlohmann::json report_json(const HarnessSpec& spec, const HarnessResult& result, const Provenance& prov) {
  nlohmann::json faults = nlohmann::json::array();
  for (const auto& f : spec.faults)
    faults.push_back({{"name", f.name}, {"loss", f.loss}, {"kill", kill_name(f.kill)}, {"kill_at", f.kill_at},
                      {"kill_moment", f.kill_moment ? nlohmann::json(distributed::moment_name(*f.kill_moment)) : nlohmann::json(nullptr)},
                      {"change", f.change ? nlohmann::json(distributed::to_string(*f.change)) : nlohmann::json(nullptr)},
                      {"change_at", f.change_at}});
  // Every method with the parameters it ran with, defaults filled in.
  nlohmann::json methods = nlohmann::json::array();
  for (const auto& m : spec.methods)
    methods.push_back({{"label", m.label}, {"method", m.method},
                       {"params", builtin_methods().find(m.method)->params().validate(m.params, m.method).json()}});
  nlohmann::json scenarios = nlohmann::json::array();
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i) {
    const auto& r = result.references[i];
    scenarios.push_back({{"name", spec.scenarios[i].name}, {"n", spec.scenarios[i].scenario.team.size()},
                         {"optimum", {{"proven", r.proven}, {"quality", r.quality}, {"solved", r.solved},
                                      {"bound", {{"solved", r.bound_solved}, {"quality", r.bound_quality}}},
                                      {"nodes", r.nodes}, {"seconds", r.seconds}}}});
  }
  nlohmann::json rows = nlohmann::json::array(), aggs = nlohmann::json::array();
  for (const auto& r : result.rows) rows.push_back(r.to_json());
  for (const auto& a : result.aggregates) aggs.push_back(a.to_json());
  return {{"report", "asymtre.compare"},
          {"version", kReportVersion},
          {"provenance", {{"git_commit", prov.git_commit}, {"asymtre_version", prov.version}, {"command", prov.command}}},
          {"parameters",
           {{"methods", methods}, {"seeds", spec.seeds}, {"faults", faults}, {"exact_node_budget", spec.exact_node_budget},
            {"retransmission", spec.retransmission ? spec.retransmission->to_json() : nlohmann::json("each method's own default")}}},
          {"scenarios", scenarios},
          {"trials", rows},
          {"aggregates", aggs}};
}

}  // namespace asymtre::compare
