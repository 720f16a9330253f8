// The methods the framework ships with, each one registration of the method interface.
#include <chrono>
#include <map>
#include <set>
#include <sstream>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/knowledge_base.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"

namespace asymtre::compare {

namespace {

using nlohmann::json;
namespace dist = asymtre::distributed;

constexpr double kMaxSeconds = 1e6;  // timeouts and windows: ~11.6 days of virtual time at most
// Default wall-clock budget of the searches: a default run is bounded (`solve --help` says so).
constexpr double kDefaultBudgetMs = 10'000;

json trace_json(const std::vector<centralized::AnytimeSearch::TracePoint>& trace) {
  json out = json::array();
  for (const auto& t : trace)
    out.push_back({{"operations", t.operations}, {"seconds", t.seconds}, {"quality", t.quality}, {"solved", t.solved}});
  return out;
}

// The trial's budget combined with the method's own.
centralized::TerminationCondition budget(const Trial& trial, const Params& p, const char* count_key,
                                         centralized::TerminationCondition (*count)(std::int64_t)) {
  centralized::TerminationCondition t = trial.termination || centralized::wall_time(p.number("budget_ms") / 1000.0);
  if (p.has(count_key)) t = t || count(p.integer(count_key));
  return t;
}

ParamSet search_budget_params(const char* count_key, const char* count_doc) {
  ParamSet s;
  s.number("budget_ms", kDefaultBudgetMs, 0, 1e9, "wall-clock budget in milliseconds (the result is the incumbent then)");
  s.integer(count_key, nullptr, 1, std::numeric_limits<std::int64_t>::max(), count_doc);
  return s;
}

// --- search: the anytime ASyMTRe search alone, no network ---------------------------------------
class SearchMethod final : public Method {
 public:
  SearchMethod() {
    params_.add(search_budget_params("operations", "utility-evaluation budget (default: none)"))
        .integer("max_orderings", nullptr, 1, std::numeric_limits<std::int64_t>::max(), "orderings to try at most (default: all)")
        .boolean("symmetry", true, "false: every permutation of robots instead of class orderings (naive, O(m·n!))");
  }
  std::string id() const override { return "search"; }
  std::string description() const override {
    return "the anytime ASyMTRe search alone on one prepared problem, no network (what a central node runs)";
  }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    centralized::AnytimeSearch::Options o;
    o.termination = budget(trial, p, "operations", &centralized::operation_budget);
    if (p.has("max_orderings")) o.max_orderings = p.integer("max_orderings");
    o.use_symmetry = p.boolean("symmetry");
    const auto s = centralized::AnytimeSearch::solve(problem, o);
    Summary out;
    out.solution = s.best;
    out.stopped_by_budget = s.termination == centralized::TerminationKind::kWallTime ||
                            s.termination == centralized::TerminationKind::kOperationBudget ||
                            s.termination == centralized::TerminationKind::kIterationBudget;
    out.reason = s.message;
    out.figures.time_to_solution = s.seconds;
    out.figures.cpu_seconds = s.seconds;
    out.figures.operations = static_cast<std::uint64_t>(s.operations);
    out.details = {{"termination", s.termination_name}, {"orderings", s.orderings},
                   {"ordering_space", s.ordering_space}, {"trace", trace_json(s.trace)}};
    return out;
  }

 private:
  ParamSet params_;
};

// --- exact: certified optimum -------------------------------------------------------------------
class ExactMethod final : public Method {
 public:
  ExactMethod() { params_.add(search_budget_params("nodes", "branch-and-bound node budget (default: none)")); }
  std::string id() const override { return "exact"; }
  std::string description() const override { return "certified optimum of the model (branch and bound); a reference, not a robot protocol"; }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    centralized::ExactSearch::Options o;
    o.termination = budget(trial, p, "nodes", &centralized::iteration_budget);
    const auto s = centralized::ExactSearch::solve(problem, o);
    Summary out;
    out.solution = s.best;
    out.stopped_by_budget = s.status == centralized::ExactSearch::Status::kBudgetExhausted;
    out.reason = s.message;
    out.figures.time_to_solution = s.seconds;
    out.figures.cpu_seconds = s.seconds;
    out.figures.operations = static_cast<std::uint64_t>(s.nodes);
    out.details = {{"proof", s.status_name}, {"termination", s.termination_name}, {"nodes", s.nodes},
                   {"bound", {{"solved", s.bound_solved}, {"quality", s.bound_quality}}}, {"trace", trace_json(s.trace)}};
    return out;
  }

