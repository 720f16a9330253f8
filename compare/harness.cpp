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
#include <thread>

#include "asymtre/centralized/exact.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/knowledge_base.hpp"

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

// "Kind{from=3,to=1,...}" -> the value of `key=`, or -1.
int field(const std::string& msg, const std::string& key) {
  const auto at = msg.find(key + "=");
  if (at == std::string::npos) return -1;
  return std::atoi(msg.c_str() + at + key.size() + 1);
}

void fill_from_planning(TrialRow& row, const distributed::PlanningResult& r) {
  row.time_to_solution = r.time_to_solution;
  row.messages = r.messages();
  row.bytes = r.bytes();
  const auto st = r.stats();
  row.by_type = st["by_type"];
  row.operations = r.operations;
  row.cpu_seconds = r.cpu_seconds;
  row.maintenance_messages = r.maintenance_messages;
  row.maintenance_bytes = r.maintenance_bytes;
  row.maintenance_operations = r.maintenance_operations;
  if (r.method == "replicated") {
    row.agreement = r.agreement;
    row.consistency_messages = r.consistency_messages;
  }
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
  FaultSchedule none, loss, robot, base;
  loss.name = "loss10";
  loss.loss = 0.10;
  robot.name = "robot_death";
  robot.kill = Kill::RandomRobot;
  base.name = "base_death";
  base.kill = Kill::BaseStation;
  return {none, loss, robot, base};
}

std::vector<FaultSchedule> maintenance_faults() {
  std::vector<FaultSchedule> out;
  for (auto k : {TeamChangeKind::SensorLoss, TeamChangeKind::Join, TeamChangeKind::Leave}) {
    FaultSchedule f;
    f.name = std::string("change_") + distributed::to_string(k);
    f.change = k;
    out.push_back(f);
  }
  return out;
}

std::string HarnessSpec::validate() const {
  if (methods.empty()) return "methods: empty";
  for (const auto& m : methods)
    if (std::find(protocol_methods().begin(), protocol_methods().end(), m) == protocol_methods().end())
      return "methods: unknown method \"" + m + "\" (known: asymtre-d, central, replicated, replicated+consistency)";
  if (scenarios.empty()) return "scenarios: empty";
  if (seeds.empty()) return "seeds: empty";
  if (faults.empty()) return "faults: empty";
  for (const auto& f : faults)
    if (auto e = f.validate(); !e.empty()) return e;
  if (threads < 1) return "threads: " + std::to_string(threads) + " must be >= 1";
  if (exact_node_budget < 1) return "exact_node_budget: must be >= 1";
  if (auto e = asymtre_d.validate(); !e.empty()) return "asymtre_d." + e;
  if (auto e = replicated.validate(); !e.empty()) return "replicated." + e;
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
  r.nodes = s.nodes;
  r.seconds = s.seconds;
  return r;
}

