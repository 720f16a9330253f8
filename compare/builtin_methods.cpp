// The methods the framework ships with, each one registration of the method interface.
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <variant>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/centralized/exact.hpp"
#include "asymtre/centralized/solver_exact.hpp"
#include "asymtre/compare/execution.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/compare/option_table.hpp"
#include "asymtre/compare/world.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/knowledge_base.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::compare {

namespace {

using nlohmann::json;
namespace dist = asymtre::distributed;

using core::kMaxSeconds;
// Default wall-clock budget of the searches: a default run is bounded (`solve --help` says so).
constexpr double kDefaultBudgetMs = 10'000;
// CBC's smallest deadline (MipExact::Options::max_seconds must be > 0).
constexpr double kMinMipSeconds = 1e-3;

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

// The solvers' own outcomes mapped onto the one Termination (the boundary's Status follows).
Termination termination_of(centralized::TerminationKind kind, std::string message) {
  using K = centralized::TerminationKind;
  const bool budget = kind == K::kWallTime || kind == K::kOperationBudget || kind == K::kIterationBudget;
  return {budget ? Termination::Kind::kBudget : Termination::Kind::kCompleted, std::move(message)};
}
template <class ProofStatus>
Termination termination_of_proof(ProofStatus status, std::string message) {
  return {status == ProofStatus::kBudgetExhausted ? Termination::Kind::kBudget : Termination::Kind::kCompleted, std::move(message)};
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
    using O = centralized::AnytimeSearch::Options;
    table_.params().add(search_budget_params("operations", "utility-evaluation budget (default: none)"));
    table_
        .optional_integer(
            "max_orderings", [](O& o) -> std::optional<std::int64_t>& { return o.max_orderings; }, 1,
            std::numeric_limits<std::int64_t>::max(), "orderings to try at most (default: all)")
        .boolean(
            "symmetry", [](O& o) -> bool& { return o.use_symmetry; },
            "false: every permutation of robots instead of class orderings (naive, O(m·n!))")
        .boolean(
            "stop_at_bound", [](O& o) -> bool& { return o.stop_at_proven_optimum; },
            "stop when the incumbent meets the optimistic bound (false: try every ordering, Table V's O(mn!))");
    table_.params().boolean("first_solution", false,
                            "stop at the first complete team solution (the cost of a first plan, Table V's O(mn²))");
  }
  std::string id() const override { return "search"; }
  std::string description() const override {
    return "the anytime ASyMTRe search alone on one prepared problem, no network (what a central node runs)";
  }
  const ParamSet& params() const override { return table_.params(); }
  bool simulated() const override { return false; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    centralized::AnytimeSearch::Options o = table_.options(p);
    o.termination = budget(trial, p, "operations", &centralized::operation_budget);
    if (p.boolean("first_solution")) o.termination = o.termination || centralized::first_solution();
    const auto s = centralized::AnytimeSearch::solve(problem, o);
    Summary out;
    out.solution = s.best;
    out.termination = termination_of(s.termination, s.message);
    out.figures.time_to_solution = s.seconds;
    out.figures.cpu_seconds = s.seconds;
    out.figures.operations = static_cast<std::uint64_t>(s.operations);
    out.figures.orderings = s.orderings;
    out.figures.ordering_space = s.ordering_space;
    out.details = {{"termination", s.termination_name},
                   {"orderings", s.orderings},
                   {"ordering_space", s.ordering_space},
                   {"trace", trace_json(s.trace)}};
    return out;
  }

 private:
  OptionTable<centralized::AnytimeSearch::Options> table_;
};

// --- exact: certified optimum -------------------------------------------------------------------
class ExactMethod final : public Method {
 public:
  ExactMethod() { params_.add(search_budget_params("nodes", "branch-and-bound node budget (default: none)")); }
  std::string id() const override { return "exact"; }
  std::string description() const override {
    return "certified optimum of the model (branch and bound; its level-2 memo takes at most 32 MiB); a reference, not a robot protocol";
  }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  bool certified() const override { return true; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    centralized::ExactSearch::Options o;
    o.termination = budget(trial, p, "nodes", &centralized::iteration_budget);
    const auto s = centralized::ExactSearch::solve(problem, o);
    Summary out;
    out.solution = s.best;
    out.termination = termination_of_proof(s.status, s.message);
    out.figures.time_to_solution = s.seconds;
    out.figures.cpu_seconds = s.seconds;
    out.figures.operations = static_cast<std::uint64_t>(s.nodes);
    out.details = {{"proof", s.status_name},
                   {"termination", s.termination_name},
                   {"nodes", s.nodes},
                   {"memo_hits", s.memo_hits},
                   {"bound", {{"solved", s.bound_solved}, {"quality", s.bound_quality}}},
                   {"incumbent", {{"solved", s.evaluation.solved}, {"quality", s.evaluation.quality}}},
                   {"gap", s.gap ? json(*s.gap) : json(nullptr)},
                   {"trace", trace_json(s.trace)}};
    return out;
  }

