#include "asymtre/distributed/central_protocol.hpp"

#include "asymtre/distributed/planning_node.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <numeric>
#include <set>
#include <stdexcept>

namespace asymtre::distributed {

std::optional<capwire::Message> receive_capability(std::span<const std::uint8_t> bytes, NodeStats& stats) {
  ++stats.received;
  if (!capwire::is_capability_kind(bytes)) return std::nullopt;
  capwire::DecodeResult r = capwire::decode(bytes);
  if (auto* m = std::get_if<capwire::Message>(&r)) return std::move(*m);
  ++stats.malformed;
  return std::nullopt;
}


namespace {

std::string check_seconds(const char* field, double v, bool allow_zero) {
  if (!std::isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0))
    return std::string(field) + ": " + std::to_string(v) + (allow_zero ? " must be finite and >= 0" : " must be finite and > 0");
  return "";
}

}  // namespace

const char* to_string(TeamChangeKind kind) {
  switch (kind) {
    case TeamChangeKind::Join: return "join";
    case TeamChangeKind::Leave: return "leave";
    case TeamChangeKind::SensorLoss: return "sensor_loss";
  }
  return "unknown";
}

std::string TeamChange::validate(const core::Scenario& scenario) const {
  if (robot < 0 || robot >= static_cast<int>(scenario.team.size()))
    return "change.robot: " + std::to_string(robot) + " is not a robot of the team (0.." +
           std::to_string(static_cast<int>(scenario.team.size()) - 1) + ")";
  if (!std::isfinite(at) || at <= 0.0) return "change.at: " + std::to_string(at) + " must be finite and > 0";
  if (kind == TeamChangeKind::SensorLoss) {
    const auto& type = scenario.robot_types[static_cast<std::size_t>(scenario.team[static_cast<std::size_t>(robot)].type)];
    if (std::find(type.sensors.begin(), type.sensors.end(), sensor) == type.sensors.end())
      return "change.sensor: robot " + scenario.team[static_cast<std::size_t>(robot)].id + " has no sensor " +
             (sensor >= 0 && sensor < static_cast<int>(scenario.sensors.size()) ? scenario.sensors[static_cast<std::size_t>(sensor)]
                                                                               : std::to_string(sensor));
  }
  return "";
}

TeamTruth team_truth(const core::Scenario& scenario, const std::optional<TeamChange>& change) {
  TeamTruth t;
  for (int r = 0; r < static_cast<int>(scenario.team.size()); ++r) {
    capwire::Capability c = capability_of(scenario, r);
    if (change && change->robot == r) {
      switch (change->kind) {
        case TeamChangeKind::Join:
          t.after.update(c);
          break;
        case TeamChangeKind::Leave: {
          t.before.update(c);
          capwire::Capability gone = c;
          gone.epoch = 1;
          gone.departed = true;
          t.after.update(gone);
          break;
        }
        case TeamChangeKind::SensorLoss: {
          t.before.update(c);
          capwire::Capability lost = c;
          lost.epoch = 1;
          std::erase(lost.sensors, static_cast<std::uint32_t>(change->sensor));
          t.after.update(lost);
          break;
        }
      }
      continue;
    }
    t.before.update(c);
    t.after.update(c);
  }
  return t;
}

std::uint64_t PlanningResult::messages() const {
  std::uint64_t m = 0;
  for (const auto& n : nodes) m += std::accumulate(n.sent.begin(), n.sent.end(), std::uint64_t{0});
  return m;
}
std::uint64_t PlanningResult::bytes() const {
  std::uint64_t b = 0;
  for (const auto& n : nodes) b += std::accumulate(n.bytes.begin(), n.bytes.end(), std::uint64_t{0});
  return b;
}