 private:
  ParamSet params_;
};

// --- the simulated protocols ----------------------------------------------------------------------

// Per-robot figures from either protocol's per-node counters (sent/bytes by kind, received,
// operations) and the robots that believe they are solved.
template <class Stats, class SolvedAt>
std::vector<RobotFigures> robot_figures(const std::vector<Stats>& nodes, const std::vector<int>& believed, SolvedAt solved_at) {
  std::vector<char> believes(nodes.size(), 0);
  for (int b : believed)
    if (b >= 0 && static_cast<std::size_t>(b) < believes.size()) believes[static_cast<std::size_t>(b)] = 1;
  std::vector<RobotFigures> out;
  out.reserve(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Stats& s = nodes[i];
    RobotFigures x;
    for (std::size_t k = 0; k < s.sent.size(); ++k) {
      x.messages += s.sent[k];
      x.bytes += s.bytes[k];
    }
    x.received = s.received;
    x.operations = s.operations;
    x.solved_at = solved_at(s);
    x.believes_solved = believes[i] != 0;
    out.push_back(x);
  }
  return out;
}

// Network keys every simulated method takes; given, they override the trial's network.
ParamSet network_params() {
  ParamSet s;
  s.number("loss", nullptr, 0, 1, "per-receiver message loss probability (default: the trial's, 0)")
      .number("jitter_us", nullptr, 0, 1e9, "uniform latency jitter bound in microseconds (default: the trial's, none)")
      .number("bandwidth_bps", nullptr, 1, 1e12, "medium bandwidth in bit/s (default: the trial's, 11e6)")
      .integer("max_events", static_cast<std::int64_t>(dist::SimulatorOptions::kDefaultMaxEvents), 1, 1'000'000'000'000,
               "simulation events at most; the run stops there (status budget_exhausted)")
      .integer("max_in_flight", static_cast<std::int64_t>(dist::SimulatorOptions::kDefaultMaxInFlight), 1, 10'000'000'000,
               "receiver copies of messages in flight at most (~16 bytes each); the run stops there (status budget_exhausted)")
      .number("budget_ms", 60'000.0, 1, 1e9,
              "real milliseconds the simulation may run; the run stops there (status budget_exhausted; the only machine-dependent limit)");
  return s;
}

dist::SimulatorOptions simulator(const Trial& trial, const Params& p) {
  dist::SimulatorOptions sim;
  sim.seed = trial.seed;
  sim.network = trial.network;
  if (p.has("loss")) sim.network.loss_probability = p.number("loss");
  if (p.has("jitter_us")) sim.network.jitter = dist::Jitter::uniform(static_cast<dist::Time>(p.number("jitter_us")));
  if (p.has("bandwidth_bps")) sim.network.bandwidth_bps = p.number("bandwidth_bps");
  sim.max_events = static_cast<std::uint64_t>(p.integer("max_events"));
  sim.max_in_flight = static_cast<std::uint64_t>(p.integer("max_in_flight"));
  sim.max_wall_seconds = p.number("budget_ms") / 1000.0;
  return sim;
}

// A run the simulator stopped at its event budget is the method's budget running out.
void event_budget(Summary& s, const dist::SimulationSummary& network) {
  if (network.reason == dist::StopReason::MemoryLimit) {
    s.stopped_by_budget = true;
    s.reason = "stopped by its memory budget (max_in_flight messages in flight) after " + std::to_string(network.events_executed) +
               " events";
    return;
  }
  if (network.reason == dist::StopReason::WallLimit) {
    s.stopped_by_budget = true;
    s.reason = "stopped by its wall-clock budget (budget_ms) after " + std::to_string(network.events_executed) + " events";
    return;
  }
  if (network.reason != dist::StopReason::EventLimit) return;
  s.stopped_by_budget = true;
  s.reason = "stopped by its event budget (max_events) after " + std::to_string(network.events_executed) + " events";
}

std::optional<double> opt_number(const Params& p, const char* key) {
  return p.has(key) ? std::optional<double>(p.number(key)) : std::nullopt;
}

// Messages of a run, by sender / addressee, from the typed trace.
struct SendLog {
  struct Send {
    dist::RobotId from, to;  // to: the message's addressee when it names one, else kBroadcast
    std::size_t size;
  };
  std::vector<Send> sends;
  void operator()(const dist::TraceEvent& e) {
    if (e.event != dist::TraceKind::Send) return;
    dist::RobotId to = e.to;
    if (const auto* m = std::get_if<dist::wire::Message>(&e.message))
      std::visit([&](const auto& msg) {
        if constexpr (requires { msg.to; }) to = static_cast<dist::RobotId>(msg.to);
      }, *m);
    sends.push_back({e.from, to, e.size});
  }
};