 private:
  ParamSet params_;
};

// --- exact-mip: the second certified optimum (MIP on COIN-OR CBC) -------------------------------
class ExactMipMethod final : public Method {
 public:
  ExactMipMethod() {
    params_.number("budget_ms", kDefaultBudgetMs, 1, 1e9,
                   "wall-clock budget in milliseconds (then: incumbent, CBC's best bound and the gap)");
  }
  std::string id() const override { return "exact-mip"; }
  std::string description() const override {
    return "certified optimum of the model as a MIP solved by COIN-OR CBC; a reference, not a robot protocol";
  }
  const ParamSet& params() const override { return params_; }
  bool simulated() const override { return false; }
  bool certified() const override { return true; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    centralized::MipExact::Options o;
    o.max_seconds = p.number("budget_ms") / 1000.0;
    // CBC cannot poll a predicate: the trial's wall time is its deadline when sooner (it needs > 0).
    if (const auto w = trial.termination.limit(centralized::TerminationKind::kWallTime))
      o.max_seconds = std::max(kMinMipSeconds, std::min(o.max_seconds, *w));
    const auto s = centralized::MipExact::solve(problem, o);
    Summary out;
    out.solution = s.best;
    out.termination = termination_of_proof(s.status, s.message);
    out.figures.time_to_solution = s.seconds;
    out.figures.cpu_seconds = s.seconds;
    out.figures.operations = static_cast<std::uint64_t>(s.nodes);
    out.details = {{"proof", s.status_name},
                   {"nodes", s.nodes},
                   {"columns", s.columns},
                   {"rows", s.rows},
                   {"bound", {{"solved", s.bound_solved}, {"quality", s.bound_quality}}},
                   {"incumbent", {{"solved", s.evaluation.solved}, {"quality", s.evaluation.quality}}},
                   {"gap", s.gap ? json(*s.gap) : json(nullptr)}};
    return out;
  }

 private:
  ParamSet params_;
};

// --- the simulated protocols ----------------------------------------------------------------------

// Per-robot figures from either protocol's per-node counters (sent/bytes by kind, received,
// operations) and the robots' final reports (whether each believes it is solved).
template <class Stats, class SolvedAt>
std::vector<RobotFigures> robot_figures(const std::vector<Stats>& nodes, const Beliefs& beliefs, SolvedAt solved_at) {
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
    x.believes_solved = i < beliefs.size() && beliefs[i] && beliefs[i]->solved();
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

// The smallest wall budget a simulation takes (0 means unbounded to the simulator).
constexpr double kMinWallSeconds = 1e-6;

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
  // The trial's termination, whichever is tighter: its wall time bounds the real seconds, its
  // iteration budget the simulation events.
  using K = centralized::TerminationKind;
  if (const auto w = trial.termination.limit(K::kWallTime))
    sim.max_wall_seconds = std::max(kMinWallSeconds, std::min(sim.max_wall_seconds, *w));
  if (const auto e = trial.termination.limit(K::kIterationBudget))
    sim.max_events = std::min(sim.max_events, static_cast<std::uint64_t>(std::max(1.0, *e)));
  sim.faults = trial.faults;
  sim.timeline_period = trial.timeline_period;
  sim.on_beliefs = trial.beliefs;
  return sim;
}

void network_figures(Figures& f, const dist::SimulationSummary& net) {
  f.collisions = net.collision_drops;
  f.final_time = dist::to_seconds(net.final_time);
}

// What the world did to the run, the same for every simulated method: the robots' report for the
// boundary to judge, who is alive, and the faults applied.
void world_outcome(Summary& out, const core::Problem& problem, TeamReport report, const dist::SimulationSummary& net, const Trial& trial) {
  out.team = std::move(report);
  for (std::size_t r = 0; r < net.robots.size() && r < static_cast<std::size_t>(problem.size()); ++r)
    out.alive.push_back(net.robots[r].alive ? 1 : 0);
  json applied = json::array();
  for (const dist::AppliedFault& f : net.faults) {
    json x{{"kind", dist::to_string(f.kind)}, {"at", f.at}};
    if (f.robot >= 0 && f.robot < problem.size()) x["robot"] = problem.scenario().team[static_cast<std::size_t>(f.robot)].id;
    else if (f.robot >= 0) x["robot"] = "#" + std::to_string(f.robot);
    if (f.sensor >= 0 && f.sensor < static_cast<int>(problem.scenario().sensors.size()))
      x["sensor"] = problem.scenario().sensors[static_cast<std::size_t>(f.sensor)];
    if (!f.when.empty()) x["when"] = f.when;
    applied.push_back(std::move(x));
  }
  out.fault_at.reset();
  out.last_fault_at.reset();
  auto struck = [&out](double at) {
    out.fault_at = out.fault_at ? std::min(*out.fault_at, at) : at;
    out.last_fault_at = out.last_fault_at ? std::max(*out.last_fault_at, at) : at;
  };
  for (const dist::AppliedFault& f : net.faults)
    if (f.kind == dist::AppliedFault::Kind::kDeath || f.kind == dist::AppliedFault::Kind::kSensorFailure) struck(f.at);
  if (trial.change && trial.change->at <= dist::to_seconds(net.final_time)) struck(trial.change->at);
  out.details["faults"] = {{"schedule", trial.faults.to_json(problem.scenario())},
                           {"loss", net.losses},
                           {"partition_drops", net.partition_drops},
                           {"sender_dead_drops", net.sender_dead_drops},
                           {"applied", std::move(applied)},
                           {"not_applied", net.faults_not_applied}};
}