nlohmann::json PlanningResult::stats() const {
  nlohmann::json j;
  j["method"] = method;
  j["seed"] = seed;
  j["time_to_solution"] = time_to_solution;
  j["operations"] = operations;
  j["cpu_seconds"] = cpu_seconds;
  const auto total = messages(), total_bytes = bytes();
  j["messages"] = total;
  j["bytes"] = total_bytes;
  j["mean_message_size"] = total ? static_cast<double>(total_bytes) / static_cast<double>(total) : 0.0;
  nlohmann::json by_type = nlohmann::json::object();
  for (std::size_t k = 0; k < capwire::kKinds; ++k) {
    std::uint64_t m = 0, b = 0;
    for (const auto& n : nodes) {
      m += n.sent[k];
      b += n.bytes[k];
    }
    by_type[std::string(capwire::kind_name(static_cast<capwire::Kind>(k + 0x10)))] = {{"messages", m}, {"bytes", b}};
  }
  j["by_type"] = std::move(by_type);
  std::uint64_t retrans = 0, malformed = 0;
  for (const auto& n : nodes) {
    retrans += n.retransmissions;
    malformed += n.malformed;
  }
  j["retransmissions"] = retrans;
  j["malformed"] = malformed;
  j["cascaded_failures"] = cascaded_failures;
  j["believed_solved"] = believed_solved;
  j["belief_mismatch"] = mismatched.size();
  j["mismatched"] = mismatched;
  j["without_plan"] = without_plan;
  j["agreement"] = agreement;
  j["distinct_solutions"] = distinct_solutions;
  j["disagreeing_robots"] = disagreeing_robots;
  j["consistency"] = {{"messages", consistency_messages}, {"bytes", consistency_bytes}};
  j["maintenance"] = {{"team_changed", team_changed}, {"messages", maintenance_messages}, {"bytes", maintenance_bytes},
                      {"operations", maintenance_operations}, {"replans", maintenance_replans}};
  j["network"] = {{"deliveries", network.deliveries}, {"losses", network.losses}, {"dead_drops", network.dead_drops},
                  {"events", network.events_executed}, {"final_time", to_seconds(network.final_time)}};
  return j;
}

centralized::AnytimeSearch::Options CentralOptions::default_search() {
  centralized::AnytimeSearch::Options o;
  o.termination = centralized::operation_budget(kDefaultOperationBudget);
  return o;
}

std::string CentralOptions::validate(int team_size) const {
  if (!station_node && (base < 0 || base >= team_size))
    return "base: " + std::to_string(base) + " is not a robot of the team (0.." + std::to_string(team_size - 1) + ")";
  for (auto e : {check_seconds("seconds_per_operation", seconds_per_operation, true),
                 check_seconds("collect_window", collect_window, true),
                 check_seconds("retransmit_timeout", retransmit_timeout, false),
                 check_seconds("ack_timeout", ack_timeout, false)})
    if (!e.empty()) return e;
  if (max_retransmits < 0) return "max_retransmits: " + std::to_string(max_retransmits) + " must be >= 0";
  if (auto e = search.validate(); !e.empty()) return "search: " + e;
  return "";
}

const PlanOutcome* PlanCache::find(const Bytes& key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}
void PlanCache::put(Bytes key, PlanOutcome outcome) { entries_.emplace(std::move(key), std::move(outcome)); }

PlanOutcome plan_from_knowledge(const core::Scenario& catalogue, const KnowledgeBase& kb, int team_size, double c_max,
                                const centralized::AnytimeSearch::Options& search, PlanCache* cache) {
  Bytes key;
  if (cache) {
    for (const auto& [robot, c] : kb.entries()) {
      const Bytes b = capwire::encode(c);
      key.insert(key.end(), b.begin(), b.end());
    }
    if (const PlanOutcome* hit = cache->find(key)) return *hit;
  }
  PlanOutcome out;
  out.solution = core::TeamSolution::all_failed(team_size);
  const auto t0 = std::chrono::steady_clock::now();
  const KnownProblem known = pose_problem(catalogue, kb, c_max);
  out.known = static_cast<int>(known.robots.size());
  if (known.problem) {
    const auto summary = centralized::AnytimeSearch::solve(*known.problem, search);
    out.operations = summary.operations;
    out.solution = lift(known, summary.best, team_size);
  }
  out.cpu_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (cache) cache->put(std::move(key), out);
  return out;
}

