#include "asymtre/distributed/asymtre_d.hpp"

#include "asymtre/distributed/knowledge_base.hpp"
#include "asymtre/distributed/network_stats.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

namespace asymtre::distributed {

namespace {

using core::RobotIdx;

// The robots' final reports: a dead or departed robot reports nothing.
std::vector<std::optional<Belief>> beliefs_of(const std::vector<AsymtreDAgent*>& agents, const Host& sim) {
  std::vector<std::optional<Belief>> out(agents.size());
  for (std::size_t r = 0; r < agents.size(); ++r)
    if (sim.alive(static_cast<RobotId>(r)) && !agents[r]->departed()) out[r] = agents[r]->belief();
  return out;
}

}  // namespace

std::uint64_t NegotiationResult::messages() const {
  std::uint64_t m = 0;
  for (const AgentStats& a : robots) m += std::accumulate(a.sent.begin(), a.sent.end(), std::uint64_t{0});
  return m;
}

std::uint64_t NegotiationResult::bytes() const {
  std::uint64_t b = 0;
  for (const AgentStats& a : robots) b += std::accumulate(a.bytes.begin(), a.bytes.end(), std::uint64_t{0});
  return b;
}

nlohmann::json NegotiationResult::by_type() const {
  std::array<std::uint64_t, kMessageKinds> msgs{}, sizes{};
  for (const AgentStats& a : robots)
    for (std::size_t k = 0; k < kMessageKinds; ++k) {
      msgs[k] += a.sent[k];
      sizes[k] += a.bytes[k];
    }
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t k = 0; k < kMessageKinds; ++k)
    out[std::string(wire::paper_tag(static_cast<wire::MessageKind>(k + 1)))] = {{"messages", msgs[k]}, {"bytes", sizes[k]}};
  return out;
}

nlohmann::json NegotiationResult::protocol_stats() const {
  nlohmann::json j;
  std::uint64_t rank = 0, rounds = 0;
  for (const AgentStats& a : robots) {
    rank += a.rank_messages;
    rounds += a.rounds;
  }
  std::map<std::size_t, std::uint64_t> sizes;
  for (const AgentStats& a : robots)
    for (const auto& [size, count] : a.sizes) sizes[size] += count;
  nlohmann::json size_distribution = nlohmann::json::object();
  for (const auto& [size, count] : sizes) size_distribution[std::to_string(size)] = count;
  j["size_distribution"] = std::move(size_distribution);
  j["rank_messages_per_round"] = rounds ? static_cast<double>(rank) / static_cast<double>(rounds) : 0.0;
  add_network_stats(j, network);
  j["execution"] = {{"streams", streams},
                    {"detections", detections},
                    {"withdrawals", withdrawals},
                    {"renegotiations", renegotiations},
                    {"stale_streams", stale_streams}};
  if (team_changed)
    j["maintenance"] = {{"messages", maintenance_messages}, {"bytes", maintenance_bytes}, {"operations", maintenance_operations}};
  return j;
}

nlohmann::json NegotiationResult::stats() const {
  nlohmann::json j = protocol_stats();
  j["seed"] = seed;
  j["time_to_solution"] = time_to_solution;
  j["operations"] = operations;
  const std::uint64_t total = messages(), total_bytes = bytes();
  j["messages"] = total;
  j["bytes"] = total_bytes;
  j["mean_message_size"] = total ? static_cast<double>(total_bytes) / static_cast<double>(total) : 0.0;
  j["by_type"] = by_type();
  nlohmann::json per = nlohmann::json::array();
  for (const AgentStats& a : robots) {
    nlohmann::json pr{{"messages_sent", std::accumulate(a.sent.begin(), a.sent.end(), std::uint64_t{0})},
                      {"received", a.received},
                      {"rank_messages", a.rank_messages},
                      {"replies", a.replies},
                      {"operations", a.operations},
                      {"rounds", a.rounds}};
    pr["solved_at"] = a.solved_at ? nlohmann::json(*a.solved_at) : nlohmann::json(nullptr);
    pr["failed_at"] = a.failed_at ? nlohmann::json(*a.failed_at) : nlohmann::json(nullptr);
    per.push_back(std::move(pr));
  }
  j["robots"] = std::move(per);
  return j;
}

NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options, const SimulatorOptions& sim_options,
                                const StartOrder& order, TraceSink* trace) {
  return run_asymtre_d(problem, options, sim_options, order, trace ? jsonl_trace(*trace) : TraceHook{});
}

NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options, const SimulatorOptions& sim_options,
                                const StartOrder& order, const TraceHook& trace) {
  return run_asymtre_d(problem, options, sim_options, order, std::nullopt, trace);
}

NegotiationResult run_asymtre_d(const core::Problem& problem, const AsymtreDOptions& options, const SimulatorOptions& sim_options_in,
                                const StartOrder& order, const std::optional<TeamChange>& change, const TraceHook& trace) {
  if (const std::string e = options.validate(); !e.empty()) throw std::invalid_argument(e);
  if (change) {
    if (const std::string e = change->validate(problem.scenario()); !e.empty()) throw std::invalid_argument(e);
    if (options.sequential_help) throw std::invalid_argument("change: not supported with sequential_help");
  }
  SimulatorOptions sim_options = sim_options_in;
  const Time change_at = change ? seconds(change->at) : kForever;
  if (change && change->kind == TeamChangeKind::kJoin) sim_options.network.outages.push_back({change->robot, 0, change_at});
  const int n = problem.size();
  std::vector<Time> delay(static_cast<std::size_t>(n), 0);
  if (!order.order.empty()) {
    if (static_cast<int>(order.order.size()) != n) throw std::invalid_argument("order: must name every robot once");
    std::vector<char> seen(static_cast<std::size_t>(n), 0);
    for (std::size_t i = 0; i < order.order.size(); ++i) {
      const RobotIdx r = order.order[i];
      if (r < 0 || r >= n || seen[static_cast<std::size_t>(r)]) throw std::invalid_argument("order: must name every robot once");
      seen[static_cast<std::size_t>(r)] = 1;
      delay[static_cast<std::size_t>(r)] = static_cast<Time>(i) * seconds(order.start_gap);
    }
  }

  NegotiationResult res;
  res.seed = sim_options.seed;
  res.robots.assign(static_cast<std::size_t>(n), {});
  const std::unique_ptr<Host> host = make_host(sim_options);
  Host& sim = *host;
  std::vector<AsymtreDAgent*> agents;
  for (int r = 0; r < n; ++r)
    agents.push_back(&sim.emplace_agent<AsymtreDAgent>(knowledge_of(problem, r), options, delay[static_cast<std::size_t>(r)],
                                                       res.robots[static_cast<std::size_t>(r)]));
  NegotiationResult res_m;  // maintenance counters
  if (change) {
    // Negotiation traffic from the change on (the execution phase's streams are not maintenance).
    sim.set_trace([&res_m, change_at, trace](const TraceRecord& rec) {
      if (rec.kind == TraceKind::kSend && rec.time >= change_at &&
          !(rec.bytes.size() > 1 && rec.bytes[1] == static_cast<std::uint8_t>(wire::MessageKind::kStream))) {
        ++res_m.maintenance_messages;
        res_m.maintenance_bytes += rec.size;
      }
      if (trace) trace(rec);
    });
    const TeamChange c = *change;
    sim.at(change_at, [&sim, &agents, &res, &res_m, c] {
      for (const AgentStats& a : res.robots) res_m.maintenance_operations += a.operations;  // before the change
      if (!sim.alive(c.robot)) return;
      if (c.kind == TeamChangeKind::kLeave) agents[static_cast<std::size_t>(c.robot)]->leave();
      if (c.kind == TeamChangeKind::kSensorLoss) agents[static_cast<std::size_t>(c.robot)]->on_sensor_failure(c.sensor);
    });
  } else if (trace) {
    sim.set_trace(trace);
  }
  sample_beliefs(
      sim, sim_options.timeline_period,
      [&agents, &sim] {
        TeamView v{beliefs_of(agents, sim), std::vector<char>(agents.size(), 0)};
        for (std::size_t r = 0; r < agents.size(); ++r) v.live[r] = sim.alive(static_cast<RobotId>(r)) && !agents[r]->departed();
        return v;
      },
      sim_options.on_beliefs);
  if (options.sequential_help) {
    NegotiationResult::Sequential seq;
    const Time exec = seconds(options.execution_time);
    // Helps of their own durations (help_duration): a snapshot just before the earliest release,
    // which moves earlier when a shorter help starts meanwhile.
    const bool timed = static_cast<bool>(options.help_duration);
    auto earliest_release = [&] {
      Time t = kForever;
      for (std::size_t r = 0; r < agents.size(); ++r)
        if (sim.alive(static_cast<RobotId>(r)) && agents[r]->next_help_end() > sim.now()) t = std::min(t, agents[r]->next_help_end());
      return t;
    };
    for (Time k = 1;; ++k) {
      Time release = kForever;
      SimulationSummary part;
      if (timed) {
        release = earliest_release();
        part = sim.run(RunLimits{release == kForever ? kForever : release - 1, UINT64_MAX, [&] { return earliest_release() < release; }});
        if (part.reason == StopReason::kPredicate && k < 10000) continue;
      } else {
        part = sim.run(RunLimits{k * exec - 1, UINT64_MAX, {}});
      }
      seq.waves.push_back({to_seconds(sim.now()), beliefs_of(agents, sim)});
      if (part.reason == StopReason::kQuiet || part.reason == StopReason::kEventLimit || part.reason == StopReason::kMemoryLimit ||
          part.reason == StopReason::kWallLimit || k >= 10000)
        break;
      if (release != kForever) sim.run(RunLimits{release, UINT64_MAX, {}});  // the releases
    }
    res.sequential = std::move(seq);
  } else {
    sim.run();
  }
  sim.stop();
  res.network = sim.summary();
  res.beliefs = beliefs_of(agents, sim);
  res.change = change;
  for (std::size_t r = 0; r < agents.size(); ++r)
    if (sim.alive(static_cast<RobotId>(r))) res.open_holds += agents[r]->open_holds();
  for (const AgentStats& a : res.robots) {
    res.operations += a.operations;
    res.time_to_solution = std::max({res.time_to_solution, a.solved_at.value_or(0.0), a.failed_at.value_or(0.0)});
    res.streams += a.sent[static_cast<std::size_t>(wire::MessageKind::kStream) - 1];
    res.detections += a.detections;
    res.withdrawals += a.withdrawals;
    res.renegotiations += a.renegotiations;
    res.stale_streams += a.stale_streams;
  }
  if (change) {
    res.team_changed = true;
    res.maintenance_messages = res_m.maintenance_messages;
    res.maintenance_bytes = res_m.maintenance_bytes;
    res.maintenance_operations = res.operations - std::min(res.operations, res_m.maintenance_operations);
  }
  // Recovery: from the first fault to the last survivor solved again.
  std::optional<double> first;
  auto earliest = [&first](double t) { first = first ? std::min(*first, t) : t; };
  const double end = to_seconds(res.network.final_time);
  for (const Outage& o : sim_options_in.network.outages)
    if (to_seconds(o.die_at) <= end) earliest(to_seconds(o.die_at));
  for (const AppliedFault& f : res.network.faults)
    if (f.kind == AppliedFault::Kind::kDeath || f.kind == AppliedFault::Kind::kSensorFailure) earliest(f.at);
  if (change) earliest(change->at);
  res.fault_at = first;
  for (int r = 0; r < n; ++r) res.in_team.push_back(sim.alive(r) && !agents[static_cast<std::size_t>(r)]->departed() ? 1 : 0);
  return res;
}

}  // namespace asymtre::distributed