// How a simulated run ended: the simulator's StopReason mapped onto the one Termination (a run
// it stopped at an event, memory or wall budget is the method's budget running out).
Termination termination_of(const dist::SimulationSummary& network, std::string completed) {
  const std::string after = " after " + std::to_string(network.events_executed) + " events";
  switch (network.reason) {
    case dist::StopReason::kMemoryLimit:
      return {Termination::Kind::kBudget, "stopped by its memory budget (max_in_flight messages in flight)" + after};
    case dist::StopReason::kWallLimit:
      return {Termination::Kind::kBudget, "stopped by its wall-clock budget (budget_ms)" + after};
    case dist::StopReason::kEventLimit:
      return {Termination::Kind::kBudget, "stopped by its event budget (max_events)" + after};
    case dist::StopReason::kQuiet:
    case dist::StopReason::kTimeLimit:
    case dist::StopReason::kPredicate:
    case dist::StopReason::kRequested:
      break;
  }
  return {Termination::Kind::kCompleted, std::move(completed)};
}

std::string secs(double x) { return json(x).dump(); }

// The execution phase's keys, bound to the ExecutionOptions of a method's options and shared by
// the simulated methods (the docs say what streams in each), with the rule between its period and
// its detection timeout.
template <class Options>
void execution_fields(OptionTable<Options>& t, std::function<dist::ExecutionOptions&(Options&)> e, const char* execution_doc,
                      const char* period_doc, const char* detection_doc, const char* mission_doc) {
  t.boolean(
       "execution", [e](Options& o) -> bool& { return e(o).enabled; }, execution_doc)
      .number(
          "period", [e](Options& o) -> double& { return e(o).period; }, 1e-3, kMaxSeconds, period_doc)
      .number(
          "detection_timeout", [e](Options& o) -> double& { return e(o).detection_timeout; }, 1e-3, kMaxSeconds, detection_doc)
      .number(
          "mission_time", [e](Options& o) -> double& { return e(o).duration; }, 0, kMaxSeconds, mission_doc);
  t.params().constraint("detection_timeout", [](const Params& p, const core::Scenario&) -> std::string {
    if (p.number("detection_timeout") > p.number("period")) return "";
    return "must be longer than the period (" + secs(p.number("period")) + " s: every stream message would be late), got " +
           secs(p.number("detection_timeout"));
  });
}

bool executing(const Params& p) { return p.boolean("execution"); }

// Table III's timeouts in force: the method's parameter, else the scenario's.
double reply_in_force(const Params& p, const core::Scenario& s) {
  return p.has("reply_timeout") ? p.number("reply_timeout") : s.parameters.timeouts.reply;
}
double confirmation_in_force(const Params& p, const core::Scenario& s) {
  return p.has("confirmation_timeout") ? p.number("confirmation_timeout") : s.parameters.timeouts.confirmation;
}

// A helper holds its offer for the confirmation timeout from its reply; the requester ranks the
// offers a reply timeout after its request. A hold shorter than that expires before every
// confirmation (the scenario's own pair is checked when it is loaded).
std::string confirmation_outlasts_reply(const Params& p, const core::Scenario& s) {
  if (confirmation_in_force(p, s) > reply_in_force(p, s)) return "";
  return "must be longer than the reply timeout (" + secs(reply_in_force(p, s)) +
         " s: every offer would expire before the requester ranks), got " + secs(confirmation_in_force(p, s));
}

// What one asymtre-d run is configured with: the agents' options and the start order.
struct AsymtreDRun {
  dist::AsymtreDOptions agent;
  dist::StartOrder order;
};

// The method's defaults: the paper's agent (AsymtreDOptions{}) with the execution phase on.
AsymtreDRun asymtre_d_defaults() {
  AsymtreDRun r;
  r.agent.execution.enabled = true;
  return r;
}

