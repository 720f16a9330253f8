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

std::optional<capwire::Message> receive_capability(std::span<const std::uint8_t> bytes, NodeStats& stats, Runtime& rt) {
  ++stats.received;
  if (!capwire::is_capability_kind(bytes)) {
    rt.reject(Rejection::kMalformed);
    return std::nullopt;
  }
  capwire::DecodeResult r = capwire::decode(bytes);
  if (auto* m = std::get_if<capwire::Message>(&r)) return std::move(*m);
  ++stats.malformed;
  rt.reject(Rejection::kMalformed);
  return std::nullopt;
}


namespace {

std::string check_seconds(const char* field, double v, bool allow_zero) {
  if (!std::isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0))
    return std::string(field) + ": " + std::to_string(v) + (allow_zero ? " must be finite and >= 0" : " must be finite and > 0");
  return "";
}

}  // namespace

const char* to_string(NodeOutcome outcome) {
  switch (outcome) {
    case NodeOutcome::kSolved: return "solved";
    case NodeOutcome::kFailed: return "failed";
    case NodeOutcome::kWaiting: return "waiting";
  }
  return "unknown";
}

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

nlohmann::json PlanningResult::by_type() const {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t k = 0; k < capwire::kKinds; ++k) {
    std::uint64_t m = 0, b = 0;
    for (const auto& n : nodes) {
      m += n.sent[k];
      b += n.bytes[k];
    }
    out[std::string(capwire::kind_name(static_cast<capwire::Kind>(k + 0x10)))] = {{"messages", m}, {"bytes", b}};
  }
  return out;
}

nlohmann::json PlanningResult::protocol_stats() const {
  nlohmann::json j;
  std::uint64_t retrans = 0, malformed = 0;
  for (const auto& n : nodes) {
    retrans += n.retransmissions;
    malformed += n.malformed;
  }
  j["retransmissions"] = retrans;
  j["malformed"] = malformed;
  j["without_plan"] = without_plan;
  j["failed_explicitly"] = failed_explicitly;
  j["failure_reasons"] = failure_reasons;
  j["retransmission"] = retransmission.to_json();
  j["execution"] = {{"enabled", execution.enabled}, {"period", execution.period},
                    {"detection_timeout", execution.detection_timeout}, {"duration", execution.duration}};
  j["detections"] = detections;
  j["elections"] = elections;
  j["replans_on_detection"] = replans_on_detection;
  j["restarts"] = restarts;  // new incarnations heard, summed over the nodes
  j["agreement"] = agreement;
  j["distinct_solutions"] = distinct_solutions;
  j["disagreeing_robots"] = disagreeing_robots;
  j["consistency"] = {{"messages", consistency_messages}, {"bytes", consistency_bytes}};
  j["network"] = {{"deliveries", network.deliveries}, {"losses", network.losses}, {"dead_drops", network.dead_drops},
                  {"collision_drops", network.collision_drops}, {"events", network.events_executed}, {"final_time", to_seconds(network.final_time)}};
  // Hostile or inconsistent messages rejected by the robots (runtime.hpp Rejection), by reason.
  nlohmann::json rejected = nlohmann::json::object();
  for (int k = 0; k < kRejections; ++k)
    rejected[to_string(static_cast<Rejection>(k))] = network.rejected[static_cast<std::size_t>(k)];
  j["rejected_messages"] = std::move(rejected);
  return j;
}

nlohmann::json PlanningResult::stats() const {
  nlohmann::json j = protocol_stats();
  j["method"] = method;
  j["seed"] = seed;
  j["time_to_solution"] = time_to_solution;
  j["operations"] = operations;
  j["cpu_seconds"] = cpu_seconds;
  const auto total = messages(), total_bytes = bytes();
  j["messages"] = total;
  j["bytes"] = total_bytes;
  j["mean_message_size"] = total ? static_cast<double>(total_bytes) / static_cast<double>(total) : 0.0;
  j["by_type"] = by_type();
  j["cascaded_failures"] = cascaded_failures;
  j["maintenance"] = {{"team_changed", team_changed}, {"messages", maintenance_messages}, {"bytes", maintenance_bytes},
                      {"operations", maintenance_operations}, {"replans", maintenance_replans}};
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
                 check_seconds("collect_window", collect_window, true)})
    if (!e.empty()) return e;
  if (auto e = retransmission.validate("retransmission"); !e.empty()) return e;
  if (auto e = execution.validate(); !e.empty()) return e;
  if (fallback && !execution.enabled) return "fallback: needs the execution phase (execution.enabled) to detect a silent base";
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
  // Heartbeats are execution traffic, not maintenance (as ASyMTRe-D's streams are not).
  if (mission_time(rt) >= change_at && !std::holds_alternative<capwire::Heartbeat>(m)) {
    ++stats.maintenance_messages;
    stats.maintenance_bytes += b.size();
  }
  if (to == kBroadcast) rt.broadcast(std::move(b));
  else rt.send(to, std::move(b));
}