class AsymtreDMethod final : public Method {
 public:
  AsymtreDMethod() {
    params_.string("order", nullptr, "start order, robot ids separated by commas (every robot once); default: all at once")
        .number("start_gap", 0.1, 0, kMaxSeconds, "seconds between robots starting in `order`")
        .boolean("simple_requests", true, "probe with simple requests and wait pn·pn_wait before complex requests")
        .number("pn_wait", 0.25, 0, kMaxSeconds, "seconds of priority wait per potential helper")
        .boolean("sequential_help", false, "a helper is released after execution_time and helps the next robot")
        .number("execution_time", 30.0, 1e-3, kMaxSeconds, "seconds a helper helps one robot (sequential help)")
        .number("reply_timeout", nullptr, 1e-3, kMaxSeconds, "Table III t: wait for replies (default: the scenario's)")
        .number("request_window", nullptr, 1e-3, kMaxSeconds, "repeat requests this long, then fail (default: the scenario's)")
        .number("confirmation_timeout", nullptr, 1e-3, kMaxSeconds, "a helper holds its offer this long (default: the scenario's)")
        .boolean("broadcast_replies", true, "not in the paper when false: replies and offer releases go to their one robot")
        .number("reply_backoff", 0.0, 0, kMaxSeconds,
                "not in the paper when > 0: a helper takes a complex request up to this many seconds late (random), so helpers spread their offers")
        .boolean("serve_while_negotiating", false,
                 "not in the paper when true: a robot still negotiating serves what it derives locally (paper/asymtre_d.md, At scale)")
        .add(network_params());
  }
  std::string id() const override { return "asymtre-d"; }
  std::string description() const override {
    return "ASyMTRe-D: every robot negotiates for itself, Contract-Net style (Sec. III, Table V row 1; simulated network)";
  }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return true; }

  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    dist::AsymtreDOptions o;
    o.simple_requests = p.boolean("simple_requests");
    o.sequential_help = p.boolean("sequential_help");
    o.pn_wait = p.number("pn_wait");
    o.execution_time = p.number("execution_time");
    o.reply_timeout = opt_number(p, "reply_timeout");
    o.request_window = opt_number(p, "request_window");
    o.confirmation_timeout = opt_number(p, "confirmation_timeout");
    o.broadcast_replies = p.boolean("broadcast_replies");
    o.reply_backoff = p.number("reply_backoff");
    o.serve_while_negotiating = p.boolean("serve_while_negotiating");
    dist::StartOrder order;
    if (p.has("order")) order.order = parse_order(problem.scenario(), p.string("order"));
    order.start_gap = p.number("start_gap");
    const dist::SimulatorOptions sim = simulator(trial, p);
    if (!trial.change) {
      const auto r = dist::run_asymtre_d(problem, o, sim, order, dist::typed_trace(trial.trace));
      Summary out = summary(r);
      event_budget(out, r.network);
      return out;
    }
    return with_change(problem, o, sim, order, trial);
  }

 private:
  static std::vector<core::RobotIdx> parse_order(const core::Scenario& s, const std::string& text) {
    auto bad = [](const std::string& what) -> void { throw core::InputError("--param order: " + what); };
    std::vector<core::RobotIdx> out;
    std::stringstream in(text);
    std::string id;
    std::set<core::RobotIdx> seen;
    while (std::getline(in, id, ',')) {
      const core::RobotIdx r = s.find_robot(id);
      if (r < 0) bad("unknown robot \"" + id + "\"");
      if (!seen.insert(r).second) bad("robot \"" + id + "\" listed twice");
      out.push_back(r);
    }
    if (out.size() != s.team.size())
      bad("names " + std::to_string(out.size()) + " robots, the team has " + std::to_string(s.team.size()));
    return out;
  }

  static Summary summary(const dist::NegotiationResult& r) {
    Summary out;
    out.solution = r.solution;
    out.reason = "negotiation ended (network quiet)";
    out.believed_solved = r.believed_solved;
    out.mismatched = r.mismatched;
    const json st = r.stats();
    Figures& f = out.figures;
    f.time_to_solution = r.time_to_solution;
    f.messages = st["messages"].get<std::uint64_t>();
    f.bytes = st["bytes"].get<std::uint64_t>();
    f.operations = r.operations;
    f.by_type = st["by_type"];
    f.robots = robot_figures(r.robots, r.believed_solved, [](const dist::AgentStats& x) { return x.solved_at; });
    for (const char* k : {"rank_messages_per_round", "size_distribution", "network", "sequential"})
      if (st.contains(k)) out.details[k] = st[k];
    return out;
  }

  // Maintenance is EMULATED (DESIGN §4a: said so in the result): the agent has no
  // re-negotiation yet, so the changed team negotiates again from scratch and the messages sent
  // by or addressed to the robots the change affects (the changed robot, the robots it provided
  // for, a joiner) are counted as the maintenance cost.
  static Summary with_change(const core::Problem& problem, const dist::AsymtreDOptions& o, const dist::SimulatorOptions& sim,
                             const dist::StartOrder& order, const Trial& trial) {
    const dist::TeamChange& change = *trial.change;
    const int n = problem.size();
    const auto before = dist::run_asymtre_d(problem, o, sim, order, dist::typed_trace(trial.trace));
    Summary out = summary(before);
    std::set<int> affected;
    if (change.kind != dist::TeamChangeKind::Leave) affected.insert(change.robot);
    if (change.kind != dist::TeamChangeKind::Join)
      for (int r = 0; r < n; ++r)
        if (const auto& a = before.solution.robots[static_cast<std::size_t>(r)])
          for (const auto& rc : a->receive)
            if (rc.from == change.robot) affected.insert(r);
    const auto truth = dist::team_truth(problem.scenario(), change);
    const auto after = dist::pose_problem(problem.scenario(), truth.after);
    Figures& f = out.figures;
    f.maintenance_emulated = true;
    out.reason = "negotiation, then the changed team re-negotiated from scratch (maintenance emulated)";
    if (!after.problem) {
      out.solution = core::TeamSolution::all_failed(n);
      return out;
    }
    std::map<int, int> sub;
    for (std::size_t i = 0; i < after.robots.size(); ++i) sub[after.robots[i]] = static_cast<int>(i);
    std::set<int> affected_sub;
    for (int r : affected)
      if (sub.count(r)) affected_sub.insert(sub[r]);
    dist::SimulatorOptions sim2 = sim;
    sim2.network.outages.clear();
    for (const auto& out_at : sim.network.outages)
      if (sub.count(out_at.robot)) sim2.network.outages.push_back({sub[out_at.robot], 0, std::nullopt});
    auto log = std::make_shared<SendLog>();
    const auto r = dist::run_asymtre_d(*after.problem, o, sim2, {}, dist::typed_trace([log](const dist::TraceEvent& e) { (*log)(e); }));
    for (const auto& s : log->sends)
      if (affected_sub.count(s.from) || affected_sub.count(s.to)) {
        ++f.maintenance_messages;
        f.maintenance_bytes += s.size;
      }
    for (int a : affected_sub) f.maintenance_operations += r.robots[static_cast<std::size_t>(a)].operations;
    f.messages += f.maintenance_messages;
    f.bytes += f.maintenance_bytes;
    f.operations += f.maintenance_operations;
    out.solution = dist::lift(after, r.solution, n);
    out.believed_solved.clear();
    out.mismatched.clear();
    for (int x : r.believed_solved) out.believed_solved.push_back(after.robots[static_cast<std::size_t>(x)]);
    for (int x : r.mismatched) out.mismatched.push_back(after.robots[static_cast<std::size_t>(x)]);
    return out;
  }

  ParamSet params_;
};

