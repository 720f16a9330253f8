#include "asymtre/distributed/planning_node.hpp"

#include <algorithm>

#include "asymtre/distributed/robot_knowledge.hpp"

namespace asymtre::distributed {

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
  if (change.kind == TeamChangeKind::kLeave) out.departed = true;
  if (change.kind == TeamChangeKind::kSensorLoss) std::erase(out.sensors, static_cast<std::uint32_t>(change.sensor));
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

RobotId unconfirmed(const core::TeamSolution& plan, RobotId self, std::uint32_t key, const std::vector<Announced>& heard, Time since) {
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

void outcomes(PlanningResult& result, const std::vector<PlanningAgent*>& robots, const Host& sim, const std::optional<TeamChange>& change) {
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const auto id = static_cast<RobotId>(r);
    if (!sim.alive(id) || (change && change->kind == TeamChangeKind::kLeave && change->robot == id)) continue;
    switch (robots[r]->outcome()) {
      case NodeOutcome::kSolved:
        break;
      case NodeOutcome::kFailed:
        result.failed_explicitly.push_back(id);
        result.failure_reasons.push_back(robots[r]->failure_reason());
        break;
      case NodeOutcome::kWaiting:
        break;  // reported through Belief::waiting (finish())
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
  const bool left = change && change->kind == TeamChangeKind::kLeave && sim.now() >= seconds(change->at);
  for (int r = 0; r < n; ++r) {
    if (!sim.alive(r) || (left && change->robot == r)) continue;
    v.live[static_cast<std::size_t>(r)] = 1;
    v.beliefs[static_cast<std::size_t>(r)] = agents[static_cast<std::size_t>(r)]->belief();
  }
  return v;
}

int roster_size(int n, const std::optional<TeamChange>& change) { return n - (change && change->kind == TeamChangeKind::kJoin ? 1 : 0); }

void finish(PlanningResult& result, const core::Problem& problem, const std::optional<TeamChange>& change,
            const std::vector<std::optional<Belief>>& beliefs, const std::vector<bool>& holds_plan, const Host& sim) {
  const int n = problem.size();
  result.team_changed = change.has_value();
  result.change = change;
  result.beliefs = beliefs;
  const bool leaver_known = change && change->kind == TeamChangeKind::kLeave;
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

PlanningResult run_planning_protocol(const core::Problem& problem, const Protocol& protocol, const SimulatorOptions& sim_options,
                                     const TraceHook& trace, const NodeFactory& make, const ResultTail& tail) {
  const int n = problem.size();
  const std::optional<TeamChange>& change = protocol.change;
  const Time change_at = change_time(change);
  std::vector<NodeStats> stats(static_cast<std::size_t>(protocol.nodes));
  SimulatorOptions so = sim_options;
  if (change && change->kind == TeamChangeKind::kJoin) so.network.outages.push_back({change->robot, 0, change_at});
  if (protocol.base) so.base = *protocol.base;
  const std::unique_ptr<Host> host = make_host(so);
  Host& sim = *host;
  if (trace) sim.set_trace(trace);
  std::vector<PlanningAgent*> agents;
  for (int r = 0; r < protocol.nodes; ++r) {
    auto agent = make(r, stats[static_cast<std::size_t>(r)], sim);
    agents.push_back(agent.get());
    sim.add_agent(std::move(agent));
  }
  if (change && change->kind != TeamChangeKind::kJoin) {
    const TeamChange c = *change;
    sim.at(change_at, [&sim, &agents, c] {
      if (sim.alive(c.robot)) agents[static_cast<std::size_t>(c.robot)]->change(c);
    });
  }
  sample_beliefs(
      sim, so.timeline_period, [&] { return team_view(agents, n, sim, change); }, so.on_beliefs);
  sim.run();
  sim.stop();

  std::vector<std::optional<Belief>> beliefs(static_cast<std::size_t>(n));
  std::vector<bool> holds(static_cast<std::size_t>(n), false);
  for (int r = 0; r < n; ++r) {
    holds[static_cast<std::size_t>(r)] = agents[static_cast<std::size_t>(r)]->held().has_value();
    if (sim.alive(r)) beliefs[static_cast<std::size_t>(r)] = agents[static_cast<std::size_t>(r)]->belief();
  }
  PlanningResult result;
  result.method = protocol.method;
  result.seed = sim_options.seed;
  result.nodes = stats;
  result.retransmission = protocol.retransmission;
  result.execution = protocol.execution;
  finish(result, problem, change, beliefs, holds, sim);
  const std::vector<PlanningAgent*> robots(agents.begin(), agents.begin() + n);
  outcomes(result, robots, sim, change);
  if (tail) tail(result, robots, sim);
  return result;
}

}  // namespace planning

}  // namespace asymtre::distributed