namespace planning {

Time change_time(const std::optional<TeamChange>& change) { return change ? seconds(change->at) : kForever; }

void send_counted(Runtime& rt, RobotId to, const capwire::Message& m, NodeStats& stats, Time change_at) {
  Bytes b = capwire::encode(m);
  const std::size_t k = capwire::kind_index(capwire::kind_of(m));
  ++stats.sent[k];
  stats.bytes[k] += b.size();
  if (rt.now() >= change_at) {
    ++stats.maintenance_messages;
    stats.maintenance_bytes += b.size();
  }
  if (to == kBroadcast) rt.broadcast(std::move(b));
  else rt.send(to, std::move(b));
}

Time charge(NodeStats& stats, const PlanOutcome& outcome, Time now, Time change_at, double seconds_per_operation) {
  ++stats.plans;
  stats.operations += static_cast<std::uint64_t>(outcome.operations);
  stats.cpu_seconds += outcome.cpu_seconds;
  if (now >= change_at) {
    stats.maintenance_operations += static_cast<std::uint64_t>(outcome.operations);
    ++stats.maintenance_plans;
  }
  return seconds(static_cast<double>(outcome.operations) * seconds_per_operation);
}

Belief belief_from_plan(const core::TeamSolution& plan, RobotId self) {
  Belief b;
  if (self >= 0 && static_cast<std::size_t>(self) < plan.robots.size()) b.own = plan.robots[static_cast<std::size_t>(self)];
  for (std::size_t r = 0; r < plan.robots.size(); ++r)
    if (const auto& a = plan.robots[r])
      for (const auto& rc : a->receive)
        if (rc.from == self) b.provides.push_back({static_cast<core::RobotIdx>(r), rc.item});
  return b;
}

capwire::Capability changed_capability(const capwire::Capability& c, const TeamChange& change) {
  capwire::Capability out = c;
  ++out.epoch;
  if (change.kind == TeamChangeKind::Leave) out.departed = true;
  if (change.kind == TeamChangeKind::SensorLoss) std::erase(out.sensors, static_cast<std::uint32_t>(change.sensor));
  return out;
}

int roster_size(int n, const std::optional<TeamChange>& change) {
  return n - (change && change->kind == TeamChangeKind::Join ? 1 : 0);
}

namespace {
// A belief in team indices -> the sub-problem's indices (robots outside it dropped).
Belief restrict_to(const std::map<RobotId, int>& sub, const Belief& b) {
  auto map = [&](RobotId r) {
    auto it = sub.find(r);
    return it == sub.end() ? core::kNoRobot : it->second;
  };
  Belief out;
  if (b.own) {
    out.own = b.own;
    for (auto& rc : out.own->receive) rc.from = map(rc.from);
  }
  for (const auto& p : b.provides)
    if (map(p.to) != core::kNoRobot) out.provides.push_back({map(p.to), p.item});
  return out;
}
}  // namespace

void finish(PlanningResult& result, const core::Problem& problem, const std::optional<TeamChange>& change,
            const std::vector<std::optional<Belief>>& beliefs, const std::vector<bool>& holds_plan, const Simulator& sim) {
  const int n = problem.size();
  result.team_changed = change.has_value();
  TeamAssembly a;
  if (!change) {
    a = assemble_team(problem, beliefs);
    result.solution = a.solution;
  } else {
    // Judged on the true team after the change (a leaver is no longer part of it).
    const TeamTruth truth = team_truth(problem.scenario(), change);
    const KnownProblem after = pose_problem(problem.scenario(), truth.after, problem.c_max());
    std::map<RobotId, int> sub;
    for (std::size_t i = 0; i < after.robots.size(); ++i) sub[after.robots[i]] = static_cast<int>(i);
    std::vector<std::optional<Belief>> sub_beliefs;
    for (RobotId r : after.robots) {
      const auto& b = beliefs[static_cast<std::size_t>(r)];
      sub_beliefs.push_back(b ? std::optional<Belief>(restrict_to(sub, *b)) : std::nullopt);
    }
    if (after.problem) {
      a = assemble_team(*after.problem, sub_beliefs);
      result.solution = lift(after, a.solution, n);
      for (auto& r : a.believed_solved) r = after.robots[static_cast<std::size_t>(r)];
      for (auto& r : a.mismatched) r = after.robots[static_cast<std::size_t>(r)];
    } else {
      result.solution = core::TeamSolution::all_failed(n);
      a.evaluation = core::evaluate(problem, result.solution);
    }
  }
  result.evaluation = a.evaluation;
  result.believed_solved = a.believed_solved;
  result.mismatched = a.mismatched;
  const bool leaver_known = change && change->kind == TeamChangeKind::Leave;
  for (int r = 0; r < n; ++r) {
    if ((leaver_known && change->robot == r) || !sim.alive(r)) continue;
    if (!holds_plan[static_cast<std::size_t>(r)]) result.without_plan.push_back(r);
  }
  result.time_to_solution = 0.0;
  for (const auto& node : result.nodes) {
    result.operations += node.operations;
    result.cpu_seconds += node.cpu_seconds;
    result.maintenance_messages += node.maintenance_messages;
    result.maintenance_bytes += node.maintenance_bytes;
    result.maintenance_operations += node.maintenance_operations;
    result.maintenance_replans += node.maintenance_plans;
    if (node.plan_at) result.time_to_solution = std::max(result.time_to_solution, *node.plan_at);
  }
  result.network = sim.summary();
}

}  // namespace planning