Time tally_search(NodeStats& stats, const PlanOutcome& outcome, Time started, Time change_at, double seconds_per_operation) {
  ++stats.plans;
  stats.operations += static_cast<std::uint64_t>(outcome.operations);
  stats.cpu_seconds += outcome.cpu_seconds;
  if (started >= change_at) {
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

RobotId relies_on(const core::TeamSolution& plan, RobotId self, const std::set<RobotId>& silent) {
  if (silent.empty()) return kBroadcast;
  std::vector<char> seen(plan.robots.size(), 0);
  std::vector<RobotId> todo{self};
  while (!todo.empty()) {
    const RobotId r = todo.back();
    todo.pop_back();
    if (r < 0 || static_cast<std::size_t>(r) >= plan.robots.size() || seen[static_cast<std::size_t>(r)]) continue;
    seen[static_cast<std::size_t>(r)] = 1;
    if (const auto& a = plan.robots[static_cast<std::size_t>(r)])
      for (const auto& rc : a->receive) {
        if (silent.count(rc.from)) return rc.from;
        todo.push_back(rc.from);
      }
  }
  return kBroadcast;
}

std::uint32_t plan_key(const core::TeamSolution& plan) {
  std::uint32_t h = 2166136261U;  // FNV-1a over the encoded plan
  for (std::uint8_t b : capwire::encode(capwire::Message{to_plan(plan, 0)})) h = (h ^ b) * 16777619U;
  h &= ~kConfirmedBit;
  return h == 0 ? 1 : h;  // 0: no plan
}

RobotId unconfirmed(const core::TeamSolution& plan, RobotId self, std::uint32_t key, const std::vector<Announced>& heard,
                    Time since) {
  if (self < 0 || static_cast<std::size_t>(self) >= plan.robots.size() || !plan.robots[static_cast<std::size_t>(self)]) return kBroadcast;
  for (const auto& rc : plan.robots[static_cast<std::size_t>(self)]->receive) {
    if (rc.from < 0 || static_cast<std::size_t>(rc.from) >= heard.size()) return rc.from;
    const Announced& a = heard[static_cast<std::size_t>(rc.from)];
    if (a.key != (key | kConfirmedBit) || a.at < since) return rc.from;
  }
  return kBroadcast;
}

KnowledgeBase without(const KnowledgeBase& kb, const std::set<RobotId>& silent) {
  if (silent.empty()) return kb;
  KnowledgeBase out;
  for (const auto& [robot, c] : kb.entries())
    if (!silent.count(robot)) out.update(c);
  return out;
}

void outcomes(PlanningResult& result, const std::vector<PlanningAgent*>& robots, const Host& sim,
              const std::optional<TeamChange>& change) {
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const auto id = static_cast<RobotId>(r);
    if (!sim.alive(id) || (change && change->kind == TeamChangeKind::Leave && change->robot == id)) continue;
    switch (robots[r]->outcome()) {
      case NodeOutcome::kSolved: break;
      case NodeOutcome::kFailed:
        result.failed_explicitly.push_back(id);
        result.failure_reasons.push_back(robots[r]->failure_reason());
        break;
      case NodeOutcome::kWaiting: break;  // reported through Belief::waiting (finish())
    }
  }
  for (const auto& n : result.nodes) {
    result.detections += n.detections;
    result.elections += n.elections;
    result.replans_on_detection += n.replans_on_detection;
    result.restarts += n.restarts;
  }
}

TeamView team_view(const std::vector<PlanningAgent*>& agents, int n, const Host& sim, const std::optional<TeamChange>& change) {
  TeamView v{std::vector<std::optional<Belief>>(static_cast<std::size_t>(n)), std::vector<char>(static_cast<std::size_t>(n), 0)};
  const bool left = change && change->kind == TeamChangeKind::Leave && sim.now() >= seconds(change->at);
  for (int r = 0; r < n; ++r) {
    if (!sim.alive(r) || (left && change->robot == r)) continue;
    v.live[static_cast<std::size_t>(r)] = 1;
    v.beliefs[static_cast<std::size_t>(r)] = agents[static_cast<std::size_t>(r)]->belief();
  }
  return v;
}

int roster_size(int n, const std::optional<TeamChange>& change) {
  return n - (change && change->kind == TeamChangeKind::Join ? 1 : 0);
}

}  // namespace planning