// The observed delay spread v of Eq. 3, from the run's message records: for every complex
// request round, the time from the request's send to the last complex reply addressed to the
// requester that the requester received. Only the two message kinds it needs are decoded.
class ReplySpread {
 public:
  void observe(const dist::TraceRecord& e) {
    if (e.bytes.size() < 2) return;
    const auto kind = static_cast<dist::wire::MessageKind>(e.bytes[1]);
    const bool request = e.kind == dist::TraceKind::kSend && kind == dist::wire::MessageKind::kComplexRequest;
    const bool reply = e.kind == dist::TraceKind::kDeliver && kind == dist::wire::MessageKind::kComplexReply;
    if (!request && !reply) return;
    const auto decoded = dist::wire::decode(e.bytes);
    const auto* m = std::get_if<dist::wire::Message>(&decoded);
    if (!m) return;
    if (const auto* rq = std::get_if<dist::wire::ComplexRequest>(m)) {
      rounds_[{e.from, rq->request_id}] = {e.time, -1};
    } else if (const auto* rp = std::get_if<dist::wire::ComplexReply>(m); rp && rp->to == e.to) {
      if (auto it = rounds_.find({rp->to, rp->request_id}); it != rounds_.end()) it->second.second = std::max(it->second.second, e.time);
    }
  }
  void fill(Figures& f) const {
    double sum = 0;
    std::uint64_t k = 0;
    for (const auto& [key, v] : rounds_)
      if (v.second >= 0) {
        sum += dist::to_seconds(v.second - v.first);
        ++k;
      }
    f.reply_rounds = k;
    if (k > 0) f.reply_spread = sum / static_cast<double>(k);
  }

 private:
  std::map<std::pair<dist::RobotId, std::uint32_t>, std::pair<dist::Time, dist::Time>> rounds_;  // (robot, request) -> (sent, last reply)
};

// The trial's hook with `spread` watching the same records.
dist::TraceHook with_spread(const Trial& trial, ReplySpread& spread) {
  return [&spread, user = trace_hook(trial)](const dist::TraceRecord& e) {
    spread.observe(e);
    if (user) user(e);
  };
}

// A protocol robot's counters on a runtime of its own (RobotNode); AgentStats and NodeStats
// count alike.
template <class Stats>
RobotNode::Counters counters_of(const Stats& s, std::optional<double> solved_at) {
  RobotNode::Counters c;
  for (const auto v : s.sent) c.messages += v;
  for (const auto v : s.bytes) c.bytes += v;
  c.received = s.received;
  c.operations = s.operations;
  c.solved_at = solved_at;
  return c;
}

// A planning protocol's robot as a RobotNode; `state` owns `stats` and the agent's options.
RobotNode planning_node(std::unique_ptr<dist::PlanningAgent> agent, std::shared_ptr<void> state, const dist::NodeStats& stats) {
  const dist::PlanningAgent* a = agent.get();
  RobotNode node;
  node.agent = std::move(agent);
  node.belief = [a]() -> std::optional<dist::Belief> { return a->belief(); };
  node.counters = [&stats] { return counters_of(stats, stats.plan_at); };
  node.state = std::move(state);
  return node;
}