namespace {

// A robot that is not the base station. Knows its own capability, the base's id and the
// protocol options; learns its plan from the base.
class CentralRobot final : public PlanningAgent {
 public:
  CentralRobot(const RobotKnowledge& knowledge, const CentralOptions& options, RobotId base, Time change_at, NodeStats& stats)
      : options_(options), self_(knowledge.self), base_(base), change_at_(change_at), stats_(stats),
        cap_(own_capability(knowledge)), team_size_(knowledge.team_size) {}

  void start(Runtime& rt) override {
    rt_ = &rt;
    announce();
  }
  void on_revive(Runtime& rt) override { start(rt); }  // resumes with its memory (plan kept)

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const std::optional<capwire::Message> msg = receive_capability(bytes, stats_);
    if (!msg) return;
    if (const auto* ack = std::get_if<capwire::CapabilityAck>(&*msg)) {
      if (ack->robot == self_ && ack->epoch == cap_.epoch) acked_ = true;
    } else if (const auto* plan = std::get_if<capwire::SolutionPlan>(&*msg)) {
      if (from != base_) return;
      if (!held_ || plan->plan > held_plan_) {
        held_ = cap_.departed ? std::nullopt : std::optional(from_plan(*plan, team_size_));
        held_plan_ = plan->plan;
        stats_.plan_at = to_seconds(rt_->now());
      }
      planning::send_counted(*rt_, base_, capwire::SolutionAck{plan->plan}, stats_, change_at_);
    }
  }

  // The robot itself changes (its sensor fails, it leaves): it re-announces.
  void change(const TeamChange& c) override {
    if (!rt_) return;
    cap_ = planning::changed_capability(cap_, c);
    if (cap_.departed) held_.reset();
    announce();
  }

  std::optional<Belief> belief() const override {
    if (!held_ || cap_.departed) return std::nullopt;
    return planning::belief_from_plan(*held_, self_);
  }
  const std::optional<core::TeamSolution>& held() const override { return held_; }

 private:
  void announce() {
    acked_ = false;
    retries_ = 0;
    rt_->cancel(timer_);
    send_capability();
  }
  void send_capability() {
    planning::send_counted(*rt_, base_, cap_, stats_, change_at_);
    timer_ = rt_->schedule(seconds(options_.retransmit_timeout), [this] {
      if (acked_ || retries_ >= options_.max_retransmits) return;
      ++retries_;
      ++stats_.retransmissions;
      send_capability();
    });
  }