TrialRow run_trial(const HarnessSpec& spec, const ScenarioCase& sc, const Reference& ref, const std::string& method,
                   const FaultSchedule& fault, std::uint64_t seed) {
  const core::Problem problem(sc.scenario);
  const int n = problem.size();
  TrialRow row;
  row.method = method;
  row.scenario = sc.name;
  row.fault = fault.name;
  row.n = n;
  row.seed = seed;

  distributed::SimulatorOptions sim;
  sim.seed = seed;
  sim.network.loss_probability = fault.loss;
  const int victim = draw_victim(fault, n, seed);
  if (victim >= 0) sim.network.outages.push_back({victim, distributed::seconds(fault.kill_at), std::nullopt});
  const std::optional<TeamChange> change = draw_change(fault, sc.scenario, seed);

  core::Evaluation eval;
  std::vector<bool> gone(static_cast<std::size_t>(n), false);
  if (victim >= 0) gone[static_cast<std::size_t>(victim)] = true;
  if (change && change->kind == TeamChangeKind::Leave) gone[static_cast<std::size_t>(change->robot)] = true;

  if (method == "asymtre-d") {
    if (!change) {
      const auto r = distributed::run_asymtre_d(problem, spec.asymtre_d, sim);
      eval = core::evaluate(problem, r.solution);  // judged again here: the harness trusts nobody
      row.time_to_solution = r.time_to_solution;
      const auto st = r.stats();
      row.messages = st["messages"].get<std::uint64_t>();
      row.bytes = st["bytes"].get<std::uint64_t>();
      row.by_type = st["by_type"];
      row.operations = r.operations;
    } else {
      // Maintenance in ASyMTRe-D is local: only the robots the change affects negotiate again
      // (the changed robot, the robots it provided for; a joiner). Their messages are counted
      // in a negotiation of the changed team: messages sent by an affected robot or addressed
      // to one; their operations are the re-planning work.
      const auto before = distributed::run_asymtre_d(problem, spec.asymtre_d, sim);
      std::set<int> affected;
      if (change->kind != TeamChangeKind::Leave) affected.insert(change->robot);
      if (change->kind != TeamChangeKind::Join)
        for (int r = 0; r < n; ++r)
          if (const auto& a = before.solution.robots[static_cast<std::size_t>(r)])
            for (const auto& rc : a->receive)
              if (rc.from == change->robot) affected.insert(r);
      const auto truth = distributed::team_truth(sc.scenario, change);
      const auto after = distributed::pose_problem(sc.scenario, truth.after);
      row.team_changed = true;
      if (after.problem) {
        std::map<int, int> sub;
        for (std::size_t i = 0; i < after.robots.size(); ++i) sub[after.robots[i]] = static_cast<int>(i);
        std::set<int> affected_sub;
        for (int r : affected)
          if (sub.count(r)) affected_sub.insert(sub[r]);
        distributed::SimulatorOptions sim2 = sim;
        sim2.network.outages.clear();
        if (victim >= 0 && sub.count(victim)) sim2.network.outages.push_back({sub[victim], 0, std::nullopt});
        distributed::TraceSink sink;
        const auto r = distributed::run_asymtre_d(*after.problem, spec.asymtre_d, sim2, {}, &sink);
        for (const auto& line : sink.lines) {
          const auto j = nlohmann::json::parse(line, nullptr, false);
          if (j.is_discarded() || j.value("event", "") != "send" || !j.contains("msg")) continue;
          const std::string msg = j["msg"];
          const int from = field(msg, "from"), to = field(msg, "to");
          if (affected_sub.count(from) || affected_sub.count(to)) {
            ++row.maintenance_messages;
            row.maintenance_bytes += j.value("size", std::uint64_t{0});
          }
        }
        for (int a : affected_sub) row.maintenance_operations += r.robots[static_cast<std::size_t>(a)].operations;
        eval = r.evaluation;
      } else {
        eval = core::evaluate(problem, core::TeamSolution::all_failed(n));
      }
      const auto st = before.stats();
      row.time_to_solution = before.time_to_solution;
      row.messages = st["messages"].get<std::uint64_t>() + row.maintenance_messages;
      row.bytes = st["bytes"].get<std::uint64_t>() + row.maintenance_bytes;
      row.by_type = st["by_type"];
      row.operations = before.operations + row.maintenance_operations;
    }
  } else if (method == "central") {
    distributed::CentralOptions o = spec.central;
    o.change = change;
    const auto r = distributed::run_central(problem, o, sim);
    eval = r.evaluation;
    if (!change) eval = core::evaluate(problem, r.solution);
    fill_from_planning(row, r);
    row.team_changed = r.team_changed;
  } else if (method == "replicated" || method == "replicated+consistency") {
    distributed::ReplicatedOptions o = spec.replicated;
    if (method == "replicated+consistency" && o.consistency_rounds == 0) o.consistency_rounds = 2;
    o.change = change;
    const auto r = distributed::run_replicated(problem, o, sim);
    eval = r.evaluation;
    if (!change) eval = core::evaluate(problem, r.solution);
    fill_from_planning(row, r);
    row.team_changed = r.team_changed;
  } else {
    throw std::invalid_argument("unknown method \"" + method + "\"");
  }

  const int team = static_cast<int>(eval.robot_quality.size()) > 0 ? static_cast<int>(eval.robot_quality.size()) : n;
  row.valid = eval.valid;
  row.violations = static_cast<int>(eval.violations.size());
  row.success = eval.success;
  row.solved = eval.solved;
  row.alive = static_cast<int>(std::count(gone.begin(), gone.end(), false));
  if (change && change->kind == TeamChangeKind::Leave) row.alive = std::min(row.alive, team);
  row.solved_fraction = static_cast<double>(eval.solved) / static_cast<double>(std::max(team, 1));
  row.survivor_solved_fraction = row.alive > 0 ? std::min(1.0, static_cast<double>(eval.solved) / row.alive) : 0.0;
  row.quality = eval.quality;
  if (ref.proven && !change && fault.kill == Kill::None)
    row.gap = ref.quality > 0.0 ? (ref.quality - eval.quality) / ref.quality : 0.0;
  return row;
}