class AsymtreDMethod final : public Method {
 public:
  AsymtreDMethod() {
    using R = AsymtreDRun;
    table_.params().string("order", nullptr, "start order, robot ids separated by commas (every robot once); default: all at once");
    table_
        .number(
            "start_gap", [](R& r) -> double& { return r.order.start_gap; }, 0, kMaxSeconds, "seconds between robots starting in `order`")
        .boolean(
            "simple_requests", [](R& r) -> bool& { return r.agent.simple_requests; },
            "probe with simple requests and wait pn·pn_wait before complex requests")
        .number(
            "pn_wait", [](R& r) -> double& { return r.agent.pn_wait; }, 0, kMaxSeconds, "seconds of priority wait per potential helper")
        .boolean(
            "sequential_help", [](R& r) -> bool& { return r.agent.sequential_help; },
            "a helper is released after execution_time and helps the next robot")
        .number(
            "execution_time", [](R& r) -> double& { return r.agent.execution_time; }, 1e-3, kMaxSeconds,
            "seconds a helper helps one robot (sequential help)");
    table_.params().boolean("world_durations", true,
                            "sequential help in a scenario with a world: a helper is freed when its guidance ends (planned as the "
                            "execution check plans it) instead of after execution_time");
    table_
        .optional_number(
            "reply_timeout", [](R& r) -> std::optional<double>& { return r.agent.reply_timeout; }, 1e-3, kMaxSeconds,
            "Table III t: wait for replies (default: the scenario's)")
        .optional_number(
            "request_window", [](R& r) -> std::optional<double>& { return r.agent.request_window; }, 1e-3, kMaxSeconds,
            "repeat requests this long, then fail (default: the scenario's)")
        .optional_number(
            "confirmation_timeout", [](R& r) -> std::optional<double>& { return r.agent.confirmation_timeout; }, 1e-3, kMaxSeconds,
            "a helper holds its offer this long (default: the scenario's)")
        .boolean(
            "broadcast_replies", [](R& r) -> bool& { return r.agent.broadcast_replies; },
            "not in the paper when false: replies and offer releases go to their one robot")
        .number(
            "reply_backoff", [](R& r) -> double& { return r.agent.reply_backoff; }, 0, kMaxSeconds,
            "not in the paper when > 0: a helper takes a complex request up to this many seconds late (random), so helpers spread their "
            "offers")
        .boolean(
            "serve_while_negotiating", [](R& r) -> bool& { return r.agent.serve_while_negotiating; },
            "not in the paper when true: a robot still negotiating serves what it derives locally (paper/asymtre_d.md, At scale)");
    execution_fields<R>(
        table_, [](R& r) -> dist::ExecutionOptions& { return r.agent.execution; },
        "execution phase after the negotiation: helpers stream to their receivers, silent or withdrawn providers are re-negotiated (false: "
        "the paper's negotiation only)",
        "seconds between two stream messages of a helper to a receiver (execution phase)",
        "seconds of silence before a receiver gives its provider up (> period)",
        "the mission (execution phase) ends at this virtual time, seconds; bounds the run");
    table_.params()
        .boolean("acknowledged_confirmations", true,
                 "confirmations resent under the trial's retransmission policy until acknowledged (false: the paper's single broadcast "
                 "confirmation)")
        .add(network_params());
    // Derived constraints, against the timeouts in force (the parameter's or the scenario's).
    table_.params()
        .constraint("reply_backoff",
                    [](const Params& p, const core::Scenario& s) -> std::string {
                      // In the agent's ticks: a backoff that rounds to the timeout is as bad.
                      const double b = p.number("reply_backoff"), reply = reply_in_force(p, s);
                      if (b == 0 || dist::seconds(b) < dist::seconds(reply)) return "";
                      return "must be shorter than the reply timeout (" + secs(reply) + " s), got " + secs(b);
                    })
        .constraint("confirmation_timeout",
                    [](const Params& p, const core::Scenario& s) -> std::string {
                      return p.has("confirmation_timeout") ? confirmation_outlasts_reply(p, s) : "";
                    })
        .constraint("reply_timeout",
                    [](const Params& p, const core::Scenario& s) -> std::string {
                      if (p.has("confirmation_timeout") || !p.has("reply_timeout") || confirmation_outlasts_reply(p, s).empty()) return "";
                      return "must be shorter than the confirmation timeout (" + secs(confirmation_in_force(p, s)) +
                             " s: every offer would expire before the requester ranks), got " + secs(p.number("reply_timeout"));
                    })
        .constraint("mission_time",
                    [](const Params& p, const core::Scenario&) -> std::string {
                      if (!executing(p) || p.number("mission_time") > 0) return "";
                      return "must be > 0 with the execution phase (the mission would end before any robot starts), got 0";
                    })
        .constraint("start_gap", [](const Params& p, const core::Scenario& s) -> std::string {
          // With the execution phase the mission ends at mission_time: a robot of `order` that
          // would start then or later could never take part.
          if (!executing(p) || !p.has("order") || s.team.size() < 2) return "";
          const double last = static_cast<double>(s.team.size() - 1) * p.number("start_gap");
          if (last < p.number("mission_time")) return "";
          return "the last robot of order would start at " + secs(last) + " s, not before the mission end (mission_time " +
                 secs(p.number("mission_time")) + " s), got " + secs(p.number("start_gap"));
        });
  }
  std::string id() const override { return "asymtre-d"; }
  std::string description() const override {
    return "ASyMTRe-D: every robot negotiates for itself, Contract-Net style (Sec. III, Table V row 1; simulated network)";
  }
  const ParamSet& params() const override { return table_.params(); }
  bool simulated() const override { return true; }

  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    AsymtreDRun run = table_.options(p);
    dist::AsymtreDOptions& o = run.agent;
    // The trial's policy applies to confirmations (requests repeat every t anyway).
    if (p.boolean("acknowledged_confirmations")) o.confirmations = trial.retransmission;
    dist::StartOrder& order = run.order;
    if (p.has("order")) order.order = parse_order(problem.scenario(), p.string("order"));
    const dist::SimulatorOptions sim = simulator(trial, p);
    std::shared_ptr<GuidanceTimes> times;
    if (o.sequential_help && p.boolean("world_durations") && problem.scenario().world) {
      times = std::make_shared<GuidanceTimes>(read_world(problem.scenario(), trial.seed), trial.seed);
      o.help_duration = [times](dist::RobotId helper, dist::RobotId previous, dist::RobotId receiver) {
        return times->seconds(helper, previous, receiver);
      };
    }
    ReplySpread spread;
    if (!trial.change) {
      const auto r = dist::run_asymtre_d(problem, o, sim, order, with_spread(trial, spread));
      Summary out = summary(r, o);
      world_outcome(out, problem, team_report(r), r.network, trial);
      if (o.sequential_help) {
        out.team->help_durations = times ? times->to_json() : json{{"source", "fixed"}, {"seconds", o.execution_time}};
        out.figures.help_durations = times ? "world" : "fixed";
        out.figures.help_seconds = times ? times->mean_seconds() : std::optional<double>(o.execution_time);
      }
      out.open_holds = r.open_holds;
      out.termination = termination_of(r.network, "negotiation ended (network quiet)");
      spread.fill(out.figures);
      return out;
    }
    return with_change(problem, o, sim, order, trial, spread);
  }

  std::optional<RobotNode> robot_node(const core::Problem& problem, const Params& p, int robot) const override {
    struct State {
      AsymtreDRun run;
      dist::AgentStats stats;
    };
    auto st = std::make_shared<State>();
    st->run = table_.options(p);
    // A robot of `order` starts start_gap after the one before it, counted from mission start.
    dist::Time delay = 0;
    if (p.has("order")) {
      const std::vector<core::RobotIdx> order = parse_order(problem.scenario(), p.string("order"));
      const auto at = std::find(order.begin(), order.end(), robot) - order.begin();
      delay = dist::seconds(static_cast<double>(at) * st->run.order.start_gap);
    }
    auto agent = std::make_unique<dist::AsymtreDAgent>(dist::knowledge_of(problem, robot), st->run.agent, delay, st->stats);
    const dist::AsymtreDAgent* a = agent.get();
    RobotNode node;
    node.agent = std::move(agent);
    node.belief = [a]() -> std::optional<dist::Belief> {
      if (a->departed()) return std::nullopt;
      return a->belief();
    };
    node.counters = [st] { return counters_of(st->stats, st->stats.solved_at); };
    node.state = st;
    return node;
  }

 private:
  static std::vector<core::RobotIdx> parse_order(const core::Scenario& s, const std::string& text) {
    auto bad = [](const std::string& what) -> void { throw ParamError("order", what); };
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
    if (out.size() != s.team.size()) bad("names " + std::to_string(out.size()) + " robots, the team has " + std::to_string(s.team.size()));
    return out;
  }

  static Summary summary(const dist::NegotiationResult& r, const dist::AsymtreDOptions& o) {
    Summary out;
    out.details = r.protocol_stats();
    Figures& f = out.figures;
    f.time_to_solution = r.time_to_solution;
    f.messages = r.messages();
    f.bytes = r.bytes();
    f.operations = r.operations;
    f.by_type = r.by_type();
    f.robots = robot_figures(r.robots, r.beliefs, [](const dist::AgentStats& x) { return x.solved_at; });
    network_figures(f, r.network);
    std::uint64_t rank = 0, rounds = 0;
    for (const dist::AgentStats& a : r.robots) {
      rank += a.rank_messages;
      rounds += a.rounds;
    }
    f.rank_messages = rounds ? static_cast<double>(rank) / static_cast<double>(rounds) : 0.0;
    f.retransmission = o.confirmations;
    out.details["retransmission"] = o.confirmations ? o.confirmations->to_json() : json(nullptr);
    return out;
  }

  // Maintenance is a real run: the change happens mid-run (SensorLoss: the robot's sensor fails
  // and it withdraws / re-negotiates; Leave: it announces and stops; Join: it starts late), and
  // the negotiation messages sent from the change on (streams excluded) are the maintenance cost.
  static Summary with_change(const core::Problem& problem, const dist::AsymtreDOptions& o, const dist::SimulatorOptions& sim,
                             const dist::StartOrder& order, const Trial& trial, ReplySpread& spread) {
    const auto r = dist::run_asymtre_d(problem, o, sim, order, trial.change, with_spread(trial, spread));
    Summary out = summary(r, o);
    spread.fill(out.figures);
    Figures& f = out.figures;
    f.maintenance_emulated = false;
    f.maintenance_messages = r.maintenance_messages;
    f.maintenance_bytes = r.maintenance_bytes;
    f.maintenance_operations = r.maintenance_operations;
    world_outcome(out, problem, team_report(r), r.network, trial);
    out.open_holds = r.open_holds;
    out.termination = termination_of(
        r.network, std::string("negotiation; the team changed (") + dist::to_string(trial.change->kind) + ") mid-run and re-negotiated");
    return out;
  }

  OptionTable<AsymtreDRun> table_{asymtre_d_defaults()};
};