  const CentralOptions& options_;
  RobotId self_, base_;
  Time change_at_;
  NodeStats& stats_;
  capwire::Capability cap_;
  int team_size_;
  Runtime* rt_ = nullptr;
  std::optional<core::TeamSolution> held_;
  std::uint32_t held_plan_ = 0;
  bool acked_ = false;
  int retries_ = 0;
  TimerId timer_ = kNoTimer;
};

// The base station: a robot of the team (it knows its own capability) or a station node with
// none. Knows the library, C_max and the roster size it was deployed with.
class CentralBase final : public PlanningAgent {
 public:
  CentralBase(const RobotKnowledge& knowledge, bool is_robot, const CentralOptions& options, int roster, Time change_at,
              NodeStats& stats)
      : options_(options), self_(knowledge.self), is_robot_(is_robot), roster_(roster), team_size_(knowledge.team_size),
        c_max_(knowledge.c_max), change_at_(change_at), stats_(stats), library_(knowledge.library) {
    if (is_robot_) own_ = own_capability(knowledge);
  }

  void start(Runtime& rt) override {
    rt_ = &rt;
    if (own_) kb_.update(*own_);
    rt_->schedule(seconds(options_.collect_window), [this] {
      if (plans_started_ == 0) plan();
    });
    if (static_cast<int>(kb_.present()) >= roster_) plan();
  }
  // A revived base has lost its knowledge: it collects again (robots resend only on change).
  void on_revive(Runtime& rt) override {
    kb_ = {};
    plans_started_ = 0;
    computing_ = false;
    start(rt);
  }

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const std::optional<capwire::Message> msg = receive_capability(bytes, stats_);
    if (!msg) return;
    if (const auto* c = std::get_if<capwire::Capability>(&*msg)) {
      // Only a robot speaks for itself here (no forwarding in this protocol).
      if (c->robot != from) return;
      const bool changed = kb_.update(*c);
      planning::send_counted(*rt_, from, capwire::CapabilityAck{c->robot, c->epoch}, stats_, change_at_);
      if (!changed) return;
      if (plans_started_ > 0 || static_cast<int>(kb_.present()) >= roster_) plan();
    } else if (const auto* ack = std::get_if<capwire::SolutionAck>(&*msg)) {
      if (ack->plan == plan_no_) acked_.insert(from);
    }
  }

  // The base robot itself changes: it knows at once and re-plans.
  void change(const TeamChange& c) override {
    if (!rt_ || !own_) return;
    own_ = planning::changed_capability(*own_, c);
    if (own_->departed) held_.reset();
    if (kb_.update(*own_)) plan();
  }

  std::optional<Belief> belief() const override {
    if (!is_robot_ || !held_ || (own_ && own_->departed)) return std::nullopt;
    return planning::belief_from_plan(*held_, self_);
  }
  const std::optional<core::TeamSolution>& held() const override { return held_; }

 private:
  void plan() {
    ++plans_started_;
    if (computing_) {
      dirty_ = true;
      return;
    }
    computing_ = true;
    dirty_ = false;
    const PlanOutcome out = plan_from_knowledge(library_, kb_, team_size_, c_max_, options_.search);
    const Time delay = planning::charge(stats_, out, rt_->now(), change_at_, options_.seconds_per_operation);
    rt_->schedule(delay, [this, sol = out.solution] { publish(sol); });
  }

  void publish(const core::TeamSolution& solution) {
    computing_ = false;
    ++plan_no_;
    plan_ = to_plan(solution, plan_no_);
    if (is_robot_ && !(own_ && own_->departed)) {
      held_ = solution;
      stats_.plan_at = to_seconds(rt_->now());
    }
    acked_.clear();
    retries_ = 0;
    rt_->cancel(ack_timer_);
    broadcast_plan();
    if (dirty_) plan();
  }

  void broadcast_plan() {
    planning::send_counted(*rt_, kBroadcast, plan_, stats_, change_at_);
    ack_timer_ = rt_->schedule(seconds(options_.ack_timeout), [this] {
      bool missing = false;
      for (const auto& [robot, c] : kb_.entries())
        if (robot != self_ && !c.departed && !acked_.count(robot)) missing = true;
      if (!missing || retries_ >= options_.max_retransmits) return;
      ++retries_;
      ++stats_.retransmissions;
      broadcast_plan();
    });
  }

  const CentralOptions& options_;
  RobotId self_;
  bool is_robot_;
  int roster_, team_size_;
  double c_max_;
  Time change_at_;
  NodeStats& stats_;
  core::Scenario library_;
  std::optional<capwire::Capability> own_;
  Runtime* rt_ = nullptr;
  KnowledgeBase kb_;
  int plans_started_ = 0;
  bool computing_ = false, dirty_ = false;
  std::uint32_t plan_no_ = 0;
  capwire::SolutionPlan plan_;
  std::optional<core::TeamSolution> held_;
  std::set<RobotId> acked_;
  int retries_ = 0;
  TimerId ack_timer_ = kNoTimer;
};

}  // namespace