namespace planning {

void finish(PlanningResult& result, const core::Problem& problem, const std::optional<TeamChange>& change,
            const std::vector<std::optional<Belief>>& beliefs, const std::vector<bool>& holds_plan, const Host& sim) {
  const int n = problem.size();
  result.team_changed = change.has_value();
  result.change = change;
  result.beliefs = beliefs;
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

// One node of the central protocol: a robot, the base station, or both in turn (central-fallback
// elects a robot to the role). Knows its own capability (robots), the base it was deployed with,
// the library, C_max, the roster size and the protocol options; learns the rest from messages.
class CentralNode final : public PlanningAgent {
 public:
  CentralNode(const RobotKnowledge& knowledge, bool is_robot, RobotId base, const CentralOptions& options, int roster,
              Time change_at, NodeStats& stats)
      : options_(options), self_(knowledge.self), deployed_base_(base), roster_(roster), team_size_(knowledge.team_size),
        c_max_(knowledge.c_max), change_at_(change_at), stats_(stats), library_(knowledge.library), knowledge_(knowledge),
        beat_(planning::heartbeat_options(options.execution), [this](RobotId) { heartbeat(); }),
        monitor_(options.execution, [this](RobotId r) { silent(r); }),
        end_(options.execution.end()), freeze_(planning::freeze_time(options.execution)) {
    if (is_robot) cap_ = own_capability(knowledge);
  }

  void start(Runtime& rt) override {
    rt_ = &rt;
    base_ = deployed_base_;
    term_ = 0;
    suspected_.clear();
    base_silent_ = false;
    attach();
    if (is_base()) begin_base(roster_);
    else announce();
  }
  // A revived node has lost its volatile state (paper/MODEL.md "Incarnations"): it starts again
  // as its deployment made it, a new incarnation, keeping only what it holds in stable storage
  // — its incarnation number, its plan counter (so its plans stay numbered above every plan it
  // published before) and its capability (its hardware; a sensor that failed stays failed). Its
  // heartbeats carry the new incarnation: the base re-plans for a revived robot, robots
  // re-announce to a revived base, which collects again.
  void on_revive(Runtime& rt) override {
    rt_ = &rt;  // a node killed at its start mark revives without having started
    ++incarnation_;
    forget();
    revived_without_plan_ = true;
    start(rt);
  }

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const std::optional<capwire::Message> msg = receive_capability(bytes, stats_, *rt_);
    if (!msg) return;
    heard(from);
    if (const auto* c = std::get_if<capwire::Capability>(&*msg)) {
      // Only a robot speaks for itself here (no forwarding in this protocol), to the base.
      if (c->robot != from) return rt_->reject(Rejection::kSpoofedSender);
      if (c->robot >= team_size_) return rt_->reject(Rejection::kUnknownSender);  // a station node has no capability
      if (!is_base()) return rt_->reject(Rejection::kUnsolicited);
      const bool changed = kb_.update(*c);
      if (options_.retransmission.acknowledged) {
        send(from, capwire::CapabilityAck{c->robot, c->epoch});
        rt_->mark(Moment::kFirstReply);  // the base's first answer to a robot
      }
      if (!changed) return rt_->reject(Rejection::kDuplicate);  // acknowledged again, not applied again
      if (plans_started_ > 0 || ready()) plan();
    } else if (const auto* ack = std::get_if<capwire::CapabilityAck>(&*msg)) {
      if (ack->robot != self_) return rt_->reject(Rejection::kMisaddressed);
      if (from != base_ || !cap_ || ack->epoch != cap_->epoch) return rt_->reject(Rejection::kUnsolicited);
      if (cap_acked_) return rt_->reject(Rejection::kDuplicate);
      cap_acked_ = true;
    } else if (const auto* plan = std::get_if<capwire::SolutionPlan>(&*msg)) {
      if (is_base() || from != base_) return rt_->reject(Rejection::kUnsolicited);
      if (confirmed_) return;  // its dependents may have heard it confirmed: it keeps that plan
      if (!held_ || from != plan_base_ || plan->plan > held_plan_) {
        held_plan_ = plan->plan;
        plan_base_ = from;
        hold(from_plan(*plan, team_size_));
      } else {
        rt_->reject(Rejection::kDuplicate);  // not newer than the plan it holds; acknowledged again
      }
      if (options_.retransmission.acknowledged) send(base_, capwire::SolutionAck{plan->plan});
    } else if (const auto* ack2 = std::get_if<capwire::SolutionAck>(&*msg)) {
      if (!is_base() || ack2->plan != plan_no_) return rt_->reject(Rejection::kUnsolicited);
      if (!acked_.insert(from).second) rt_->reject(Rejection::kDuplicate);
    } else if (const auto* hb = std::get_if<capwire::Heartbeat>(&*msg)) {
      if (hb->base && from != base_ && !options_.fallback)
        return rt_->reject(Rejection::kUnsolicited);  // no elections in plain central: not our base
      if (from >= 0) {  // link sources are nodes (screened)
        if (static_cast<std::size_t>(from) >= peer_plan_.size()) peer_plan_.resize(static_cast<std::size_t>(from) + 1);
        planning::Announced& a = peer_plan_[static_cast<std::size_t>(from)];
        // An older incarnation cannot speak after a newer one (the dead send nothing): stale.
        if (hb->incarnation < a.incarnation) return rt_->reject(Rejection::kUnsolicited);
        const bool restarted = planning::restarted(a, hb->incarnation, incarnation_);
        a = {hb->plan, rt_->now(), hb->incarnation, true};
        if (restarted) incarnation_changed(from);
      }
      // A robot announcing an older plan missed the newer one (every copy lost): send it again.
      // After the freeze heartbeats announce plan keys: a robot announcing another plan than the
      // final one gets it again.
      // (A robot that left announces no plan after the freeze: it needs none.)
      if (is_base() && !hb->base && plan_no_ > 0 &&
          (frozen() ? (hb->plan & ~planning::kConfirmedBit) != plan_key_ && !departed(from)
                    : (hb->plan & ~planning::kConfirmedBit) < plan_no_))
        send(from, plan_);
      confirm();
      if (hb->base && from != base_) claim_heard(from, hb->term);
    } else {
      rt_->reject(Rejection::kUnsolicited);  // digests and capability requests are replicated's
    }
  }

  void on_sensor_failure(int sensor) override {
    if (!rt_ || !cap_) return;
    change(TeamChange{TeamChangeKind::SensorLoss, self_, sensor, to_seconds(mission_time(*rt_))});
  }

  // The robot itself changes (its sensor fails, it leaves): it re-announces (the base robot
  // knows at once and re-plans).
  void change(const TeamChange& c) override {
    if (!rt_ || !cap_) return;
    cap_ = planning::changed_capability(*cap_, c);
    if (cap_->departed) {
      held_.reset();
      held_key_ = 0;
    }
    // What it runs or provides may need what it lost: its plan is void until a new one comes.
    if (held_ && !is_base()) void_ = true;
    if (is_base()) {
      if (kb_.update(*cap_)) plan();
    } else {
      announce();
    }
  }

  std::optional<Belief> belief() const override {
    if (!cap_ || cap_->departed) return std::nullopt;
    if (!held_) {
      if (!failure_.empty()) return std::nullopt;  // an explicit failure: believes nothing
      Belief w;
      w.waiting = true;
      return w;
    }
    Belief b = planning::belief_from_plan(*held_, self_);
    // Confirmed, its direct providers announced this plan confirmed after the freeze, and theirs
    // before them: an older suspicion of a robot further up its chain (a bursty link of its own
    // to that robot) no longer says anything (soak seed 3, trial 2248: r4 confirmed through r1,
    // still suspecting r1's provider r2, dropped its solution, and its receiver r3, confirmed
    // by r4, believed in help r4 no longer gave).
    if ((!confirmed_ && planning::relies_on(*held_, self_, suspected_) != kBroadcast) || void_ || (frozen() && !confirmed_))
      b.own.reset();
    return b;
  }
  const std::optional<core::TeamSolution>& held() const override { return held_; }

  NodeOutcome outcome() const override {
    if (const auto b = belief(); b && b->own) return NodeOutcome::kSolved;
    if (held_ || !failure_.empty() || !cap_ || cap_->departed) return NodeOutcome::kFailed;
    return NodeOutcome::kWaiting;
  }
  std::string failure_reason() const override {
    if (held_) {
      const RobotId dead = confirmed_ ? kBroadcast : planning::relies_on(*held_, self_, suspected_);
      if (dead != kBroadcast) return "relies on robot " + std::to_string(dead) + ", which fell silent";
      if (void_) return "it lost a sensor and no new plan came";
      if (frozen() && !confirmed_)
        return "robot " + std::to_string(unconfirmed()) + " did not confirm plan " + std::to_string(held_plan_) + " at the end";
      if (!belief() || !belief()->own) return "the plan leaves it unsolved";
      return "";
    }
    return failure_;
  }

  void on_stop() override { stats_.retransmissions = cap_tx_.retransmissions() + plan_tx_.retransmissions(); }

 private:
  bool is_base() const { return base_ == self_; }
  bool executing() const { return options_.execution.enabled && rt_->now() < end_; }
  // Plans no longer change (the base publishes none): heartbeats now announce final plans.
  bool frozen() const { return options_.execution.enabled && rt_->now() >= freeze_; }
  // After the freeze: the first provider that did not announce the plan it holds, confirmed.
  RobotId unconfirmed() const {
    if (!held_) return kBroadcast;
    return planning::unconfirmed(*held_, self_, held_key_, peer_plan_, freeze_);
  }
  void confirm() {
    if (!confirmed_ && held_ && !void_ && frozen() && unconfirmed() == kBroadcast) confirmed_ = true;
  }

  void send(RobotId to, const capwire::Message& m) { planning::send_counted(*rt_, to, m, stats_, change_at_); }

  void attach() {
    // The mission's instants on this robot's clock.
    end_ = options_.execution.end_on(*rt_);
    freeze_ = rt_->mission_start() + planning::freeze_time(options_.execution);
    beat_.attach(*rt_);
    monitor_.attach(*rt_);
    if (!options_.execution.enabled) return;
    beat_.add(kBroadcast);
    if (!is_base()) monitor_.expect(base_);
    if (rt_->now() < end_)
      rt_->schedule(end_ - rt_->now(), [this] {
        if (!is_base() && !held_ && failure_.empty()) failure_ = "no plan from the base station by the end of the mission";
      });
  }

  void heartbeat() {
    confirm();
    // Plan numbers until the freeze (the base resends a newer plan to a robot announcing an older
    // one), then the key of the plan's content (the confirmation compares what plans say).
    std::uint32_t plan = is_base() && !cap_ ? plan_no_ : held_plan_;
    if (frozen() && plan != 0) plan = is_base() && !cap_ ? plan_key_ : held_key_;
    send(kBroadcast, capwire::Heartbeat{term_, void_ ? 0 : plan | (confirmed_ ? planning::kConfirmedBit : 0), is_base(), incarnation_});
  }

  bool departed(RobotId r) const {
    const capwire::Capability* c = kb_.find(r);
    return c && c->departed;
  }

  // Node `r` announced a new incarnation: the old one died (inside a detection timeout, or this
  // node would have suspected it) and took its volatile state along.
  void incarnation_changed(RobotId r) {
    ++stats_.restarts;
    if (r == base_ && !is_base()) {
      // The base lost what it knew: tell it again (it plans once it knows the roster, or at the
      // end of its collect window). The plan held stays until a newer one comes.
      announce();
    } else if (is_base() && plans_started_ > 0) {
      // A robot lost its plan: plan again (number + 1), which every robot hears.
      ++stats_.replans_on_detection;
      plan();
    }
  }

  // Everything volatile, as before the node first started (on_revive).
  void forget() {
    rt_->cancel(election_);
    election_ = kNoTimer;
    rt_->cancel(collect_);
    collect_ = kNoTimer;
    cap_tx_.stop();
    plan_tx_.stop();
    cap_acked_ = false;
    announced_ = false;
    held_.reset();
    held_plan_ = 0;
    held_key_ = 0;
    plan_base_ = kBroadcast;
    failure_.clear();
    peer_plan_.clear();
    void_ = false;
    confirmed_ = false;
    kb_ = {};
    plans_started_ = 0;
    expected_ = 0;
    computing_ = false;
    dirty_ = false;
    plan_ = {};
    plan_key_ = 0;
    acked_.clear();
  }

  // Any message is a sign of life.
  void heard(RobotId from) {
    if (!options_.execution.enabled) return;
    if (executing() && !monitor_.heard(from)) monitor_.expect(from);
    if (suspected_.empty() || suspected_.erase(from) == 0) return;
    if (from == base_ && base_silent_) {
      // The base is back (revived, or a partition healed): tell it who we are again.
      base_silent_ = false;
      rt_->cancel(election_);
      announce();
      return;
    }
    membership_changed();
  }

  void silent(RobotId r) {
    ++stats_.detections;
    suspected_.insert(r);
    if (r == base_ && !is_base()) {
      base_silent_ = true;
      if (!options_.fallback) {
        if (!held_ && failure_.empty()) failure_ = "the base station fell silent before sending a plan";
        return;
      }
      // Lowest live id first: wait one period per lower id not known to be dead.
      int rank = 0;
      for (RobotId i = 0; i < self_ && i < roster_; ++i)
        if (i != base_ && !suspected_.count(i)) ++rank;
      const std::uint32_t term = term_;
      rt_->cancel(election_);
      election_ = rt_->schedule(seconds(options_.execution.period * rank), [this, term] {
        if (term_ == term && base_silent_) claim();
      });
      return;
    }
    membership_changed();
  }

  // A node fell silent or came back: the base plans without (with) it.
  void membership_changed() {
    if (!is_base() || plans_started_ == 0) return;
    ++stats_.replans_on_detection;
    plan();
  }

  // central-fallback: this robot takes the base role for term + 1.
  void claim() {
    ++term_;
    ++stats_.elections;
    base_ = self_;
    base_silent_ = false;
    cap_tx_.stop();
    plan_no_ = std::max(plan_no_, held_plan_);
    int expected = 0;
    for (RobotId i = 0; i < roster_; ++i)
      if (!suspected_.count(i)) ++expected;
    begin_base(expected);
    heartbeat();  // the claim
  }

  void claim_heard(RobotId from, std::uint32_t term) {
    if (term < term_ || (term == term_ && from > base_)) return;
    const bool was_base = is_base();
    base_ = from;
    term_ = term;
    base_silent_ = false;
    suspected_.erase(from);
    rt_->cancel(election_);
    if (was_base) {
      plan_tx_.stop();
      rt_->cancel(collect_);
    }
    if (executing()) monitor_.expect(from);
    announce();
  }

  // --- robot side ---
  void announce() {
    if (!cap_) return;
    cap_acked_ = false;
    const bool first = !announced_;
    announced_ = true;
    cap_tx_.start(
        *rt_, options_.retransmission, [this](int) { send(base_, *cap_); }, [this] { return cap_acked_; });
    if (first) rt_->mark(Moment::kFirstReply);
  }

  void hold(std::optional<core::TeamSolution> plan) {
    const bool first = !held_;
    held_ = cap_ && cap_->departed ? std::nullopt : std::move(plan);
    held_key_ = held_ ? planning::plan_key(*held_) : 0;
    // A plan the base computed before it knew this robot's sensor loss may need the lost sensor
    // (soak seed 3 trial 624: the loss at the start, the plan from the first capability, the
    // newer plan lost while the robot was dead, then the base died): void as well.
    void_ = held_ && cap_ && cap_->epoch > 0 && !is_base() && !own_part_possible(*held_);
    stats_.plan_at = to_seconds(mission_time(*rt_));
    failure_.clear();
    if (first && held_) {
      rt_->mark(Moment::kConfirmed);
      rt_->mark(Moment::kExecuting);
    }
  }

  // --- base side ---
  void begin_base(int expected) {
    kb_ = {};
    plans_started_ = 0;
    computing_ = false;
    dirty_ = false;
    acked_.clear();
    expected_ = expected;
    if (cap_) kb_.update(*cap_);
    rt_->cancel(collect_);
    collect_ = rt_->schedule(seconds(options_.collect_window), [this] {
      if (plans_started_ == 0) plan();
    });
    if (ready()) plan();
  }

  int known_present() const {
    int n = 0;
    for (const auto& [robot, c] : kb_.entries())
      if (!c.departed && !suspected_.count(robot)) ++n;
    return n;
  }
  bool ready() const { return known_present() >= expected_; }

  void plan() {
    if (final_out()) return;
    ++plans_started_;
    if (computing_) {
      dirty_ = true;
      return;
    }
    computing_ = true;
    dirty_ = false;
    const PlanOutcome out =
        plan_from_knowledge(library_, planning::without(kb_, suspected_), team_size_, c_max_, options_.search);
    const Time cost = planning::tally_search(stats_, out, mission_time(*rt_), change_at_, options_.seconds_per_operation);
    const std::uint32_t term = term_;
    rt_->compute(cost, [this, term, sol = out.solution] {
      computing_ = false;
      if (is_base() && term == term_ && !final_out()) publish(sol);
    });
  }

  // After the freeze the final plan is out and no other is published; a base revived since then
  // forgot it and publishes one more from what the robots announce again (the same knowledge
  // gives the same plan, so the robots confirmed by its old incarnation still hold).
  bool final_out() const { return frozen() && plan_no_ > 0 && !revived_without_plan_; }

  void publish(const core::TeamSolution& solution) {
    revived_without_plan_ = false;
    ++plan_no_;
    plan_ = to_plan(solution, plan_no_);
    plan_key_ = planning::plan_key(solution);
    if (cap_) {
      held_plan_ = plan_no_;
      plan_base_ = self_;
      hold(solution);
    } else {
      // A station node's moments: its plan is out, the team executes.
      rt_->mark(Moment::kConfirmed);
      rt_->mark(Moment::kExecuting);
    }
    acked_.clear();
    plan_tx_.start(
        *rt_, options_.retransmission, [this](int) { send(kBroadcast, plan_); },
        [this] {
          for (const auto& [robot, c] : kb_.entries())
            if (robot != self_ && !c.departed && !suspected_.count(robot) && !acked_.count(robot)) return false;
          return true;
        });
    if (dirty_) plan();
  }

  const CentralOptions& options_;
  // Stable storage (survives a death): the incarnation number, the plan counter plan_no_ and the
  // capability cap_ (below).
  std::uint32_t incarnation_ = 0;
  RobotId self_, deployed_base_;
  int roster_, team_size_;
  double c_max_;
  Time change_at_;
  NodeStats& stats_;
  core::Scenario library_;
  RobotKnowledge knowledge_;  // as deployed; own_part_possible() applies its sensor losses

  // Its own part of `plan` (what it runs and what it provides) is possible with the sensors it
  // has now (its capability).
  bool own_part_possible(const core::TeamSolution& plan) const {
    if (!cap_ || self_ < 0 || static_cast<std::size_t>(self_) >= plan.robots.size()) return true;
    RobotKnowledge k = knowledge_;
    std::vector<core::SensorId>& sensors = k.library.robot_types[static_cast<std::size_t>(k.robot().type)].sensors;
    std::erase_if(sensors, [this](core::SensorId x) {
      return !std::binary_search(cap_->sensors.begin(), cap_->sensors.end(), static_cast<std::uint32_t>(x));
    });
    const core::Problem model = own_problem(k);
    const std::optional<core::Assignment>& mine = plan.robots[static_cast<std::size_t>(self_)];
    const int own = mine ? core::find_potential(model, 0, *mine) : -1;
    if (mine && own < 0) return false;
    for (const std::optional<core::Assignment>& a : plan.robots)
      if (a)
        for (const core::Receipt& rc : a->receive)
          if (rc.from == self_) {
            const int i = model.find_item(rc.item);
            if (i < 0 || !model.service(0, own, i)) return false;
          }
    return true;
  }
  std::optional<capwire::Capability> cap_;  // nullopt: a station node
  Runtime* rt_ = nullptr;
  // Roles and liveness.
  RobotId base_ = 0;
  std::uint32_t term_ = 0;
  std::set<RobotId> suspected_;
  bool base_silent_ = false;
  TimerId election_ = kNoTimer;
  StreamSender beat_;
  StreamMonitor monitor_;
  Time end_, freeze_;  // the mission end and the freeze on its clock, converted at start (read per heartbeat)
  // Robot side.
  Retransmitter cap_tx_;
  bool cap_acked_ = false, announced_ = false;
  std::optional<core::TeamSolution> held_;
  std::uint32_t held_plan_ = 0;
  std::uint32_t held_key_ = 0;  // planning::plan_key(*held_) (0: none), announced after the freeze
  RobotId plan_base_ = kBroadcast;
  std::string failure_;
  // The plan each node last announced, by node id (key 0: nothing heard): a map insert per
  // heartbeat was most of central's cost at n = 1000.
  std::vector<planning::Announced> peer_plan_;
  bool void_ = false;       // it lost a sensor since its plan came
  bool confirmed_ = false;  // after the freeze: its providers confirmed the plan it holds
  // Base side.
  KnowledgeBase kb_;
  int plans_started_ = 0, expected_ = 0;
  bool computing_ = false, dirty_ = false;
  std::uint32_t plan_no_ = 0;  // stable: the last plan number it published
  bool revived_without_plan_ = false;  // revived, and published nothing since
  capwire::SolutionPlan plan_;
  std::uint32_t plan_key_ = 0;  // planning::plan_key of plan_
  std::set<RobotId> acked_;
  Retransmitter plan_tx_;
  TimerId collect_ = kNoTimer;
};

}  // namespace