// Shared by central and replicated: the search budget inside the planning node(s), its CPU
// model, the network, the retransmission policy and the execution phase.
template <class Options>
void planning_fields(OptionTable<Options>& t) {
  t.params().integer("operations", dist::kDefaultOperationBudget, 1, 1'000'000'000'000,
                     "search budget of each plan, in utility evaluations");
  t.number(
       "seconds_per_operation", [](Options& o) -> double& { return o.seconds_per_operation; }, 0, 1,
       "virtual CPU seconds per search operation")
      .number(
          "collect_window", [](Options& o) -> double& { return o.collect_window; }, 0, kMaxSeconds,
          "plan with what is known this long after the start");
  t.params()
      .add(network_params())
      .integer("retransmit_count", nullptr, 0, dist::RetransmissionPolicy::kMaxCount,
               "resends of a capability or plan at most (default: the trial's policy, else the method's)")
      .number("retransmit_interval", nullptr, dist::RetransmissionPolicy::kMinInterval, dist::RetransmissionPolicy::kMaxInterval,
              "seconds between resends (default: the trial's policy, else the method's)")
      .boolean("acknowledged", nullptr,
               "receivers acknowledge and acknowledged messages are not resent (default: the trial's policy, else the method's)");
  execution_fields<Options>(
      t, [](Options& o) -> dist::ExecutionOptions& { return o.execution; },
      "execution phase after planning: heartbeats every period, silent nodes detected and planned without",
      "seconds between heartbeats (execution phase)", "seconds of silence before a node is presumed dead (> period)",
      "the mission (execution phase) ends at this virtual time, seconds");
}