std::unique_ptr<PlanningAgent> make_central_robot(const RobotKnowledge& knowledge, const CentralOptions& options, RobotId base,
                                                  Time change_at, NodeStats& stats) {
  return std::make_unique<CentralRobot>(knowledge, options, base, change_at, stats);
}

std::unique_ptr<PlanningAgent> make_central_base(const RobotKnowledge& knowledge, bool is_robot, const CentralOptions& options,
                                                 int roster, Time change_at, NodeStats& stats) {
  return std::make_unique<CentralBase>(knowledge, is_robot, options, roster, change_at, stats);
}

PlanningResult run_central(const core::Problem& problem, const CentralOptions& options, const SimulatorOptions& sim_options,
                           const TraceHook& trace) {
  const int n = problem.size();
  if (auto e = options.validate(n); !e.empty()) throw std::invalid_argument("central options: " + e);
  if (options.change) {
    if (auto e = options.change->validate(problem.scenario()); !e.empty()) throw std::invalid_argument("central options: " + e);
  }
  const RobotId base_id = options.station_node ? n : options.base;
  const Time change_at = planning::change_time(options.change);
  const int roster = planning::roster_size(n, options.change);
  const int nodes = n + (options.station_node ? 1 : 0);
  std::vector<NodeStats> stats(static_cast<std::size_t>(nodes));

  SimulatorOptions so = sim_options;
  if (options.change && options.change->kind == TeamChangeKind::Join)
    so.network.outages.push_back({options.change->robot, 0, change_at});
  Simulator sim(so);
  if (trace) sim.set_trace(trace);
  // Each node is built from what its robot knows (deployment), nothing else.
  std::vector<PlanningAgent*> agents;
  for (int r = 0; r < nodes; ++r) {
    NodeStats& st = stats[static_cast<std::size_t>(r)];
    RobotKnowledge k = knowledge_of(problem, std::min(r, n - 1));
    k.self = r;
    auto agent = r == base_id ? make_central_base(k, !options.station_node, options, roster, change_at, st)
                              : make_central_robot(k, options, base_id, change_at, st);
    agents.push_back(agent.get());
    sim.add_agent(std::move(agent));
  }
  if (options.change && options.change->kind != TeamChangeKind::Join) {
    const TeamChange c = *options.change;
    sim.events().schedule_at(change_at, [&sim, &agents, c] {
      if (sim.alive(c.robot)) agents[static_cast<std::size_t>(c.robot)]->change(c);
    });
  }
  sim.run();
  sim.stop();

  // Each robot's final report; the dead report nothing.
  std::vector<std::optional<Belief>> beliefs(static_cast<std::size_t>(n));
  std::vector<bool> holds(static_cast<std::size_t>(n), false);
  for (int r = 0; r < n; ++r) {
    holds[static_cast<std::size_t>(r)] = agents[static_cast<std::size_t>(r)]->held().has_value();
    if (sim.alive(r)) beliefs[static_cast<std::size_t>(r)] = agents[static_cast<std::size_t>(r)]->belief();
  }
  PlanningResult result;
  result.method = "central";
  result.seed = sim_options.seed;
  result.nodes = stats;
  planning::finish(result, problem, options.change, beliefs, holds, sim);
  return result;
}

}  // namespace asymtre::distributed