// Shared by central and replicated: the search budget inside the planning node(s), its CPU
// model, and the network.
ParamSet planning_params() {
  ParamSet s;
  s.integer("operations", dist::kDefaultOperationBudget, 1, 1'000'000'000'000, "search budget of each plan, in utility evaluations")
      .number("seconds_per_operation", dist::kDefaultSecondsPerOperation, 0, 1, "virtual CPU seconds per search operation")
      .number("collect_window", 1.0, 0, kMaxSeconds, "plan with what is known this long after the start")
      .add(network_params());
  return s;
}

Summary planning_summary(const dist::PlanningResult& r) {
  Summary out;
  out.solution = r.solution;
  out.reason = r.team_changed ? "plans distributed; the team changed and was re-planned" : "plans distributed (network quiet)";
  out.believed_solved = r.believed_solved;
  out.mismatched = r.mismatched;
  const json st = r.stats();
  Figures& f = out.figures;
  f.time_to_solution = r.time_to_solution;
  f.cpu_seconds = r.cpu_seconds;
  f.messages = r.messages();
  f.bytes = r.bytes();
  f.operations = r.operations;
  f.by_type = st["by_type"];
  f.maintenance_messages = r.maintenance_messages;
  f.maintenance_bytes = r.maintenance_bytes;
  f.maintenance_operations = r.maintenance_operations;
  // Robots only: a station node is not part of the team.
  const std::vector<dist::NodeStats> robots(r.nodes.begin(), r.nodes.begin() + static_cast<std::ptrdiff_t>(
                                                                  std::min(r.nodes.size(), r.solution.robots.size())));
  f.robots = robot_figures(robots, r.believed_solved, [](const dist::NodeStats& x) { return x.plan_at; });
  for (const char* k : {"retransmissions", "malformed", "without_plan", "agreement", "distinct_solutions", "disagreeing_robots",
                        "consistency", "network"})
    if (st.contains(k)) out.details[k] = st[k];
  out.details["maintenance_replans"] = r.maintenance_replans;
  event_budget(out, r.network);
  return out;
}