HarnessResult run_harness(const HarnessSpec& spec) {
  if (auto e = spec.validate(); !e.empty()) throw std::invalid_argument("harness: " + e);
  HarnessResult out;
  for (const auto& sc : spec.scenarios) out.references.push_back(compute_reference(core::Problem(sc.scenario), spec.exact_node_budget));
  struct Job {
    std::size_t scenario;
    std::string method;
    std::size_t fault;
    std::uint64_t seed;
  };
  std::vector<Job> jobs;
  for (std::size_t s = 0; s < spec.scenarios.size(); ++s)
    for (std::size_t f = 0; f < spec.faults.size(); ++f)
      for (const auto& m : spec.methods)
        for (auto seed : spec.seeds) jobs.push_back({s, m, f, seed});
  out.rows.resize(jobs.size());
  auto work = [&](std::size_t i) {
    const Job& j = jobs[i];
    out.rows[i] = run_trial(spec, spec.scenarios[j.scenario], out.references[j.scenario], j.method, spec.faults[j.fault], j.seed);
    out.rows[i].index = i;
  };
  if (spec.threads <= 1) {
    for (std::size_t i = 0; i < jobs.size(); ++i) work(i);
  } else {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < spec.threads; ++t)
      pool.emplace_back([&] {
        for (std::size_t i = next++; i < jobs.size(); i = next++) work(i);
      });
    for (auto& t : pool) t.join();
  }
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
                   {"valid", valid},
                   {"violations", violations},
                   {"success", success},
                   {"solved", solved},
                   {"alive", alive},
                   {"solved_fraction", solved_fraction},
                   {"survivor_solved_fraction", survivor_solved_fraction},
                   {"quality", quality},
                   {"gap", gap ? nlohmann::json(*gap) : nlohmann::json(nullptr)},
                   {"time_to_solution", time_to_solution},
                   {"messages", messages},
                   {"bytes", bytes},
                   {"by_type", by_type},
                   {"operations", operations},
                   {"cpu_seconds", cpu_seconds},
                   {"team_changed", team_changed},
                   {"maintenance_messages", maintenance_messages},
                   {"maintenance_bytes", maintenance_bytes},
                   {"maintenance_operations", maintenance_operations},
                   {"consistency_messages", consistency_messages}};
  j["agreement"] = agreement ? nlohmann::json(*agreement) : nlohmann::json(nullptr);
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
          {"maintenance_operations", to_json(maintenance_operations)}};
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
                      {"change", f.change ? nlohmann::json(distributed::to_string(*f.change)) : nlohmann::json(nullptr)},
                      {"change_at", f.change_at}});
  nlohmann::json scenarios = nlohmann::json::array();
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i) {
    const auto& r = result.references[i];
    scenarios.push_back({{"name", spec.scenarios[i].name}, {"n", spec.scenarios[i].scenario.team.size()},
                         {"optimum", {{"proven", r.proven}, {"quality", r.quality}, {"solved", r.solved},
                                      {"nodes", r.nodes}, {"seconds", r.seconds}}}});
  }
  nlohmann::json rows = nlohmann::json::array(), aggs = nlohmann::json::array();
  for (const auto& r : result.rows) rows.push_back(r.to_json());
  for (const auto& a : result.aggregates) aggs.push_back(a.to_json());
  return {{"report", "asymtre.compare"},
          {"version", kReportVersion},
          {"provenance", {{"git_commit", prov.git_commit}, {"asymtre_version", prov.version}, {"command", prov.command}}},
          {"parameters",
           {{"methods", spec.methods},
            {"seeds", spec.seeds},
            {"faults", faults},
            {"exact_node_budget", spec.exact_node_budget},
            {"seconds_per_operation", spec.central.seconds_per_operation},
            {"central", {{"collect_window", spec.central.collect_window}, {"retransmit_timeout", spec.central.retransmit_timeout},
                         {"ack_timeout", spec.central.ack_timeout}, {"max_retransmits", spec.central.max_retransmits},
                         {"operation_budget", distributed::kDefaultOperationBudget}}},
            {"replicated", {{"collect_window", spec.replicated.collect_window}, {"announce_repeats", spec.replicated.announce_repeats},
                            {"consistency_rounds", spec.replicated.consistency_rounds}}},
            {"asymtre_d", {{"simple_requests", spec.asymtre_d.simple_requests}, {"pn_wait", spec.asymtre_d.pn_wait}}}}},
          {"scenarios", scenarios},
          {"trials", rows},
          {"aggregates", aggs}};
}

}  // namespace asymtre::compare