// The planning methods' defaults: their options struct with the execution phase on.
template <class Options>
Options executing_defaults() {
  Options o;
  o.execution.enabled = true;
  return o;
}

// With the execution phase the mission ends at mission_time: planning must be able to start
// before it (a robot whose capability is lost is waited for until the collect window closes).
std::string planning_before_mission_end(const Params& p, double planning_at, const char* what) {
  if (!executing(p) || planning_at < p.number("mission_time")) return "";
  return std::string(what) + " " + secs(planning_at) + " s, not before the mission end (mission_time " + secs(p.number("mission_time")) +
         " s)";
}

// The trial's policy (or the method's default), with the method's params on top.
dist::RetransmissionPolicy retransmission(const Trial& trial, const Params& p, const dist::RetransmissionPolicy& method_default) {
  dist::RetransmissionPolicy r = trial.retransmission.value_or(method_default);
  if (p.has("retransmit_count")) r.count = static_cast<int>(p.integer("retransmit_count"));
  if (p.has("retransmit_interval")) r.interval = p.number("retransmit_interval");
  if (p.has("acknowledged")) r.acknowledged = p.boolean("acknowledged");
  if (auto e = r.validate("trial.retransmission"); !e.empty()) throw core::InputError(e);
  return r;
}

Summary planning_summary(const core::Problem& problem, const dist::PlanningResult& r, const Trial& trial) {
  Summary out;
  out.details = r.protocol_stats();
  out.details["maintenance_replans"] = r.maintenance_replans;
  Figures& f = out.figures;
  f.time_to_solution = r.time_to_solution;
  f.cpu_seconds = r.cpu_seconds;
  f.messages = r.messages();
  f.bytes = r.bytes();
  f.operations = r.operations;
  f.by_type = r.by_type();
  f.maintenance_messages = r.maintenance_messages;
  f.maintenance_bytes = r.maintenance_bytes;
  f.maintenance_operations = r.maintenance_operations;
  // Robots only: a station node is not part of the team.
  const std::vector<dist::NodeStats> robots(
      r.nodes.begin(), r.nodes.begin() + static_cast<std::ptrdiff_t>(std::min(r.nodes.size(), static_cast<std::size_t>(problem.size()))));
  f.robots = robot_figures(robots, r.beliefs, [](const dist::NodeStats& x) { return x.plan_at; });
  network_figures(f, r.network);
  f.agreement = r.agreement;
  f.distinct_solutions = r.distinct_solutions;
  f.detections = static_cast<std::int64_t>(r.detections);
  f.consistency_messages = r.consistency_messages;
  f.retransmission = r.retransmission;
  world_outcome(out, problem, team_report(r), r.network, trial);
  out.termination = termination_of(
      r.network, r.team_changed ? "plans distributed; the team changed and was re-planned" : "plans distributed (network quiet)");
  return out;
}

centralized::AnytimeSearch::Options plan_search(const Params& p) {
  centralized::AnytimeSearch::Options o;
  o.termination = centralized::operation_budget(p.integer("operations"));
  return o;
}