std::unique_ptr<PlanningAgent> make_central_robot(const RobotKnowledge& knowledge, const CentralOptions& options, RobotId base,
                                                  Time change_at, NodeStats& stats) {
  return std::make_unique<CentralNode>(knowledge, true, base, options, knowledge.team_size, change_at, stats);
}

std::unique_ptr<PlanningAgent> make_central_base(const RobotKnowledge& knowledge, bool is_robot, const CentralOptions& options,
                                                 int roster, Time change_at, NodeStats& stats) {
  return std::make_unique<CentralNode>(knowledge, is_robot, knowledge.self, options, roster, change_at, stats);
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
  so.base = base_id;
  const std::unique_ptr<Host> host = make_host(so);
  Host& sim = *host;
  if (trace) sim.set_trace(trace);
  // Each node is built from what its robot knows (deployment), nothing else.
  std::vector<PlanningAgent*> agents;
  for (int r = 0; r < nodes; ++r) {
    NodeStats& st = stats[static_cast<std::size_t>(r)];
    const RobotKnowledge k = r < n ? knowledge_of(problem, r) : station_knowledge(problem, r);
    auto agent = r == base_id ? make_central_base(k, !options.station_node, options, roster, change_at, st)
                              : make_central_robot(k, options, base_id, change_at, st);
    agents.push_back(agent.get());
    sim.add_agent(std::move(agent));
  }
  if (options.change && options.change->kind != TeamChangeKind::Join) {
    const TeamChange c = *options.change;
    sim.at(change_at, [&sim, &agents, c] {
      if (sim.alive(c.robot)) agents[static_cast<std::size_t>(c.robot)]->change(c);
    });
  }
  sample_beliefs(sim, so.timeline_period, [&] { return planning::team_view(agents, n, sim, options.change); }, so.on_beliefs);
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
  result.method = options.fallback ? "central-fallback" : "central";
  result.seed = sim_options.seed;
  result.nodes = stats;
  result.retransmission = options.retransmission;
  result.execution = options.execution;
  planning::finish(result, problem, options.change, beliefs, holds, sim);
  planning::outcomes(result, std::vector<PlanningAgent*>(agents.begin(), agents.begin() + n), sim, options.change);
  return result;
}

}  // namespace asymtre::distributed
