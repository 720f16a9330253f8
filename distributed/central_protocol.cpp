#include "asymtre/distributed/central_protocol.hpp"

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

PlanOutcome plan_from_knowledge(const core::Scenario& catalogue, const KnowledgeBase& kb, int team_size,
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
  const KnownProblem known = pose_problem(catalogue, kb);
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

namespace detail {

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

namespace {
// Team solution in team indices -> the sub-problem's indices (robots outside it dropped).
core::TeamSolution restrict_to(const KnownProblem& known, const core::TeamSolution& team) {
  std::map<RobotId, int> sub;
  for (std::size_t i = 0; i < known.robots.size(); ++i) sub[known.robots[i]] = static_cast<int>(i);
  core::TeamSolution out = core::TeamSolution::all_failed(static_cast<int>(known.robots.size()));
  for (std::size_t i = 0; i < known.robots.size(); ++i) {
    const auto r = static_cast<std::size_t>(known.robots[i]);
    if (r >= team.robots.size() || !team.robots[r]) continue;
    core::Assignment a = *team.robots[r];
    for (auto& rc : a.receive) {
      auto it = sub.find(rc.from);
      rc.from = it == sub.end() ? core::kNoRobot : it->second;
    }
    out.robots[i] = std::move(a);
  }
  return out;
}
}  // namespace

void finish(PlanningResult& result, const core::Problem& problem, const std::optional<TeamChange>& change,
            const std::vector<std::optional<core::TeamSolution>>& beliefs, const Simulator& sim) {
  const int n = problem.size();
  std::vector<bool> alive(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) alive[static_cast<std::size_t>(r)] = sim.alive(r);
  result.team_changed = change.has_value();
  if (!change) {
    const Assembly a = assemble(problem, beliefs, alive);
    result.solution = a.solution;
    result.evaluation = a.evaluation;
    result.cascaded_failures = a.cascaded_failures;
  } else {
    // The true team after the change (a leaver is no longer part of it).
    const TeamTruth truth = team_truth(problem.scenario(), change);
    const KnownProblem after = pose_problem(problem.scenario(), truth.after);
    std::vector<std::optional<core::TeamSolution>> sub_beliefs;
    std::vector<bool> sub_alive;
    for (RobotId r : after.robots) {
      const auto& b = beliefs[static_cast<std::size_t>(r)];
      sub_beliefs.push_back(b ? std::optional<core::TeamSolution>(restrict_to(after, *b)) : std::nullopt);
      sub_alive.push_back(alive[static_cast<std::size_t>(r)]);
    }
    if (after.problem) {
      const Assembly a = assemble(*after.problem, sub_beliefs, sub_alive);
      result.solution = lift(after, a.solution, n);
      result.evaluation = a.evaluation;
      result.cascaded_failures = a.cascaded_failures;
    } else {
      result.solution = core::TeamSolution::all_failed(n);
      result.evaluation = core::evaluate(problem, result.solution);
    }
  }
  const std::set<RobotId> leaver = change && change->kind == TeamChangeKind::Leave ? std::set<RobotId>{change->robot}
                                                                                    : std::set<RobotId>{};
  for (int r = 0; r < n; ++r) {
    if (leaver.count(r) || !alive[static_cast<std::size_t>(r)]) continue;
    const auto& b = beliefs[static_cast<std::size_t>(r)];
    if (!b) result.without_plan.push_back(r);
    else if (static_cast<std::size_t>(r) < b->robots.size() && b->robots[static_cast<std::size_t>(r)])
      result.believed_solved.push_back(r);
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

}  // namespace detail

namespace {

struct CentralShared {
  const core::Problem* problem = nullptr;
  CentralOptions options;
  int n = 0;
  RobotId base = 0;
  Time change_at = kForever;
  TeamTruth truth;
  std::vector<NodeStats> stats;
  std::vector<std::optional<core::TeamSolution>> beliefs;  // per robot
  std::vector<std::uint32_t> belief_plan;
};

// A robot that is not the base station.
class CentralRobot final : public Agent {
 public:
  CentralRobot(CentralShared& sh, RobotId self) : sh_(sh), self_(self) {
    const auto* c = sh_.truth.before.find(self);
    cap_ = c ? *c : *sh_.truth.after.find(self);
  }

  void start(Runtime& rt) override {
    rt_ = &rt;
    announce();
  }
  void on_revive(Runtime& rt) override { start(rt); }  // resumes with its memory (plan kept)

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    NodeStats& st = sh_.stats[static_cast<std::size_t>(self_)];
    const std::optional<capwire::Message> msg = receive_capability(bytes, st);
    if (!msg) return;
    const capwire::Message* m = &*msg;
    if (const auto* ack = std::get_if<capwire::CapabilityAck>(m)) {
      if (ack->robot == self_ && ack->epoch == cap_.epoch) acked_ = true;
    } else if (const auto* plan = std::get_if<capwire::SolutionPlan>(m)) {
      if (from != sh_.base) return;
      auto& held = sh_.beliefs[static_cast<std::size_t>(self_)];
      if (!held || plan->plan > sh_.belief_plan[static_cast<std::size_t>(self_)]) {
        held = cap_.departed ? std::nullopt : std::optional(from_plan(*plan, sh_.n));
        sh_.belief_plan[static_cast<std::size_t>(self_)] = plan->plan;
        st.plan_at = to_seconds(rt_->now());
      }
      detail::send_counted(*rt_, sh_.base, capwire::SolutionAck{plan->plan}, st, sh_.change_at);
    }
  }

  // The harness's team-change event for this robot.
  void change() {
    if (!rt_) return;
    const auto* c = sh_.truth.after.find(self_);
    if (!c) return;
    cap_ = *c;
    if (cap_.departed) sh_.beliefs[static_cast<std::size_t>(self_)].reset();
    announce();
  }

 private:
  void announce() {
    acked_ = false;
    retries_ = 0;
    rt_->cancel(timer_);
    send_capability();
  }
  void send_capability() {
    NodeStats& st = sh_.stats[static_cast<std::size_t>(self_)];
    detail::send_counted(*rt_, sh_.base, cap_, st, sh_.change_at);
    timer_ = rt_->schedule(seconds(sh_.options.retransmit_timeout), [this] {
      if (acked_ || retries_ >= sh_.options.max_retransmits) return;
      ++retries_;
      ++sh_.stats[static_cast<std::size_t>(self_)].retransmissions;
      send_capability();
    });
  }

  CentralShared& sh_;
  RobotId self_;
  Runtime* rt_ = nullptr;
  capwire::Capability cap_;
  bool acked_ = false;
  int retries_ = 0;
  TimerId timer_ = kNoTimer;
};

// The base station: a robot of the team (it knows its own capability) or a station node.
class CentralBase final : public Agent {
 public:
  explicit CentralBase(CentralShared& sh) : sh_(sh), self_(sh.base), is_robot_(!sh.options.station_node) {}

  void start(Runtime& rt) override {
    rt_ = &rt;
    if (is_robot_) {
      if (const auto* c = sh_.truth.before.find(self_)) kb_.update(*c);
    }
    expected_ = sh_.truth.before.present();
    rt_->schedule(seconds(sh_.options.collect_window), [this] {
      if (plans_started_ == 0) plan();
    });
    if (kb_.present() >= expected_) plan();
  }
  // A revived base has lost its knowledge: it collects again (robots resend only on change).
  void on_revive(Runtime& rt) override {
    kb_ = {};
    plans_started_ = 0;
    computing_ = false;
    start(rt);
  }

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    NodeStats& st = sh_.stats[static_cast<std::size_t>(self_)];
    const std::optional<capwire::Message> msg = receive_capability(bytes, st);
    if (!msg) return;
    const capwire::Message* m = &*msg;
    if (const auto* c = std::get_if<capwire::Capability>(m)) {
      // Only a robot speaks for itself here (no forwarding in this protocol).
      if (c->robot != from) return;
      const bool changed = kb_.update(*c);
      detail::send_counted(*rt_, from, capwire::CapabilityAck{c->robot, c->epoch}, st, sh_.change_at);
      if (!changed) return;
      if (plans_started_ > 0 || kb_.present() >= expected_) plan();
    } else if (const auto* ack = std::get_if<capwire::SolutionAck>(m)) {
      if (ack->plan == plan_no_) acked_.insert(from);
    }
  }

  void change() {
    // The base itself changes: it knows at once and re-plans.
    if (!rt_ || !is_robot_) return;
    if (const auto* c = sh_.truth.after.find(self_)) {
      if (kb_.update(*c)) plan();
    }
  }

 private:
  NodeStats& stats() { return sh_.stats[static_cast<std::size_t>(self_)]; }

  void plan() {
    ++plans_started_;
    if (computing_) {
      dirty_ = true;
      return;
    }
    computing_ = true;
    dirty_ = false;
    const PlanOutcome out = plan_from_knowledge(sh_.problem->scenario(), kb_, sh_.n, sh_.options.search);
    NodeStats& st = stats();
    ++st.plans;
    st.operations += static_cast<std::uint64_t>(out.operations);
    st.cpu_seconds += out.cpu_seconds;
    if (rt_->now() >= sh_.change_at) {
      st.maintenance_operations += static_cast<std::uint64_t>(out.operations);
      ++st.maintenance_plans;
    }
    const Time delay = seconds(static_cast<double>(out.operations) * sh_.options.seconds_per_operation);
    rt_->schedule(delay, [this, sol = out.solution] { publish(sol); });
  }

  void publish(const core::TeamSolution& solution) {
    computing_ = false;
    ++plan_no_;
    plan_ = to_plan(solution, plan_no_);
    if (is_robot_) {
      sh_.beliefs[static_cast<std::size_t>(self_)] = solution;
      sh_.belief_plan[static_cast<std::size_t>(self_)] = plan_no_;
      stats().plan_at = to_seconds(rt_->now());
    }
    acked_.clear();
    retries_ = 0;
    rt_->cancel(ack_timer_);
    broadcast_plan();
    if (dirty_) plan();
  }

  void broadcast_plan() {
    detail::send_counted(*rt_, kBroadcast, plan_, stats(), sh_.change_at);
    ack_timer_ = rt_->schedule(seconds(sh_.options.ack_timeout), [this] {
      bool missing = false;
      for (const auto& [robot, c] : kb_.entries())
        if (robot != self_ && !c.departed && !acked_.count(robot)) missing = true;
      if (!missing || retries_ >= sh_.options.max_retransmits) return;
      ++retries_;
      ++stats().retransmissions;
      broadcast_plan();
    });
  }

  CentralShared& sh_;
  RobotId self_;
  bool is_robot_;
  Runtime* rt_ = nullptr;
  KnowledgeBase kb_;
  std::size_t expected_ = 0;
  int plans_started_ = 0;
  bool computing_ = false, dirty_ = false;
  std::uint32_t plan_no_ = 0;
  capwire::SolutionPlan plan_;
  std::set<RobotId> acked_;
  int retries_ = 0;
  TimerId ack_timer_ = kNoTimer;
};

}  // namespace

PlanningResult run_central(const core::Problem& problem, const CentralOptions& options, const SimulatorOptions& sim_options,
                           const TraceHook& trace) {
  const int n = problem.size();
  if (auto e = options.validate(n); !e.empty()) throw std::invalid_argument("central options: " + e);
  if (options.change) {
    if (auto e = options.change->validate(problem.scenario()); !e.empty()) throw std::invalid_argument("central options: " + e);
  }
  CentralShared sh;
  sh.problem = &problem;
  sh.options = options;
  sh.n = n;
  sh.base = options.station_node ? n : options.base;
  sh.change_at = detail::change_time(options.change);
  sh.truth = team_truth(problem.scenario(), options.change);
  const int nodes = n + (options.station_node ? 1 : 0);
  sh.stats.assign(static_cast<std::size_t>(nodes), {});
  sh.beliefs.assign(static_cast<std::size_t>(n), std::nullopt);
  sh.belief_plan.assign(static_cast<std::size_t>(n), 0);

  SimulatorOptions so = sim_options;
  if (options.change && options.change->kind == TeamChangeKind::Join)
    so.network.outages.push_back({options.change->robot, 0, sh.change_at});
  Simulator sim(so);
  if (trace) sim.set_trace(trace);
  std::vector<CentralRobot*> robots(static_cast<std::size_t>(n), nullptr);
  CentralBase* base = nullptr;
  for (int r = 0; r < nodes; ++r) {
    if (r == sh.base) base = &sim.emplace_agent<CentralBase>(sh);
    else robots[static_cast<std::size_t>(r)] = &sim.emplace_agent<CentralRobot>(sh, r);
  }
  if (options.change && options.change->kind != TeamChangeKind::Join) {
    const RobotId who = options.change->robot;
    sim.events().schedule_at(sh.change_at, [&sim, &robots, base, who] {
      if (!sim.alive(who)) return;
      if (robots[static_cast<std::size_t>(who)]) robots[static_cast<std::size_t>(who)]->change();
      else base->change();
    });
  }
  sim.run();
  sim.stop();

  PlanningResult result;
  result.method = "central";
  result.seed = sim_options.seed;
  result.nodes = sh.stats;
  detail::finish(result, problem, options.change, sh.beliefs, sim);
  return result;
}

}  // namespace asymtre::distributed