class CentralMethod final : public Method {
 public:
  // fallback: robots elect a new base when the base falls silent ("central-fallback").
  explicit CentralMethod(bool fallback) : fallback_(fallback) {
    planning_fields(table_);
    table_.boolean(
        "station_node", [](dist::CentralOptions& o) -> bool& { return o.station_node; }, "the base station is an extra node, not robot 0");
    table_.params().constraint("collect_window", [](const Params& p, const core::Scenario&) {
      return planning_before_mission_end(p, p.number("collect_window"), "the base would plan at");
    });
    if (fallback_)
      table_.params().constraint("execution", [](const Params& p, const core::Scenario&) -> std::string {
        return executing(p) ? "" : "central-fallback needs the execution phase to detect a silent base";
      });
  }
  std::string id() const override { return fallback_ ? "central-fallback" : "central"; }
  std::string description() const override {
    return fallback_ ? "central with a fallback election: when the base falls silent the lowest live robot becomes the base, "
                       "collects the capabilities again and re-plans (simulated network)"
                     : "base station collects every robot's capability, runs the anytime search, broadcasts the plan (Table V row 2; "
                       "simulated network)";
  }
  const ParamSet& params() const override { return table_.params(); }
  bool simulated() const override { return true; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    dist::CentralOptions o = table_.options(p);
    o.search = plan_search(p);
    o.retransmission = retransmission(trial, p, dist::RetransmissionPolicy::central_default());
    o.fallback = fallback_;
    o.change = trial.change;
    dist::SimulatorOptions sim = simulator(trial, p);
    sim.base = o.station_node ? problem.size() : o.base;  // where a base_death strikes
    return planning_summary(problem, dist::run_central(problem, o, sim, trace_hook(trial)), trial);
  }
  std::optional<RobotNode> robot_node(const core::Problem& problem, const Params& p, int robot) const override {
    struct State {
      dist::CentralOptions options;
      dist::NodeStats stats;
    };
    auto st = std::make_shared<State>();
    dist::CentralOptions& o = st->options;
    o = table_.options(p);
    if (o.station_node)
      throw core::InputError("--param station_node: not on a team of robot processes (robot " + std::to_string(o.base) + " is the base)");
    o.search = plan_search(p);
    o.retransmission = retransmission(Trial{}, p, dist::RetransmissionPolicy::central_default());
    o.fallback = fallback_;
    const dist::RobotKnowledge k = dist::knowledge_of(problem, robot);
    std::unique_ptr<dist::PlanningAgent> agent = robot == o.base
                                                     ? dist::make_central_base(k, true, o, problem.size(), dist::kForever, st->stats)
                                                     : dist::make_central_robot(k, o, o.base, dist::kForever, st->stats);
    return planning_node(std::move(agent), st, st->stats);
  }

 private:
  bool fallback_;
  OptionTable<dist::CentralOptions> table_{executing_defaults<dist::CentralOptions>()};
};

class ReplicatedMethod final : public Method {
 public:
  ReplicatedMethod() {
    using O = dist::ReplicatedOptions;
    planning_fields(table_);
    table_
        .integer(
            "consistency_rounds", [](O& o) -> int& { return o.consistency_rounds; }, 0, 100, "digest rounds before planning (0: none)")
        .number(
            "digest_interval", [](O& o) -> double& { return o.digest_interval; }, 1e-3, kMaxSeconds, "seconds between digest rounds");
    table_.params()
        .constraint("collect_window",
                    [](const Params& p, const core::Scenario&) {
                      return planning_before_mission_end(p, p.number("collect_window"), "the robots would plan at");
                    })
        .constraint("consistency_rounds", [](const Params& p, const core::Scenario&) {
          // The digest rounds run after the collect window, one every digest_interval.
          const double planning_at =
              p.number("collect_window") + static_cast<double>(p.integer("consistency_rounds")) * p.number("digest_interval");
          return planning_before_mission_end(p, planning_at, "with the digest rounds the robots would plan at");
        });
  }
  std::string id() const override { return "replicated"; }
  std::string description() const override {
    return "every robot collects every capability and runs the same search itself (Table V row 3; simulated network)";
  }
  const ParamSet& params() const override { return table_.params(); }
  bool simulated() const override { return true; }
  Summary solve(const core::Problem& problem, const Params& p, const Trial& trial) const override {
    dist::ReplicatedOptions o = table_.options(p);
    o.search = plan_search(p);
    o.retransmission = retransmission(trial, p, dist::RetransmissionPolicy::replicated_default());
    o.change = trial.change;
    return planning_summary(problem, dist::run_replicated(problem, o, simulator(trial, p), trace_hook(trial)), trial);
  }
  std::optional<RobotNode> robot_node(const core::Problem& problem, const Params& p, int robot) const override {
    struct State {
      dist::ReplicatedOptions options;
      dist::NodeStats stats;
    };
    auto st = std::make_shared<State>();
    dist::ReplicatedOptions& o = st->options;
    o = table_.options(p);
    o.search = plan_search(p);
    o.retransmission = retransmission(Trial{}, p, dist::RetransmissionPolicy::replicated_default());
    auto agent = dist::make_replicated_robot(dist::knowledge_of(problem, robot), o, problem.size(), false, dist::kForever, st->stats);
    return planning_node(std::move(agent), st, st->stats);
  }

 private:
  OptionTable<dist::ReplicatedOptions> table_{executing_defaults<dist::ReplicatedOptions>()};
};

}  // namespace

const MethodRegistry& builtin_methods() {
  static const MethodRegistry registry = [] {
    MethodRegistry r;
    r.add(std::make_unique<AsymtreDMethod>());
    r.add(std::make_unique<CentralMethod>(false));
    r.add(std::make_unique<ReplicatedMethod>());
    r.add(std::make_unique<CentralMethod>(true));
    r.add(std::make_unique<ExactMethod>());
    r.add(std::make_unique<SearchMethod>());
    r.add(std::make_unique<ExactMipMethod>());
    return r;
  }();
  return registry;
}

}  // namespace asymtre::compare