centralized::AnytimeSearch::Options plan_search(const Params& p) {
  centralized::AnytimeSearch::Options o;
  o.termination = centralized::operation_budget(p.integer("operations"));
  return o;
}

class CentralMethod final : public Method {
 public:
  CentralMethod() {
    params_.add(planning_params())
        .boolean("station_node", false, "the base station is an extra node, not robot 0")
        .number("retransmit_timeout", 0.05, 1e-3, kMaxSeconds, "resend an unacknowledged capability after this long")
        .number("ack_timeout", 0.05, 1e-3, kMaxSeconds, "rebroadcast a plan not acknowledged by every known robot")
        .integer("max_retransmits", 20, 0, 1000, "resends of a capability or plan at most");
  }
  std::string id() const override { return "central"; }
  std::string description() const override {
    return "base station collects every robot's capability, runs the anytime search, broadcasts the plan (Table V row 2; simulated network)";
  }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return true; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    dist::CentralOptions o;
    o.search = plan_search(p);
    o.seconds_per_operation = p.number("seconds_per_operation");
    o.collect_window = p.number("collect_window");
    o.station_node = p.boolean("station_node");
    o.retransmit_timeout = p.number("retransmit_timeout");
    o.ack_timeout = p.number("ack_timeout");
    o.max_retransmits = static_cast<int>(p.integer("max_retransmits"));
    o.change = trial.change;
    return planning_summary(dist::run_central(problem, o, simulator(trial, p), dist::typed_trace(trial.trace)));
  }

 private:
  ParamSet params_;
};

class ReplicatedMethod final : public Method {
 public:
  ReplicatedMethod() {
    params_.add(planning_params())
        .integer("announce_repeats", 1, 1, 1000, "broadcasts of each capability")
        .number("announce_gap", 0.05, 1e-3, kMaxSeconds, "seconds between repeats")
        .integer("consistency_rounds", 0, 0, 100, "digest rounds before planning (0: none)")
        .number("digest_interval", 0.05, 1e-3, kMaxSeconds, "seconds between digest rounds");
  }
  std::string id() const override { return "replicated"; }
  std::string description() const override {
    return "every robot collects every capability and runs the same search itself (Table V row 3; simulated network)";
  }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return true; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    dist::ReplicatedOptions o;
    o.search = plan_search(p);
    o.seconds_per_operation = p.number("seconds_per_operation");
    o.collect_window = p.number("collect_window");
    o.announce_repeats = static_cast<int>(p.integer("announce_repeats"));
    o.announce_gap = p.number("announce_gap");
    o.consistency_rounds = static_cast<int>(p.integer("consistency_rounds"));
    o.digest_interval = p.number("digest_interval");
    o.change = trial.change;
    return planning_summary(dist::run_replicated(problem, o, simulator(trial, p), dist::typed_trace(trial.trace)));
  }

 private:
  ParamSet params_;
};

}  // namespace

const MethodRegistry& builtin_methods() {
  static const MethodRegistry registry = [] {
    MethodRegistry r;
    r.add(std::make_unique<AsymtreDMethod>());
    r.add(std::make_unique<CentralMethod>());
    r.add(std::make_unique<ReplicatedMethod>());
    r.add(std::make_unique<ExactMethod>());
    r.add(std::make_unique<SearchMethod>());
    return r;
  }();
  return registry;
}

}  // namespace asymtre::compare
